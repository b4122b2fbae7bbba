//! Runs of wheels along paths in the moving soil patch, as a multibody
//! master would drive them (the wheel-state interface): the heading, spin
//! and ground-plane motion follow the path, the height follows the load
//! (each communication step lowers or lifts the wheel by
//! `LOAD_GAIN` × h × (Fz − load)/load, a stiff first-order master that
//! settles where the soil carries the load). Used by the tests and
//! `examples/moving_patch.rs`.

use super::config::{Outputs, Placed};
use super::wheel::{SceneError, WheelScene};
use nalgebra::Vector3;

/// Vertical speed of the master per wheel load of imbalance [m/s].
pub const LOAD_GAIN: f64 = 0.2;

/// A point of a wheel's path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Centre in the ground plane [m].
    pub x: f64,
    /// Centre in the ground plane [m].
    pub y: f64,
    /// Velocity [m/s].
    pub vx: f64,
    /// Velocity [m/s].
    pub vy: f64,
    /// Heading [rad].
    pub heading: f64,
    /// Heading rate [rad/s].
    pub heading_rate: f64,
}

/// A circle of radius `rc` about (`cx`, `cy`), anticlockwise at speed `v`,
/// starting at angle `phi0` (from the centre), heading `beta` into the turn.
pub fn circle(cx: f64, cy: f64, rc: f64, v: f64, phi0: f64, beta: f64) -> impl Fn(f64) -> PathPoint {
    move |t| {
        let phi = phi0 + v * t / rc;
        PathPoint {
            x: cx + rc * phi.cos(),
            y: cy + rc * phi.sin(),
            vx: -v * phi.sin(),
            vy: v * phi.cos(),
            heading: phi + std::f64::consts::FRAC_PI_2 + beta,
            heading_rate: v / rc,
        }
    }
}

/// A straight line from (`x0`, `y0`) along `heading` at speed `v`, reaching
/// full speed after `ramp` seconds (uniform acceleration).
pub fn line(x0: f64, y0: f64, heading: f64, v: f64, ramp: f64) -> impl Fn(f64) -> PathPoint {
    move |t| {
        let (s, vv) = if t < ramp { (0.5 * v * t * t / ramp, v * t / ramp) } else { (v * (t - 0.5 * ramp), v) };
        let (sn, cs) = heading.sin_cos();
        PathPoint { x: x0 + s * cs, y: y0 + s * sn, vx: vv * cs, vy: vv * sn, heading, heading_rate: 0.0 }
    }
}

/// What a run gave: per communication step, each wheel's outputs, and
/// whether the patch laid or dropped tiles during the step.
#[derive(Debug, Clone, Default)]
pub struct RunLog {
    /// Outputs per step, one per wheel.
    pub outs: Vec<Vec<Outputs>>,
    /// The patch changed (tiles laid or dropped) during the step.
    pub changed: Vec<bool>,
}

impl RunLog {
    /// Wheel k's series of `f` over steps `from..`.
    pub fn series(&self, k: usize, from: usize, f: impl Fn(&Outputs) -> f64) -> Vec<f64> {
        self.outs[from.min(self.outs.len())..].iter().map(|o| f(&o[k])).collect()
    }
}

/// Drive the scene's wheels along `paths` (wheel k follows `paths[k]`,
/// time from the start of the run) for `steps` communication steps of `h`,
/// spinning at v / (r (1 − `slip`)) (slip ratio `slip`; 0: free rolling,
/// positive: driven), the heights following the scene's load. The paths
/// start after `settle` seconds in which the wheels only sink in.
/// `z_fixed`: hold every wheel centre at this height instead. `watch` sees
/// the scene after every step (with the step's index).
#[allow(clippy::too_many_arguments)]
pub fn drive(
    scene: &mut WheelScene,
    paths: &[&dyn Fn(f64) -> PathPoint],
    slip: f64,
    settle: f64,
    h: f64,
    steps: usize,
    z_fixed: Option<f64>,
    watch: &mut dyn FnMut(usize, &WheelScene),
) -> Result<RunLog, SceneError> {
    let r = scene.radius();
    let load = scene.load();
    let nw = paths.len();
    let mut z: Vec<f64> = (0..nw).map(|k| scene.wheel_k(k).centre.z).collect();
    let mut fz = vec![0.0; nw];
    let mut log = RunLog::default();
    let counts = |s: &WheelScene| s.patch().map_or((0, 0), |p| (p.st.laid, p.st.dropped));
    for n in 0..steps {
        let t = n as f64 * h - settle;
        let mut ps = Vec::with_capacity(nw);
        for (k, path) in paths.iter().enumerate() {
            let moving = t >= 0.0;
            let p = path(t.max(0.0));
            let (vx, vy, rate) = if moving { (p.vx, p.vy, p.heading_rate) } else { (0.0, 0.0, 0.0) };
            z[k] = match z_fixed {
                Some(z) => z,
                None => z[k] + h * LOAD_GAIN * (fz[k] - load) / load,
            };
            let v = vx.hypot(vy);
            ps.push(Placed {
                pos: Vector3::new(p.x, p.y, z[k]),
                vel: Vector3::new(vx, vy, 0.0),
                heading: p.heading,
                camber: 0.0,
                heading_rate: rate,
                camber_rate: 0.0,
                omega: v / r / (1.0 - slip),
            });
        }
        let before = counts(scene);
        let outs = scene.advance_placed_many(h, &ps)?;
        log.changed.push(counts(scene) != before);
        for (k, o) in outs.iter().enumerate() {
            fz[k] = o.force_world[2];
        }
        log.outs.push(outs);
        watch(n, scene);
    }
    Ok(log)
}
