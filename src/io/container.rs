//! A versioned, checksummed binary container for serde payloads, and a cache
//! of them keyed by every input that shapes the payload.
//!
//! Layout: magic (8 bytes), kind (8 bytes, e.g. `b"BED\0\0\0\0\0"`), format
//! version (u32 LE), key length (u32 LE) and key (UTF-8: the canonical text of
//! the inputs), payload length (u64 LE), payload (bincode), FNV-1a 64 checksum
//! (u64 LE) of everything before it. Any mismatch is reported, never ignored.

use super::checksum::Fnv;
use serde::{de::DeserializeOwned, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"WSOILBIN";

/// Why a container could not be used.
#[derive(Debug, Clone, PartialEq)]
pub enum ContainerError {
    /// Not readable.
    Io(String),
    /// Not a container, or of another kind.
    NotContainer(String),
    /// Written by another format version.
    Version {
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        expected: u32,
    },
    /// Made from other inputs.
    KeyMismatch {
        /// Key in the file.
        found: String,
        /// Key asked for.
        expected: String,
    },
    /// Truncated, or its checksum does not match.
    Corrupt(String),
}

impl std::fmt::Display for ContainerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ContainerError::Io(e) => write!(f, "cannot read: {e}"),
            ContainerError::NotContainer(e) => write!(f, "not a file of this kind: {e}"),
            ContainerError::Version { found, expected } => {
                write!(f, "format version {found}, this build reads version {expected}")
            }
            ContainerError::KeyMismatch { found, expected } => {
                write!(f, "made from other inputs (file: {found}; wanted: {expected})")
            }
            ContainerError::Corrupt(e) => write!(f, "corrupt: {e}"),
        }
    }
}

/// Encode `payload` under `kind`, `version` and `key`.
pub fn encode<T: Serialize>(kind: &[u8; 8], version: u32, key: &str, payload: &T) -> Result<Vec<u8>, String> {
    let body = bincode::serialize(payload).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(body.len() + key.len() + 48);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(kind);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(key.len() as u32).to_le_bytes());
    out.extend_from_slice(key.as_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&body);
    let mut h = Fnv::new();
    h.write(&out);
    out.extend_from_slice(&h.finish().to_le_bytes());
    Ok(out)
}

/// Decode what [`encode`] wrote; `key = None` accepts any key. Returns the key too.
pub fn decode<T: DeserializeOwned>(
    bytes: &[u8],
    kind: &[u8; 8],
    version: u32,
    key: Option<&str>,
) -> Result<(String, T), ContainerError> {
    let take = |at: usize, n: usize| {
        bytes.get(at..at + n).ok_or_else(|| ContainerError::Corrupt(format!("truncated at {} bytes", bytes.len())))
    };
    if take(0, 8)? != MAGIC {
        return Err(ContainerError::NotContainer("bad magic".into()));
    }
    if take(8, 8)? != kind {
        return Err(ContainerError::NotContainer(format!(
            "kind {:?}, expected {:?}",
            String::from_utf8_lossy(take(8, 8)?),
            String::from_utf8_lossy(kind)
        )));
    }
    let found = u32::from_le_bytes(take(16, 4)?.try_into().unwrap());
    if found != version {
        return Err(ContainerError::Version { found, expected: version });
    }
    let klen = u32::from_le_bytes(take(20, 4)?.try_into().unwrap()) as usize;
    let kbytes = take(24, klen)?;
    let at = 24 + klen;
    let plen = u64::from_le_bytes(take(at, 8)?.try_into().unwrap()) as usize;
    let end = (at + 8).checked_add(plen).ok_or_else(|| ContainerError::Corrupt("bad length".into()))?;
    if bytes.len() != end + 8 {
        return Err(ContainerError::Corrupt(format!("{} bytes, header says {}", bytes.len(), end + 8)));
    }
    let mut h = Fnv::new();
    h.write(&bytes[..end]);
    if h.finish() != u64::from_le_bytes(bytes[end..].try_into().unwrap()) {
        return Err(ContainerError::Corrupt("checksum mismatch".into()));
    }
    let file_key =
        String::from_utf8(kbytes.to_vec()).map_err(|_| ContainerError::Corrupt("key is not UTF-8".into()))?;
    if let Some(k) = key {
        if k != file_key {
            return Err(ContainerError::KeyMismatch { found: file_key, expected: k.to_string() });
        }
    }
    let payload = bincode::deserialize(&bytes[at + 8..end]).map_err(|e| ContainerError::Corrupt(e.to_string()))?;
    Ok((file_key, payload))
}

/// Write bytes atomically (temporary file, then rename), so a crash never
/// leaves a half-written file under the final name.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    let mut f = std::fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    f.write_all(bytes).map_err(|e| format!("{}: {e}", tmp.display()))?;
    f.sync_all().ok();
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// What [`Cache::load_or_make`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum CacheOutcome {
    /// Loaded from the file.
    Loaded(PathBuf),
    /// Made and written, with the reason the file could not be used (None: there was none).
    Made(PathBuf, Option<String>),
}

