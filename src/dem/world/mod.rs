//! The DEM world: particles, geometry bodies and the time step as named,
//! timed stages, one file per stage:
//!
//! 1. `integrate` (first half, `integration.rs`): half kick, drift, free
//!    rotation; sphere positions and velocities from their bodies; geometry
//!    bodies advance.
//! 2. `neighbors` (`neighbors.rs`): displacement check, and when needed reorder
//!    by cell and rebuild the Verlet list (history carried over).
//! 3. `pair_forces` (`pairs.rs`): one evaluation per listed pair (half list,
//!    rows by the first sphere): the first sphere's share is summed along its
//!    row into its own slot, the partner's share goes to the pair's slot in the
//!    partner's reverse row.
//! 4. `geometry` (`geometry.rs`, with `near_bodies.rs` to skip far bodies): each
//!    sphere queries the geometry bodies and applies the particle–geometry
//!    law, with history keyed by (sphere, body, feature).
//! 5. `gather` (`gather.rs`): each body sums its spheres' pair and geometry
//!    contributions in a fixed order; per-geometry loads are summed serially.
//! 6. `integrate` (second half, in `gather.rs`): closing half kick.
//!
//! Optionally (`fused.rs`, [`WorldConfig::fused`]) the geometry stage runs
//! first and stages 3, 5 and 6 run as one pass, tile by tile, with the same
//! results bitwise.
//!
//! Every parallel stage partitions its work into fixed chunks and each chunk
//! writes only its own slots (`chunks.rs`), so results are bitwise independent
//! of the thread count. Save and restore are in `state.rs`.

mod chunks;
mod fused;
mod gather;
mod geo_lanes;
mod geometry;
mod integration;
mod live;
mod near_bodies;
mod neighbors;
mod pairs;
mod probe;
mod remove;
mod state;
mod timers;
mod workers;

pub use geometry::{GeoContact, GeometryLoad};
pub use state::WorldSnapshot;
pub use timers::StageTimers;
pub use workers::Workers;

use crate::dem::clump::ClumpTemplate;
use crate::dem::geometry::GeometryBody;
use crate::dem::integrate;
use crate::dem::material::{Material, PairCoeffs};
use crate::dem::neighbor::{Domain, NeighborList};
use crate::dem::particles::{BodyKin, Particles};
use crate::dem::{check_dt_fraction, DT_FRACTION_DEFAULT};
use crate::dispatch_parts;
use chunks::Disjoint;
use fused::fused_pass;
use gather::{BodySlots, GatherCtx};
use live::LiveChunks;
pub use live::LiveCounts;
use nalgebra::{UnitQuaternion, Vector3};
use near_bodies::NearBodies;
use pairs::{PairCtx, PairOutJ, PairSlots, PairStats};
pub use probe::{PairParts, PairProbe, PairTiming};
use state::State;
use std::sync::Arc;
use std::time::Instant;

/// How to build a [`World`].
#[derive(Debug, Clone)]
pub struct WorldConfig {
    /// The soil material (particle–particle and particle–geometry coefficients).
    pub material: Material,
    /// Particle templates; a body refers to one by index.
    pub templates: Vec<ClumpTemplate>,
    /// Gravity [m/s²].
    pub gravity: Vector3<f64>,
    /// Requested time step; `None`: `dt_fraction` × the Rayleigh step.
    pub dt: Option<f64>,
    /// Fraction of the Rayleigh step used when `dt` is `None` (default
    /// [`DT_FRACTION_DEFAULT`]; checked by [`check_dt_fraction`]).
    pub dt_fraction: f64,
    /// Verlet skin; `None`: 0.4 × the smallest sphere radius.
    pub skin: Option<f64>,
    /// Domain (periodic x/y, grid bounds).
    pub domain: Domain,
    /// Reorder particles by cell every this many list builds (0: never).
    pub reorder_every: u32,
    /// Threads of a private rayon pool (`None`: the caller's / global pool).
    pub threads: Option<usize>,
    /// Evaluate pairs and gather tile by tile in one pass (`fused.rs`)
    /// instead of one sweep each; the results are bitwise the same. Off by
    /// default: on the 2-core development machine it measured 1–7 % slower
    /// on one thread and 4–15 % on two (`dem_bench --ab-blocks`, RESULTS.md).
    pub fused: bool,
}

