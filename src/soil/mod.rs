//! The wheel–soil model behind the FMU: reads the scene's parameters and inputs
//! from the variable table, dispatches to a soil model, and writes the outputs.
//!
//! Conventions (DESIGN §2): ground x along travel, y left, z up; wheel frame x
//! along the heading, y along the spin axis; forces and moments are those of
//! the soil on the wheel, moments about the wheel centre. Slip ratio
//! `i = 1 − v_travel·cos(beta)/(omega·r)`: eq. 14 with the travel speed
//! projected on the wheel heading, so that a wheel rolling freely along its
//! heading has i = 0 whatever the side slip.

pub mod bekker;
pub mod dem;

use crate::materials::MaterialFile;
use crate::model::{Log, LogCategory, Model, ModelInfo, StepError, Values};
use bekker::{BekkerOutput, BekkerParams, Wheel};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::PathBuf;

/// Drive modes (enumeration `DriveMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DriveMode {
    /// v_travel and omega given.
    Prescribed,
    /// omega free.
    Towed,
    /// v_travel free.
    SelfPropelled,
}

/// Names of the force and moment outputs the moving-average filter acts on.
const FILTERED: [&str; 10] = [
    "Fx", "Fy", "Fz", "Mx", "My", "Mz", "drawbar_pull", "side_force", "gross_traction",
    "gross_traction_eq16",
];

/// Time-weighted moving average over a window of simulated time.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Filter {
    window: f64,
    /// (end time, step length, values) of past steps, oldest first.
    history: VecDeque<(f64, f64, [f64; 10])>,
}

