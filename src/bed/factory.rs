//! The particle factory: one periodic block settled, replicated along x,
//! relaxed in the full bin, trimmed level at z = 0 and relaxed again. The
//! choices are documented in [`crate::bed`].

use super::measure::{self, Walls};
use super::{Bed, BedBody, BedSpec, Shape, SizeSpec};
use crate::dem::neighbor::Domain;
use crate::dem::{ClumpTemplate, PlaneWall, World, WorldConfig};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::time::Instant;

/// Solid fraction assumed when sizing the insertion: above what these frictional
/// clumps reach when poured (≈ 0.55–0.62), so the settled block always comes out
/// deeper than asked.
pub const INSERT_SOLID_FRACTION: f64 = 0.64;
/// Extra settled height inserted above the requested depth, in particle
/// lengths (the rough top layer that the trim removes).
pub const EXTRA_LENGTHS: f64 = 1.0;
/// Gap between neighbouring bounding spheres of the insertion lattice, in
/// sphere radii; the jitter stays inside it, so no two particles start in contact.
pub const LATTICE_GAP: f64 = 0.12;
/// Settled when the mean kinetic energy per particle is below that of a
/// particle moving at this speed [m/s] (at two checks in a row).
pub const SETTLE_SPEED: f64 = 0.005;
/// Interval of the settle checks [s simulated].
pub const CHECK_INTERVAL: f64 = 0.005;
/// Time cap of the block settle [s simulated].
pub const BLOCK_TIME_CAP: f64 = 4.0;
/// Time cap of each relaxation in the full bin [s simulated].
pub const RELAX_TIME_CAP: f64 = 1.0;
/// Shortest relaxation [s simulated] (lets a disturbance travel the bed and back).
pub const RELAX_TIME_MIN: f64 = 0.05;

/// Options of [`make_bed_with`] beyond the spec (none of them changes the bed).
#[derive(Default)]
pub struct MakeOptions<'a> {
    /// Call `on_frame` every this many steps while settling and relaxing (0: never).
    pub frame_every: usize,
    /// Receives (stage name, world) for VTK frames.
    pub on_frame: Option<FrameSink<'a>>,
}

/// Receives (stage name, world) for VTK frames.
pub type FrameSink<'a> = Box<dyn FnMut(&str, &World) + 'a>;

/// A small deterministic generator (SplitMix64), so beds do not depend on the
/// version of any random-number crate.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Self {
        Rng(seed ^ 0x5eed_bed5_0000_0001)
    }
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub(crate) fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniformly distributed rotation (Shoemake's method).
    pub(crate) fn rotation(&mut self) -> UnitQuaternion<f64> {
        let (u1, u2, u3) = (self.uniform(), self.uniform(), self.uniform());
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let t = std::f64::consts::TAU;
        UnitQuaternion::from_quaternion(Quaternion::new(
            b * (t * u3).cos(),
            a * (t * u2).sin(),
            a * (t * u2).cos(),
            b * (t * u3).sin(),
        ))
    }
}

/// Body kinematics as stored in a bed.
pub(crate) fn bed_body(template: u32, pos: Vector3<f64>, q: &UnitQuaternion<f64>) -> BedBody {
    BedBody { template, pos: [pos.x, pos.y, pos.z], orient: [q.w, q.i, q.j, q.k] }
}

/// All bodies of a world in tag (insertion) order: independent of the
/// engine's reordering and so of the thread count.
pub(crate) fn bodies_of(w: &World) -> Vec<BedBody> {
    (0..w.particles().n_bodies() as u32)
        .map(|tag| {
            let k = w.body(tag);
            let tpl = w.particles().body_template[w.particles().index_of_tag[tag as usize] as usize];
            bed_body(tpl, k.pos, &k.orient)
        })
        .collect()
}

/// Cells of the insertion lattice of one block and their spacing.
struct Lattice {
    nx: usize,
    ny: usize,
    nz: usize,
    hx: f64,
    hy: f64,
    h: f64,
}