impl WorldConfig {
    /// Defaults for a material and templates: gravity −9.81 z, dt
    /// [`DT_FRACTION_DEFAULT`] × dt_R, a non-periodic domain (bounds then only
    /// matter for periodic axes).
    pub fn new(material: Material, templates: Vec<ClumpTemplate>) -> Self {
        WorldConfig {
            material,
            templates,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            dt: None,
            dt_fraction: DT_FRACTION_DEFAULT,
            skin: None,
            domain: Domain { lo: Vector3::zeros(), hi: Vector3::zeros(), periodic: [false, false] },
            reorder_every: 20,
            threads: None,
            fused: false,
        }
    }
}

/// Health of the state, for a caller's stability check.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stability {
    /// Largest overlap over the smaller radius in any contact.
    pub max_overlap_ratio: f64,
    /// Translational + rotational kinetic energy of the active bodies [J].
    pub kinetic_energy: f64,
    /// Whether any position, velocity or angular momentum is NaN or infinite.
    pub non_finite: bool,
    /// Number of particle–particle contacts.
    pub pair_contacts: usize,
    /// Number of particle–geometry contacts.
    pub geometry_contacts: usize,
}

/// A DEM world.
pub struct World {
    st: State,
    geometry: Vec<Box<dyn GeometryBody>>,
    pool: Option<Arc<rayon::ThreadPool>>,
    /// See [`World::set_hot_workers`].
    hot_workers: bool,
    timers: StageTimers,
    /// Each sphere's share of the pairs in its own row (per-step scratch).
    s_force: Vec<Vector3<f64>>,
    s_torque: Vec<Vector3<f64>>,
    out_j: Vec<PairOutJ>,
    /// Each sphere's own rolling-couple magnitudes summed along its row, and
    /// the partner's per pair in reverse-list order (only with particle–particle
    /// rolling friction; empty otherwise).
    s_roll: Vec<f64>,
    out_roll: Vec<f64>,
    stats: PairStats,
    near: NearBodies,
    /// Whether the geometry stage skips far bodies and spheres (see
    /// [`World::set_near_lists`]).
    near_lists: bool,
    /// Whether the geometry stage evaluates its contacts a batch at a time
    /// (see [`World::set_geometry_batches`]).
    geo_lanes: bool,
    /// Per-chunk geometry contact buffers (reused scratch).
    geo_chunks: Vec<Vec<GeoContact>>,
    /// Each record's share of its body's load, beside `st.geo` (made by the
    /// geometry stage, summed by `sum_loads`).
    geo_shares: Vec<geometry::LoadShare>,
    /// See [`WorldConfig::fused`].
    fused: bool,
    /// Ranges of the fused pass (`None`: by thread count and size).
    fused_ranges: Option<usize>,
    /// See [`World::set_wide_kernels`].
    wide: bool,
    /// The chunks the per-step stages hand out (`live.rs`).
    live: LiveChunks,
    /// See [`World::set_live_chunks`].
    live_on: bool,
    /// See [`World::set_single_precision_law`].
    single_law: bool,
    /// What the pair stage runs: all of it, except inside [`World::time_pair_stage`].
    probe: PairProbe,
}

