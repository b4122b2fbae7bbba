//! The wheel–soil model behind the FMU: reads the scene's parameters and inputs
//! from the variable table, dispatches to a soil model, and writes the outputs.
//!
//! Conventions (docs/conventions.md): ground x along travel, y left, z up; wheel frame x
//! along the heading, y along the spin axis; forces and moments are those of
//! the soil on the wheel, moments about the wheel centre. Slip ratio
//! `i = 1 − v_travel·cos(beta)/(omega·r)`: eq. 14 with the travel speed
//! projected on the wheel heading, so that a wheel rolling freely along its
//! heading has i = 0 whatever the side slip.

pub mod bekker;
pub mod coupling;
pub mod dem;
pub mod dem_bed;
pub mod dem_patch;
pub mod fidelity;
mod filter;
mod multi;
pub mod variables;
pub mod velocity_csv;
pub mod wheel_state;
pub mod wheel_vars;

use crate::fmi2::model::{Log, LogCategory, Model, ModelInfo, RealVar, StepError, Values};
use crate::materials::MaterialFile;
use crate::scene::kinematics::{is_locked, slip_ratio, Drive, SlipKinematics, WheelState};
use bekker::{BekkerOutput, BekkerParams, Wheel};
use filter::Filter;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::PathBuf;
use variables::*;

/// Number of force and moment outputs ([`FILTERED`]).
pub const N_FORCES: usize = 16;

/// The force and moment outputs, in the order of [`StepOutputs::forces`]; the
/// moving-average filter acts on these.
const FILTERED: [RealVar; N_FORCES] = [
    FX,
    FY,
    FZ,
    MX,
    MY,
    MZ,
    DRAWBAR_PULL,
    SIDE_FORCE,
    GROSS_TRACTION,
    GROSS_TRACTION_EQ16,
    WHEEL_LOAD_FORCE_X,
    WHEEL_LOAD_FORCE_Y,
    WHEEL_LOAD_FORCE_Z,
    WHEEL_LOAD_MOMENT_X,
    WHEEL_LOAD_MOMENT_Y,
    WHEEL_LOAD_MOMENT_Z,
];

/// What either soil model gives for a step: the one shape in which both hand
/// their outputs to [`write_outputs`], the one place that writes them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepOutputs {
    /// Fx, Fy, Fz, Mx, My, Mz, drawbar pull, side force, gross traction,
    /// gross traction by eq. 16, and the world-frame force and moment
    /// (`wheel_load.*`) ([`FILTERED`] order).
    pub forces: [f64; N_FORCES],
    /// Sinkage [m].
    pub sinkage: f64,
    /// Slip ratio in use.
    pub slip: f64,
    /// Spin rate in use [rad/s].
    pub omega: f64,
    /// Travel speed in use [m/s].
    pub v_travel: f64,
    /// Side-slip angle in use [rad].
    pub beta: f64,
    /// Camber in use [rad].
    pub camber: f64,
    /// Entry angle [rad].
    pub entry_angle: f64,
    /// Exit angle [rad].
    pub exit_angle: f64,
    /// Wheel contacts (DEM; 0 otherwise).
    pub contacts: i32,
    /// Active particles (DEM; 0 otherwise).
    pub active: i32,
    /// Kinetic energy of the soil (DEM; 0 otherwise) [J].
    pub kinetic_energy: f64,
    /// Largest overlap over radius (DEM; 0 otherwise).
    pub max_overlap_ratio: f64,
    /// Tiles of the moving patch laid and dropped so far (DEM; 0 otherwise).
    pub patch_tiles: i32,
}

/// Write a step's outputs, with the forces as filtered, and the wall time per
/// simulated second.
fn write_outputs(values: &mut Values, o: &StepOutputs, forces: &[f64; N_FORCES], wall_per_sim: f64) {
    for (h, x) in FILTERED.iter().zip(forces) {
        values.set_real(*h, *x);
    }
    values.set_real(SINKAGE, o.sinkage);
    values.set_real(SLIP_RATIO, o.slip);
    values.set_real(OMEGA_WHEEL, o.omega);
    values.set_real(V_WHEEL, o.v_travel);
    values.set_real(SLIP_ANGLE_WHEEL, o.beta);
    values.set_real(CAMBER, o.camber);
    values.set_real(ENTRY_ANGLE, o.entry_angle);
    values.set_real(EXIT_ANGLE, o.exit_angle);
    values.set_int(DEM_CONTACTS, o.contacts);
    values.set_int(DEM_ACTIVE_PARTICLES, o.active);
    values.set_real(DEM_KINETIC_ENERGY, o.kinetic_energy);
    values.set_real(DEM_MAX_OVERLAP_RATIO, o.max_overlap_ratio);
    values.set_real(DEM_WALL_PER_SIM, wall_per_sim);
    values.set_int(DEM_PATCH_TILES, o.patch_tiles);
}