impl Lattice {
    /// `rb`: the largest bounding radius; `volume`: the mean particle volume.
    fn of(spec: &BedSpec, rb: f64, volume: f64) -> Lattice {
        let r = spec.template.radius;
        let gap = LATTICE_GAP * r;
        let h = 2.0 * rb + gap;
        let lb = spec.block_length();
        let nx = ((lb / h).floor() as usize).max(1);
        let ny = (((spec.width - gap) / h).floor() as usize).max(1);
        let extent = 2.0 * rb;
        // In f64 first: a tiny particle in a large bin must give a large count
        // for the budget check, not an overflowed one.
        let want = (lb * spec.width * (spec.depth + EXTRA_LENGTHS * extent) * INSERT_SOLID_FRACTION / volume).ceil();
        let nz = (want / (nx * ny) as f64).ceil().min(usize::MAX as f64 / 16.0) as usize;
        Lattice { nx, ny, nz, hx: lb / nx as f64, hy: spec.width / ny as f64, h }
    }
}

/// Particles the factory inserts for `spec` (all blocks), before anything is
/// allocated: the bed it makes holds fewer (the trim removes the top layer),
/// so this bounds the bed's size from above. Saturates instead of overflowing.
pub fn estimate_particles(spec: &BedSpec) -> Result<u64, String> {
    spec.validate()?;
    let tpl = spec.template.template(spec.material()?.density)?;
    let l = Lattice::of(spec, tpl.bounding_radius, tpl.volume);
    let per_block = (l.nx as f64) * (l.ny as f64) * (l.nz as f64);
    Ok((per_block * spec.blocks as f64).min(u64::MAX as f64) as u64)
}

/// Peak memory of the factory per inserted particle [bytes]: measured on the
/// paper's bed (92,106 particles, 471 MiB peak: 5.2 kB each), rounded up.
pub const BYTES_PER_PARTICLE: u64 = 6 * 1024;

/// Insertion lattice of one block: a jittered simple-cubic lattice of the
/// particles' bounding spheres, periodic-consistent along x (and y when the
/// block is periodic there), sized so that the settled block is deeper than
/// the requested depth. `templates`: the size classes, equally likely (the
/// spacing is that of the largest, the count that of the mean volume); every
/// body is given template 0 here.
pub(crate) fn insertion_lattice(
    spec: &BedSpec,
    templates: &[ClumpTemplate],
    rng: &mut Rng,
) -> Result<Vec<BedBody>, String> {
    let (rb, volume) = super::size::lattice_figures(templates);
    let Lattice { nx, ny, nz, hx, hy, h } = Lattice::of(spec, rb, volume);
    let gap = LATTICE_GAP * spec.template.radius;
    let jit = 0.45 * gap;
    // The size follows the user's parameters: refuse what cannot be allocated
    // instead of aborting the host (callers check a budget first; this is the
    // last line).
    let n = nx.saturating_mul(ny).saturating_mul(nz);
    let mut out = Vec::new();
    out.try_reserve_exact(n)
        .map_err(|e| format!("bed: cannot allocate the insertion lattice of {n} particles ({e})"))?;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let mut p = Vector3::new(
                    (i as f64 + 0.5) * hx,
                    -0.5 * spec.width + (j as f64 + 0.5) * hy,
                    -spec.depth + 0.5 * h + k as f64 * h,
                );
                for a in 0..3 {
                    p[a] += jit * (2.0 * rng.uniform() - 1.0);
                }
                let q = rng.rotation();
                out.push(bed_body(0, p, &q));
            }
        }
    }
    Ok(out)
}

/// A world for the bodies, with plane walls: floor, side walls (unless periodic
/// in y), end walls at x = 0 and x = `spec.length` when `periodic_x` is None,
/// else periodic along x with that length.
pub(crate) fn world_for(
    spec: &BedSpec,
    templates: &[ClumpTemplate],
    bodies: &[BedBody],
    periodic_x: Option<f64>,
) -> Result<World, String> {
    world_for_threads(spec, templates, bodies, periodic_x, None)
}

