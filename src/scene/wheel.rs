//! The paper's scene: a faceted rigid wheel driven through a DEM soil bed with
//! forward and side slip (section 4), every drive mode, start-up without a
//! shock, six-axis load, sinkage, stress profiles, and an active zone.
//!
//! Frames (docs/conventions.md): ground x along travel, y left, z up, the undisturbed
//! surface at z = 0. The wheel heading is yawed by the side-slip angle beta;
//! the wheel frame has x along the heading, y along the spin axis.
//!
//! Choices, and why:
//! - **The mesh does not spin.** The wheel mesh keeps its orientation (heading
//!   only) and the spin enters through the surface velocity ω × (p − c) that
//!   the contact law sees. A cylinder is invariant under rotation about its
//!   axis, so the soil feels the same surface to within the chord sag
//!   (0.25 mm for 72 facets on the paper's wheel), without the facet-passing
//!   vibration of a rotating faceted mesh.
//! - **Wheel dynamics** per DEM step, symplectic Euler on the free degrees of
//!   freedom: z under the load (vertical_mode = load; mass = load/g), omega
//!   (towed; inertia m r²/2, no driving torque), v_travel (self_propelled; no
//!   drawbar load). The soil load of step k drives the velocity used in step
//!   k + 1.
//! - **Start-up** (`settle_time`, `ramp_time`): the wheel starts with its lowest
//!   point 2 mm above the surface, at rest. During `settle_time` it is lowered
//!   quasi-statically: its vertical speed is proportional to the imbalance
//!   between the soil's vertical force and a load that ramps from 0 to
//!   `wheel.load` over the first half of `settle_time` (0.2 m/s per wheel load
//!   of imbalance), so it never falls onto the bed. In position mode it moves
//!   towards the input height at most 0.2 m/s. Then v_travel and omega ramp
//!   linearly from 0 to their inputs over `ramp_time`; after that the inputs
//!   apply as given.
//! - **Communication steps** are covered by whole DEM steps; the part of a
//!   step that is not a multiple of the DEM step is carried to the next one
//!   (always less than one DEM step), so the DEM step stays at its stable value.
//! - **Outputs** are averages over the DEM steps of the communication step.

pub use super::config::{Bin, Inputs, Outputs, PatchConfig, Placed, SceneConfig, WheelStart};
use super::guard::ForceGuard;
use super::kinematics::Drive;
use super::patch::Patch;
pub use super::stress::StressProfile;
use super::wheel_body::wheel_of;
pub use super::wheel_body::WheelBody;
use crate::dem::{ClumpTemplate, Material, PlaneWall, World, WorldConfig};
use crate::geom::wheel_mesh;
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

pub(super) const G: f64 = 9.81;
/// Quasi-static lowering: vertical speed per wheel load of force imbalance.
const SETTLE_SPEED: f64 = 0.2;
/// Gap between the wheel's lowest point and the surface at the start.
const START_GAP: f64 = 0.002;

/// Everything of the scene that is not in the world.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct SceneState {
    /// Simulated time of the DEM.
    pub(super) t: f64,
    /// Communication time not yet covered by DEM steps.
    pub(super) carry: f64,
    /// Wheel vertical speed (dynamic phase).
    pub(super) vz: f64,
    /// Free spin (towed) or travel speed (self-propelled).
    pub(super) free: f64,
    /// Each wheel's (x, y) at the last active-zone update (NaN: never).
    pub(super) zone: Vec<[f64; 2]>,
    /// Running mean of each wheel's force.
    pub(super) guards: Vec<ForceGuard>,
    /// Stress profile of the first wheel.
    pub(super) stress: StressProfile,
    /// Each wheel's outputs of the last communication step.
    pub(super) last: Vec<Outputs>,
}

/// Why a step failed.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// What happened and what to do.
    pub message: String,
    /// The state is ruined: only a restore or a reset helps.
    pub fatal: bool,
}

/// The wheels in the bed.
pub struct WheelScene {
    pub(super) world: World,
    pub(super) material: Material,
    pub(super) templates: Vec<ClumpTemplate>,
    /// Geometry index of the first wheel.
    pub(super) wheel: usize,
    /// Geometry index of each wheel.
    pub(super) wheels: Vec<usize>,
    pub(super) cfg: SceneConfig,
    pub(super) bin: Bin,
    /// Tags of the soil's bodies.
    pub(super) tags: Vec<u32>,
    pub(super) st: SceneState,
    /// The moving soil patch (None: the bin).
    pub(super) patch: Option<Patch>,
    /// By tag: bodies of the patch's frozen ring.
    pub(super) pinned: Vec<bool>,
    pub(super) mass: f64,
    pub(super) inertia: f64,
    pub(super) radius: f64,
}

