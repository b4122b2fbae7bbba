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

pub use super::config::{Bin, Inputs, Outputs, Placed, SceneConfig};
use super::guard::{overlap_message, ForceGuard, FORCE_GUARD_TAU, FORCE_LIMIT_LOAD, FORCE_LIMIT_POSITION};
use super::kinematics::Drive;
pub use super::stress::StressProfile;
use super::wheel_body::wheel_of;
pub use super::wheel_body::WheelBody;
use crate::dem::{ClumpTemplate, Material, PlaneWall, World, WorldConfig};
use crate::geom::wheel_mesh;
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

const G: f64 = 9.81;
/// Quasi-static lowering: vertical speed per wheel load of force imbalance.
const SETTLE_SPEED: f64 = 0.2;
/// Gap between the wheel's lowest point and the surface at the start.
const START_GAP: f64 = 0.002;

/// Everything of the scene that is not in the world.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct SceneState {
    /// Simulated time of the DEM.
    t: f64,
    /// Communication time not yet covered by DEM steps.
    carry: f64,
    /// Wheel vertical speed (dynamic phase).
    vz: f64,
    /// Free spin (towed) or travel speed (self-propelled).
    free: f64,
    /// Wheel x at the last active-zone update (NaN: never).
    zone_x: f64,
    /// Wheel y at the last active-zone update.
    zone_y: f64,
    /// Running mean of the wheel force.
    guard: ForceGuard,
    stress: StressProfile,
    last: Outputs,
}

/// Why a step failed.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// What happened and what to do.
    pub message: String,
    /// The state is ruined: only a restore or a reset helps.
    pub fatal: bool,
}

/// The wheel in the bed.
pub struct WheelScene {
    world: World,
    material: Material,
    templates: Vec<ClumpTemplate>,
    wheel: usize,
    cfg: SceneConfig,
    bin: Bin,
    tags: Vec<u32>,
    st: SceneState,
    mass: f64,
    inertia: f64,
    radius: f64,
}