/// Bekker parameters as a plain serialisable record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct BekkerRecord([f64; 11]);

impl From<&BekkerParams> for BekkerRecord {
    fn from(p: &BekkerParams) -> Self {
        BekkerRecord([p.kc, p.kphi, p.n, p.c, p.phi, p.kx, p.ky, p.d, p.e, p.mu_rr, p.alpha])
    }
}

impl From<BekkerRecord> for BekkerParams {
    fn from(r: BekkerRecord) -> Self {
        let [kc, kphi, n, c, phi, kx, ky, d, e, mu_rr, alpha] = r.0;
        BekkerParams { kc, kphi, n, c, phi, kx, ky, d, e, mu_rr, alpha }
    }
}

/// The Bekker/Janosi scene after initialization.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Scene {
    drive: Drive,
    position_mode: bool,
    radius: f64,
    width: f64,
    load: f64,
    bekker: BekkerRecord,
}

/// The soil model in use.
enum Soil {
    Bekker(Scene),
    Dem(Box<dem::DemSoil>),
}

/// The initialized model: its soil, the output filter, and the wheel-state
/// track (kinematics = wheel_state only).
struct Active {
    soil: Soil,
    filter: Filter,
    track: Option<wheel_state::Track>,
    /// Wheels 2.. and the ground's rut memory.
    many: multi::Many,
}

/// Serialised form of [`Active`].
#[derive(Serialize, Deserialize)]
enum Saved {
    Bekker(Scene, Filter, Option<wheel_state::Track>, multi::Many),
    Dem(Vec<u8>, Filter, Option<wheel_state::Track>, multi::Many),
}

/// The wheel–soil FMU model.
pub struct WheelSoil {
    resources: Option<PathBuf>,
    active: Option<Active>,
    /// The watch on the master's coupling in position mode.
    coupling: coupling::CouplingWatch,
}

/// The Bekker parameters in the table, in [`BekkerRecord`] order.
const BEKKER_VARS: [RealVar; 11] = [
    BEKKER_KC,
    BEKKER_KPHI,
    BEKKER_N,
    BEKKER_C,
    BEKKER_PHI,
    BEKKER_KX,
    BEKKER_KY,
    BEKKER_D,
    BEKKER_E,
    BEKKER_MU_RR,
    BEKKER_ALPHA,
];

fn resolve_bekker(values: &Values) -> Result<BekkerParams, String> {
    let material = values.string(MATERIAL);
    let (name, section) = MaterialFile::resolve(material)?;
    let preset = BekkerParams::from_section(&name, &section)?;
    let mut rec = BekkerRecord::from(&preset);
    let source = values.enumeration(BEKKER_SOURCE)?;
    if source == BekkerSource::Parameters {
        for (k, var) in BEKKER_VARS.iter().enumerate() {
            rec.0[k] = values.real(*var);
        }
    }
    let p = BekkerParams::from(rec);
    p.validate().map_err(|e| {
        if source == BekkerSource::Parameters {
            format!("{e}. Remedy: other bekker.* values, or bekker.source = material_preset (1) for the Table 4 preset of the material")
        } else {
            format!("the Table 4 preset of material = {material:?}: {e}. Remedy: correct the material file's entry, or set bekker.source = parameters (2)")
        }
    })?;
    Ok(p)
}

/// A towed or self-propelled wheel without an equilibrium in bekker_janosi, in
/// the FMU's names: the solver's reason alone names neither the inputs nor a way out.
fn no_equilibrium(e: String, drive: &str, beta: f64, load: f64) -> String {
    format!(
        "drive_mode = {drive} at slip_angle = {beta} rad, wheel.load = {load} N: {e}. Remedy: a slip_angle nearer 0, \
         drive_mode = prescribed (1) with the slip set by v_travel and omega, or soil_model = dem (2)"
    )
}

