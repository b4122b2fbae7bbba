//! The DEM world: particles, geometry bodies and the time step as named,
//! timed stages:
//!
//! 1. `integrate` (first half): half kick, drift, free rotation; sphere
//!    positions and velocities from their bodies; geometry bodies advance.
//! 2. `neighbors`: displacement check, and when needed reorder by cell and
//!    rebuild the Verlet list (history carried over).
//! 3. `pair_forces`: one evaluation per listed pair (half list, rows by the
//!    first sphere): the first sphere's share is summed along its row into its
//!    own slot, the partner's share goes to the pair's slot in the partner's
//!    reverse row.
//! 4. `geometry`: each sphere queries the geometry bodies and applies the
//!    particle–geometry law, with history keyed by (sphere, body, feature).
//! 5. `gather`: each body sums its spheres' pair and geometry contributions in
//!    a fixed order; per-geometry loads are summed serially.
//! 6. `integrate` (second half): closing half kick.
//!
//! Every parallel stage partitions its work into fixed chunks and each chunk
//! writes only its own slots, so results are bitwise independent of the
//! thread count.

use crate::dem::clump::ClumpTemplate;
use crate::dem::contact::{interact, pair_wrench, ContactData, History};
use crate::dem::geometry::{GeometryBody, PlaneWall};
use crate::dem::integrate;
use crate::dem::lanes;
use crate::dem::material::{Material, PairCoeffs};
use crate::dem::neighbor::{cell_order, Domain, NeighborList, CHUNK};
use crate::dem::particles::{BodyKin, Particles};
use crate::dispatch_parts;
use nalgebra::{UnitQuaternion, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::{Duration, Instant};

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
    /// Fraction of the Rayleigh step used when `dt` is `None` (default 0.2).
    pub dt_fraction: f64,
    /// Verlet skin; `None`: 0.4 × the smallest sphere radius.
    pub skin: Option<f64>,
    /// Domain (periodic x/y, grid bounds).
    pub domain: Domain,
    /// Reorder particles by cell every this many list builds (0: never).
    pub reorder_every: u32,
    /// Threads of a private rayon pool (`None`: the caller's / global pool).
    pub threads: Option<usize>,
}

impl WorldConfig {
    /// Defaults for a material and templates: gravity −9.81 z, dt 0.2 dt_R, a
    /// non-periodic domain (bounds then only matter for periodic axes).
    pub fn new(material: Material, templates: Vec<ClumpTemplate>) -> Self {
        WorldConfig {
            material,
            templates,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            dt: None,
            dt_fraction: super::DT_FRACTION_DEFAULT,
            skin: None,
            domain: Domain { lo: Vector3::zeros(), hi: Vector3::zeros(), periodic: [false, false] },
            reorder_every: 20,
            threads: None,
        }
    }
}

/// Accumulated wall-clock time per stage; callers read it to profile.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimers {
    /// Displacement checks, reorders and Verlet list builds.
    pub neighbors: Duration,
    /// Particle–particle contact forces.
    pub pair_forces: Duration,
    /// Particle–geometry contact search and forces.
    pub geometry: Duration,
    /// Summing contributions per body and per geometry.
    pub gather: Duration,
    /// Both integration halves and sphere updates.
    pub integrate: Duration,
    /// Steps timed.
    pub steps: u64,
    /// List builds during the timed steps.
    pub rebuilds: u64,
    /// Reorders during the timed steps.
    pub reorders: u64,
}

impl StageTimers {
    /// Sum of all stages.
    pub fn total(&self) -> Duration {
        self.neighbors + self.pair_forces + self.geometry + self.gather + self.integrate
    }
}

/// One particle–geometry contact of the last step (forces on the sphere).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GeoContact {
    /// Sphere index (valid until the next reorder).
    pub sphere: u32,
    /// Stable sphere tag.
    pub sphere_tag: u32,
    /// Geometry body index.
    pub geometry: u32,
    /// Feature of the geometry (face, edge, vertex id).
    pub feature: u64,
    /// Contact point on the surface.
    pub point: Vector3<f64>,
    /// Unit normal, surface → sphere.
    pub normal: Vector3<f64>,
    /// Overlap [m].
    pub overlap: f64,
    /// Normal force on the sphere.
    pub f_normal: Vector3<f64>,
    /// Tangential force on the sphere.
    pub f_tangential: Vector3<f64>,
    /// Torque on the sphere about its centre (tangential lever + rolling).
    pub torque: Vector3<f64>,
    /// Velocity of the sphere's material point minus the surface's, at the point.
    pub v_rel: Vector3<f64>,
    /// Tangential history.
    pub hist: History,
}

/// Total load of the particles on one geometry body, from the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GeometryLoad {
    /// Force on the body [N].
    pub force: Vector3<f64>,
    /// Moment about the body's reference point [N m] (rolling-friction couples
    /// on the spheres are not reflected onto the geometry).
    pub moment: Vector3<f64>,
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

