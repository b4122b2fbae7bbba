//! The moving-average filter on the force and moment outputs (`output.filter_window`).

use super::N_FORCES;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Time-weighted moving average over a window of simulated time.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(super) struct Filter {
    pub(super) window: f64,
    /// (end time, step length, values) of past steps, oldest first.
    pub(super) history: VecDeque<(f64, f64, [f64; N_FORCES])>,
}

impl Filter {
    pub(super) fn push(&mut self, t_end: f64, h: f64, x: [f64; N_FORCES]) -> [f64; N_FORCES] {
        if self.window <= 0.0 {
            return x;
        }
        self.history.push_back((t_end, h, x));
        let from = t_end - self.window;
        while self.history.front().is_some_and(|(te, _, _)| *te <= from) {
            self.history.pop_front();
        }
        // Weights over the largest one: a step near f64::MAX long would make
        // w·x overflow to infinity (the FMI fuzzer, seed 16), and the mean is
        // the same for weights scaled alike.
        let wmax = self.history.iter().map(|(te, hh, _)| hh.min(te - from)).fold(0.0, f64::max);
        let mut sum = [0.0; N_FORCES];
        let mut wsum = 0.0;
        for (te, hh, v) in &self.history {
            let w = hh.min(te - from) / wmax;
            wsum += w;
            for (s, x) in sum.iter_mut().zip(v) {
                *s += w * x;
            }
        }
        // At a time so large that the window is below its resolution
        // (t_end − window rounds to t_end) no step has weight: the latest
        // step is then the mean.
        if !(wsum > 0.0) {
            return x;
        }
        sum.map(|s| s / wsum)
    }

    /// Whether a restored filter is one this model could have made: a finite
    /// window ≥ 0, and a history of finite samples with steps > 0.
    pub(super) fn check(&self) -> Result<(), String> {
        let ok = self.window.is_finite()
            && self.window >= 0.0
            && self
                .history
                .iter()
                .all(|(te, h, v)| te.is_finite() && *h > 0.0 && h.is_finite() && v.iter().all(|x| x.is_finite()));
        if ok {
            Ok(())
        } else {
            Err("model state is corrupt: its output filter holds a negative or non-finite window or sample".into())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::VecDeque;

    #[test]
    fn moving_average_of_a_step_near_f64_max_stays_finite() {
        // The FMI fuzzer (seed 16): a window of 1e308 and a step of 1.797e308
        // made w·x overflow and Fx read infinity.
        let mut f = Filter { window: 1e308, history: VecDeque::new() };
        let mut x = [0.0; N_FORCES];
        x[0] = 980.0;
        assert_eq!(f.push(0.2, 0.2, x)[0], 980.0);
        x[0] = 1000.0;
        let m = f.push(0.2 + f64::MAX, f64::MAX, x)[0];
        assert!(m.is_finite() && (980.0..=1000.0).contains(&m), "{m}");
    }

    #[test]
    fn moving_average_weights_by_time_and_forgets_old_steps() {
        let mut f = Filter { window: 1.0, history: VecDeque::new() };
        let mut x = [0.0; N_FORCES];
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
