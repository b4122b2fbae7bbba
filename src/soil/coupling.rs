//! A watch on the master's coupling in `vertical_mode = position`.
//!
//! A master that integrates the wheel's height against the soil force and
//! hands the FMU a new `z` every communication step couples explicitly: the
//! force it integrates with is held over the step and lags the motion. The
//! wheel–soil contact is stiff, so a communication step too long for it makes
//! the loop unstable, and on the DEM soil that shows in the `z` input as a
//! fast oscillation of the wheel at the contact's own frequency (about 18 Hz
//! for a 15 kg wheel on the default scene, README "Co-simulation: coupling
//! stability") whose swings grow and then stay at centimetres, the wheel
//! hopping in and out of the soil. A stable loop moves `z` by less, or lets
//! a disturbance decay within a few swings.
//!
//! The watch finds the swings of `z` (turning points that `z` moves back from
//! by at least [`MIN_SWING`]) and warns when [`SWINGS`] of them in a row are
//! fast (each within [`MAX_HALF_PERIOD`]) and do not decay (by [`KEEP`]). It looks at the
//! input only, so it serves either soil model; it warns once per episode and
//! never changes the step (the master decides).

use serde::{Deserialize, Serialize};

/// Smallest swing of `z` that counts [m]: 5 mm, above the millimetres by which
/// a stably coupled wheel moves on the DEM's noisy force, below the 6–20 mm
/// swings of an unstable loop's first cycles.
pub const MIN_SWING: f64 = 5e-3;
/// Longest half period of a swing that counts [s]: faster than 3.3 Hz, the
/// wheel on the soil (an unstable loop at long steps hops the wheel out of
/// the soil at 4–5 Hz), not a body on its suspension (1–2 Hz) or the slow
/// settling of the sinkage.
pub const MAX_HALF_PERIOD: f64 = 0.15;
/// Swings in a row that make an episode: three periods.
pub const SWINGS: usize = 6;
/// What "does not decay" means: the last three swings of an episode add up to
/// at least this fraction of the first three. A wheel on sand damped at 10 %
/// of critical or more loses 61 % over three swings; an unstable loop grows,
/// or hops irregularly at centimetres.
pub const KEEP: f64 = 0.5;

/// The watch's state: kept in the FMU state, so a restored run warns as the
/// original did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct CouplingWatch {
    /// The first `z` seen, until `z` has moved [`MIN_SWING`] from it.
    anchor: Option<(f64, f64)>,
    /// Direction of the present swing: +1 up, −1 down, 0 none yet.
    dir: i8,
    /// The running extremum of the present swing (z, t).
    ext: (f64, f64),
    /// The last turning point (z, t).
    turn: (f64, f64),
    /// Amplitudes of the fast swings in a row, oldest first.
    swings: [f64; SWINGS],
    /// How many of `swings` are filled.
    count: usize,
    /// Whether this episode has been warned about.
    warned: bool,
}

