//! Soil beds: the paper's particle factory (section 2: one block settled under
//! periodic boundaries and repeated along the bin), bed files and a cache,
//! measurements (bulk density, solid fraction, surface, angle of repose) and
//! VTK output.
//!
//! # Frame
//! docs/conventions.md: x ∈ [0, length] along the bin, y ∈ [−width/2, width/2], floor at
//! z = −depth, the level surface at z = 0.
//!
//! # The factory ([`make_bed`])
//! 1. **Insertion.** One block (length/blocks along x, the bin's width and
//!    floor) is filled on a simple-cubic lattice of the particles' bounding
//!    spheres with a gap of [`factory::LATTICE_GAP`] radii between neighbours;
//!    each centre is jittered by up to 0.45 of the gap per axis and each
//!    particle gets a uniformly random orientation, all from a SplitMix64
//!    stream of the spec's `seed` (no two particles start in contact, and the
//!    lattice spacing divides the block length, so it is periodic-consistent).
//!    Enough layers are inserted to fill the depth plus
//!    [`factory::EXTRA_LENGTHS`] particle lengths at solid fraction
//!    [`factory::INSERT_SOLID_FRACTION`] (0.64, above what poured frictional
//!    clumps reach), so the settled block is always deeper than asked; the
//!    factory checks that the settled block's lowest surface column is above
//!    z = 0 and refuses otherwise. Particles start at rest.
//! 2. **Block settle.** Periodic along x (and y when `side_walls` is false),
//!    plane walls at y = ±width/2 and the floor at z = −depth. Settled when the
//!    mean kinetic energy per particle is below that of a particle moving at
//!    [`factory::SETTLE_SPEED`] (5 mm/s) at two checks
//!    [`factory::CHECK_INTERVAL`] (5 ms) apart, not before the free-fall time
//!    of the top layer, capped at [`factory::BLOCK_TIME_CAP`] (4 s simulated).
//! 3. **Replication.** The block's bodies (positions wrapped into the block)
//!    are copied `blocks` times at x offsets of k·block length, so the seams
//!    meet exactly as the periodic images did and add no overlap beyond the
//!    block's own largest. The bodies that would cut the end walls at x = 0 and
//!    x = length deeper than that overlap (those straddling the periodic
//!    boundary at the bin's two ends) are removed.
//! 4. **Relaxation in the bin**: end walls, not periodic, same criterion,
//!    between [`factory::RELAX_TIME_MIN`] (0.05 s) and
//!    [`factory::RELAX_TIME_CAP`] (1 s).
//! 5. **Trim**: every body with any part above z = 0 (the top of its highest
//!    sphere) is removed, so no particle sticks out of the surface and the
//!    column tops lie within a particle size below z = 0; then a second
//!    relaxation. Removing bodies needs a new world (the engine has no body
//!    removal), so tangential contact history restarts at each stage; the
//!    relaxations absorb that. A final trim removes any body that rose above
//!    z = 0 while relaxing (elastic rebound of the unloaded top; usually none).
//!
//! The factory is deterministic: the same spec gives the same bed bitwise, for
//! any thread count (the engine's stages are partitioned in fixed chunks and
//! bodies are read back in insertion order).
//!
//! # Several sizes ([`size`], [`make_bed_sized`])
//! A spread of the clump scale about the median template (uniform or
//! lognormal, in equally likely classes); the bed's templates are the
//! classes. Spread 0 (the default) is the monodisperse bed bitwise. As for
//! a non-line shape, such a bed is not part of the cache key.
//!
//! # Measurements
//! - **Bulk density and solid fraction** ([`measure::solid_fraction`]): in the
//!   central box one particle length in from the walls and the floor and one
//!   particle length below the mean surface, by centre counting: the
//!   union volume of each body's template (the clump's spheres with their
//!   overlap counted once) for every body whose centre of mass lies in the
//!   box, over the box volume. Bulk density = solid fraction × solid density.
//! - **Surface** ([`measure::surface`]): the highest sphere top in each column
//!   of a grid of one particle length (so a column holds about one surface
//!   particle); mean and standard deviation over the columns.
//! - **Largest overlap** ([`measure::max_overlap`]): over sphere pairs of
//!   different bodies and sphere–wall pairs, divided by the smaller radius.
//! - **Angle of repose** ([`repose`]): the lifted-cylinder test on a rough
//!   base of frozen particles.
//!
//! # The default template ([`TemplateSpec::default`])
//! Two 9.5 mm spheres at a centre distance of 0.7 r (docs/modelling.md),
//! kept after measuring it (material 1311, seed 1, dt = 0.2 dt_R):
//! - one settled paper block (0.603 × 0.48 m, 0.60 m deep, `wheelsoil bed
//!   --length 0.603 --blocks 1`): solid fraction 0.601 in the central box,
//!   bulk density 1,983 kg/m³ (inside GEMM's 1,500–2,000), 18,181 particles,
//!   largest overlap 0.09 r; the bulk figure gives 0.601 × 0.8683 m³ /
//!   5.400e-6 m³ = 96,600 particles for the paper's bed (97,152), the wall
//!   layers and the trimmed surface taking a few per cent off the made bed.
//! - the paper's bed itself (`wheelsoil bed --preset paper --threads 1`):
//!   92,106 particles (5 % under the paper's 97,152), solid fraction 0.600,
//!   bulk density 1,980 kg/m³, surface −8.3 ± 5.5 mm, largest overlap
//!   0.077 r; 536 s wall (292 s CPU on one shared core), peak memory
//!   471 MiB; loading it from the cache: 0.05 s, 14 MiB.
//! - angle of repose (lifted cylinder, 0.3 m, 2,403 particles): 23° for
//!   1311 and 25° for 1111, the difference being within one seed's scatter;
//!   short of GEMM's 34° because both materials have no particle–particle
//!   rolling friction, and no line template can close that gap here: the
//!   particle count fixes the clump volume (≈ 6.3 r³ with 9.5 mm spheres),
//!   and at that volume every 1–4-sphere line has the same aspect ratio
//!   ≈ 1.35. A rounder clump (smaller distance) to add particles would push
//!   the bulk density above 2,000 kg/m³.
//!
//! # Other shapes ([`Shape`], [`TemplateSpec::template_shaped`])
//! A triangle (3 spheres, equilateral) and a tetrahedron (4 spheres,
//! regular), edge `distance` radii, at the default's union volume
//! (5.400e-6 m³ = 1.504 sphere volumes, [`TemplateSpec::with_volume`]) so the
//! paper's particle count is kept: triangle d = 0.4216 r, tetrahedron
//! d = 0.3365 r (extent 2.42 r and 2.34 r against the line's 2.70 r; the
//! volume fixes them rounder than the line). Measured (material 1311, dt =
//! 0.2 dt_R; `wheelsoil repose --shape S --seed N --threads 1`, and
//! `cargo run --release --example bed_shapes -- --block 0.2 S` for one
//! settled periodic block 0.2 × 0.48 m, 0.60 m deep, before the trim):
//!
//! | shape | repose 1311, seeds 1–5 [°] | 1111, seed 1 | block solid fraction | bulk density |
//! |---|---|---|---|---|
//! | line, d = 0.7 | 23.2, 26.3, 16.3, 25.3, 25.2 | 25.3 (earlier figure) | 0.603 | 1,991 kg/m³ |
//! | triangle, d = 0.4216 | 23.4, 25.1, 23.9, 24.0, 23.4 | 23.3 | 0.591 | 1,951 kg/m³ |
//! | tetrahedron, d = 0.3365 | 24.7, 23.8, 23.7, 24.0, 23.9 | 24.2 | 0.586 | 1,935 kg/m³ |
//!
//! One full paper block (0.603 m, `--block 0.603 S`): triangle 0.590
//! (1,948 kg/m³, 21,432 particles), tetrahedron 0.585 (1,929 kg/m³); at
//! these fractions the paper's bed holds about 94,900 and 94,000 particles.
//!
//! All three meet GEMM's bulk density and none its 34°: the shapes differ by
//! less than the seed scatter (the triangle and tetrahedron scatter less than
//! the line). Giving up the particle count (larger distance, larger volume,
//! seed 1; union volume in sphere volumes): line d = 1.4 r 28.2° (1.88),
//! d = 1.9 r 29.8° (2.00); triangle d = 1.0 r 27.2° (2.22), d = 1.6 r 31.2°
//! (2.83: about 51,500 particles for the paper's bed); tetrahedron
//! d = 1.0 r 27.2° (2.67), d = 1.6 r 27.7° (3.68). Shape alone
//! with 9.5 mm spheres and the paper's particle count stays near 24°; the
//! gap to 34° needs particle–particle rolling friction (or another material
//! figure), not a clump shape.