impl Scene {
    /// Whether a restored scene is one [`WheelSoil::initialize`] could have made.
    fn check(&self) -> Result<(), String> {
        let positive = [self.radius, self.width, self.load].iter().all(|x| x.is_finite() && *x > 0.0);
        if !positive {
            return Err("model state is corrupt: the wheel's radius, width or load is not finite and positive".into());
        }
        BekkerParams::from(self.bekker).validate().map_err(|e| format!("model state is corrupt: {e}"))
    }

    fn evaluate(&self, values: &Values) -> Result<StepOutputs, String> {
        self.evaluate_at(values.real(V_TRAVEL), values.real(OMEGA), values.real(SLIP_ANGLE), values.real(Z), 1.0)
    }

    /// The wheel-state interface: the slip interface at the derived
    /// kinematics (camber ignored: the wheel is taken upright at pos.z), its
    /// load rotated into the world. `track` holds the one-time camber
    /// warning; `ground`, where there is one, the ruts the wheel may meet.
    fn evaluate_state(
        &self,
        st: &WheelState,
        k: &SlipKinematics,
        track: &mut wheel_state::Track,
        log: Log,
        ground: Option<&bekker::rut::Ground>,
    ) -> Result<StepOutputs, String> {
        if k.camber.abs() > wheel_state::BEKKER_CAMBER_MAX {
            return Err(format!(
                "the wheel state's camber {:.4} rad ({:.2} deg, from wheel_state.rot) exceeds {:.1} deg, the most bekker_janosi takes: it \
                 ignores camber and models the wheel upright, which at this tilt is no model of the wheel. Remedy: soil_model = dem (2), \
                 which tilts the wheel, or a smaller camber",
                k.camber,
                k.camber.to_degrees(),
                wheel_state::BEKKER_CAMBER_MAX.to_degrees()
            ));
        }
        if k.camber.abs() > wheel_state::BEKKER_CAMBER_WARN && !track.camber_warned {
            log(LogCategory::Warning, &format!(
                "bekker_janosi ignores camber: the wheel state's camber {:.4} rad ({:.2} deg) is taken as 0 (the wheel upright at \
                 wheel_state.pos.z, sinkage = r - pos.z); logged once. soil_model = dem (2) tilts the wheel",
                k.camber,
                k.camber.to_degrees()
            ));
            track.camber_warned = true;
        }
        let ratio = ground.map_or(1.0, |g| {
            let p = BekkerParams::from(self.bekker);
            g.ratio(&self.footprint(st, k), self.radius - st.pos[2], p.kc / self.width + p.kphi, p.n)
        });
        let mut o = self.evaluate_at(k.v_travel, k.omega, k.beta, st.pos[2], ratio).map_err(|e| {
            format!(
                "kinematics = wheel_state, derived travel speed {} m/s, spin {} rad/s, slip angle {} rad (camber {} rad ignored): {e}",
                k.v_travel, k.omega, k.beta, k.camber
            )
        })?;
        wheel_state::slip_frame_to_world(&mut o, k.travel_yaw);
        o.camber = k.camber;
        Ok(o)
    }

    /// The wheel's footprint on the ground: below its centre (camber
    /// ignored, as the model does), along its direction of motion (its heading
    /// when it stands).
    fn footprint(&self, st: &WheelState, k: &SlipKinematics) -> bekker::rut::Footprint {
        let [vx, vy, _] = st.lin_vel;
        let v = vx.hypot(vy);
        let dir = if v > 1e-9 { [vx / v, vy / v] } else { [k.heading.cos(), k.heading.sin()] };
        bekker::rut::Footprint { at: [st.pos[0], st.pos[1]], dir, radius: self.radius, width: self.width }
    }

    /// The footprint now and how far its bottom point moved forward along
    /// its direction of motion since the position `prev`.
    fn swept(&self, st: &WheelState, k: &SlipKinematics, prev: [f64; 3]) -> (bekker::rut::Footprint, f64) {
        let f = self.footprint(st, k);
        let back = (st.pos[0] - prev[0]) * f.dir[0] + (st.pos[1] - prev[1]) * f.dir[1];
        (f, back.max(0.0))
    }