/// Everything needed to continue a world bitwise (the geometry bodies' own
/// state included, through [`GeometryBody::state`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WorldSnapshot {
    state: State,
    geometry: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct State {
    material: Material,
    templates: Vec<ClumpTemplate>,
    pp: PairCoeffs,
    pg: PairCoeffs,
    gravity: Vector3<f64>,
    dt: f64,
    domain: Domain,
    reorder_every: u32,
    reorder_request: bool,
    builds_since_reorder: u32,
    particles: Particles,
    list: NeighborList,
    geo: Vec<GeoContact>,
    geo_start: Vec<u32>,
    loads: Vec<GeometryLoad>,
    time: f64,
    steps: u64,
    forces_ready: bool,
}

/// Summary of the last pair stage, for [`World::stability`].
#[derive(Debug, Clone, Copy, Default)]
struct PairStats {
    contacts: usize,
    max_overlap_ratio: f64,
}

/// The partner's share (force and torque on the second sphere), stored in
/// reverse-list order so each sphere's gather reads it contiguously.
#[derive(Debug, Clone, Copy, Default)]
struct PairOutJ {
    f: Vector3<f64>,
    t: Vector3<f64>,
}

/// Write access to distinct elements of a slice from several workers.
/// Invariant: every index is written by at most one chunk of a stage.
struct Disjoint<T>(*mut T, usize);
unsafe impl<T: Send> Sync for Disjoint<T> {}
unsafe impl<T: Send> Send for Disjoint<T> {}
impl<T> Disjoint<T> {
    fn new(v: &mut [T]) -> Self {
        Disjoint(v.as_mut_ptr(), v.len())
    }
    /// # Safety
    /// `i` in bounds and not accessed by any other worker during the stage.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    unsafe fn at(&self, i: usize) -> &mut T {
        debug_assert!(i < self.1);
        &mut *self.0.add(i)
    }
}

/// Run `f(start, end)` over fixed chunks of `0..n`, in parallel when large.
fn for_ranges(n: usize, f: impl Fn(usize, usize) + Sync + Send) {
    if n <= CHUNK {
        f(0, n);
    } else {
        (0..n.div_ceil(CHUNK)).into_par_iter().for_each(|c| f(c * CHUNK, ((c + 1) * CHUNK).min(n)));
    }
}

/// Like [`for_ranges`], collecting one result per chunk in chunk order.
fn map_ranges<R: Send>(n: usize, f: impl Fn(usize, usize) -> R + Sync + Send) -> Vec<R> {
    if n <= CHUNK {
        vec![f(0, n)]
    } else {
        (0..n.div_ceil(CHUNK)).into_par_iter().map(|c| f(c * CHUNK, ((c + 1) * CHUNK).min(n))).collect()
    }
}

/// A DEM world.
pub struct World {
    st: State,
    geometry: Vec<Box<dyn GeometryBody>>,
    pool: Option<Arc<rayon::ThreadPool>>,
    timers: StageTimers,
    /// Each sphere's share of the pairs in its own row (per-step scratch).
    s_force: Vec<Vector3<f64>>,
    s_torque: Vec<Vector3<f64>>,
    out_j: Vec<PairOutJ>,
    stats: PairStats,
    near: NearPlanes,
    /// Per-chunk geometry contact buffers (reused scratch).
    geo_chunks: Vec<Vec<GeoContact>>,
}

/// Which fixed plane walls each sphere can reach before the next list build.
///
/// A sphere moves at most skin/2 between builds, so a plane farther than
/// r + skin/2 (+ the JKR margin) at a build cannot be touched until the next
/// one: most spheres of a bed then skip the plane queries altogether. Bit g of
/// `mask[s]` is set when sphere s is near body g; bodies that are not planes,
/// planes beyond the 32nd, and planes that moved since the masks were made are
/// always queried.
#[derive(Debug, Clone, Default)]
struct NearPlanes {
    /// List build the masks belong to (`u64::MAX`: none yet).
    build: u64,
    mask: Vec<u32>,
    /// (body, point, normal) of each filtered plane when the masks were made.
    planes: Vec<(usize, Vector3<f64>, Vector3<f64>)>,
}

/// Point and normal of a plane wall with no velocity (`None` for anything else).
fn fixed_plane(g: &dyn GeometryBody) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let a: &dyn std::any::Any = g;
    let w = a.downcast_ref::<PlaneWall>()?;
    let m = w.motion;
    (m.velocity == Vector3::zeros() && m.angular_velocity == Vector3::zeros()).then_some((w.point, w.normal))
}