pub mod factory;
pub mod file;
pub mod measure;
pub mod repose;
pub mod size;
pub mod spec;
pub mod tile;
pub mod vtk;

pub use factory::{
    estimate_particles, make_bed, make_bed_shaped, make_bed_sized, make_bed_with, replicate, settle_block, BlockReport,
    FactoryLog, MakeOptions, StageReport, BYTES_PER_PARTICLE,
};
pub use file::{default_cache_dir, load, load_or_make, save, BED_FORMAT_VERSION, BED_KIND};
pub use size::{SizeDistribution, SizeSpec};
pub use spec::{BedSpec, Shape, TemplateSpec, FACTORY_VERSION};

use crate::dem::{ClumpTemplate, World};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// A made bed: the spec it came from, its templates, bodies at rest and figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bed {
    /// The spec the bed was made from.
    pub spec: BedSpec,
    /// Particle templates (principal frame), as [`World`] takes them.
    pub templates: Vec<ClumpTemplate>,
    /// The bodies, at rest.
    pub bodies: Vec<BedBody>,
    /// Measured figures.
    pub stats: BedStats,
}

/// One body of a bed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BedBody {
    /// Template index into [`Bed::templates`].
    pub template: u32,
    /// Centre of mass [m].
    pub pos: [f64; 3],
    /// Orientation, principal body frame to world, as a unit quaternion (w, i, j, k).
    pub orient: [f64; 4],
}