impl Filter {
    fn push(&mut self, t_end: f64, h: f64, x: [f64; 10]) -> [f64; 10] {
        if self.window <= 0.0 {
            return x;
        }
        self.history.push_back((t_end, h, x));
        let from = t_end - self.window;
        while self.history.front().is_some_and(|(te, _, _)| *te <= from) {
            self.history.pop_front();
        }
        let mut sum = [0.0; 10];
        let mut wsum = 0.0;
        for (te, hh, v) in &self.history {
            let w = hh.min(te - from);
            wsum += w;
            for k in 0..10 {
                sum[k] += w * v[k];
            }
        }
        sum.map(|s| s / wsum)
    }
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
    drive: DriveMode,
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

/// The initialized model: its soil and the output filter.
struct Active {
    soil: Soil,
    filter: Filter,
}

/// Serialised form of [`Active`].
#[derive(Serialize, Deserialize)]
enum Saved {
    Bekker(Scene, Filter),
    Dem(Vec<u8>, Filter),
}

/// The wheel–soil FMU model.
pub struct WheelSoil {
    resources: Option<PathBuf>,
    active: Option<Active>,
}

/// Bekker parameter names in the table, in [`BekkerRecord`] order, with their
/// material-file keys.
const BEKKER_VARS: [(&str, &str); 11] = [
    ("bekker.kc", "bekker.kc"),
    ("bekker.kphi", "bekker.kphi"),
    ("bekker.n", "bekker.n"),
    ("bekker.c", "bekker.c"),
    ("bekker.phi", "bekker.phi"),
    ("bekker.kx", "bekker.kx"),
    ("bekker.ky", "bekker.ky"),
    ("bekker.d", "bekker.d"),
    ("bekker.e", "bekker.e"),
    ("bekker.mu_rr", "bekker.mu_rr"),
    ("bekker.alpha", "bekker.alpha"),
];

/// Largest |v·cos(beta)/(omega·r)| the slip ratio resolves: a wheel whose rim
/// turns slower than a millionth of its travel speed counts as locked.
pub const SLIP_SPEED_RATIO_CAP: f64 = 1e6;

/// Slip ratio `i = 1 − v·cos(beta)/(omega·r)` for travel speed `v`, spin
/// `omega`, side slip `beta`, radius `r` (eq. 14 projected on the heading).
///
/// Convention where eq. 14 has no value: a wheel at rest (both speeds 0) has
/// i = 0; a locked wheel (omega·r = 0 while it travels, forward or backward)
/// has i = 1 − 10⁶, the limit of eq. 14 as the rim speed falls to a
/// millionth of the travel speed. The speed ratio is capped at ±10⁶, so i
/// is finite and continuous in omega up to the lock.
pub fn slip_ratio(v: f64, omega: f64, beta: f64, r: f64) -> f64 {
    let rim = omega * r;
    let along = v * beta.cos();
    if along.abs() < 1e-12 {
        return if rim.abs() < 1e-12 { 0.0 } else { 1.0 };
    }
    let q = if rim.abs() < 1e-12 { SLIP_SPEED_RATIO_CAP } else { (along / rim).clamp(-SLIP_SPEED_RATIO_CAP, SLIP_SPEED_RATIO_CAP) };
    1.0 - q
}

/// Whether the wheel is locked: it travels while its rim turns slower than
/// [`SLIP_SPEED_RATIO_CAP`] allows (see [`slip_ratio`]).
pub fn is_locked(v: f64, omega: f64, beta: f64, r: f64) -> bool {
    let along = (v * beta.cos()).abs();
    along >= 1e-12 && (omega * r).abs() * SLIP_SPEED_RATIO_CAP <= along
}

fn resolve_bekker(values: &Values) -> Result<BekkerParams, String> {
    let material = values.string("material");
    let (name, section) = MaterialFile::resolve(material)?;
    let preset = BekkerParams::from_section(&name, &section)?;
    let mut rec = BekkerRecord::from(&preset);
    if values.int("bekker.source") == 2 {
        for (k, (var, _)) in BEKKER_VARS.iter().enumerate() {
            rec.0[k] = values.real(var);
        }
    }
    let p = BekkerParams::from(rec);
    p.validate().map_err(|e| {
        if values.int("bekker.source") == 2 {
            format!("{e}. Remedy: other bekker.* values, or bekker.source = material_preset (1) for the Table 4 preset of the material")
        } else {
            format!("the Table 4 preset of material = {material:?}: {e}. Remedy: correct the material file's entry, or set bekker.source = parameters (2)")
        }
    })?;
    Ok(p)
}

impl Scene {
    fn evaluate(&self, values: &mut Values) -> Result<[f64; 10], String> {
        let p = BekkerParams::from(self.bekker);
        let w = Wheel { radius: self.radius, width: self.width };
        let r = self.radius;
        let v = values.real("v_travel");
        let omega = values.real("omega");
        let beta = values.real("slip_angle");
        // Reversing is the forward case turned by 180° about z: solved with the
        // speeds' signs flipped, then Fx, Fy, My and the ground-frame forces
        // flipped back (Fz, sinkage, slip and the angles are unchanged).
        let dir = |x: f64| if x < 0.0 { -1.0 } else { 1.0 };
        let (mut out, v_use, omega_use, s): (BekkerOutput, f64, f64, f64) = match self.drive {
            DriveMode::Prescribed => {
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
                    bekker::evaluate_sinkage(&p, &w, r - values.real("z"), i, beta)
                } else {
                    bekker::evaluate_load(&p, &w, self.load, i, beta)
                }
                .map_err(|e| {
                    format!(
                        "at v_travel = {v} m/s, omega = {omega} rad/s, slip_angle = {beta} rad (slip ratio {i}): {e}. \
                         Remedy: inputs inside the model's range, or soil_model = dem (2)"
                    )
                })?;
                (o, v, omega, s)
            }
            DriveMode::Towed => {
                let o = bekker::solve_towed(&p, &w, self.load, beta)?;
                (o, v, v * beta.cos() / (r * (1.0 - o.slip)), dir(v))
            }
            DriveMode::SelfPropelled => {
                let o = bekker::solve_self_propelled(&p, &w, self.load, beta)?;
                (o, omega * r * (1.0 - o.slip) / beta.cos(), omega, dir(omega))
            }
        };
        out.fx *= s;
        out.fy *= s;
        out.my *= s;
        out.drawbar_pull *= s;
        out.side_force *= s;
        values.set_real("sinkage", out.sinkage.max(0.0));
        values.set_real("slip_ratio", out.slip);
        values.set_real("omega_wheel", omega_use);
        values.set_real("v_wheel", v_use);
        values.set_real("entry_angle", out.entry_angle);
        values.set_real("exit_angle", 0.0);
        values.set_int("dem.contacts", 0);
        values.set_int("dem.active_particles", 0);
        values.set_real("dem.kinetic_energy", 0.0);
        values.set_real("dem.max_overlap_ratio", 0.0);
        let gte = -out.my / r;
        Ok([out.fx, out.fy, out.fz, 0.0, out.my, 0.0, out.drawbar_pull, out.side_force, gte, gte])
    }
}

fn write_forces(values: &mut Values, f: &[f64; 10]) {
    for (name, x) in FILTERED.iter().zip(f) {
        values.set_real(name, *x);
    }
}