    /// The slip interface at travel speed `v`, spin `omega`, side slip `beta`,
    /// height `z` (position mode), in soil whose pressure is `ratio` times the
    /// virgin one (1: virgin; [`bekker::rut`]).
    fn evaluate_at(&self, v: f64, omega: f64, beta: f64, z: f64, ratio: f64) -> Result<StepOutputs, String> {
        let p = BekkerParams::from(self.bekker);
        let w = Wheel { radius: self.radius, width: self.width };
        let r = self.radius;
        // Reversing is the forward case turned by 180° about z: solved with the
        // speeds' signs flipped, then Fx, Fy, My and the ground-frame forces
        // flipped back (Fz, sinkage, slip and the angles are unchanged).
        let dir = |x: f64| if x < 0.0 { -1.0 } else { 1.0 };
        let (mut out, v_use, omega_use, s): (BekkerOutput, f64, f64, f64) = match self.drive {
            Drive::Prescribed => {
                if is_locked(v, omega, beta, r) {
                    return Err(format!(
                        "a locked wheel (omega = {omega} rad/s while v_travel = {v} m/s) is outside bekker_janosi: eq. 14's slip ratio \
                         runs to minus infinity and the model's contact area (1 - i)^alpha and bulldozing term with it. \
                         Remedy: soil_model = dem (2), which models a skidding wheel, or an omega that turns the wheel"
                    ));
                }
                let s = if omega != 0.0 { dir(omega) } else { dir(v) };
                let i = slip_ratio(v, omega, beta, r);
                let o = if self.position_mode {
                    bekker::evaluate_sinkage_in(&p, &w, r - z, i, beta, ratio)
                } else {
                    bekker::evaluate_load(&p, &w, self.load, i, beta)
                }
                .map_err(|e| {
                    let (z, what) = if self.position_mode {
                        (format!(", z = {z} m (sinkage r - z = {} m)", r - z), "within the limit above and z >= 0 m (the centre at or above the surface)")
                    } else {
                        (String::new(), "or wheel.load within the limit above")
                    };
                    format!(
                        "at v_travel = {v} m/s, omega = {omega} rad/s, slip_angle = {beta} rad{z} (slip ratio {i}): {e}. \
                         Remedy: a slip ratio (v_travel, omega) {what}, or soil_model = dem (2)"
                    )
                })?;
                (o, v, omega, s)
            }
            Drive::Towed => {
                let o = bekker::solve_towed(&p, &w, self.load, beta)
                    .map_err(|e| no_equilibrium(e, "towed (2)", beta, self.load))?;
                (o, v, v * beta.cos() / (r * (1.0 - o.slip)), dir(v))
            }
            Drive::SelfPropelled => {
                let o = bekker::solve_self_propelled(&p, &w, self.load, beta)
                    .map_err(|e| no_equilibrium(e, "self_propelled (3)", beta, self.load))?;
                (o, omega * r * (1.0 - o.slip) / beta.cos(), omega, dir(omega))
            }
        };
        out.fx *= s;
        out.fy *= s;
        out.my *= s;
        out.drawbar_pull *= s;
        out.side_force *= s;
        let gte = -out.my / r;
        // The load in the ground frame: the wheel frame turned by the heading β.
        let q = wheel_state::yaw(beta);
        let fw = q * nalgebra::Vector3::new(out.fx, out.fy, out.fz);
        let mw = q * nalgebra::Vector3::new(0.0, out.my, 0.0);
        Ok(StepOutputs {
            forces: [
                out.fx,
                out.fy,
                out.fz,
                0.0,
                out.my,
                0.0,
                out.drawbar_pull,
                out.side_force,
                gte,
                gte,
                fw.x,
                fw.y,
                fw.z,
                mw.x,
                mw.y,
                mw.z,
            ],
            sinkage: out.sinkage.max(0.0),
            slip: out.slip,
            omega: omega_use,
            v_travel: v_use,
            beta,
            entry_angle: out.entry_angle,
            exit_angle: 0.0,
            ..StepOutputs::default()
        })
    }
}