/// [`world_for`] with the world's own thread pool.
pub(crate) fn world_for_threads(
    spec: &BedSpec,
    templates: &[ClumpTemplate],
    bodies: &[BedBody],
    periodic_x: Option<f64>,
    threads: Option<usize>,
) -> Result<World, String> {
    let mat = spec.material()?;
    let mut cfg = WorldConfig::new(mat, templates.to_vec());
    cfg.dt_fraction = spec.dt_fraction;
    cfg.threads = threads;
    let top = bodies.iter().map(|b| b.pos[2]).fold(0.0, f64::max) + 1.0;
    let lx = periodic_x.unwrap_or(spec.length);
    cfg.domain = Domain {
        lo: Vector3::new(0.0, -0.5 * spec.width, -spec.depth),
        hi: Vector3::new(lx, 0.5 * spec.width, top),
        periodic: [periodic_x.is_some(), !spec.side_walls],
    };
    let mut w = World::new(cfg)?;
    w.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, 0.0, -spec.depth), Vector3::z())));
    if spec.side_walls {
        w.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, -0.5 * spec.width, 0.0), Vector3::y())));
        w.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, 0.5 * spec.width, 0.0), -Vector3::y())));
    }
    if periodic_x.is_none() {
        w.add_geometry(Box::new(PlaneWall::new(Vector3::zeros(), Vector3::x())));
        w.add_geometry(Box::new(PlaneWall::new(Vector3::new(spec.length, 0.0, 0.0), -Vector3::x())));
    }
    for b in bodies {
        w.add_body(b.template as usize, b.position(), Vector3::zeros(), b.rotation(), Vector3::zeros())?;
    }
    Ok(w)
}