impl WheelScene {
    /// Build the scene from a settled bed: `bodies` as (template, centre,
    /// orientation). With `cfg.patch`, `bodies` is the tile: one settled
    /// block periodic along x and y (src/bed/tile.rs) spanning x ∈ [0,
    /// bin.length), y ∈ [−bin.width/2, bin.width/2), laid around the wheels.
    pub fn new(
        cfg: SceneConfig,
        material: Material,
        templates: Vec<ClumpTemplate>,
        bodies: &[(u32, Vector3<f64>, UnitQuaternion<f64>)],
        bin: Bin,
    ) -> Result<WheelScene, String> {
        Self::build(cfg, material, templates, bodies, bin, true)
    }

    /// [`WheelScene::new`]; `lay`: lay the patch's first tiles (not when a
    /// saved state follows).
    pub(super) fn build(
        cfg: SceneConfig,
        material: Material,
        templates: Vec<ClumpTemplate>,
        bodies: &[(u32, Vector3<f64>, UnitQuaternion<f64>)],
        bin: Bin,
        lay: bool,
    ) -> Result<WheelScene, String> {
        cfg.validate(&bin)?;
        if lay && cfg.patch.is_some() && bodies.is_empty() {
            return Err("the moving soil patch needs the bodies of its tile (a settled block, src/bed/tile.rs); none were given".into());
        }
        let r = cfg.diameter / 2.0;
        let mut wc = WorldConfig::new(material.clone(), templates.clone());
        wc.dt_fraction = cfg.dt_fraction;
        wc.threads = cfg.threads;
        let mut world = World::new(wc)?;
        // The scene's run time is what a user waits for: the pair law in
        // single precision, 1.03-1.06x faster, its results within the noise
        // of the double law's (README "Frozen chunks skipped, and the pair
        // law in single precision").
        world.set_single_precision_law(true);
        let mut tags = Vec::with_capacity(bodies.len());
        if cfg.patch.is_none() {
            for (t, p, q) in bodies {
                tags.push(world.add_body(*t as usize, *p, Vector3::zeros(), *q, Vector3::zeros())?);
            }
        }
        let (l, w, d) = (bin.length, bin.width, bin.depth);
        world.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, 0.0, -d), Vector3::z())));
        if cfg.patch.is_none() {
            world.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, -w / 2.0, 0.0), Vector3::y())));
            world.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, w / 2.0, 0.0), -Vector3::y())));
            world.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, 0.0, 0.0), Vector3::x())));
            world.add_geometry(Box::new(PlaneWall::new(Vector3::new(l, 0.0, 0.0), -Vector3::x())));
        }
        let mesh = wheel_mesh(cfg.diameter, cfg.width, cfg.facets).map_err(|e| e.to_string())?;
        let extent = mesh.vertices().iter().map(|v| v.norm()).fold(0.0, f64::max);
        let starts = cfg.wheel_starts();
        let mut wheels = Vec::with_capacity(starts.len());
        let mut prints: Vec<[f64; 4]> = Vec::new();
        for (k, s0) in starts.iter().enumerate() {
            let mut body = WheelBody {
                mesh: mesh.clone(),
                centre: Vector3::new(s0.x, s0.y, r),
                heading: s0.heading,
                camber: s0.camber,
                heading_rate: 0.0,
                camber_rate: 0.0,
                velocity: Vector3::zeros(),
                spin: 0.0,
                extent,
            };
            let low = body.lowest_z();
            body.centre.z += START_GAP - low;
            let fp = body.footprint();
            if let Some(m) = prints.iter().position(|q| fp[0] < q[1] && q[0] < fp[1] && fp[2] < q[3] && q[2] < fp[3]) {
                return Err(format!(
                    "wheels {m} and {k} overlap at the start: wheel {k} at ({:.3}, {:.3}) m spans x {:.3} .. {:.3} m, y {:.3} .. {:.3} m, \
                     wheel {m} spans x {:.3} .. {:.3} m, y {:.3} .. {:.3} m (wheel.diameter {}, wheel.width {} m). Remedy: start \
                     positions further apart",
                    s0.x, s0.y, fp[0], fp[1], fp[2], fp[3], prints[m][0], prints[m][1], prints[m][2], prints[m][3], cfg.diameter, cfg.width
                ));
            }
            prints.push(fp);
            wheels.push(world.add_geometry(Box::new(body)));
        }
        let nw = wheels.len();
        let patch = cfg.patch.map(|pc| {
            let block = bodies.iter().map(|(t, p, q)| (*t, [p.x, p.y, p.z], [q.w, q.i, q.j, q.k])).collect();
            Patch::new(pc.size, pc.track_length, 0.5 * cfg.width + r, l, w, block, nw)
        });
        let mass = cfg.load / G;
        let st = SceneState {
            t: 0.0,
            carry: 0.0,
            vz: 0.0,
            free: 0.0,
            zone: vec![[f64::NAN; 2]; nw],
            guards: vec![ForceGuard::default(); nw],
            stress: StressProfile { normal: vec![0.0; cfg.stress_bins], shear: vec![0.0; cfg.stress_bins], steps: 0 },
            last: vec![Outputs::default(); nw],
        };
        let mut s = WheelScene {
            world,
            material,
            templates,
            wheel: wheels[0],
            wheels,
            bin,
            tags,
            st,
            patch,
            pinned: Vec::new(),
            mass,
            inertia: 0.5 * mass * r * r,
            radius: r,
            cfg,
        };
        if lay {
            s.update_patch().map_err(|e| e.message)?;
        }
        s.update_zone(true);
        Ok(s)
    }

    /// Vertical load of each wheel [N].
    pub fn load(&self) -> f64 {
        self.cfg.load
    }

    /// Number of wheels.
    pub fn wheel_count(&self) -> usize {
        self.wheels.len()
    }

    /// Wheel `k`.
    pub fn wheel_k(&self, k: usize) -> &WheelBody {
        wheel_of(&self.world, self.wheels[k])
    }

    /// The moving patch (None: the bin).
    pub fn patch(&self) -> Option<&Patch> {
        self.patch.as_ref()
    }

    /// Lay and drop the patch's tiles for the wheels' positions (when a
    /// wheel moved an eighth of a tile); returns whether anything changed.
    fn update_patch(&mut self) -> Result<bool, SceneError> {
        // Called every DEM step: without a patch it must cost nothing.
        if self.patch.is_none() {
            return Ok(false);
        }
        let centres: Vec<[f64; 2]> = (0..self.wheels.len()).map(|k| self.wheel_k(k).centre.xy().into()).collect();
        let Some(patch) = self.patch.as_mut() else { return Ok(false) };
        if !patch.due(&centres) {
            return Ok(false);
        }
        let world = &mut self.world;
        let fail = |e: String| SceneError { message: format!("the moving soil patch: {e}"), fatal: true };
        let mut lay = |b: &[crate::bed::tile::Placement]| -> Result<Vec<u32>, String> {
            b.iter().map(|(t, p, q)| world.add_body(*t as usize, *p, Vector3::zeros(), *q, Vector3::zeros())).collect()
        };
        let up = patch.update(&centres, &mut lay).map_err(fail)?;
        if !up.remove.is_empty() {
            let map = world.remove_bodies(&up.remove).map_err(fail)?;
            patch.retag(&map);
        }
        if !up.any() {
            return Ok(false);
        }
        self.tags = patch.all_tags();
        self.pinned = vec![false; world.particles().n_bodies()];
        for t in patch.ring_tags() {
            self.pinned[t as usize] = true;
        }
        self.update_zone(true);
        Ok(true)
    }

    /// Centres of the bed's bodies, in the order the scene was built with.
    pub fn body_positions(&self) -> Vec<Vector3<f64>> {
        self.tags.iter().map(|&t| self.world.body(t).pos).collect()
    }

    /// The DEM world (for diagnostics and output).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world, to switch measurement knobs in benchmarks.
    #[doc(hidden)]
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The wheel body.
    pub fn wheel(&self) -> &WheelBody {
        wheel_of(&self.world, self.wheel)
    }

    fn wheel_mut(&mut self) -> &mut WheelBody {
        self.world.geometry_as::<WheelBody>(self.wheel).expect("wheel body")
    }

    fn wheel_mut_k(&mut self, k: usize) -> &mut WheelBody {
        self.world.geometry_as::<WheelBody>(self.wheels[k]).expect("wheel body")
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.st.t
    }

    /// The DEM step.
    pub fn dt(&self) -> f64 {
        self.world.dt()
    }

    /// Outputs of the last communication step.
    pub fn outputs(&self) -> Outputs {
        self.st.last[0]
    }

    /// Outputs of the last communication step, one per wheel.
    pub fn outputs_all(&self) -> &[Outputs] {
        &self.st.last
    }

    /// The stress profile accumulated since the last [`WheelScene::take_stress`].
    pub fn take_stress(&mut self) -> StressProfile {
        let n = self.cfg.stress_bins;
        std::mem::replace(&mut self.st.stress, StressProfile { normal: vec![0.0; n], shear: vec![0.0; n], steps: 0 })
    }

    /// Wheel radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Freeze the particles outside the zones around the wheels (and those
    /// of the patch's ring), wake those inside. Done again only after a wheel
    /// has moved a tenth of its radius, since every change costs a
    /// neighbour-list rebuild.
    pub(super) fn update_zone(&mut self, force: bool) {
        let whole = self.cfg.active_zone == f64::INFINITY && self.cfg.active_depth == f64::INFINITY;
        if self.patch.is_none() && whole && self.cfg.active_behind == f64::INFINITY {
            return;
        }
        let cs: Vec<Vector3<f64>> = (0..self.wheels.len()).map(|k| self.wheel_k(k).centre).collect();
        let r = self.radius;
        let still = |c: &Vector3<f64>, z: &[f64; 2]| (c.x - z[0]).abs() < 0.1 * r && (c.y - z[1]).abs() < 0.1 * r;
        if !force && cs.iter().zip(&self.st.zone).all(|(c, z)| still(c, z)) {
            return;
        }
        for (z, c) in self.st.zone.iter_mut().zip(&cs) {
            *z = [c.x, c.y];
        }
        let half = self.cfg.active_zone * self.radius;
        let floor = -self.cfg.active_depth * self.radius;
        // Along x each zone spans [c.x - back, c.x + ahead]: `active_behind`
        // on the side the wheel comes from, `active_zone` on the other (both
        // `active_zone` while it stands still).
        let behind = self.cfg.active_behind.min(self.cfg.active_zone) * self.radius;
        let spans: Vec<(f64, f64)> = (0..self.wheels.len())
            .map(|k| {
                let vx = self.wheel_k(k).velocity.x;
                if vx > 0.0 {
                    (behind, half)
                } else if vx < 0.0 {
                    (half, behind)
                } else {
                    (half, half)
                }
            })
            .collect();
        let mut changes = Vec::new();
        for &tag in &self.tags {
            let p = self.world.body(tag).pos;
            let pinned = self.pinned.get(tag as usize).copied().unwrap_or(false);
            let near = cs.iter().zip(&spans).any(|(c, &(back, ahead))| {
                let dx = p.x - c.x;
                dx >= -back && dx <= ahead && (p.y - c.y).abs() <= half
            });
            changes.push((tag, near && p.z >= floor && !pinned));
        }
        for (tag, a) in changes {
            self.world.set_active(tag, a);
        }
    }

    fn ramp(&self) -> f64 {
        ((self.st.t - self.cfg.settle_time) / self.cfg.ramp_time.max(1e-12)).clamp(0.0, 1.0)
    }

    /// Set the wheel's velocities for the next DEM step from a multibody
    /// state: the state's velocities plus what takes the wheel from where it
    /// is to the state's pose over the communication step (`vel`, `rates`:
    /// set once per communication step). During `settle_time` the height
    /// approaches pos.z at most [`SETTLE_SPEED`], as in position mode.
    fn control_placed(&mut self, k: usize, p: &Placed, vel: Vector3<f64>, rates: (f64, f64)) {
        let dt = self.world.dt();
        let settling = self.st.t < self.cfg.settle_time;
        let z_now = self.wheel_k(k).centre.z;
        let vz = if settling { ((p.pos.z - z_now) / dt).clamp(-SETTLE_SPEED, SETTLE_SPEED) } else { vel.z };
        let wb = self.wheel_mut_k(k);
        wb.velocity = Vector3::new(vel.x, vel.y, vz);
        wb.spin = p.omega;
        (wb.heading_rate, wb.camber_rate) = rates;
    }

    /// Set the wheel's velocities for the next DEM step from the inputs, the
    /// start-up sequence and the load of the last step.
    fn control(&mut self, inp: &Inputs, force: Vector3<f64>, moment: Vector3<f64>, h_comm: f64) {
        let dt = self.world.dt();
        let s = self.ramp();
        let settling = self.st.t < self.cfg.settle_time;
        let (m, w) = (self.mass, self.cfg.load);
        let axis = self.wheel().axis();
        let z_now = self.wheel().centre.z;
        // Vertical.
        let vz = if self.cfg.position_mode {
            let target = inp.z;
            let v = (target - z_now) / if settling { dt } else { h_comm.max(dt) };
            if settling {
                v.clamp(-SETTLE_SPEED, SETTLE_SPEED)
            } else {
                v
            }
        } else if settling {
            let ramp = (self.st.t / (0.5 * self.cfg.settle_time).max(1e-12)).min(1.0);
            let v = (force.z - ramp * w) / w * SETTLE_SPEED;
            self.st.vz = v;
            v
        } else {
            self.st.vz += dt * (force.z - w) / m;
            self.st.vz
        };
        // Spin and travel.
        let (v, omega) = match self.cfg.drive {
            Drive::Prescribed => (s * inp.v_travel, s * inp.omega),
            Drive::Towed => {
                if !settling {
                    self.st.free += dt * moment.dot(&axis) / self.inertia;
                }
                (s * inp.v_travel, self.st.free)
            }
            Drive::SelfPropelled => {
                if !settling {
                    self.st.free += dt * force.x / m;
                }
                (self.st.free, s * inp.omega)
            }
        };
        let wb = self.wheel_mut();
        wb.heading = inp.beta;
        wb.velocity = Vector3::new(v, 0.0, vz);
        wb.spin = omega;
    }

    /// Advance by the communication step `h` with `inp`.
    pub fn advance(&mut self, h: f64, inp: &Inputs) -> Result<Outputs, SceneError> {
        self.one_wheel("the slip interface")?;
        let (r, depth) = (self.radius, self.bin.depth);
        if self.cfg.position_mode && inp.z - r < -depth {
            // The wheel would crush the soil against the floor, and the guards
            // would blame the step (the extremes sweep).
            return Err(SceneError {
                message: format!(
                    "z = {} m puts the wheel's lowest point {:.4} m below the surface, through the floor of the dem.bed_depth = {depth} m \
                     bin. Remedy: z >= {:.4} m (wheel.diameter / 2 - dem.bed_depth), better well above it",
                    inp.z,
                    r - inp.z,
                    r - depth
                ),
                fatal: false,
            });
        }
        Ok(self.run(h, Command::Slip(inp))?[0])
    }

    /// Advance by the communication step `h` with the wheel following a
    /// multibody state (the wheel-state interface; position-driven).
    pub fn advance_placed(&mut self, h: f64, p: &Placed) -> Result<Outputs, SceneError> {
        self.one_wheel("advance_placed")?;
        Ok(self.run(h, Command::Placed(std::slice::from_ref(p)))?[0])
    }

    /// Advance by `h` with wheel k following `p[k]` (`p.len()` must equal
    /// [`WheelScene::wheel_count`]); one [`Outputs`] per wheel.
    pub fn advance_placed_many(&mut self, h: f64, p: &[Placed]) -> Result<Vec<Outputs>, SceneError> {
        if p.len() != self.wheels.len() {
            return Err(SceneError {
                message: format!("{} wheel states for {} wheels: give one state per wheel", p.len(), self.wheels.len()),
                fatal: false,
            });
        }
        self.run(h, Command::Placed(p))
    }

    fn one_wheel(&self, what: &str) -> Result<(), SceneError> {
        if self.wheels.len() == 1 {
            return Ok(());
        }
        Err(SceneError {
            message: format!(
                "{what} drives one wheel, but the scene has {}: use advance_placed_many",
                self.wheels.len()
            ),
            fatal: false,
        })
    }

    fn run(&mut self, h: f64, cmd: Command) -> Result<Vec<Outputs>, SceneError> {
        let dt = self.world.dt();
        let nw = self.wheels.len();
        // The wheel-state interface: the velocities and rates that take the
        // wheel to the state's pose over the step (set once per step, so the
        // pose the DEM reaches is the state's, not a lagging one).
        let placed: Vec<_> = match cmd {
            Command::Placed(ps) => ps
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let wb = self.wheel_k(k);
                    let hh = h.max(dt);
                    let turn = (p.heading - wb.heading + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI;
                    let vel = p.vel + (p.pos - wb.centre) / hh;
                    (vel, (p.heading_rate + turn / hh, p.camber_rate + (p.camber - wb.camber) / hh))
                })
                .collect(),
            Command::Slip(_) => Vec::new(),
        };
        let total = h + self.st.carry;
        let n = (total / dt + 1e-9).floor() as usize;
        self.st.carry = (total - n as f64 * dt).max(0.0);
        let r = self.radius;
        let mut sum_f = vec![Vector3::zeros(); nw];
        let mut sum_m = vec![Vector3::zeros(); nw];
        let mut sum_t16 = vec![0.0; nw];
        let mut load = self.world.geometry_load(self.wheel);
        let mut guard_peak = vec![0.0f64; nw];
        // The whole loop on the DEM's workers: a hand-off to them per DEM
        // step cost more than the default scene's serial work between steps.
        let workers = self.world.workers();
        workers.install_hot(|| -> Result<(), SceneError> {
            for _ in 0..n {
                match cmd {
                    Command::Placed(ps) => {
                        for (k, p) in ps.iter().enumerate() {
                            self.control_placed(k, p, placed[k].0, placed[k].1)
                        }
                    }
                    Command::Slip(inp) => self.control(inp, load.force, load.moment, h),
                }
                self.world.step_n(1);
                self.st.t += dt;
                for k in 0..nw {
                    let l = self.world.geometry_load(self.wheels[k]);
                    self.st.guards[k].observe(l.force.norm(), dt);
                    guard_peak[k] = guard_peak[k].max(self.st.guards[k].mean);
                    sum_f[k] += l.force;
                    sum_m[k] += l.moment;
                    sum_t16[k] += self.accumulate_contacts(k);
                    if k == 0 {
                        load = l;
                    }
                }
                if !self.update_patch()? {
                    self.update_zone(false);
                }
            }
            Ok(())
        })?;
        let stab = self.world.stability();
        let active = self.world.particles().body_active.iter().filter(|a| **a).count();
        let mut outs = Vec::with_capacity(nw);
        for k in 0..nw {
            let wb = self.wheel_k(k).clone();
            let kk = 1.0 / n.max(1) as f64;
            let (f, mo) = if n > 0 {
                (sum_f[k] * kk, sum_m[k] * kk)
            } else {
                (self.last_world_force(k), self.last_world_moment(k))
            };
            let rot = wb.rotation();
            let fw = rot.inverse_transform_vector(&f);
            let mw = rot.inverse_transform_vector(&mo);
            let (entry, exit, contacts) = self.patch_angles(k);
            let v = wb.velocity.x;
            let slip = super::kinematics::slip_ratio(v, wb.spin, wb.heading, r);
            let out = Outputs {
                force: [fw.x, fw.y, fw.z],
                moment: [mw.x, mw.y, mw.z],
                force_world: [f.x, f.y, f.z],
                moment_world: [mo.x, mo.y, mo.z],
                drawbar_pull: f.x,
                side_force: f.y,
                sinkage: -wb.lowest_z(),
                slip,
                omega: wb.spin,
                v_travel: v,
                gross_traction: -mw.y / r,
                gross_traction_eq16: if n > 0 { sum_t16[k] * kk / r } else { self.st.last[k].gross_traction_eq16 },
                entry_angle: entry,
                exit_angle: exit,
                contacts,
                active,
                kinetic_energy: stab.kinetic_energy,
                max_overlap_ratio: stab.max_overlap_ratio,
                z: wb.centre.z,
                x: wb.centre.x,
                y: wb.centre.y,
            };
            self.check(k, &out, stab.non_finite, guard_peak[k])?;
            if self.patch.is_some() {
                self.check_in_patch(k)?;
            } else if let Command::Placed(_) = cmd {
                self.check_in_bin(k)?;
            } else {
                self.check_bin_ends()?;
            }
            outs.push(out);
        }
        self.st.last.clone_from(&outs);
        Ok(outs)
    }

    fn last_world_force(&self, k: usize) -> Vector3<f64> {
        let o = &self.st.last[k];
        self.wheel_k(k).rotation() * Vector3::new(o.force[0], o.force[1], o.force[2])
    }

    fn last_world_moment(&self, k: usize) -> Vector3<f64> {
        let o = &self.st.last[k];
        self.wheel_k(k).rotation() * Vector3::new(o.moment[0], o.moment[1], o.moment[2])
    }
}

/// What drives the wheel over a communication step.
#[derive(Clone, Copy)]
enum Command<'a> {
    /// The slip interface.
    Slip(&'a Inputs),
    /// Multibody states, one per wheel.
    Placed(&'a [Placed]),
}
