//! The moving soil patch behind the FMU (`dem.patch = moving`): its
//! parameters, its tile (made once and cached like the bed) and the particle
//! budget it needs. The patch itself is src/scene/patch.rs.

use super::variables::*;
use crate::bed::{self, BedSpec};
use crate::fmi2::model::{LogCategory, Values};
use crate::io::container::{Cache, CacheOutcome};
use crate::scene::wheel::{Bin, PatchConfig};
use std::path::{Path, PathBuf};

/// The patch the parameters ask for (None: `dem.patch = bin`).
pub fn patch_config(values: &Values) -> Result<Option<PatchConfig>, String> {
    Ok(match values.enumeration(DEM_PATCH)? {
        SoilPatch::Bin => None,
        SoilPatch::Moving => {
            Some(PatchConfig { size: values.real(DEM_PATCH_SIZE), track_length: values.real(DEM_TRACK_LENGTH) })
        }
    })
}

/// The tile's spec: a `dem.bed_width` square of the bed's soil.
pub fn tile_spec(spec: &BedSpec) -> BedSpec {
    bed::tile::tile_spec(spec, spec.width)
}

/// The scene's bin for a tile: its footprint and depth.
pub fn tile_bin(tile: &BedSpec) -> Bin {
    Bin { length: tile.length, width: tile.width, depth: tile.depth }
}

/// File name of a prebuilt tile under the FMU's `resources/beds/`.
pub fn prebuilt_tile_name(tile: &BedSpec) -> PathBuf {
    Cache { dir: PathBuf::new() }.path_for("tile", &format!("tile; {}", tile.key()))
}

/// Tiles a patch holds at most, about: the live square (2 `size` across,
/// straddling one more tile), its ring, and a ring-bordered band along
/// `track_length` of path, for `wheels` wheels.
pub fn tiles_estimate(size: f64, track_length: f64, side: f64, wheels: usize) -> u64 {
    let across = (2.0 * size / side).ceil() + 1.0 + 2.0;
    let track = (track_length / side).ceil() * 3.0;
    ((across * across + track) * wheels as f64).min(u64::MAX as f64 / 2.0) as u64
}

/// Find the tile: prebuilt in the FMU's resources, else in the cache folder
/// (`dem.bed_cache`, or the default cache), made there when missing.
pub fn find_tile(
    tile: &BedSpec,
    values: &Values,
    resources: Option<&Path>,
    log: &mut dyn FnMut(LogCategory, &str),
) -> Result<bed::Bed, String> {
    if let Some(res) = resources {
        let p = res.join("beds").join(prebuilt_tile_name(tile));
        if p.exists() {
            if let Ok(bytes) = std::fs::read(&p) {
                let key = format!("tile; {}", tile.key());
                match crate::io::container::decode::<bed::Bed>(
                    &bytes,
                    bed::tile::TILE_KIND,
                    bed::BED_FORMAT_VERSION,
                    Some(&key),
                ) {
                    Ok((_, b)) => {
                        let n = b.bodies.len();
                        log(LogCategory::Event, &format!("soil tile loaded from the FMU's resources ({n} particles)"));
                        return Ok(b);
                    }
                    Err(e) => log(LogCategory::Warning, &format!("prebuilt tile not used: {e}")),
                }
            }
        }
    }
    let dir = match values.string(DEM_BED_CACHE) {
        "" => bed::default_cache_dir(),
        d => PathBuf::from(d),
    };
    let (b, outcome) = bed::tile::load_or_make_tile(tile, &dir, &mut |_, _| {}).map_err(|e| {
        format!("the soil tile of dem.patch = moving: {e}. Remedy: set dem.bed_cache to a folder you can write to")
    })?;
    match outcome {
        CacheOutcome::Loaded(p) => log(LogCategory::Event, &format!("soil tile loaded from {}", p.display())),
        CacheOutcome::Made(p, _) => log(
            LogCategory::Event,
            &format!(
                "soil tile made ({} particles, {:.1} s) and cached in {}",
                b.bodies.len(),
                b.stats.make_seconds,
                p.display()
            ),
        ),
    }
    Ok(b)
}