impl WheelScene {
    /// Build the scene from a settled bed: `bodies` as (template, centre, orientation).
    pub fn new(
        cfg: SceneConfig,
        material: Material,
        templates: Vec<ClumpTemplate>,
        bodies: &[(u32, Vector3<f64>, UnitQuaternion<f64>)],
        bin: Bin,
    ) -> Result<WheelScene, String> {
        cfg.validate(&bin)?;
        let r = cfg.diameter / 2.0;
        let mut wc = WorldConfig::new(material.clone(), templates.clone());
        wc.dt_fraction = cfg.dt_fraction;
        wc.threads = cfg.threads;
        let mut world = World::new(wc)?;
        let mut tags = Vec::with_capacity(bodies.len());
        for (t, p, q) in bodies {
            tags.push(world.add_body(*t as usize, *p, Vector3::zeros(), *q, Vector3::zeros())?);
        }
        let (l, w, d) = (bin.length, bin.width, bin.depth);
        world.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, 0.0, -d), Vector3::z())));
        world.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, -w / 2.0, 0.0), Vector3::y())));
        world.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, w / 2.0, 0.0), -Vector3::y())));
        world.add_geometry(Box::new(PlaneWall::new(Vector3::new(0.0, 0.0, 0.0), Vector3::x())));
        world.add_geometry(Box::new(PlaneWall::new(Vector3::new(l, 0.0, 0.0), -Vector3::x())));
        let mesh = wheel_mesh(cfg.diameter, cfg.width, cfg.facets).map_err(|e| e.to_string())?;
        let extent = mesh.vertices().iter().map(|v| v.norm()).fold(0.0, f64::max);
        let mut body = WheelBody {
            mesh,
            centre: Vector3::new(cfg.x0, cfg.y0, r),
            heading: cfg.heading0,
            camber: cfg.camber0,
            heading_rate: 0.0,
            camber_rate: 0.0,
            velocity: Vector3::zeros(),
            spin: 0.0,
            extent,
        };
        let low = body.lowest_z();
        body.centre.z += START_GAP - low;
        let wheel = world.add_geometry(Box::new(body));
        let mass = cfg.load / G;
        let st = SceneState {
            t: 0.0,
            carry: 0.0,
            vz: 0.0,
            free: 0.0,
            zone_x: f64::NAN,
            zone_y: 0.0,
            guard: ForceGuard::default(),
            stress: StressProfile { normal: vec![0.0; cfg.stress_bins], shear: vec![0.0; cfg.stress_bins], steps: 0 },
            last: Outputs::default(),
        };
        let mut s = WheelScene {
            world,
            material,
            templates,
            wheel,
            bin,
            tags,
            st,
            mass,
            inertia: 0.5 * mass * r * r,
            radius: r,
            cfg,
        };
        s.update_zone(true);
        Ok(s)
    }

    /// Centres of the bed's bodies, in the order the scene was built with.
    pub fn body_positions(&self) -> Vec<Vector3<f64>> {
        self.tags.iter().map(|&t| self.world.body(t).pos).collect()
    }

    /// The DEM world (for diagnostics and output).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The wheel body.
    pub fn wheel(&self) -> &WheelBody {
        wheel_of(&self.world, self.wheel)
    }

    fn wheel_mut(&mut self) -> &mut WheelBody {
        self.world.geometry_as::<WheelBody>(self.wheel).expect("wheel body")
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
        self.st.last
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

    /// Freeze the particles outside the zone around the wheel, wake those inside.
    /// Done again only after the wheel has moved a tenth of its radius, since
    /// every change costs a neighbour-list rebuild.
    fn update_zone(&mut self, force: bool) {
        if self.cfg.active_zone == f64::INFINITY && self.cfg.active_depth == f64::INFINITY {
            return;
        }
        let c = self.wheel().centre;
        if !force
            && (c.x - self.st.zone_x).abs() < 0.1 * self.radius
            && (c.y - self.st.zone_y).abs() < 0.1 * self.radius
        {
            return;
        }
        self.st.zone_x = c.x;
        self.st.zone_y = c.y;
        let half = self.cfg.active_zone * self.radius;
        let floor = -self.cfg.active_depth * self.radius;
        let mut changes = Vec::new();
        for &tag in &self.tags {
            let p = self.world.body(tag).pos;
            changes.push((tag, (p.x - c.x).abs() <= half && (p.y - c.y).abs() <= half && p.z >= floor));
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
    fn control_placed(&mut self, p: &Placed, vel: Vector3<f64>, rates: (f64, f64)) {
        let dt = self.world.dt();
        let settling = self.st.t < self.cfg.settle_time;
        let z_now = self.wheel().centre.z;
        let vz = if settling { ((p.pos.z - z_now) / dt).clamp(-SETTLE_SPEED, SETTLE_SPEED) } else { vel.z };
        let wb = self.wheel_mut();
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
        self.run(h, Command::Slip(inp))
    }

    /// Advance by the communication step `h` with the wheel following a
    /// multibody state (the wheel-state interface; position-driven).
    pub fn advance_placed(&mut self, h: f64, p: &Placed) -> Result<Outputs, SceneError> {
        self.run(h, Command::Placed(p))
    }

    fn run(&mut self, h: f64, cmd: Command) -> Result<Outputs, SceneError> {
        let dt = self.world.dt();
        // The wheel-state interface: the velocities and rates that take the
        // wheel to the state's pose over the step (set once per step, so the
        // pose the DEM reaches is the state's, not a lagging one).
        let placed = if let Command::Placed(p) = cmd {
            let wb = self.wheel();
            let hh = h.max(dt);
            let turn = (p.heading - wb.heading + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            let vel = p.vel + (p.pos - wb.centre) / hh;
            Some((vel, (p.heading_rate + turn / hh, p.camber_rate + (p.camber - wb.camber) / hh)))
        } else {
            None
        };
        let total = h + self.st.carry;
        let n = (total / dt + 1e-9).floor() as usize;
        self.st.carry = (total - n as f64 * dt).max(0.0);
        let r = self.radius;
        let mut sum_f = Vector3::zeros();
        let mut sum_m = Vector3::zeros();
        let mut sum_t16 = 0.0;
        let mut load = self.world.geometry_load(self.wheel);
        let mut guard_peak: f64 = 0.0;
        for _ in 0..n {
            match cmd {
                Command::Placed(p) => {
                    let (vel, rates) = placed.expect("set for a placed command");
                    self.control_placed(p, vel, rates)
                }
                Command::Slip(inp) => self.control(inp, load.force, load.moment, h),
            }
            self.world.step_n(1);
            self.st.t += dt;
            load = self.world.geometry_load(self.wheel);
            self.st.guard.observe(load.force.norm(), dt);
            guard_peak = guard_peak.max(self.st.guard.mean);
            sum_f += load.force;
            sum_m += load.moment;
            sum_t16 += self.accumulate_contacts();
            self.update_zone(false);
        }
        let wb = self.wheel().clone();
        let k = 1.0 / n.max(1) as f64;
        let (f, mo) = if n > 0 { (sum_f * k, sum_m * k) } else { (self.last_world_force(), self.last_world_moment()) };
        let rot = wb.rotation();
        let fw = rot.inverse_transform_vector(&f);
        let mw = rot.inverse_transform_vector(&mo);
        let stab = self.world.stability();
        let (entry, exit, contacts) = self.patch_angles();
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
            gross_traction_eq16: if n > 0 { sum_t16 * k / r } else { self.st.last.gross_traction_eq16 },
            entry_angle: entry,
            exit_angle: exit,
            contacts,
            active: self.world.particles().body_active.iter().filter(|a| **a).count(),
            kinetic_energy: stab.kinetic_energy,
            max_overlap_ratio: stab.max_overlap_ratio,
            z: wb.centre.z,
            x: wb.centre.x,
            y: wb.centre.y,
        };
        self.check(&out, stab.non_finite, guard_peak)?;
        if let Command::Placed(_) = cmd {
            self.check_in_bin()?;
        } else {
            self.check_bin_ends()?;
        }
        self.st.last = out;
        Ok(out)
    }

    fn last_world_force(&self) -> Vector3<f64> {
        let o = &self.st.last;
        self.wheel().rotation() * Vector3::new(o.force[0], o.force[1], o.force[2])
    }

    fn last_world_moment(&self) -> Vector3<f64> {
        let o = &self.st.last;
        self.wheel().rotation() * Vector3::new(o.moment[0], o.moment[1], o.moment[2])
    }

    /// Stress bins and eq. 16 from the wheel's contacts of the last DEM step;
    /// returns the eq. 16 torque (positive where it resists the spin).
    fn accumulate_contacts(&mut self) -> f64 {
        let wb = wheel_of(&self.world, self.wheel);
        let (c, axis, fwd) = (wb.centre, wb.axis(), wb.forward());
        let spin_sign = if wb.spin < 0.0 { -1.0 } else { 1.0 };
        let n = self.cfg.stress_bins;
        let mut t16 = 0.0;
        let st = &mut self.st.stress;
        for gc in self.world.geometry_contacts().iter().filter(|g| g.geometry as usize == self.wheel) {
            // Forces on the wheel are the reaction of those on the sphere.
            let fn_w = -gc.f_normal;
            let ft_w = -gc.f_tangential;
            let d = gc.point - c;
            let d_plane = d - axis * d.dot(&axis);
            // Moment of the tangential force about the axis; a force that
            // resists the spin gives a moment against it.
            let m_axis = d.cross(&ft_w).dot(&axis);
            t16 += -spin_sign * m_axis;
            let theta = fwd.dot(&d_plane).atan2(-d_plane.z);
            let k = ((theta + std::f64::consts::FRAC_PI_2) / std::f64::consts::PI * n as f64).floor();
            if k >= 0.0 && (k as usize) < n {
                let k = k as usize;
                st.normal[k] += fn_w.norm();
                let lever = d_plane.norm().max(1e-12);
                st.shear[k] += -spin_sign * m_axis / lever;
            }
        }
        st.steps += 1;
        t16
    }

    /// Entry and exit angles (from the bottom, forward and backward) of the
    /// wheel's contacts carrying more than 2 % of the largest contact force.
    fn patch_angles(&self) -> (f64, f64, usize) {
        let wb = self.wheel();
        let (c, axis, fwd) = (wb.centre, wb.axis(), wb.forward());
        let cs: Vec<_> = self.world.geometry_contacts().iter().filter(|g| g.geometry as usize == self.wheel).collect();
        let fmax = cs.iter().map(|g| g.f_normal.norm()).fold(0.0, f64::max);
        let (mut entry, mut exit) = (0.0f64, 0.0f64);
        for g in &cs {
            if g.f_normal.norm() < 0.02 * fmax {
                continue;
            }
            let d = g.point - c;
            let d = d - axis * d.dot(&axis);
            let theta = fwd.dot(&d).atan2(-d.z);
            entry = entry.max(theta);
            exit = exit.max(-theta);
        }
        (entry, exit, cs.len())
    }

    fn check(&self, o: &Outputs, non_finite: bool, guard_peak: f64) -> Result<(), SceneError> {
        let finite = o.force.iter().chain(o.moment.iter()).all(|x| x.is_finite())
            && [o.sinkage, o.gross_traction, o.gross_traction_eq16, o.kinetic_energy, o.z]
                .iter()
                .all(|x| x.is_finite());
        if non_finite || !finite {
            return Err(SceneError {
                message: "the DEM went unstable: non-finite positions or forces. Remedy: a smaller dem.dt_fraction (e.g. half), then restore an earlier FMU state or reset".into(),
                fatal: true,
            });
        }
        if o.max_overlap_ratio > self.cfg.max_overlap_ratio {
            let (c, ratio) = (&self.cfg, o.max_overlap_ratio);
            let message = overlap_message(ratio, c.max_overlap_ratio, c.dt_fraction, c.load, c.position_mode);
            return Err(SceneError { message, fatal: true });
        }
        let m_bed: f64 = self.tags.iter().map(|&t| self.world.body_template(t).mass).sum();
        if o.kinetic_energy > m_bed * G * self.radius * 10.0 {
            return Err(SceneError {
                message: format!(
                    "the DEM went unstable: the soil's kinetic energy {:.3e} J exceeds ten times its weight times the wheel radius. Remedy: a smaller dem.dt_fraction",
                    o.kinetic_energy
                ),
                fatal: true,
            });
        }
        let (limit, mode) =
            if self.cfg.position_mode { (FORCE_LIMIT_POSITION, "position") } else { (FORCE_LIMIT_LOAD, "load") };
        if guard_peak > limit * self.cfg.load {
            return Err(SceneError {
                message: format!(
                    "the DEM went unstable: the wheel force, averaged over {FORCE_GUARD_TAU} s, reached {guard_peak:.0} N, more than \
                     {limit} x wheel.load = {:.0} N in vertical_mode = {mode}: the wheel-soil contact blew up. Remedy: a smaller \
                     dem.dt_fraction, a wider wheel.width or a smaller dem.particle_radius{}; then restore an earlier FMU state or reset",
                    limit * self.cfg.load,
                    if self.cfg.position_mode { ", or a z input that does not drive the wheel deep into the soil" } else { "" }
                ),
                fatal: true,
            });
        }
        Ok(())
    }

    /// The wheel-state interface: the whole mesh must stay 1 cm inside the bin's walls.
    fn check_in_bin(&self) -> Result<(), SceneError> {
        let wb = self.wheel();
        let [x0, x1, y0, y1] = wb.footprint();
        let (l, w) = (self.bin.length, self.bin.width);
        let m = 0.01;
        if x0 < m || x1 > l - m || y0 < -w / 2.0 + m || y1 > w / 2.0 - m {
            return Err(SceneError {
                message: format!(
                    "the wheel left the soil bin: at centre ({:.3}, {:.3}) m, heading {:.1} deg, it spans x {x0:.3} .. {x1:.3} m and y \
                     {y0:.3} .. {y1:.3} m, while the bin (world frame, fixed) spans x {m} .. {:.3} m and y {:.3} .. {:.3} m (dem.bed_length \
                     x dem.bed_width, 1 cm kept from the walls). Remedy: a path inside the bin (wheel_state.pos), a longer dem.bed_length or \
                     a wider dem.bed_width, a shorter run, or soil_model = bekker_janosi (1), which has no bin",
                    wb.centre.x,
                    wb.centre.y,
                    wb.heading.to_degrees(),
                    l - m,
                    -w / 2.0 + m,
                    w / 2.0 - m
                ),
                fatal: false,
            });
        }
        Ok(())
    }

    /// The slip interface: the wheel travels along x and stops at the bin's ends.
    fn check_bin_ends(&self) -> Result<(), SceneError> {
        let wb = self.wheel();
        let (r, l, x0) = (self.radius, self.bin.length, self.cfg.x0);
        if wb.centre.x + r > l - 0.01 {
            return Err(SceneError {
                message: format!(
                    "the wheel reached the end of the {l} m bin at x = {:.3} m: from its start at x = {x0:.3} m it can travel {:.3} m forward. \
                     Remedy: a longer dem.bed_length, a smaller dem.wheel_x0 (at least {:.3} m), or a shorter run",
                    wb.centre.x,
                    l - 0.01 - r - x0,
                    r + 0.01
                ),
                fatal: false,
            });
        }
        if wb.centre.x - r < 0.01 {
            return Err(SceneError {
                message: format!(
                    "the wheel reached the start of the {l} m bin at x = {:.3} m travelling backward at {:.3} m/s: from its start at \
                     x = {x0:.3} m it can travel {:.3} m backward. Remedy: a larger dem.wheel_x0 (at most {:.3} m; 0 = automatic places a \
                     wheel that starts reversing at the far end), a longer dem.bed_length, or a shorter run",
                    wb.centre.x,
                    wb.velocity.x,
                    x0 - 0.01 - r,
                    l - 0.01 - r
                ),
                fatal: false,
            });
        }
        Ok(())
    }

    /// Bytes of the whole scene (configuration, material, templates and
    /// state), so [`WheelScene::from_bytes`] continues it bitwise anywhere.
    pub fn save(&self) -> Vec<u8> {
        let full = Full {
            cfg: self.cfg.clone(),
            material: self.material.clone(),
            templates: self.templates.clone(),
            bin: self.bin,
            tags: self.tags.clone(),
            world: self.world.save_bytes(),
            st: self.st.clone(),
        };
        bincode::serialize(&full).expect("scene state serialises")
    }

    /// A scene from [`WheelScene::save`].
    pub fn from_bytes(b: &[u8]) -> Result<WheelScene, String> {
        let full: Full = bincode::deserialize(b).map_err(|e| format!("scene state is corrupt: {e}"))?;
        if full.st.stress.normal.len() != full.cfg.stress_bins {
            return Err("scene state is corrupt: stress bins do not match its configuration".into());
        }
        // An empty bed with the same geometry, then the world's state over it.
        let mut cfg = full.cfg.clone();
        let (zone, depth) = (cfg.active_zone, cfg.active_depth);
        cfg.active_zone = f64::INFINITY;
        cfg.active_depth = f64::INFINITY;
        let mut s = WheelScene::new(cfg, full.material, full.templates, &[], full.bin)?;
        s.cfg.active_zone = zone;
        s.cfg.active_depth = depth;
        s.world.restore_bytes(&full.world)?;
        let st = &full.st;
        let finite = [st.t, st.carry, st.vz, st.free, st.guard.mean].iter().all(|x| x.is_finite()) && st.carry >= 0.0;
        if !finite || s.world.stability().non_finite {
            return Err("scene state is corrupt: non-finite time, wheel speeds or particle state".into());
        }
        s.tags = full.tags;
        s.st = full.st;
        Ok(s)
    }
}

/// What drives the wheel over a communication step.
#[derive(Clone, Copy)]
enum Command<'a> {
    /// The slip interface.
    Slip(&'a Inputs),
    /// A multibody state.
    Placed(&'a Placed),
}

/// Serialised form of a scene.
#[derive(Serialize, Deserialize)]
struct Full {
    cfg: SceneConfig,
    material: Material,
    templates: Vec<ClumpTemplate>,
    bin: Bin,
    tags: Vec<u32>,
    world: Vec<u8>,
    st: SceneState,
}