impl Model for WheelSoil {
    fn info() -> &'static ModelInfo {
        &variables::INFO
    }

    fn new(resources: Option<PathBuf>) -> Self {
        if let Some(r) = &resources {
            crate::materials::use_fmu_presets(r.join("presets"));
        }
        WheelSoil { resources, active: None, coupling: Default::default() }
    }

    fn initialize(&mut self, values: &mut Values, start_time: f64, log: Log) -> Result<(), String> {
        let drive: Drive = values.enumeration(DRIVE_MODE)?;
        let position_mode = values.enumeration(VERTICAL_MODE)? == VerticalMode::Position;
        let filter = Filter { window: values.real(OUTPUT_FILTER_WINDOW), history: VecDeque::new() };
        let kinematics = values.enumeration(KINEMATICS)?;
        let wheels = multi::wheels(values, kinematics)?;
        let mut states = Vec::new();
        let state = match kinematics {
            Kinematics::Slip => None,
            Kinematics::WheelState => {
                if !position_mode {
                    return Err("kinematics = wheel_state needs vertical_mode = position (2): the wheel state sets the wheel's height \
                                (wheel_state.pos.z), so it cannot also be free under wheel.load. Remedy: vertical_mode = 2, or kinematics = slip (1) \
                                for a wheel under a load"
                        .into());
                }
                if drive != Drive::Prescribed {
                    return Err(format!(
                        "kinematics = wheel_state needs drive_mode = prescribed (1), not {drive:?}: the wheel state sets both the travel \
                         velocity and the spin. Remedy: drive_mode = 1, or kinematics = slip (1) for a towed or self-propelled wheel"
                    ));
                }
                states = multi::read_all(values, wheels).map_err(|e| format!("at the start inputs: {e}"))?;
                Some(states[0])
            }
        };
        let track = state.as_ref().map(|(st, _)| wheel_state::Track::new(start_time, st));
        let mut many = multi::Many::new(&states[states.len().min(1)..], start_time, &filter);
        self.coupling = Default::default();
        if values.enumeration(SOIL_MODEL)? == SoilModel::Dem {
            let soil = dem::DemSoil::new(values, self.resources.as_deref(), &states, log)?;
            let o = soil.initial_outputs();
            write_outputs(values, &o, &o.forces, 0.0);
            for k in 1..wheels {
                multi::write_wheel(values, k, &o, &o.forces);
            }
            self.active = Some(Active { soil: Soil::Dem(Box::new(soil)), filter, track, many });
            return Ok(());
        }
        if position_mode && drive != Drive::Prescribed {
            return Err(format!(
                "drive_mode = {drive:?} needs vertical_mode = load in bekker_janosi: the towed and self-propelled equilibria are solved under wheel.load"
            ));
        }
        let bekker = resolve_bekker(values)?;
        if values.enumeration(BEKKER_SOURCE)? == BekkerSource::MaterialPreset {
            let set: Vec<&str> =
                BEKKER_VARS.iter().filter(|v| values.was_set(v.row())).map(|v| VARIABLES[v.row()].name).collect();
            if !set.is_empty() {
                log(LogCategory::Warning, &format!(
                    "{} set but bekker.source = material_preset: the Table 4 preset of the material is used; set bekker.source = parameters (2) to use them",
                    set.join(", ")
                ));
            }
        }
        log(LogCategory::Event, &format!("bekker_janosi with {bekker:?}"));
        let scene = Scene {
            drive,
            position_mode,
            radius: values.real(WHEEL_DIAMETER) / 2.0,
            width: values.real(WHEEL_WIDTH),
            load: values.real(WHEEL_LOAD),
            bekker: BekkerRecord::from(&bekker),
        };
        let mut track = track;
        if track.is_some() {
            many.ground = Some(multi::new_ground(values, wheels)?);
        }
        let o = match (&state, &mut track) {
            (Some((st, k)), Some(tr)) => scene.evaluate_state(st, k, tr, log, many.ground.as_ref()),
            _ => scene.evaluate(values),
        }
        .map_err(|e| format!("at the start inputs: {e}"))?;
        write_outputs(values, &o, &o.forces, 0.0);
        for (k, (st, kin)) in states.iter().enumerate().skip(1) {
            let o = scene
                .evaluate_state(st, kin, &mut many.more[k - 1].track, log, many.ground.as_ref())
                .map_err(|m| format!("at the start inputs: {}", multi::of_wheel(k, m)))?;
            multi::write_wheel(values, k, &o, &o.forces);
        }
        self.active = Some(Active { soil: Soil::Bekker(scene), filter, track, many });
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, t: f64, h: f64, log: Log) -> Result<(), StepError> {
        let wall = std::time::Instant::now();
        let active = self
            .active
            .as_mut()
            .ok_or_else(|| StepError { message: "model is not initialized".into(), fatal: true })?;
        let refuse = |message: String| StepError { message, fatal: false };
        let o = match &mut active.track {
            None => match &mut active.soil {
                Soil::Bekker(scene) => scene.evaluate(values).map_err(refuse)?,
                Soil::Dem(d) => d.step(values, t, h)?,
            },
            Some(track) => {
                // Checked before anything moves, so a refused step leaves the state as it was.
                let states = multi::read_all(values, 1 + active.many.more.len()).map_err(refuse)?;
                track.check_jump(t, &states[0].0).map_err(refuse)?;
                for (k, e) in active.many.more.iter().enumerate() {
                    e.track.check_jump(t, &states[k + 1].0).map_err(|m| refuse(multi::of_wheel(k + 1, m)))?;
                }
                let outs = match &mut active.soil {
                    Soil::Bekker(scene) => {
                        let m = &mut active.many;
                        let mut outs = Vec::with_capacity(states.len());
                        for (k, (st, kin)) in states.iter().enumerate() {
                            let tr = if k == 0 { &mut *track } else { &mut m.more[k - 1].track };
                            let o = scene.evaluate_state(st, kin, tr, log, m.ground.as_ref());
                            outs.push(o.map_err(|e| refuse(multi::of_wheel(k, e)))?);
                        }
                        // Every wheel read the ground as it was at the step's start; now each marks its rut.
                        if let Some(g) = &mut m.ground {
                            for (k, ((st, kin), o)) in states.iter().zip(&outs).enumerate() {
                                let prev = if k == 0 { track.pos() } else { m.more[k - 1].track.pos() };
                                let (f, back) = scene.swept(st, kin, prev);
                                g.mark(k, &f, back, o.sinkage);
                            }
                        }
                        outs
                    }
                    Soil::Dem(d) => d.step_states(values, &states, t, h)?,
                };
                track.advance(t, &states[0].0);
                for (e, (st, _)) in active.many.more.iter_mut().zip(&states[1..]) {
                    e.track.advance(t, st);
                }
                for (k, (e, o)) in active.many.more.iter_mut().zip(&outs[1..]).enumerate() {
                    let f = e.filter.push(t + h, h, o.forces);
                    multi::write_wheel(values, k + 1, o, &f);
                }
                outs[0]
            }
        };
        let f = active.filter.push(t + h, h, o.forces);
        // A subnormal h (a valid step) would make the ratio infinite.
        let wall_per_sim = (wall.elapsed().as_secs_f64() / h).min(f64::MAX);
        write_outputs(values, &o, &f, wall_per_sim);
        multi::clear_unused(values, 1 + active.many.more.len());
        // After the step, so that a refused step the master retries is not counted twice.
        if values.enumeration(VERTICAL_MODE) == Ok(VerticalMode::Position) {
            if let Some(m) = self.coupling.observe(values.real(Z), t, h) {
                log(LogCategory::Warning, &format!("fmi2DoStep: {m}"));
            }
        }
        Ok(())
    }

    fn save_state(&self) -> Result<Vec<u8>, String> {
        let saved = self.active.as_ref().map(|a| match &a.soil {
            Soil::Bekker(s) => Saved::Bekker(s.clone(), a.filter.clone(), a.track.clone(), a.many.clone()),
            Soil::Dem(d) => Saved::Dem(d.save(), a.filter.clone(), a.track.clone(), a.many.clone()),
        });
        bincode::serialize(&(saved, self.coupling)).map_err(|e| e.to_string())
    }

    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let (saved, coupling): (Option<Saved>, coupling::CouplingWatch) =
            bincode::deserialize(bytes).map_err(|e| format!("model state is corrupt: {e}"))?;
        // A blob can decode and still hold what this model never makes (a
        // rewritten payload behind a valid checksum): check before use, so
        // the outputs after a restore stay finite.
        let active = match saved {
            None => None,
            Some(Saved::Bekker(s, filter, track, many)) => {
                filter.check()?;
                s.check()?;
                track.as_ref().map_or(Ok(()), |t| t.check())?;
                many.check(track.is_some())?;
                Some(Active { soil: Soil::Bekker(s), filter, track, many })
            }
            Some(Saved::Dem(b, filter, track, many)) => {
                filter.check()?;
                track.as_ref().map_or(Ok(()), |t| t.check())?;
                many.check(track.is_some())?;
                Some(Active { soil: Soil::Dem(Box::new(dem::DemSoil::from_bytes(&b)?)), filter, track, many })
            }
        };
        self.active = active;
        self.coupling = coupling;
        Ok(())
    }
}

crate::export_fmi2!(crate::soil::WheelSoil);