impl BedBody {
    /// Centre of mass as a vector.
    pub fn position(&self) -> Vector3<f64> {
        Vector3::new(self.pos[0], self.pos[1], self.pos[2])
    }

    /// Orientation; the stored quaternion is taken as is (no renormalisation),
    /// so a bed loaded into a world is bitwise the bed that was saved.
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        let [w, i, j, k] = self.orient;
        UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k))
    }

    /// Sphere centres and radii in the world frame.
    pub fn spheres(&self, templates: &[ClumpTemplate]) -> Vec<(Vector3<f64>, f64)> {
        let t = &templates[self.template as usize];
        let (p, q) = (self.position(), self.rotation());
        t.offsets.iter().zip(&t.radii).map(|(o, r)| (p + q * o, *r)).collect()
    }

    /// Height of the body's highest point [m].
    pub fn top(&self, templates: &[ClumpTemplate]) -> f64 {
        self.spheres(templates).iter().map(|(c, r)| c.z + r).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Figures of a bed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BedStats {
    /// Bodies (clumps).
    pub particles: usize,
    /// Spheres.
    pub spheres: usize,
    /// Bulk density in the central box [kg/m³].
    pub bulk_density: f64,
    /// Solid fraction in the central box.
    pub solid_fraction: f64,
    /// Mean of the column tops [m] (just below 0 for a trimmed bed).
    pub surface_mean: f64,
    /// Standard deviation of the column tops [m].
    pub surface_std: f64,
    /// Largest overlap over the smaller radius (pairs and walls).
    pub max_overlap_ratio: f64,
    /// Wall-clock seconds to make the bed.
    pub make_seconds: f64,
}

impl Bed {
    /// A world holding the bed at rest, with plane walls: the floor (geometry
    /// 0), the side walls (1, 2; absent when the bed is periodic in y) and the
    /// end walls at x = 0 and x = length (next two). `threads`: the world's
    /// own pool (None: the caller's).
    pub fn build_world(&self, threads: Option<usize>) -> Result<World, String> {
        let mut w = factory::world_for_threads(&self.spec, &self.templates, &self.bodies, None, threads)?;
        w.request_rebuild();
        Ok(w)
    }
}