impl NearPlanes {
    fn update(&mut self, geometry: &[Box<dyn GeometryBody>], p: &Particles, list: &NeighborList, pg: &PairCoeffs) {
        if self.build == list.builds && self.mask.len() == p.n_spheres() {
            return;
        }
        self.build = list.builds;
        self.planes.clear();
        for (g, body) in geometry.iter().enumerate().take(32) {
            if let Some((x0, nrm)) = fixed_plane(&**body) {
                self.planes.push((g, x0, nrm));
            }
        }
        let half_skin = 0.5 * list.skin;
        let jkr = pg.parts.jkr;
        let planes = &self.planes;
        self.mask.resize(p.n_spheres(), 0);
        self.mask.par_chunks_mut(CHUNK).enumerate().for_each(|(c, ms)| {
            for (k, m) in ms.iter_mut().enumerate() {
                let s = c * CHUNK + k;
                let r = p.s_radius[s];
                let margin = if jkr { -pg.jkr_break_overlap(r) } else { 0.0 };
                // 1 % slack over the bound keeps rounding on the safe side.
                let reach = (r + margin + half_skin) * 1.01;
                *m = 0;
                for &(g, x0, nrm) in planes {
                    if (p.s_pos[s] - x0).dot(&nrm) < reach {
                        *m |= 1 << g;
                    }
                }
            }
        });
    }