/// A folder of containers, one file per key.
#[derive(Debug, Clone)]
pub struct Cache {
    /// The folder.
    pub dir: PathBuf,
}

impl Cache {
    /// File that holds `key`.
    pub fn path_for(&self, prefix: &str, key: &str) -> PathBuf {
        let mut h = Fnv::new();
        h.write(key.as_bytes());
        self.dir.join(format!("{prefix}-{:016x}.bin", h.finish()))
    }

    /// Load the payload for `key`, or make it with `make` and store it. A file
    /// that is corrupt, of another version or of other inputs is remade and the
    /// reason returned, never used.
    pub fn load_or_make<T: Serialize + DeserializeOwned>(
        &self,
        prefix: &str,
        kind: &[u8; 8],
        version: u32,
        key: &str,
        make: impl FnOnce() -> Result<T, String>,
    ) -> Result<(T, CacheOutcome), String> {
        let path = self.path_for(prefix, key);
        let reason = match std::fs::read(&path) {
            Ok(bytes) => match decode::<T>(&bytes, kind, version, Some(key)) {
                Ok((_, t)) => return Ok((t, CacheOutcome::Loaded(path))),
                Err(e) => Some(format!("{}: {e}", path.display())),
            },
            Err(_) => None,
        };
        // Fail before the (possibly long) make, not after it, when the result
        // could not be stored.
        probe_writable(&self.dir)
            .map_err(|e| format!("cannot store in the cache folder {}: {e}", self.dir.display()))?;
        let t = make()?;
        write_atomic(&path, &encode(kind, version, key, &t)?)?;
        Ok((t, CacheOutcome::Made(path, reason)))
    }
}

/// Create `dir` if needed and check that a file can be written in it.
pub fn probe_writable(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let probe = dir.join(format!(".probe-{}", std::process::id()));
    std::fs::write(&probe, b"")?;
    std::fs::remove_file(&probe)
}

#[cfg(test)]
mod tests {
    use super::*;

    const KIND: &[u8; 8] = b"TEST\0\0\0\0";

    #[test]
    fn round_trip_is_exact() {
        let v: Vec<f64> = (0..1000).map(|i| (i as f64).sin() * 1e-7).collect();
        let b = encode(KIND, 3, "k=1", &v).unwrap();
        let (k, w): (String, Vec<f64>) = decode(&b, KIND, 3, Some("k=1")).unwrap();
        assert_eq!(k, "k=1");
        assert!(v.iter().zip(&w).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn every_flipped_byte_is_refused() {
        let b = encode(KIND, 1, "key", &vec![1.0f64, 2.0, 3.0]).unwrap();
        for i in 0..b.len() {
            let mut c = b.clone();
            c[i] ^= 0x40;
            assert!(decode::<Vec<f64>>(&c, KIND, 1, Some("key")).is_err(), "flip at {i} accepted");
        }
        assert!(decode::<Vec<f64>>(&b[..b.len() - 1], KIND, 1, Some("key")).is_err());
    }

    #[test]
    fn other_version_kind_or_key_is_refused_with_the_reason() {
        let b = encode(KIND, 1, "key", &1u32).unwrap();
        assert!(matches!(decode::<u32>(&b, KIND, 2, None), Err(ContainerError::Version { found: 1, expected: 2 })));
        assert!(matches!(decode::<u32>(&b, b"OTHER\0\0\0", 1, None), Err(ContainerError::NotContainer(_))));
        assert!(matches!(decode::<u32>(&b, KIND, 1, Some("other")), Err(ContainerError::KeyMismatch { .. })));
    }

    #[test]
    fn cache_remakes_a_corrupt_file_and_says_why() {
        let dir = std::env::temp_dir().join(format!("wsoil-cache-test-{}", std::process::id()));
        let cache = Cache { dir: dir.clone() };
        let (v, o) = cache.load_or_make("t", KIND, 1, "a", || Ok(7u64)).unwrap();
        assert_eq!(v, 7);
        assert!(matches!(o, CacheOutcome::Made(_, None)));
        let (v, o) = cache.load_or_make("t", KIND, 1, "a", || Ok(8u64)).unwrap();
        assert_eq!(v, 7, "second call must load, not make");
        assert!(matches!(o, CacheOutcome::Loaded(_)));
        let p = cache.path_for("t", "a");
        let mut bytes = std::fs::read(&p).unwrap();
        let n = bytes.len();
        bytes[n - 12] ^= 1;
        std::fs::write(&p, bytes).unwrap();
        let (v, o) = cache.load_or_make("t", KIND, 1, "a", || Ok(9u64)).unwrap();
        assert_eq!(v, 9);
        match o {
            CacheOutcome::Made(_, Some(r)) => assert!(r.contains("checksum"), "{r}"),
            o => panic!("{o:?}"),
        }
        std::fs::remove_dir_all(dir).ok();
    }
}
