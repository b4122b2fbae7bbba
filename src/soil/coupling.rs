//! A watch on the master's coupling in `vertical_mode = position`.
//!
//! A master that integrates the wheel's height against the soil force and
//! hands the FMU a new `z` every communication step couples explicitly: the
//! force it integrates with is held over the step. The wheel–soil contact is
//! stiff, so a communication step too long for it makes the loop unstable,
//! and that instability shows first in the `z` input: its increments
//! alternate in sign from step to step and grow (the loop's fastest mode
//! sampled at two steps a period). A stable loop, even with noisy DEM forces,
//! moves `z` smoothly (the master integrates the force twice) or with
//! alternations that decay. The watch looks only at the input, so it serves
//! either soil model; it warns once per growing episode and never changes
//! the step (the master decides; README, "Co-simulation: coupling
//! stability").

use serde::{Deserialize, Serialize};

/// Consecutive sign-alternating, growing increments of `z` that make an
/// episode: with independent noise each step has a chance of about 1/4 of
/// continuing one, so 6 in a row stay rare where a genuine instability,
/// growing by a steady factor every step, passes them in 6 steps.
pub const ALTERNATIONS: u32 = 6;
/// Growth of the increment over an episode needed to warn: an oscillation
/// that merely persists is not the exponential growth of an unstable loop.
pub const GROWTH: f64 = 4.0;
/// Increments below this [m] are noise of the master's integration, not an
/// oscillation of the contact: a tenth of a millimetre, far below a DEM
/// particle (9.5–20 mm radius) and the millimetres of an unstable loop.
pub const FLOOR: f64 = 1e-4;

/// The watch's state: kept in the FMU state, so a restored run warns as the
/// original did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct CouplingWatch {
    /// The `z` input of the last step.
    z_prev: Option<f64>,
    /// The last increment of `z` [m].
    dz_prev: f64,
    /// Consecutive alternating growing increments so far.
    run: u32,
    /// |increment| before the episode began [m].
    base: f64,
    /// Whether this episode has been warned about.
    warned: bool,
}

impl CouplingWatch {
    /// Take the `z` input of the step from `t` by `h`; a message when it
    /// completes a growing alternation.
    pub fn observe(&mut self, z: f64, t: f64, h: f64) -> Option<String> {
        let Some(zp) = self.z_prev.replace(z) else { return None };
        let dz = z - zp;
        let grows = dz.abs() >= FLOOR && dz * self.dz_prev < 0.0 && dz.abs() > self.dz_prev.abs();
        if grows {
            if self.run == 0 {
                self.base = self.dz_prev.abs().max(FLOOR);
            }
            self.run += 1;
        } else {
            self.run = 0;
            self.warned = false;
        }
        self.dz_prev = dz;
        if self.run < ALTERNATIONS || self.warned || dz.abs() < GROWTH * self.base {
            return None;
        }
        self.warned = true;
        Some(format!(
            "coupling unstable: the z input alternated in sign with growing amplitude over the last {} communication steps \
             (increment {:.2} mm to {:.2} mm, t = {:.4} s): the master's coupling is unstable at communicationStepSize h = {h} s. \
             Remedy: a smaller communication step (e.g. h = {} s), or output.filter_window of two steps ({} s) \
             (README, Co-simulation: coupling stability)",
            self.run,
            1e3 * self.base,
            1e3 * dz.abs(),
            t + h,
            h / 2.0,
            2.0 * h
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feed `z(k)` for `n` steps of `h`; the messages and the step of the first.
    fn feed(n: usize, h: f64, z: impl Fn(usize) -> f64) -> (Vec<String>, Option<usize>) {
        let mut w = CouplingWatch::default();
        let mut msgs = Vec::new();
        let mut first = None;
        for k in 0..n {
            if let Some(m) = w.observe(z(k), k as f64 * h, h) {
                first.get_or_insert(k);
                msgs.push(m);
            }
        }
        (msgs, first)
    }

    fn alt(k: usize) -> f64 {
        if k % 2 == 0 {
            1.0
        } else {
            -1.0
        }
    }

    #[test]
    fn a_decaying_alternation_around_the_equilibrium_is_not_warned_about() {
        // A stable loop after a disturbance: 5 mm alternating, decaying by 0.8 a step.
        let (msgs, _) = feed(200, 0.01, |k| 0.22 + 5e-3 * 0.8f64.powi(k as i32) * alt(k));
        assert!(msgs.is_empty(), "{msgs:?}");
    }

    #[test]
    fn a_steady_alternation_and_smooth_motion_are_not_warned_about() {
        // A persisting period-2 ripple of 1 mm (a limit cycle, no growth) and
        // a slow sinusoidal settling: neither grows.
        assert!(feed(300, 0.01, |k| 0.22 + 1e-3 * alt(k)).0.is_empty());
        assert!(feed(300, 0.002, |k| 0.22 + 0.02 * (k as f64 * 0.05).sin()).0.is_empty());
    }

    #[test]
    fn noise_below_the_floor_is_not_warned_about_even_when_it_grows() {
        // Growing alternation that stays below 0.1 mm.
        assert!(feed(30, 0.01, |k| 0.22 + 1e-7 * 1.3f64.powi(k as i32) * alt(k)).0.is_empty());
    }

    #[test]
    fn a_growing_alternation_is_warned_about_once_with_the_step_and_the_remedy() {
        // Unstable: 0.2 mm growing by 1.5 a step, after 20 quiet steps.
        let z = |k: usize| if k < 20 { 0.22 } else { 0.22 + 2e-4 * 1.5f64.powi((k - 20) as i32) * alt(k) };
        let (msgs, first) = feed(40, 0.02, z);
        assert_eq!(msgs.len(), 1, "{msgs:?}");
        let first = first.unwrap();
        // The first increment that alternates is at k = 21; six more grow.
        assert!((26..=30).contains(&first), "warned at step {first}");
        let m = &msgs[0];
        assert!(m.contains("h = 0.02 s"), "{m}");
        assert!(m.contains("output.filter_window"), "{m}");
        assert!(m.contains("h = 0.01 s"), "{m}");
    }

    #[test]
    fn a_new_episode_after_a_calm_is_warned_about_again() {
        let z = |k: usize| {
            let j = k % 40;
            if j < 20 {
                0.22
            } else {
                0.22 + 2e-4 * 1.5f64.powi((j - 20) as i32) * alt(k)
            }
        };
        assert_eq!(feed(80, 0.02, z).0.len(), 2);
    }

    #[test]
    fn random_noise_increments_rarely_make_an_episode() {
        // Independent increments of 1 mm: each step continues an episode with
        // chance 1/4 (alternates and grows); 6 in a row with a growth of 4
        // in 10,000 steps should stay within a handful.
        let mut s: u64 = 12345;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut z = 0.22;
        let zs: Vec<f64> = (0..10_000)
            .map(|_| {
                z += 2e-3 * rnd();
                z
            })
            .collect();
        let (msgs, _) = feed(zs.len(), 0.01, |k| zs[k]);
        assert!(msgs.len() <= 5, "{} warnings on random-walk z", msgs.len());
    }
}