    /// Bits of the bodies whose queries the masks may skip this step.
    fn filtered(&self, geometry: &[Box<dyn GeometryBody>]) -> u32 {
        let mut bits = 0u32;
        for &(g, x0, nrm) in &self.planes {
            if fixed_plane(&*geometry[g]) == Some((x0, nrm)) {
                bits |= 1 << g;
            }
        }
        bits
    }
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
        super::check_dt_fraction("world: dt_fraction", cfg.dt_fraction)?;
        let dt = cfg.dt.unwrap_or(cfg.dt_fraction * dt_r);
        if !(dt > 0.0) {
            return Err(format!("world: dt = {dt} must be positive"));
        }
        if dt > dt_r {
            return Err(format!(
                "world: requested time step dt = {dt:e} s exceeds the stable bound, the Rayleigh time \
                 step {dt_r:e} s of the smallest sphere (r = {rmin} m); use at most {:e} s (20 %)",
                0.2 * dt_r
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
                rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| format!("world: threads = {n}: {e}"))?,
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
            timers: StageTimers::default(),
            s_force: Vec::new(),
            s_torque: Vec::new(),
            out_j: Vec::new(),
            stats: PairStats::default(),
            near: NearPlanes { build: u64::MAX, ..Default::default() },
            geo_chunks: Vec::new(),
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
            // The partner's slot holds the exact negative of the force on i.
            let f = -self.out_j[l.rev_pos[q] as usize].f;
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
        let non_finite = p.body.iter().any(|k| {
            !(k.pos.iter().chain(k.vel.iter()).chain(k.angmom.iter()).all(|v| v.is_finite()))
        });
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

    /// Snapshot of the whole state (serde), for bitwise continuation.
    pub fn snapshot(&self) -> WorldSnapshot {
        WorldSnapshot { state: self.st.clone(), geometry: self.geometry.iter().map(|g| g.state()).collect() }
    }

    /// Restore a snapshot taken from a world with the same geometry bodies.
    pub fn restore(&mut self, s: &WorldSnapshot) -> Result<(), String> {
        if s.geometry.len() != self.geometry.len() {
            return Err(format!(
                "restore: snapshot has {} geometry bodies, world has {}",
                s.geometry.len(),
                self.geometry.len()
            ));
        }
        for (g, gs) in self.geometry.iter_mut().zip(&s.geometry) {
            g.set_state(gs)?;
        }
        self.st = s.state.clone();
        // Pair outputs are per-step scratch; the body forces they produced are in the state.
        self.out_j = vec![PairOutJ::default(); self.st.list.pair_i.len()];
        self.stats = PairStats::default();
        // The near-plane masks belong to the list they were made with.
        self.near.build = u64::MAX;
        // Every touching pair rewrites its slots each step and the others must
        // be zero, so zeroed scratch continues bitwise; only `pair_contacts` and
        // `stability` see no pair forces until the next step.
        Ok(())
    }

    /// Serialise the snapshot with bincode.
    pub fn save_bytes(&self) -> Vec<u8> {
        bincode::serialize(&self.snapshot()).expect("world snapshot serialises")
    }

    /// Restore from [`World::save_bytes`].
    pub fn restore_bytes(&mut self, b: &[u8]) -> Result<(), String> {
        let s: WorldSnapshot = bincode::deserialize(b).map_err(|e| format!("restore: {e}"))?;
        self.restore(&s)
    }

    /// Advance `n` steps.
    pub fn step_n(&mut self, n: usize) {
        match self.pool.clone() {
            Some(pool) => pool.install(|| {
                for _ in 0..n {
                    self.step_inner()
                }
            }),
            // Run the loop on a worker of the global pool: parallel stages
            // started from outside a pool pay a cross-thread hand-off each.
            None if rayon::current_thread_index().is_none() => rayon::scope(|_| {
                for _ in 0..n {
                    self.step_inner()
                }
            }),
            None => {
                for _ in 0..n {
                    self.step_inner()
                }
            }
        }
    }

    /// Advance one step.
    pub fn step(&mut self) {
        self.step_n(1)
    }

    fn step_inner(&mut self) {
        if !self.st.forces_ready {
            let t0 = Instant::now();
            self.update_spheres();
            self.timers.integrate += t0.elapsed();
            self.neighbors();
            self.forces_and_kick(false);
            self.st.forces_ready = true;
        }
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

    /// Half kick, drift and rotation of each active body, then its spheres'
    /// positions and velocities (a body's spheres are contiguous, so one pass).
    /// Returns whether any sphere moved more than skin/2 since the last list
    /// build: checked here, while the new position is in a register, instead
    /// of in a separate pass over all spheres.
    fn first_half(&mut self) -> bool {
        let st = &mut self.st;
        let (dt, g) = (st.dt, st.gravity);
        let p = &mut st.particles;
        let templates = &st.templates;
        let dom = st.domain;
        let body = Disjoint::new(&mut p.body);
        let (tpl, act, f, tq, ss) = (&p.body_template, &p.body_active, &p.body_force, &p.body_torque, &p.sphere_start);
        let (pos, vel, om, arm) =
            (Disjoint::new(&mut p.s_pos), Disjoint::new(&mut p.s_vel), Disjoint::new(&mut p.s_omega), Disjoint::new(&mut p.s_arm));
        let loc = &p.s_local;
        let ref_pos = &st.list.ref_pos;
        let check = st.list.valid && ref_pos.len() == p.s_pos.len();
        let lim2 = 0.25 * st.list.skin * st.list.skin;
        let far = |x: &Vector3<f64>, s: usize| {
            let mut d = x - ref_pos[s];
            dom.min_image(&mut d);
            d.norm_squared() > lim2
        };
        let moved = map_ranges(p.body.len(), |a, b| {
            let mut moved = false;
            // Spheres of a body from its (new) pose.
            let place = |k: usize, moved: &mut bool| unsafe {
                let kin = body.at(k);
                for s in ss[k] as usize..ss[k + 1] as usize {
                    let r = kin.orient.transform_vector(&loc[s]);
                    let x = kin.pos + r;
                    *pos.at(s) = x;
                    *vel.at(s) = kin.vel + kin.omega.cross(&r);
                    *arm.at(s) = r;
                    *om.at(s) = kin.omega;
                    *moved |= check && far(&x, s);
                }
            };
            // Clumps wait for a full batch of free rotations (independent
            // chains of divisions, evaluated together); their spheres follow.
            let mut pend = [0usize; integrate::ROT_W];
            let mut np = 0;
            let rotate = |pend: &[usize; integrate::ROT_W], np: usize, moved: &mut bool| unsafe {
                let mut rb = integrate::RotBatch::default();
                let mut l = [[0.0; 3]; integrate::ROT_W];
                for lane in 0..integrate::ROT_W {
                    // Unused lanes repeat the first body; their results are dropped.
                    let k = pend[if lane < np { lane } else { 0 }];
                    let kin = body.at(k);
                    let q = kin.orient.quaternion();
                    rb.q[lane] = [q.w, q.i, q.j, q.k];
                    let ti = templates[tpl[k] as usize].inertia;
                    rb.inv_i[lane] = [1.0 / ti.x, 1.0 / ti.y, 1.0 / ti.z];
                    l[lane] = [kin.angmom.x, kin.angmom.y, kin.angmom.z];
                }
                let w = integrate::rotate_free_batch::<{ integrate::ROT_W }>(&mut rb, &l, dt);
                for lane in 0..np {
                    let kin = body.at(pend[lane]);
                    let [qw, qx, qy, qz] = rb.q[lane];
                    kin.orient = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(qw, qx, qy, qz));
                    kin.omega = Vector3::new(w[lane][0], w[lane][1], w[lane][2]);
                    place(pend[lane], moved);
                }
            };
            for k in a..b {
                if !act[k] {
                    continue;
                }
                // SAFETY: body k and its spheres are written only by this chunk.
                unsafe {
                    let kin = body.at(k);
                    let t = &templates[tpl[k] as usize];
                    integrate::kick_drift(kin, t, &f[k], &tq[k], &g, dt);
                    dom.wrap(&mut kin.pos);
                    let s0 = ss[k] as usize;
                    if t.is_single() {
                        kin.omega = kin.angmom / t.inertia.x;
                        *pos.at(s0) = kin.pos;
                        *vel.at(s0) = kin.vel;
                        *om.at(s0) = kin.omega;
                        moved |= check && far(&kin.pos, s0);
                    } else {
                        pend[np] = k;
                        np += 1;
                        if np == integrate::ROT_W {
                            rotate(&pend, np, &mut moved);
                            np = 0;
                        }
                    }
                }
            }
            if np > 0 {
                rotate(&pend, np, &mut moved);
            }
            moved
        });
        !check || moved.into_iter().any(|m| m)
    }

    fn update_spheres(&mut self) {
        let p = &mut self.st.particles;
        let n = p.n_spheres();
        let (pos, vel, om, arm) =
            (Disjoint::new(&mut p.s_pos), Disjoint::new(&mut p.s_vel), Disjoint::new(&mut p.s_omega), Disjoint::new(&mut p.s_arm));
        let (sb, loc, act, body) = (&p.s_body, &p.s_local, &p.s_active, &p.body);
        for_ranges(n, |a, b| {
            for s in a..b {
                if !act[s] {
                    continue;
                }
                let k = &body[sb[s] as usize];
                let l = loc[s];
                // SAFETY: sphere s is written only by the chunk holding s.
                unsafe {
                    if l == Vector3::zeros() {
                        *pos.at(s) = k.pos;
                        *vel.at(s) = k.vel;
                        *arm.at(s) = l;
                    } else {
                        let r = k.orient.transform_vector(&l);
                        *pos.at(s) = k.pos + r;
                        *vel.at(s) = k.vel + k.omega.cross(&r);
                        *arm.at(s) = r;
                    }
                    *om.at(s) = k.omega;
                }
            }
        });
    }

    fn neighbors(&mut self) {
        let st = &self.st;
        let need = st.list.needs_rebuild(&st.particles, &st.domain);
        self.neighbors_after_drift(need);
    }

    /// The neighbour stage, told whether the list must be rebuilt (the
    /// displacement criterion fired, or the list is invalid).
    fn neighbors_after_drift(&mut self, rebuild: bool) {
        let t0 = Instant::now();
        let st = &mut self.st;
        if rebuild {
            st.list.park_frozen(&st.particles);
            // Also at the first build: bodies arrive in whatever order the
            // caller added them.
            let due = st.builds_since_reorder >= st.reorder_every || st.list.builds == 0;
            let reorder = st.reorder_request || (st.reorder_every > 0 && due);
            if reorder && st.particles.n_bodies() > 0 {
                let rmax = st.particles.s_radius.iter().copied().fold(0.0, f64::max);
                let order = cell_order(&st.particles, 2.0 * rmax + st.list.skin, &st.domain);
                let perm = st.particles.permute(&order);
                // Geometry history follows the spheres to their new indices.
                let mut inv = vec![0u32; perm.len()];
                for (new, &old) in perm.iter().enumerate() {
                    inv[old as usize] = new as u32;
                }
                for g in &mut st.geo {
                    g.sphere = inv[g.sphere as usize];
                }
                st.geo.sort_by_key(|g| g.sphere);
                rebuild_geo_start(&st.geo, &mut st.geo_start, perm.len());
                st.list.rebuild(&st.particles, &st.domain, Some(&perm));
                st.builds_since_reorder = 0;
                st.reorder_request = false;
                self.timers.reorders += 1;
            } else {
                st.list.rebuild(&st.particles, &st.domain, None);
                st.builds_since_reorder += 1;
            }
            // Slots are rewritten only while a pair touches (or just stopped), so
            // they start from zero after a build.
            self.out_j.clear();
            self.out_j.resize(st.list.pair_i.len(), PairOutJ::default());
            self.timers.rebuilds += 1;
        }
        self.timers.neighbors += t0.elapsed();
    }

    fn forces_and_kick(&mut self, kick: bool) {
        let t0 = Instant::now();
        let pp = self.st.pp;
        let n = self.st.particles.n_spheres();
        self.s_force.resize(n, Vector3::zeros());
        self.s_torque.resize(n, Vector3::zeros());
        self.stats = dispatch_parts!(
            pp.parts,
            pair_stage::<>(&pp, &self.st.particles, &self.st.domain, &mut self.st.list, &mut self.s_force, &mut self.s_torque, &mut self.out_j, self.st.dt)
        );
        let t1 = Instant::now();
        self.timers.pair_forces += t1 - t0;
        let pg = self.st.pg;
        if self.geometry.is_empty() {
            self.st.geo.clear();
        } else {
            self.near.update(&self.geometry, &self.st.particles, &self.st.list, &pg);
            let filtered = self.near.filtered(&self.geometry);
            let near = (&self.near.mask[..], filtered);
            let refs: Vec<GeomRef<'_>> = self.geometry.iter().map(|g| GeomRef::of(&**g)).collect();
            let st = &self.st;
            dispatch_parts!(
                pg.parts,
                geometry_stage::<>(&pg, &st.particles, &refs, near, &st.geo, &st.geo_start, &mut self.geo_chunks, st.dt)
            );
            self.st.geo.clear();
            for c in &self.geo_chunks {
                self.st.geo.extend_from_slice(c);
            }
        }
        rebuild_geo_start(&self.st.geo, &mut self.st.geo_start, self.st.particles.n_spheres());
        let t2 = Instant::now();
        self.timers.geometry += t2 - t1;
        self.gather(kick);
        self.timers.gather += t2.elapsed();
    }

    /// Sum each body's contributions in a fixed order, then (if `kick`) apply
    /// the closing half kick right away, while the body is in cache.
    fn gather(&mut self, kick: bool) {
        let st = &mut self.st;
        let (dt, grav) = (st.dt, st.gravity);
        let templates = &st.templates;
        let p = &mut st.particles;
        let l = &st.list;
        let (sf, stq) = (&self.s_force, &self.s_torque);
        let out_j = &self.out_j;
        let geo = &st.geo;
        let gs = &st.geo_start;
        let (bf, bt) = (Disjoint::new(&mut p.body_force), Disjoint::new(&mut p.body_torque));
        let (act, ss, arm, tpl) = (&p.body_active, &p.sphere_start, &p.s_arm, &p.body_template);
        let body = Disjoint::new(&mut p.body);
        for_ranges(p.body.len(), |a, b| {
            for k in a..b {
                if !act[k] {
                    continue;
                }
                let mut f = Vector3::zeros();
                let mut t = Vector3::zeros();
                for s in ss[k] as usize..ss[k + 1] as usize {
                    let mut fs = sf[s];
                    let mut ts = stq[s];
                    for o in &out_j[l.rev_start[s] as usize..l.rev_start[s + 1] as usize] {
                        fs += o.f;
                        ts += o.t;
                    }
                    for c in &geo[gs[s] as usize..gs[s + 1] as usize] {
                        fs += c.f_normal + c.f_tangential;
                        ts += c.torque;
                    }
                    f += fs;
                    t += ts + arm[s].cross(&fs);
                }
                unsafe {
                    *bf.at(k) = f;
                    *bt.at(k) = t;
                    if kick {
                        integrate::second_half(body.at(k), &templates[tpl[k] as usize], &f, &t, &grav, dt);
                    }
                }
            }
        });
        for l in &mut st.loads {
            *l = GeometryLoad::default();
        }
        for c in geo.iter() {
            let m = self.geometry[c.geometry as usize].motion();
            let f = -(c.f_normal + c.f_tangential);
            let ld = &mut st.loads[c.geometry as usize];
            ld.force += f;
            ld.moment += (c.point - m.reference).cross(&f);
        }
    }
}

fn rebuild_geo_start(geo: &[GeoContact], start: &mut Vec<u32>, n: usize) {
    start.clear();
    start.resize(n + 1, 0);
    for g in geo {
        start[g.sphere as usize + 1] += 1;
    }
    for s in 0..n {
        start[s + 1] += start[s];
    }
}

#[allow(clippy::too_many_arguments)]
fn pair_stage<const D: bool, const R: bool, const J: bool>(
    pc: &PairCoeffs,
    p: &Particles,
    dom: &Domain,
    list: &mut NeighborList,
    s_force: &mut [Vector3<f64>],
    s_torque: &mut [Vector3<f64>],
    out_j: &mut [PairOutJ],
    dt: f64,
) -> PairStats {
    let n = p.n_spheres();
    let (rs, pi, pj, rp) = (&list.row_start, &list.pair_i, &list.pair_j, &list.rev_pos);
    let hist = Disjoint::new(&mut list.hist);
    let (fo, to) = (Disjoint::new(s_force), Disjoint::new(s_torque));
    let outj = Disjoint::new(out_j);
    // Chunks of rows (spheres): a row's pairs and its sphere's slot belong to
    // the chunk, and so does each pair's reverse slot (rev_pos is a permutation).
    let parts = map_ranges(n, |a, b| {
        let mut st = PairStats::default();
        let (q0, q1) = (rs[a] as usize, rs[b] as usize);
        // Pass 1 selects the pairs in contact without a data-dependent branch;
        // pass 2 evaluates them, in pair order, several at a time.
        let mut sel = vec![0u32; q1 - q0];
        let mut m = 0;
        for q in q0..q1 {
            let (i, j) = (pi[q] as usize, pj[q] as usize);
            let mut d = p.s_pos[i] - p.s_pos[j];
            dom.min_image(&mut d);
            let sum = p.s_radius[i] + p.s_radius[j];
            // SAFETY: pair q belongs to this chunk only.
            let h = unsafe { hist.at(q) };
            let touch = d.norm_squared() < sum * sum || (J && h.touching);
            sel[m] = q as u32;
            m += touch as usize;
            if !touch && h.touching {
                // Just separated: clear the history and the partner's slot.
                *h = History::default();
                unsafe { *outj.at(rp[q] as usize) = PairOutJ::default() };
            }
        }
        for i in a..b {
            // SAFETY: sphere i belongs to this chunk only.
            unsafe {
                *fo.at(i) = Vector3::zeros();
                *to.at(i) = Vector3::zeros();
            }
        }
        // Both frozen (until the next build drops the pair): nothing moves.
        let movable = |q: usize| p.s_inv_mass[pi[q] as usize] + p.s_inv_mass[pj[q] as usize] != 0.0;
        // The result of one contact, applied in pair order (so each sphere's
        // sum has the same order whatever the batching).
        let mut apply = |q: usize, i: usize, f: Vector3<f64>, ti: Vector3<f64>, tj: Vector3<f64>, ovl: f64| unsafe {
            *fo.at(i) += f;
            *to.at(i) += ti;
            *outj.at(rp[q] as usize) = PairOutJ { f: -f, t: tj };
            st.contacts += 1;
            st.max_overlap_ratio = st.max_overlap_ratio.max(ovl);
        };
        if !J {
            let mut k = 0;
            while k < m {
                let mut bt = lanes::Batch::default();
                let mut qs = [0usize; lanes::W];
                let mut cnt = 0;
                while cnt < lanes::W && k < m {
                    let q = sel[k] as usize;
                    k += 1;
                    if !movable(q) {
                        continue;
                    }
                    let (i, j) = (pi[q] as usize, pj[q] as usize);
                    let mut d = p.s_pos[i] - p.s_pos[j];
                    dom.min_image(&mut d);
                    bt.d.set(cnt, &d);
                    bt.ri[cnt] = p.s_radius[i];
                    bt.rj[cnt] = p.s_radius[j];
                    bt.inv_m[cnt] = p.s_inv_mass[i] + p.s_inv_mass[j];
                    bt.vi.set(cnt, &p.s_vel[i]);
                    bt.vj.set(cnt, &p.s_vel[j]);
                    bt.wi.set(cnt, &p.s_omega[i]);
                    bt.wj.set(cnt, &p.s_omega[j]);
                    // SAFETY: as above.
                    bt.xi.set(cnt, &Vector3::from(unsafe { hist.at(q) }.xi));
                    if R {
                        bt.arm_i.set(cnt, &p.s_arm[i]);
                        bt.arm_j.set(cnt, &p.s_arm[j]);
                        bt.ii[cnt] = p.s_inv_inertia[i];
                        bt.ij[cnt] = p.s_inv_inertia[j];
                    }
                    qs[cnt] = q;
                    cnt += 1;
                }
                if cnt == 0 {
                    break;
                }
                // Unused lanes repeat lane 0 (finite inputs); their results are dropped.
                for l in cnt..lanes::W {
                    bt.copy_lane(0, l);
                }
                let o = lanes::pair_batch::<D, R>(pc, &bt, dt);
                for (l, &q) in qs.iter().enumerate().take(cnt) {
                    // SAFETY: as above.
                    let h = unsafe { hist.at(q) };
                    *h = lanes::history(&o, l);
                    let i = pi[q] as usize;
                    if o.touching[l] {
                        let ovl = o.delta[l] / bt.ri[l].min(bt.rj[l]);
                        apply(q, i, o.f.get(l), o.ti.get(l), o.tj.get(l), ovl);
                    } else {
                        unsafe { *outj.at(rp[q] as usize) = PairOutJ::default() };
                    }
                }
            }
        } else {
            for &q in &sel[..m] {
                let q = q as usize;
                if !movable(q) {
                    continue;
                }
                // SAFETY: as above.
                let h = unsafe { hist.at(q) };
                let (i, j) = (pi[q] as usize, pj[q] as usize);
                let mut d = p.s_pos[i] - p.s_pos[j];
                dom.min_image(&mut d);
                let (ri, rj) = (p.s_radius[i], p.s_radius[j]);
                let sum = ri + rj;
                let dist = d.norm_squared().sqrt();
                let nrm = d * (1.0 / dist);
                let delta = sum - dist;
                let (ai, aj) = (ri - 0.5 * delta, rj - 0.5 * delta);
                let vi = p.s_vel[i] - p.s_omega[i].cross(&nrm) * ai;
                let vj = p.s_vel[j] + p.s_omega[j].cross(&nrm) * aj;
                let (mut di, mut dj, mut resp) = (0.0, 0.0, 0.0);
                if R {
                    di = (p.s_arm[i] - nrm * ai).norm();
                    dj = (p.s_arm[j] + nrm * aj).norm();
                    resp = di * p.s_inv_inertia[i] + dj * p.s_inv_inertia[j];
                }
                let c = ContactData {
                    n: nrm,
                    delta,
                    r_star: ri * rj / sum,
                    m_star: 1.0 / (p.s_inv_mass[i] + p.s_inv_mass[j]),
                    v_rel: vi - vj,
                    w_rel: p.s_omega[i] - p.s_omega[j],
                    roll_response: resp,
                };
                match interact::<D, R, J>(pc, &c, h, dt) {
                    None => unsafe { *outj.at(rp[q] as usize) = PairOutJ::default() },
                    Some(cf) => {
                        let (f, ti, tj) = pair_wrench::<R>(&nrm, &cf, (ai, aj), (di, dj));
                        apply(q, i, f, ti, tj, delta / ri.min(rj));
                    }
                }
            }
        }
        st
    });
    parts.into_iter().fold(PairStats::default(), |a, b| PairStats {
        contacts: a.contacts + b.contacts,
        max_overlap_ratio: a.max_overlap_ratio.max(b.max_overlap_ratio),
    })
}

/// A geometry body as the force stage sees it: plane walls are recognised once
/// per step so their (trivial) query is inlined instead of a virtual call.
enum GeomRef<'a> {
    Plane(&'a PlaneWall),
    Other(&'a dyn GeometryBody),
}

impl GeomRef<'_> {
    fn of(g: &dyn GeometryBody) -> GeomRef<'_> {
        let a: &dyn std::any::Any = g;
        match a.downcast_ref::<PlaneWall>() {
            Some(p) => GeomRef::Plane(p),
            None => GeomRef::Other(g),
        }
    }
    fn body(&self) -> &dyn GeometryBody {
        match self {
            GeomRef::Plane(p) => *p,
            GeomRef::Other(g) => *g,
        }
    }
}

fn geometry_stage<const D: bool, const R: bool, const J: bool>(
    pc: &PairCoeffs,
    p: &Particles,
    bodies: &[GeomRef<'_>],
    (near, filtered): (&[u32], u32),
    old: &[GeoContact],
    old_start: &[u32],
    chunks: &mut Vec<Vec<GeoContact>>,
    dt: f64,
) {
    let motions: Vec<_> = bodies.iter().map(|b| b.body().motion()).collect();
    let bounds: Vec<_> = bodies.iter().map(|b| b.body().bounds()).collect();
    let n = p.n_spheres();
    // One record buffer per chunk, kept from step to step: a fresh vector per
    // step is large enough to be mapped and unmapped by the allocator each
    // time, and the page faults cost more than the contacts.
    chunks.resize_with(n.div_ceil(CHUNK).max(1), Vec::new);
    chunks.par_iter_mut().enumerate().for_each(|(c, recs)| {
        let (a, b) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
        recs.clear();
        let mut buf = Vec::new();
        for s in a..b {
            if !p.s_active[s] {
                continue;
            }
            let (x, r) = (p.s_pos[s], p.s_radius[s]);
            let margin = if J { -pc.jkr_break_overlap(r) } else { 0.0 };
            let prev = if s + 1 < old_start.len() { &old[old_start[s] as usize..old_start[s + 1] as usize] } else { &[][..] };
            // Bodies to query: those not filtered, and the filtered ones near s.
            let query = !filtered | near[s];
            if query == 0 && bodies.len() <= 32 {
                continue;
            }
            for (g, body) in bodies.iter().enumerate() {
                if g < 32 && query & (1 << g) == 0 {
                    continue;
                }
                if let Some((lo, hi)) = bounds[g] {
                    let e = Vector3::repeat(r + margin);
                    if (x + e).zip_map(&lo, |a, b| (a < b) as u8).sum() > 0 || (x - e).zip_map(&hi, |a, b| (a > b) as u8).sum() > 0 {
                        continue;
                    }
                }
                buf.clear();
                match body {
                    GeomRef::Plane(w) => w.contacts(&x, r, margin, &mut buf),
                    GeomRef::Other(g) => g.contacts(&x, r, margin, &mut buf),
                }
                for sc in &buf {
                    let mut h = prev
                        .iter()
                        .find(|o| o.geometry == g as u32 && o.feature == sc.feature)
                        .map(|o| o.hist)
                        .unwrap_or_default();
                    let lever = sc.point - x;
                    let v_rel = p.s_vel[s] + p.s_omega[s].cross(&lever) - motions[g].velocity_at(&sc.point);
                    let mut di = 0.0;
                    if R {
                        di = (p.s_arm[s] + lever).norm();
                    }
                    let c = ContactData {
                        n: sc.normal,
                        delta: sc.overlap,
                        r_star: r,
                        m_star: 1.0 / p.s_inv_mass[s],
                        v_rel,
                        w_rel: p.s_omega[s] - motions[g].angular_velocity,
                        roll_response: di * p.s_inv_inertia[s],
                    };
                    if let Some(cf) = interact::<D, R, J>(pc, &c, &mut h, dt) {
                        let fnv = sc.normal * cf.f_n;
                        let mut torque = lever.cross(&(fnv + cf.f_t));
                        if R {
                            torque += cf.roll * di;
                        }
                        recs.push(GeoContact {
                            sphere: s as u32,
                            sphere_tag: p.s_tag[s],
                            geometry: g as u32,
                            feature: sc.feature,
                            point: sc.point,
                            normal: sc.normal,
                            overlap: sc.overlap,
                            f_normal: fnv,
                            f_tangential: cf.f_t,
                            torque,
                            v_rel,
                            hist: h,
                        });
                    }
                }
            }
        }
    });
}