impl World {
    /// Build an empty world; errors name the offending input.
    pub fn new(cfg: WorldConfig) -> Result<World, String> {
        cfg.material.validate()?;
        if cfg.templates.is_empty() {
            return Err("world: templates = [] (at least one particle template is needed)".into());
        }
        let rmin = cfg.templates.iter().flat_map(|t| t.radii.iter().copied()).fold(f64::MAX, f64::min);
        let rmax = cfg.templates.iter().flat_map(|t| t.radii.iter().copied()).fold(0.0, f64::max);
        let dt_r = cfg.material.rayleigh_dt(rmin);
        check_dt_fraction("world: dt_fraction", cfg.dt_fraction)?;
        let dt = cfg.dt.unwrap_or(cfg.dt_fraction * dt_r);
        if !(dt > 0.0) {
            return Err(format!("world: dt = {dt} must be positive"));
        }
        if dt > dt_r {
            return Err(format!(
                "world: requested time step dt = {dt:e} s exceeds the stable bound, the Rayleigh time \
                 step {dt_r:e} s of the smallest sphere (r = {rmin} m); use at most {:e} s ({} %)",
                DT_FRACTION_DEFAULT * dt_r,
                100.0 * DT_FRACTION_DEFAULT
            ));
        }
        let skin = cfg.skin.unwrap_or(0.4 * rmin);
        if !(skin > 0.0) {
            return Err(format!("world: skin = {skin} must be positive"));
        }
        let pp = cfg.material.pair_pp();
        let pg = cfg.material.pair_pg();
        if pp.parts.jkr {
            let brk = -pp.jkr_break_overlap(0.5 * rmax);
            if brk >= skin {
                return Err(format!("world: skin = {skin} must exceed the JKR break distance {brk} m"));
            }
        }
        for k in 0..2 {
            if cfg.domain.periodic[k] && !(cfg.domain.hi[k] - cfg.domain.lo[k] > 3.0 * (2.0 * rmax + skin)) {
                return Err(format!("world: periodic axis {k} must be longer than 3 cut-off distances"));
            }
        }
        let pool = match cfg.threads {
            Some(n) => Some(Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| format!("world: threads = {n}: {e}"))?,
            )),
            None => None,
        };
        let st = State {
            material: cfg.material,
            templates: cfg.templates,
            pp,
            pg,
            gravity: cfg.gravity,
            dt,
            domain: cfg.domain,
            reorder_every: cfg.reorder_every,
            reorder_request: false,
            builds_since_reorder: 0,
            particles: Particles::default(),
            list: NeighborList { skin, ..Default::default() },
            geo: Vec::new(),
            geo_start: vec![0],
            loads: Vec::new(),
            time: 0.0,
            steps: 0,
            forces_ready: false,
        };
        Ok(World {
            st,
            geometry: Vec::new(),
            pool,
            hot_workers: true,
            timers: StageTimers::default(),
            s_force: Vec::new(),
            s_torque: Vec::new(),
            out_j: Vec::new(),
            s_roll: Vec::new(),
            out_roll: Vec::new(),
            stats: PairStats::default(),
            near: NearBodies::new(),
            near_lists: true,
            geo_lanes: true,
            geo_chunks: Vec::new(),
            geo_shares: Vec::new(),
            fused: cfg.fused,
            fused_ranges: None,
            wide: true,
            live: LiveChunks::default(),
            live_on: true,
            single_law: false,
            probe: PairProbe::Full,
        })
    }

    /// Add a body of template `template`; returns its stable tag.
    pub fn add_body(
        &mut self,
        template: usize,
        pos: Vector3<f64>,
        vel: Vector3<f64>,
        orient: UnitQuaternion<f64>,
        omega: Vector3<f64>,
    ) -> Result<u32, String> {
        let t = self
            .st
            .templates
            .get(template)
            .ok_or_else(|| format!("add_body: template = {template} but only {} exist", self.st.templates.len()))?;
        if !(pos.iter().chain(vel.iter()).chain(omega.iter()).all(|v| v.is_finite())) {
            return Err("add_body: position, velocity and angular velocity must be finite".into());
        }
        // Angular momentum from the body-frame inertia: L = R I Rᵀ ω.
        let w_body = orient.inverse_transform_vector(&omega);
        let angmom = orient.transform_vector(&w_body.component_mul(&t.inertia));
        let omega = integrate::omega_of(&orient, &angmom, &t.inertia);
        let kin = BodyKin { pos, vel, angmom, omega, orient };
        let tag = self.st.particles.push(&self.st.templates, template as u32, kin);
        let n = self.st.particles.n_spheres();
        self.st.geo_start.resize(n + 1, *self.st.geo_start.last().unwrap());
        self.st.list.valid = false;
        self.live.invalidate();
        // Once running, a new body joins at the next force evaluation (its first
        // half kick sees no contact force); re-evaluating now would advance
        // every contact history twice.
        if self.st.steps == 0 {
            self.st.forces_ready = false;
        }
        Ok(tag)
    }

    /// Add a geometry body; returns its index.
    pub fn add_geometry(&mut self, g: Box<dyn GeometryBody>) -> usize {
        self.geometry.push(g);
        self.st.loads.push(GeometryLoad::default());
        if self.st.steps == 0 {
            self.st.forces_ready = false;
        }
        self.geometry.len() - 1
    }

    /// A geometry body.
    pub fn geometry(&self, id: usize) -> &dyn GeometryBody {
        &*self.geometry[id]
    }

    /// A geometry body as its concrete type (e.g. to move a wheel mesh).
    pub fn geometry_as<T: GeometryBody>(&mut self, id: usize) -> Option<&mut T> {
        let b: &mut dyn std::any::Any = &mut *self.geometry[id];
        b.downcast_mut::<T>()
    }

    /// Freeze (`false`) or wake (`true`) a body by tag. A frozen body is not
    /// integrated and has zero velocity, but other bodies still touch it and
    /// its contact histories are kept. Freezing discards its velocity and keeps
    /// its last contact force, which is what it gets on waking. Cheap to call
    /// for many bodies between steps: waking only marks the list for one rebuild.
    pub fn set_active(&mut self, tag: u32, active: bool) {
        let p = &mut self.st.particles;
        let b = p.index_of_tag[tag as usize] as usize;
        if p.body_active[b] == active {
            return;
        }
        p.body_active[b] = active;
        self.live.invalidate();
        let t = &self.st.templates[p.body_template[b] as usize];
        if !active {
            let k = &mut p.body[b];
            k.vel = Vector3::zeros();
            k.angmom = Vector3::zeros();
            k.omega = Vector3::zeros();
        }
        for s in p.sphere_start[b] as usize..p.sphere_start[b + 1] as usize {
            p.s_active[s] = active;
            p.s_inv_mass[s] = if active { 1.0 / t.mass } else { 0.0 };
            p.s_inv_inertia[s] = if active { 1.0 / t.min_inertia() } else { 0.0 };
            if !active {
                p.s_vel[s] = Vector3::zeros();
                p.s_omega[s] = Vector3::zeros();
            }
        }
        if active {
            // Frozen–frozen pairs are not listed: the woken body needs them back.
            self.st.list.valid = false;
        }
    }

    /// Set a body's velocity and angular velocity (world frame).
    pub fn set_velocity(&mut self, tag: u32, vel: Vector3<f64>, omega: Vector3<f64>) {
        let p = &mut self.st.particles;
        let b = p.index_of_tag[tag as usize] as usize;
        let t = &self.st.templates[p.body_template[b] as usize];
        let k = &mut p.body[b];
        k.vel = vel;
        let wb = k.orient.inverse_transform_vector(&omega);
        k.angmom = k.orient.transform_vector(&wb.component_mul(&t.inertia));
        k.omega = omega;
        for s in p.sphere_start[b] as usize..p.sphere_start[b + 1] as usize {
            p.s_vel[s] = vel + omega.cross(&p.s_arm[s]);
            p.s_omega[s] = omega;
        }
    }

    /// Kinematics of a body by tag.
    pub fn body(&self, tag: u32) -> &BodyKin {
        &self.st.particles.body[self.st.particles.index_of_tag[tag as usize] as usize]
    }

    /// Template of a body by tag.
    pub fn body_template(&self, tag: u32) -> &ClumpTemplate {
        let p = &self.st.particles;
        &self.st.templates[p.body_template[p.index_of_tag[tag as usize] as usize] as usize]
    }

    /// The particle arrays (read only; indices change on reorder, tags do not).
    pub fn particles(&self) -> &Particles {
        &self.st.particles
    }

    /// The material.
    pub fn material(&self) -> &Material {
        &self.st.material
    }

    /// Particle–particle and particle–geometry coefficients.
    pub fn pair_coeffs(&self) -> (PairCoeffs, PairCoeffs) {
        (self.st.pp, self.st.pg)
    }

    /// Change gravity (e.g. tilt it to emulate an incline).
    pub fn set_gravity(&mut self, g: Vector3<f64>) {
        self.st.gravity = g;
    }

    /// Time step [s].
    pub fn dt(&self) -> f64 {
        self.st.dt
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.st.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.st.steps
    }

    /// The neighbour list (pairs, history, build count).
    pub fn neighbor_list(&self) -> &NeighborList {
        &self.st.list
    }

    /// Stage timers accumulated since creation or the last reset.
    pub fn timers(&self) -> &StageTimers {
        &self.timers
    }

    /// Zero the stage timers.
    pub fn reset_timers(&mut self) {
        self.timers = StageTimers::default();
    }

    /// Force a Verlet list rebuild at the next step.
    pub fn request_rebuild(&mut self) {
        self.st.list.valid = false;
    }

    /// Force a reorder (with rebuild) at the next step.
    pub fn request_reorder(&mut self) {
        self.st.reorder_request = true;
        self.st.list.valid = false;
    }

    /// Particle–geometry contacts of the last step, sorted by sphere index.
    pub fn geometry_contacts(&self) -> &[GeoContact] {
        &self.st.geo
    }

    /// Load on geometry body `id` from the last step.
    pub fn geometry_load(&self, id: usize) -> GeometryLoad {
        self.st.loads[id]
    }

    /// Particle–particle contacts of the last step as (sphere tag i, sphere
    /// tag j, force on i, unit normal j → i).
    pub fn pair_contacts(&self) -> Vec<(u32, u32, Vector3<f64>, Vector3<f64>)> {
        let p = &self.st.particles;
        let l = &self.st.list;
        let mut v = Vec::new();
        for q in 0..l.pair_i.len().min(self.out_j.len()) {
            if !l.hist[q].touching {
                continue;
            }
            // The partner's slot holds the exact negative of the force on i
            // (both rounded to f32, see `PairOutJ`).
            let f = -self.out_j[l.rev_pos[q] as usize].force();
            let (i, j) = (l.pair_i[q] as usize, l.pair_j[q] as usize);
            let mut d = p.s_pos[i] - p.s_pos[j];
            self.st.domain.min_image(&mut d);
            v.push((p.s_tag[i], p.s_tag[j], f, d.normalize()));
        }
        v
    }

    /// Kinetic energy (translation + rotation) of the active bodies [J].
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.st.particles;
        let mut e = 0.0;
        for b in 0..p.n_bodies() {
            if p.body_active[b] {
                let k = &p.body[b];
                let m = self.st.templates[p.body_template[b] as usize].mass;
                e += 0.5 * m * k.vel.norm_squared() + 0.5 * k.omega.dot(&k.angmom);
            }
        }
        e
    }

    /// Stability indicators of the current state.
    pub fn stability(&self) -> Stability {
        let p = &self.st.particles;
        let non_finite =
            p.body.iter().any(|k| !(k.pos.iter().chain(k.vel.iter()).chain(k.angmom.iter()).all(|v| v.is_finite())));
        let mut m = self.stats.max_overlap_ratio;
        for g in &self.st.geo {
            m = m.max(g.overlap / p.s_radius[g.sphere as usize]);
        }
        Stability {
            max_overlap_ratio: m,
            kinetic_energy: self.kinetic_energy(),
            non_finite,
            pair_contacts: self.stats.contacts,
            geometry_contacts: self.st.geo.len(),
        }
    }

    /// Advance `n` steps.
    pub fn step_n(&mut self, n: usize) {
        self.workers().install_hot(|| {
            for _ in 0..n {
                self.step_inner()
            }
        })
    }

    /// The threads this world's parallel stages run on. A caller that steps
    /// the world many times between its own short tasks (a scene's
    /// communication step) runs the whole loop inside [`Workers::install`]:
    /// then each step starts on a worker, instead of handing off to one and
    /// waiting for it (a futex wake and sleep per step).
    pub fn workers(&self) -> Workers {
        Workers(self.pool.clone(), self.hot_workers)
    }

    /// Whether [`Workers::install_hot`] keeps the pool's threads awake
    /// (default on); off, each parallel stage wakes them. For measurement.
    #[doc(hidden)]
    pub fn set_hot_workers(&mut self, on: bool) {
        self.hot_workers = on;
    }

    /// Whether the integration stage and the pair stage's batched law run
    /// their AVX2 builds where the CPU has AVX2 (default on); off, the
    /// portable build everywhere. The results
    /// are bitwise the same either way; for tests and measurement.
    #[doc(hidden)]
    pub fn set_wide_kernels(&mut self, on: bool) {
        self.wide = on;
    }

    /// Whether the pair stage's batched law (every particle–particle contact
    /// without cohesion) computes in single precision or in double (the
    /// default). Either way the centre distance, normal and overlap come
    /// from double-precision positions, and the forces are stored and summed
    /// as before. Single precision is not bitwise the double law's; the
    /// wheel scene turns it on (its run time is what users wait for), the
    /// bed factory and the repose tests keep double, so beds and their
    /// cache stay bitwise as they were (README "Frozen chunks skipped, and
    /// the pair law in single precision").
    pub fn set_single_precision_law(&mut self, on: bool) {
        self.single_law = on;
    }

    /// Advance one step.
    pub fn step(&mut self) {
        self.step_n(1)
    }

    /// One step, stage by stage. Forces are evaluated once before the first
    /// step (or after bodies were added to a world that has not run yet), so
    /// that the first half kick sees them.
    fn step_inner(&mut self) {
        if !self.st.forces_ready {
            let t0 = Instant::now();
            self.update_spheres();
            self.timers.integrate += t0.elapsed();
            self.neighbors();
            self.forces_and_kick(false);
            self.st.forces_ready = true;
        }
        self.refresh_live();
        let t0 = Instant::now();
        let moved = self.first_half();
        for g in &mut self.geometry {
            g.advance(self.st.dt);
        }
        self.timers.integrate += t0.elapsed();
        self.neighbors_after_drift(moved);
        self.forces_and_kick(true);
        self.st.time += self.st.dt;
        self.st.steps += 1;
        self.timers.steps += 1;
    }

    /// Zero the per-pair output slots for the current list: slots are
    /// rewritten only while a pair touches (or just stopped), so they start
    /// from zero after a build.
    fn reset_pair_slots(&mut self) {
        let np = self.st.list.pair_i.len();
        self.out_j.clear();
        self.out_j.resize(np, PairOutJ::default());
        self.out_roll.clear();
        if self.st.pp.parts.rolling {
            self.out_roll.resize(np, 0.0);
        }
    }

    /// Writers on the pair stage's per-step slots (sized for the current list).
    fn pair_slots(&mut self) -> PairSlots {
        PairSlots {
            fo: Disjoint::new(&mut self.s_force),
            to: Disjoint::new(&mut self.s_torque),
            outj: Disjoint::new(&mut self.out_j),
            ro: Disjoint::new(&mut self.s_roll),
            rj_out: Disjoint::new(&mut self.out_roll),
        }
    }

    /// Switch between the fused pass and the staged one (see
    /// [`WorldConfig::fused`]); the state is the same either way.
    pub fn set_fused(&mut self, fused: bool) {
        self.fused = fused;
    }

    /// Split the fused pass into exactly `ranges` ranges (`None`: by thread
    /// count and size). Results do not depend on it; tests use it to make
    /// every range boundary case happen on a small bed.
    #[doc(hidden)]
    pub fn set_fused_ranges(&mut self, ranges: Option<usize>) {
        self.fused_ranges = ranges.map(|r| r.max(1));
    }

    /// Stages 3 to 5 (pairs, geometry, gather), and stage 6, the closing half
    /// kick, when `kick`: staged, or geometry first and then the fused pass.
    fn forces_and_kick(&mut self, kick: bool) {
        let pp = self.st.pp;
        let n = self.st.particles.n_spheres();
        self.s_force.resize(n, Vector3::zeros());
        self.s_torque.resize(n, Vector3::zeros());
        if pp.parts.rolling {
            self.s_roll.resize(n, 0.0);
        }
        if !self.fused {
            // After the neighbour stage: a rebuild changes the pair rows.
            self.refresh_live();
            let t0 = Instant::now();
            self.pair_forces();
            let t1 = Instant::now();
            self.timers.pair_forces += t1 - t0;
            self.geometry_forces();
            let t2 = Instant::now();
            self.timers.geometry += t2 - t1;
            self.gather(kick);
            self.timers.gather += t2.elapsed();
            return;
        }
        let t0 = Instant::now();
        self.geometry_forces();
        let t1 = Instant::now();
        self.timers.geometry += t1 - t0;
        let slots = self.pair_slots();
        let hist = Disjoint::new(&mut self.st.list.hist);
        let bodies = BodySlots::of(&mut self.st.particles);
        let st = &self.st;
        let pctx =
            PairCtx::new(&pp, &st.particles, &st.domain, (&st.list, hist), slots, (st.dt, self.wide, self.single_law));
        let gctx = GatherCtx::new(st, slots, bodies, kick);
        let lists = (&st.list.row_start[..], &st.list.pair_j[..], &st.particles.sphere_start[..]);
        let out = dispatch_parts!(pp.parts, fused_pass(&pctx, &gctx, lists, self.fused_ranges));
        self.stats = out.stats;
        self.sum_loads();
        // One pass does both stages: its wall time is split between them in
        // the ratio of their CPU time.
        let wall = t1.elapsed();
        let cpu = (out.pair_cpu + out.gather_cpu).as_secs_f64();
        let share = if cpu > 0.0 { out.pair_cpu.as_secs_f64() / cpu } else { 1.0 };
        let pairs = wall.mul_f64(share);
        self.timers.pair_forces += pairs;
        self.timers.gather += wall.saturating_sub(pairs);
    }
}
