//! Bed files (the versioned, checksummed container of [`crate::io::container`])
//! and the bed cache keyed by [`BedSpec::key`].

use super::{make_bed, Bed, BedSpec};
use crate::io::container::{self, Cache, CacheOutcome};
use std::path::{Path, PathBuf};

/// Container kind of bed files.
pub const BED_KIND: &[u8; 8] = b"BED\0\0\0\0\0";
/// Format version of bed files: bump it when [`Bed`]'s serialised layout
/// changes, or when the engine makes a different bed from the same spec (a
/// cached bed must be what a fresh machine would make).
/// 2: [`BedSpec`](super::BedSpec) holds the size distribution.
/// 3: contact histories and partner shares stored in single precision
/// (issue 10 item 1): beds settle to different (statistically equal) states.
/// 4: [`TemplateSpec`](super::TemplateSpec) holds the last sphere's radius
/// ratio (the beds themselves are those of format 3).
pub const BED_FORMAT_VERSION: u32 = 4;

/// Write a bed file (atomically: a crash never leaves a half-written file).
pub fn save(bed: &Bed, path: &Path) -> Result<(), String> {
    let bytes = container::encode(BED_KIND, BED_FORMAT_VERSION, &bed.spec.key(), bed)?;
    container::write_atomic(path, &bytes)
}

/// Read a bed file. With `expect`, a file made from any other inputs is
/// refused; every refusal (unreadable, corrupt, other version, other inputs)
/// says why and names the file.
pub fn load(path: &Path, expect: Option<&BedSpec>) -> Result<Bed, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("bed file {}: {e}", path.display()))?;
    let key = expect.map(|s| s.key());
    let (file_key, bed): (String, Bed) = container::decode(&bytes, BED_KIND, BED_FORMAT_VERSION, key.as_deref())
        .map_err(|e| format!("bed file {}: {e}", path.display()))?;
    // The key is stored beside the payload; both must tell the same story.
    if file_key != bed.spec.key() {
        return Err(format!(
            "bed file {}: its key does not match the spec it holds (made by another factory version or material file?)",
            path.display()
        ));
    }
    Ok(bed)
}

/// Load the bed of `spec` from the cache in `cache_dir`, or make and store it.
/// A cached file that is corrupt, of another version or of other inputs is
/// remade and the outcome says why ([`CacheOutcome::Made`]).
pub fn load_or_make(
    spec: &BedSpec,
    cache_dir: &Path,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<(Bed, CacheOutcome), String> {
    spec.validate()?;
    let cache = Cache { dir: cache_dir.to_path_buf() };
    let key = spec.key();
    let (bed, outcome): (Bed, CacheOutcome) =
        cache.load_or_make("bed", BED_KIND, BED_FORMAT_VERSION, &key, || make_bed(spec, progress))?;
    Ok((bed, outcome))
}

/// The bed cache folder: `$WHEELSOIL_CACHE`, else `$XDG_CACHE_HOME/wheelsoil`,
/// else `~/.cache/wheelsoil`, else `wheelsoil-cache` in the temporary folder.
pub fn default_cache_dir() -> PathBuf {
    let env = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(d) = env("WHEELSOIL_CACHE") {
        return d;
    }
    if let Some(d) = env("XDG_CACHE_HOME") {
        return d.join("wheelsoil");
    }
    if let Some(h) = env("HOME") {
        return h.join(".cache").join("wheelsoil");
    }
    std::env::temp_dir().join("wheelsoil-cache")
}
