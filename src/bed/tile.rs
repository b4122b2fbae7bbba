//! The tile of the moving soil patch (src/scene/patch.rs): one block settled
//! periodic along x **and** y, trimmed level at z = 0 and relaxed again under
//! the same periodic boundaries, so that copies laid side by side in both
//! directions join without gaps or extra overlap.
//!
//! The bin's bed ([`super::make_bed`]) cannot serve: its block is settled
//! between side walls (the FMU's bed always has them), so its y faces are
//! wall layers, and its ends are relaxed against end walls after the
//! replication. A tile is made from its own spec: `length` × `width` is the
//! tile's footprint, `blocks` = 1 and `side_walls` = false (periodic in y).

use super::factory::{bodies_of, settle_block, trim, world_for, MakeOptions, RELAX_TIME_CAP, RELAX_TIME_MIN};
use super::{measure, Bed, BedSpec};
use crate::dem::ClumpTemplate;
use crate::io::container::{Cache, CacheOutcome};
use std::path::Path;

/// Container kind of a cached tile.
pub const TILE_KIND: &[u8; 8] = b"WSTILE01";

/// The spec of a tile of `side` × `side` m cut from the soil of `bed`
/// (same depth, template, material, seed and step).
pub fn tile_spec(bed: &BedSpec, side: f64) -> BedSpec {
    BedSpec { length: side, width: side, blocks: 1, side_walls: false, ..bed.clone() }
}

/// Make a tile of `spec` (which must have `blocks` = 1 and `side_walls` =
/// false). Its bodies lie in x ∈ [0, length), y ∈ [−width/2, width/2)
/// (centres wrapped), below z = 0.
pub fn make_tile(spec: &BedSpec, progress: &mut dyn FnMut(&str, f64)) -> Result<Bed, String> {
    if spec.blocks != 1 || spec.side_walls {
        return Err(format!(
            "tile: the spec must have blocks = 1 and side_walls = false (got {} and {})",
            spec.blocks, spec.side_walls
        ));
    }
    let t0 = std::time::Instant::now();
    let mat = spec.material()?;
    let templates = vec![spec.template.template(mat.density)?];
    let (block, _) = settle_block(spec, &templates, &mut MakeOptions::default(), &mut |m, f| progress(m, 0.6 * f))?;
    let (kept, _) = trim(block, &templates, 0.0);
    progress("tile: trimmed at z = 0, relaxing under periodic boundaries", 0.6);
    let mut w = world_for(spec, &templates, &kept, Some(spec.length))?;
    relax(&mut w);
    if w.stability().non_finite {
        return Err("tile: the relaxation diverged (non-finite state); lower dt_fraction".into());
    }
    let (bodies, _) = trim(wrapped(bodies_of(&w), spec), &templates, 0.0);
    let mut stats = measure::stats(spec, &templates, &bodies);
    stats.make_seconds = t0.elapsed().as_secs_f64();
    progress(&format!("tile: {} particles", bodies.len()), 1.0);
    Ok(Bed { spec: spec.clone(), templates, bodies, stats })
}

/// Relax for at least [`RELAX_TIME_MIN`], at most [`RELAX_TIME_CAP`], until the
/// mean speed is below the factory's settle speed.
fn relax(w: &mut crate::dem::World) {
    let n = w.particles().n_bodies().max(1);
    let m: f64 = (0..n as u32).map(|t| w.body_template(t).mass).sum::<f64>() / n as f64;
    let threshold = 0.5 * m * super::factory::SETTLE_SPEED.powi(2);
    let chunk = ((super::factory::CHECK_INTERVAL / w.dt()).ceil() as usize).max(1);
    let (t0, mut quiet) = (w.time(), 0);
    while w.time() - t0 < RELAX_TIME_CAP {
        w.step_n(chunk);
        let ke = w.kinetic_energy() / n as f64;
        quiet = if ke < threshold && w.time() - t0 >= RELAX_TIME_MIN { quiet + 1 } else { 0 };
        if quiet >= 2 {
            break;
        }
    }
}

/// Centres wrapped into the tile's footprint (the periodic world lets them drift out).
fn wrapped(mut bodies: Vec<super::BedBody>, spec: &BedSpec) -> Vec<super::BedBody> {
    for b in &mut bodies {
        b.pos[0] = b.pos[0].rem_euclid(spec.length);
        b.pos[1] = (b.pos[1] + 0.5 * spec.width).rem_euclid(spec.width) - 0.5 * spec.width;
    }
    bodies
}

/// Load the tile of `spec` from the cache in `dir`, or make and store it.
pub fn load_or_make_tile(
    spec: &BedSpec,
    dir: &Path,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<(Bed, CacheOutcome), String> {
    spec.validate()?;
    let cache = Cache { dir: dir.to_path_buf() };
    let key = format!("tile; {}", spec.key());
    cache.load_or_make("tile", TILE_KIND, super::BED_FORMAT_VERSION, &key, || make_tile(spec, progress))
}

/// A body as the scene takes it: template, centre, orientation.
pub type Placement = (u32, nalgebra::Vector3<f64>, nalgebra::UnitQuaternion<f64>);

/// Templates and bodies of a tile as the scene takes them.
pub fn tile_bodies(tile: &Bed) -> (Vec<ClumpTemplate>, Vec<Placement>) {
    (tile.templates.clone(), tile.bodies.iter().map(|b| (b.template, b.position(), b.rotation())).collect())
}
