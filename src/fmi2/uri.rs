//! `fmuResourceLocation` handling: a `file:` URI to a local path.

use std::path::PathBuf;

/// Turn a `file:` URI (`file:/p`, `file:///p`, `file://host/p`, percent-encoded)
/// into a path. The host, when present, is ignored: FMI masters pass
/// `localhost` or the machine's name for a local folder.
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .or_else(|| uri.strip_prefix("FILE:"))
        .ok_or_else(|| format!("resource location `{uri}` is not a file: URI"))?;
    let path = if let Some(after) = rest.strip_prefix("//") {
        match after.find('/') {
            Some(i) => &after[i..],
            None => return Err(format!("resource location `{uri}` has a host but no path")),
        }
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!("resource location `{uri}` is not an absolute path"));
    }
    Ok(PathBuf::from(percent_decode(path)?))
}

fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s.get(i + 1..i + 3).ok_or_else(|| format!("truncated percent escape in `{s}`"))?;
            let v = u8::from_str_radix(hex, 16).map_err(|_| format!("bad percent escape `%{hex}` in `{s}`"))?;
            out.push(v);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("percent-decoded `{s}` is not UTF-8"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_uri_forms_give_the_same_path() {
        for u in [
            "file:///tmp/a%20b/resources",
            "file:/tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources",
            "file://somehost/tmp/a b/resources",
        ] {
            assert_eq!(file_uri_to_path(u).unwrap(), PathBuf::from("/tmp/a b/resources"), "{u}");
        }
    }

    #[test]
    fn non_file_and_bad_escapes_are_refused() {
        assert!(file_uri_to_path("http://x/y").is_err());
        assert!(file_uri_to_path("file:///tmp/%zz").is_err());
        assert!(file_uri_to_path("file:///tmp/%2").is_err());
        assert!(file_uri_to_path("file:relative/path").is_err());
    }
}