/// Outcome of one settle or relax stage.
#[derive(Debug, Clone, Copy)]
pub struct StageReport {
    /// Simulated time of the stage [s].
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Mean kinetic energy per particle at the end [J].
    pub ke_per_particle: f64,
    /// Whether the criterion was met (false: stopped at the time cap).
    pub settled: bool,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Step until the mean kinetic energy per particle is below that of a
/// particle at [`SETTLE_SPEED`] at two checks in a row, not before `t_min`
/// and not after `t_cap`.
fn settle(
    w: &mut World,
    stage: &str,
    t_min: f64,
    t_cap: f64,
    opts: &mut MakeOptions,
    progress: &mut dyn FnMut(&str, f64),
) -> StageReport {
    let t_wall = Instant::now();
    let n = w.particles().n_bodies().max(1);
    let mass: f64 = (0..n as u32).map(|t| w.body_template(t).mass).sum::<f64>() / n as f64;
    let threshold = 0.5 * mass * SETTLE_SPEED * SETTLE_SPEED;
    let check = ((CHECK_INTERVAL / w.dt()).ceil() as usize).max(1);
    let chunk = if opts.frame_every > 0 { check.min(opts.frame_every) } else { check };
    let (t0, s0) = (w.time(), w.steps());
    let mut quiet = 0;
    let mut since_check = 0;
    let mut since_frame = 0;
    loop {
        w.step_n(chunk);
        since_check += chunk;
        since_frame += chunk;
        if opts.frame_every > 0 && since_frame >= opts.frame_every {
            since_frame = 0;
            if let Some(f) = opts.on_frame.as_mut() {
                f(stage, w);
            }
        }
        if since_check < check {
            continue;
        }
        since_check = 0;
        let t = w.time() - t0;
        let ke = w.kinetic_energy() / n as f64;
        quiet = if ke < threshold && t >= t_min { quiet + 1 } else { 0 };
        // Progress in log KE towards the threshold, or in time, whichever is further.
        let f_time = t / t_cap;
        progress(&format!("{stage}: t = {t:.3} s, KE/particle = {ke:.2e} J (target {threshold:.1e})"), f_time.min(1.0));
        if quiet >= 2 || t >= t_cap {
            return StageReport {
                time: t,
                steps: w.steps() - s0,
                ke_per_particle: ke,
                settled: quiet >= 2,
                seconds: t_wall.elapsed().as_secs_f64(),
            };
        }
    }
}

/// Copies of the block's bodies shifted by k × block length, k = 0..blocks.
/// Positions are the block's wrapped positions, so a body near x = block
/// length meets the next copy's bodies near its start exactly as it met their
/// periodic images.
pub fn replicate(block: &[BedBody], block_length: f64, blocks: usize) -> Vec<BedBody> {
    let mut out = Vec::with_capacity(block.len() * blocks);
    for k in 0..blocks {
        let dx = k as f64 * block_length;
        out.extend(block.iter().map(|b| BedBody { pos: [b.pos[0] + dx, b.pos[1], b.pos[2]], ..*b }));
    }
    out
}

/// What the factory did, stage by stage (for the CLI's report).
#[derive(Debug, Clone, Default)]
pub struct FactoryLog {
    /// Bodies inserted into the block.
    pub inserted: usize,
    /// The block settle.
    pub block: Option<StageReport>,
    /// Largest overlap over radius in the settled block.
    pub block_max_overlap: f64,
    /// Bodies removed at the end walls after replication.
    pub removed_at_ends: usize,
    /// Relaxation in the full bin.
    pub relax_bin: Option<StageReport>,
    /// Bodies removed by the trim at z = 0.
    pub trimmed: usize,
    /// Relaxation after the trim.
    pub relax_trimmed: Option<StageReport>,
    /// Bodies removed by the final trim (risen above z = 0 while relaxing).
    pub final_trimmed: usize,
}

/// A settled periodic block and what it took.
#[derive(Debug, Clone, Copy)]
pub struct BlockReport {
    /// Bodies inserted.
    pub inserted: usize,
    /// The settle stage.
    pub stage: StageReport,
    /// Largest overlap over radius in the settled block (through the periodic boundaries).
    pub max_overlap: f64,
}

/// Insert and settle one block of `spec` (stage 1 of the factory): bodies in
/// insertion order, x wrapped into [0, block length). Several `templates` are
/// equally likely size classes ([`super::size`]), drawn from the class stream.
pub fn settle_block(
    spec: &BedSpec,
    templates: &[ClumpTemplate],
    opts: &mut MakeOptions,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<(Vec<BedBody>, BlockReport), String> {
    spec.validate()?;
    let lb = spec.block_length();
    let mut rng = Rng::new(spec.seed);
    let mut lattice = insertion_lattice(spec, templates, &mut rng)?;
    super::size::assign_classes(&mut lattice, templates.len(), spec.seed);
    progress(&format!("block: {} particles inserted on a jittered lattice", lattice.len()), 0.0);
    let mut w = world_for(spec, templates, &lattice, Some(lb))?;
    let top = lattice.iter().map(|b| b.pos[2]).fold(f64::MIN, f64::max);
    let t_fall = (2.0 * (top + spec.depth) / 9.81).sqrt();
    let stage = settle(&mut w, "settle block", t_fall, BLOCK_TIME_CAP, opts, progress);
    if w.stability().non_finite {
        return Err("bed: the block settle diverged (non-finite state); lower dt_fraction".into());
    }
    let block = bodies_of(&w);
    drop(w);
    let walls = Walls { floor: -spec.depth, side: spec.side_walls.then_some(0.5 * spec.width), ends: None };
    let per = [Some(lb), (!spec.side_walls).then_some(spec.width)];
    let max_overlap = measure::max_overlap(&block, templates, per, &walls);
    // The settled block must reach above z = 0 everywhere, or the trim would leave holes.
    let surf = measure::surface(&block, templates, lb, spec.width, measure::column(templates));
    if surf.min < 0.0 {
        return Err(format!(
            "bed: the settled block's surface dips to z = {:.4} m, below the requested level z = 0 \
             (insertion too low for this template; factory constants INSERT_SOLID_FRACTION / EXTRA_LENGTHS)",
            surf.min
        ));
    }
    Ok((block, BlockReport { inserted: lattice.len(), stage, max_overlap }))
}

/// Make a bed; `progress` receives messages and the overall fraction done.
pub fn make_bed(spec: &BedSpec, progress: &mut dyn FnMut(&str, f64)) -> Result<Bed, String> {
    make_bed_with(spec, &mut MakeOptions::default(), progress).map(|(b, _)| b)
}

/// [`make_bed`] with frames and the stage log.
pub fn make_bed_with(
    spec: &BedSpec,
    opts: &mut MakeOptions,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<(Bed, FactoryLog), String> {
    make_bed_shaped(spec, Shape::Line, opts, progress)
}

/// [`make_bed_with`] with the spec's template arranged in `shape`.
///
/// The shape is not a field of [`BedSpec`], so it is not part of
/// [`BedSpec::key`]: a bed of another shape than [`Shape::Line`] must not be
/// cached or saved under its spec's key (its bodies would be loaded with the
/// line template). The CLI only prints and writes VTK for such beds.
pub fn make_bed_shaped(
    spec: &BedSpec,
    shape: Shape,
    opts: &mut MakeOptions,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<(Bed, FactoryLog), String> {
    make_bed_sized(spec, shape, &spec.size, opts, progress)
}

/// [`make_bed_shaped`] with a size distribution ([`super::size`]): the bed's
/// templates are the size classes. The bed's spec carries `size` (so a line
/// bed of it is cached under a key of its own); `spec.size` must be mono or
/// equal to `size`. At spread 0 the bed is [`make_bed_shaped`]'s bitwise.
pub fn make_bed_sized(
    spec: &BedSpec,
    shape: Shape,
    size: &SizeSpec,
    opts: &mut MakeOptions,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<(Bed, FactoryLog), String> {
    let t_start = Instant::now();
    if !spec.size.is_mono() && spec.size != *size {
        return Err(format!("bed: the spec's size distribution {:?} and the one asked for {size:?} differ", spec.size));
    }
    let spec = &BedSpec { size: *size, ..spec.clone() };
    spec.validate()?;
    let mat = spec.material()?;
    let templates = size.templates(&spec.template, shape, mat.density).map_err(|e| format!("bed: {e}"))?;
    let r = spec.template.radius;
    let mut log = FactoryLog::default();
    let lb = spec.block_length();
    // Overall progress: block 0–0.6, relax in the bin 0.6–0.8, after the trim 0.8–1.
    let span = |a: f64, b: f64| move |f: f64| a + (b - a) * f;

    // 1. Insert and settle one block under periodic boundaries along x.
    let to = span(0.0, 0.6);
    let (block, rep) = settle_block(spec, &templates, opts, &mut |m, f| progress(m, to(f)))?;
    log.inserted = rep.inserted;
    log.block = Some(rep.stage);
    log.block_max_overlap = rep.max_overlap;

    // 2. Replicate along x; drop the bodies that would cut the end walls deeper
    //    than the block's own largest overlap.
    let all = replicate(&block, lb, spec.blocks);
    let tol = log.block_max_overlap * r;
    let mut kept = Vec::with_capacity(all.len());
    for b in all {
        let cut = b.spheres(&templates).iter().any(|(c, rs)| c.x - rs < -tol || c.x + rs > spec.length + tol);
        if cut {
            log.removed_at_ends += 1;
        } else {
            kept.push(b);
        }
    }
    progress(
        &format!(
            "bin: {} blocks, {} particles ({} cut by the end walls removed)",
            spec.blocks,
            kept.len(),
            log.removed_at_ends
        ),
        0.6,
    );

    // 3. Relax in the full bin (end walls, not periodic).
    let mut w = world_for(spec, &templates, &kept, None)?;
    let to = span(0.6, 0.8);
    log.relax_bin =
        Some(settle(&mut w, "relax bin", RELAX_TIME_MIN, RELAX_TIME_CAP, opts, &mut |m, f| progress(m, to(f))));
    let relaxed = bodies_of(&w);
    drop(w);

    // 4. Trim: remove every body with any part above z = 0, and relax again.
    let (kept, gone) = trim(relaxed, &templates, 0.0);
    log.trimmed = gone;
    progress(&format!("trim: {gone} particles above z = 0 removed, {} left", kept.len()), 0.8);
    let mut w = world_for(spec, &templates, &kept, None)?;
    let to = span(0.8, 1.0);
    log.relax_trimmed =
        Some(settle(&mut w, "relax trimmed", RELAX_TIME_MIN, RELAX_TIME_CAP, opts, &mut |m, f| progress(m, to(f))));
    if w.stability().non_finite {
        return Err("bed: the relaxation diverged (non-finite state); lower dt_fraction".into());
    }
    let (bodies, gone) = trim(bodies_of(&w), &templates, 0.0);
    log.final_trimmed = gone;
    drop(w);

    let mut stats = measure::stats(spec, &templates, &bodies);
    stats.make_seconds = t_start.elapsed().as_secs_f64();
    progress(&format!("done: {} particles in {:.1} s", bodies.len(), stats.make_seconds), 1.0);
    Ok((Bed { spec: spec.clone(), templates, bodies, stats }, log))
}

/// Split bodies into those entirely at or below `level` and the count of the others.
pub(crate) fn trim(bodies: Vec<BedBody>, templates: &[ClumpTemplate], level: f64) -> (Vec<BedBody>, usize) {
    let n = bodies.len();
    let kept: Vec<_> = bodies.into_iter().filter(|b| b.top(templates) <= level).collect();
    let gone = n - kept.len();
    (kept, gone)
}
