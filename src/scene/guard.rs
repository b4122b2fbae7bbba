//! The force guard of the wheel scene: a running mean of the wheel force
//! that tells a blow-up of the wheel–soil contact from the spikes of single
//! DEM steps (docs/modelling.md, "Stability guard").

use serde::{Deserialize, Serialize};

/// Time constant of the force guard's running mean [s]: long against a DEM
/// step and a contact's duration, short against any vehicle motion.
pub const FORCE_GUARD_TAU: f64 = 0.02;
/// The force guard's limit on the running mean of |F|, in wheel loads, when
/// the wheel carries its load: a mean of 4 W for 0.02 s would throw the wheel
/// up at 3 g; in sand it never comes near.
pub const FORCE_LIMIT_LOAD: f64 = 4.0;
/// The limit in position mode, where the master may push the wheel deep and
/// the soil's reaction is legitimately several loads (Bekker's 1311 at a
/// sinkage of half the radius: about 20 W).
pub const FORCE_LIMIT_POSITION: f64 = 50.0;

/// Running mean of the wheel force's magnitude over [`FORCE_GUARD_TAU`]: a
/// blow-up of the wheel–soil contact shows as a mean far beyond the load,
/// where single DEM steps may spike harmlessly.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ForceGuard {
    /// Running mean of |F| [N].
    pub mean: f64,
}

impl ForceGuard {
    /// Take the force magnitude of one DEM step of length `dt`.
    pub fn observe(&mut self, force: f64, dt: f64) {
        self.mean += (force - self.mean) * (dt / FORCE_GUARD_TAU).min(1.0);
    }
}

/// The overlap guard's message, with the remedies in the order that helps.
/// Above the default step the step is the likely cause; at or below it the
/// overlap comes from the load and the speed of the rim driving particles
/// into each other (measured: 5 kN at 99 % slip and a 3 m/s rim exceeds the
/// limit at 0.2, 0.1 and 0.05 of the Rayleigh step alike), so a smaller step
/// would not help and is named last.
pub fn overlap_message(overlap: f64, limit: f64, dt_fraction: f64, load: f64, position_mode: bool) -> String {
    let default = crate::dem::DT_FRACTION_DEFAULT;
    // In position mode the z input, not wheel.load, presses the wheel in.
    let push = if position_mode {
        "a higher z input or a deeper dem.bed_depth (a wheel pushed deep crushes the soil between it and the floor), or lower wheel speeds (omega, v_travel)".to_string()
    } else {
        format!("lower wheel speeds (omega, v_travel) or a smaller wheel.load (now {load} N)")
    };
    let remedy = if dt_fraction > default {
        format!("a smaller dem.dt_fraction (now {dt_fraction}, the default is {default}), or {push}")
    } else {
        format!(
            "{push}; at dem.dt_fraction = {dt_fraction} (the default {default} or below) the step is rarely the cause, \
             a smaller one helps only if the overlap shrinks with it"
        )
    };
    format!(
        "the DEM went unstable: an overlap of {overlap:.3} of a sphere radius (limit {limit}). Remedy: {remedy}; then restore an earlier FMU state or reset"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The guard's running mean fed `n` DEM steps of `dt` from `f(k)`; returns its peak.
    fn peak(dt: f64, n: usize, f: impl Fn(usize) -> f64) -> f64 {
        let mut g = ForceGuard::default();
        let mut p: f64 = 0.0;
        for k in 0..n {
            g.observe(f(k), dt);
            p = p.max(g.mean);
        }
        p
    }

    #[test]
    fn force_guard_catches_a_wheel_force_blow_up() {
        // issue 11: a 1 mm wide wheel swung Fz 27 -> 3298 -> -0.7 N (load 980 N)
        // unnoticed. A contact blowing up like that, with the magnitude some
        // steps at 20 load and the rest near nothing, lasting 0.05 s:
        let w = 980.33;
        let dt = 1e-5;
        let p = peak(dt, 5000, |k| if k % 4 == 0 { 20.0 * w } else { 0.7 });
        assert!(p > FORCE_LIMIT_LOAD * w, "peak {p}");
        // sustained far beyond the load trips it in position mode too
        assert!(peak(dt, 10000, |_| 60.0 * w) > FORCE_LIMIT_POSITION * w);
    }

    #[test]
    fn force_guard_ignores_single_step_spikes_of_a_healthy_run() {
        let w = 980.33;
        let dt = 1e-5;
        // the load with noise, and a spike of 30 loads one step in a thousand
        let p = peak(dt, 200_000, |k| {
            let noise = 0.4 * w * ((k as f64 * 0.37).sin());
            if k % 1000 == 999 {
                30.0 * w
            } else {
                w + noise
            }
        });
        assert!(p < 2.0 * w, "peak {p}");
    }

    #[test]
    fn overlap_at_the_default_step_names_speed_and_load_before_the_step() {
        // The extremes sweep: 5 kN at 99 % slip and a 3 m/s rim tripped the
        // overlap guard at dem.dt_fraction 0.2, 0.1 and 0.05 alike, while the
        // message put "a smaller dem.dt_fraction" first.
        let m = overlap_message(0.67, 0.6, 0.2, 5000.0, false);
        let (speed, step) = (m.find("omega").unwrap(), m.rfind("dem.dt_fraction").unwrap());
        assert!(m.contains("wheel.load (now 5000 N)") && speed < step, "{m}");
        assert!(!m.contains("z input"), "{m}");
        // above the default the step comes first
        let m = overlap_message(1.1, 0.6, 0.5, 980.0, false);
        assert!(m.find("dem.dt_fraction").unwrap() < m.find("omega").unwrap(), "{m}");
        // in position mode the z input presses the wheel in, not wheel.load
        let m = overlap_message(0.63, 0.6, 0.2, 980.0, true);
        assert!(m.contains("a higher z input") && !m.contains("wheel.load"), "{m}");
    }
}