impl CouplingWatch {
    /// Take the `z` input of the step from `t` by `h`; a message when it
    /// completes an episode of fast swings that do not decay.
    pub fn observe(&mut self, z: f64, t: f64, h: f64) -> Option<String> {
        if self.dir == 0 {
            let (z0, t0) = *self.anchor.get_or_insert((z, t));
            if (z - z0).abs() >= MIN_SWING {
                self.dir = if z > z0 { 1 } else { -1 };
                self.ext = (z, t);
                self.turn = (z0, t0);
            }
            return None;
        }
        let d = f64::from(self.dir);
        if d * (z - self.ext.0) > 0.0 {
            self.ext = (z, t);
            return None;
        }
        if d * (self.ext.0 - z) < MIN_SWING {
            return None;
        }
        // `z` turned at the extremum: a swing from the last turning point to it.
        let (amp, half) = ((self.ext.0 - self.turn.0).abs(), self.ext.1 - self.turn.1);
        self.turn = self.ext;
        self.ext = (z, t);
        self.dir = -self.dir;
        if half > MAX_HALF_PERIOD {
            self.count = 0;
            self.warned = false;
            return None;
        }
        if self.count == SWINGS {
            self.swings.rotate_left(1);
            self.count -= 1;
        }
        self.swings[self.count] = amp;
        self.count += 1;
        let half_n = SWINGS / 2;
        let early: f64 = self.swings[..half_n].iter().sum();
        let late: f64 = self.swings[SWINGS - half_n..].iter().sum();
        if self.count < SWINGS || self.warned || late < KEEP * early {
            return None;
        }
        self.warned = true;
        Some(format!(
            "coupling unstable: the z input swung {SWINGS} times in a row by {:.1} to {:.1} mm at half periods of at most \
             {MAX_HALF_PERIOD} s without decaying (up to t = {t:.4} s): the wheel oscillates on the soil, and the master's \
             coupling is likely unstable at communicationStepSize h = {h} s. Remedy: a smaller communication step (e.g. h = {} s); \
             output.filter_window does not help, it delays the force further (README, Co-simulation: coupling stability)",
            1e3 * self.swings.iter().cloned().fold(f64::INFINITY, f64::min),
            1e3 * self.swings.iter().cloned().fold(0.0, f64::max),
            h / 2.0,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Feed `z(t)` sampled at steps of `h` for `n` steps; the messages and the
    /// time of the first.
    fn feed(n: usize, h: f64, z: impl Fn(f64) -> f64) -> (Vec<String>, Option<f64>) {
        let mut w = CouplingWatch::default();
        let mut msgs = Vec::new();
        let mut first = None;
        for k in 0..n {
            let t = k as f64 * h;
            if let Some(m) = w.observe(z(t), t, h) {
                first.get_or_insert(t);
                msgs.push(m);
            }
        }
        (msgs, first)
    }

    /// An 18 Hz oscillation of amplitude `a(t)` about 40 mm of sinkage, from t = 0.3 s.
    fn osc(a: impl Fn(f64) -> f64) -> impl Fn(f64) -> f64 {
        move |t| 0.2275 + if t < 0.3 { 0.0 } else { a(t - 0.3) * (2.0 * PI * 18.0 * (t - 0.3)).sin() }
    }

    #[test]
    fn a_decaying_oscillation_of_the_wheel_is_not_warned_about() {
        // A stable loop after the release: 15 mm decaying at a damping ratio of 0.1.
        let (msgs, _) = feed(800, 0.001, osc(|s| 0.015 * (-0.1 * 2.0 * PI * 18.0 * s).exp()));
        assert!(msgs.is_empty(), "{msgs:?}");
    }

    #[test]
    fn small_noise_and_a_slow_body_bounce_are_not_warned_about() {
        // A steady 2 mm ripple at 18 Hz (below the smallest swing that counts)
        // and a 30 mm bounce at 1.5 Hz (too slow for the contact).
        assert!(feed(1000, 0.002, osc(|_| 0.002)).0.is_empty());
        assert!(feed(1000, 0.002, |t| 0.2275 + 0.03 * (2.0 * PI * 1.5 * t).sin()).0.is_empty());
    }

    #[test]
    fn a_growing_oscillation_is_warned_about_once_with_the_step_and_the_remedy() {
        // Unstable at h = 3 ms: 6 mm growing 1.1 times a swing (the measured
        // default scene), sampled at the communication step.
        let h = 0.003;
        let (msgs, first) = feed(260, h, osc(|s| 0.003 * 1.1f64.powf(2.0 * 18.0 * s)));
        assert_eq!(msgs.len(), 1, "{msgs:?}");
        // The first swing that counts begins once z has moved 5 mm from rest
        // (about five half periods after the start at 0.3 s, t = 0.45 s); six
        // swings of 28 ms later the episode is complete.
        let first = first.unwrap();
        assert!((0.55..0.70).contains(&first), "warned at t = {first}");
        let m = &msgs[0];
        assert!(m.contains("h = 0.003 s"), "{m}");
        assert!(m.contains("h = 0.0015 s"), "{m}");
        assert!(m.contains("output.filter_window"), "{m}");
    }

    #[test]
    fn a_sustained_oscillation_after_a_calm_is_warned_about_again() {
        // Two episodes of a steady 10 mm hop, 0.4 s of calm between them.
        let z = osc(|s| if s % 0.8 < 0.4 { 0.010 } else { 0.0 });
        assert_eq!(feed(1600, 0.001, z).0.len(), 2);
    }

    #[test]
    fn a_decay_within_the_window_is_told_from_a_steady_oscillation() {
        // 30 mm at the start, decaying 0.75 times a swing (a damping ratio
        // of 9 %): it passes six swings of 5 mm, but decays, so no episode;
        // 0.9 a swing (3 %, lighter than sand) keeps enough to be warned about.
        assert!(feed(800, 0.001, osc(|s| 0.03 * 0.75f64.powf(2.0 * 18.0 * s))).0.is_empty());
        assert_eq!(feed(800, 0.001, osc(|s| 0.03 * 0.9f64.powf(2.0 * 18.0 * s))).0.len(), 1);
    }
}