impl Model for WheelSoil {
    fn info() -> &'static ModelInfo {
        &crate::variables::INFO
    }

    fn new(resources: Option<PathBuf>) -> Self {
        WheelSoil { resources, active: None }
    }

    fn initialize(&mut self, values: &mut Values, _start_time: f64, log: Log) -> Result<(), String> {
        let drive = match values.int("drive_mode") {
            1 => DriveMode::Prescribed,
            2 => DriveMode::Towed,
            _ => DriveMode::SelfPropelled,
        };
        let position_mode = values.int("vertical_mode") == 2;
        let filter = Filter { window: values.real("output.filter_window"), history: VecDeque::new() };
        if values.int("soil_model") == 2 {
            let soil = dem::DemSoil::new(values, self.resources.as_deref(), log)?;
            let f = soil.initial_outputs(values);
            write_forces(values, &f);
            values.set_real("dem.wall_per_sim", 0.0);
            self.active = Some(Active { soil: Soil::Dem(Box::new(soil)), filter });
            return Ok(());
        }
        if position_mode && drive != DriveMode::Prescribed {
            return Err(format!(
                "drive_mode = {drive:?} needs vertical_mode = load in bekker_janosi: the towed and self-propelled equilibria are solved under wheel.load"
            ));
        }
        let bekker = resolve_bekker(values)?;
        if values.int("bekker.source") == 1 {
            let set: Vec<&str> = BEKKER_VARS.iter().map(|(v, _)| *v).filter(|v| values.was_set(v)).collect();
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
            radius: values.real("wheel.diameter") / 2.0,
            width: values.real("wheel.width"),
            load: values.real("wheel.load"),
            bekker: BekkerRecord::from(&bekker),
        };
        let f = scene.evaluate(values).map_err(|e| format!("at the start inputs: {e}"))?;
        write_forces(values, &f);
        values.set_real("dem.wall_per_sim", 0.0);
        self.active = Some(Active { soil: Soil::Bekker(scene), filter });
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, t: f64, h: f64, _log: Log) -> Result<(), StepError> {
        let wall = std::time::Instant::now();
        let active = self.active.as_mut().ok_or_else(|| StepError {
            message: "model is not initialized".into(),
            fatal: true,
        })?;
        let f = match &mut active.soil {
            Soil::Bekker(scene) => scene.evaluate(values).map_err(|e| StepError { message: e, fatal: false })?,
            Soil::Dem(d) => d.step(values, t, h)?,
        };
        let f = active.filter.push(t + h, h, f);
        write_forces(values, &f);
        values.set_real("dem.wall_per_sim", wall.elapsed().as_secs_f64() / h);
        Ok(())
    }

    fn save_state(&self) -> Result<Vec<u8>, String> {
        let saved = self.active.as_ref().map(|a| match &a.soil {
            Soil::Bekker(s) => Saved::Bekker(s.clone(), a.filter.clone()),
            Soil::Dem(d) => Saved::Dem(d.save(), a.filter.clone()),
        });
        bincode::serialize(&saved).map_err(|e| e.to_string())
    }

    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let saved: Option<Saved> =
            bincode::deserialize(bytes).map_err(|e| format!("model state is corrupt: {e}"))?;
        self.active = match saved {
            None => None,
            Some(Saved::Bekker(s, filter)) => Some(Active { soil: Soil::Bekker(s), filter }),
            Some(Saved::Dem(b, filter)) => Some(Active { soil: Soil::Dem(Box::new(dem::DemSoil::from_bytes(&b)?)), filter }),
        };
        Ok(())
    }
}

crate::export_fmi2!(crate::soil::WheelSoil);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slip_ratio_follows_eq14_projected_on_the_heading() {
        let r = 0.26745;
        let w = 0.0976 / r;
        assert!((slip_ratio(0.0976 * (1.0 - 0.216), w, 0.0, r) - 0.216).abs() < 1e-12);
        let b = 12f64.to_radians();
        assert!((slip_ratio(0.0976 / b.cos(), w, b, r)).abs() < 1e-12);
        assert_eq!(slip_ratio(0.0, 0.0, 0.0, r), 0.0);
        // reversing: the same slip as forward with both speeds mirrored
        assert_eq!(slip_ratio(-0.0976 * (1.0 - 0.216), -w, 0.0, r), slip_ratio(0.0976 * (1.0 - 0.216), w, 0.0, r));
        // spinning in place: 100 % slip
        assert_eq!(slip_ratio(0.0, w, 0.0, r), 1.0);
    }

    #[test]
    fn locked_wheel_slip_ratio_is_eq14_saturated_not_zero() {
        let r = 0.26745;
        // issue 11: the DEM reported slip_ratio = 0 for a locked wheel
        for v in [0.1, -0.1, 1e-6] {
            let i = slip_ratio(v, 0.0, 0.0, r);
            assert_eq!(i, 1.0 - SLIP_SPEED_RATIO_CAP, "v = {v}");
            assert!(is_locked(v, 0.0, 0.0, r));
        }
        // continuous up to the lock: a rim at a millionth of the travel speed is locked too
        let v = 0.2;
        assert_eq!(slip_ratio(v, v / r * 1e-7, 0.0, r), 1.0 - SLIP_SPEED_RATIO_CAP);
        assert!((slip_ratio(v, v / r * 1e-3, 0.0, r) - (1.0 - 1e3)).abs() < 1e-6);
        assert!(!is_locked(v, v / r * 1e-3, 0.0, r));
        assert!(!is_locked(0.0, 0.0, 0.0, r));
    }

    #[test]
    fn moving_average_weights_by_time_and_forgets_old_steps() {
        let mut f = Filter { window: 1.0, history: VecDeque::new() };
        let mut x = [0.0; 10];
        x[0] = 1.0;
        assert_eq!(f.push(0.5, 0.5, x)[0], 1.0);
        x[0] = 3.0;
        // 0.5 s at 1 and 0.5 s at 3.
        assert_eq!(f.push(1.0, 0.5, x)[0], 2.0);
        // Window [0.5, 1.5]: 0.5 s at 3, 0.5 s at 5.
        x[0] = 5.0;
        assert_eq!(f.push(1.5, 0.5, x)[0], 4.0);
        // A step longer than the window counts only its last second.
        x[0] = 7.0;
        assert_eq!(f.push(4.0, 2.5, x)[0], 7.0);
    }
}
