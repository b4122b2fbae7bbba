//! The stage timers a world accumulates, for profiling.

use std::time::Duration;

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

    /// Each stage's mean wall time per timed step in µs, as one line for a
    /// report: `neighbours 12 (3 builds), pairs 45, geometry …`.
    pub fn per_step_line(&self) -> String {
        let us = |d: Duration| 1e6 * d.as_secs_f64() / self.steps.max(1) as f64;
        format!(
            "neighbours {:.0} ({} builds), pairs {:.0}, geometry {:.0}, gather {:.0}, integrate {:.0}",
            us(self.neighbors),
            self.rebuilds,
            us(self.pair_forces),
            us(self.geometry),
            us(self.gather),
            us(self.integrate)
        )
    }
}

/// Timers of several runs or blocks, summed stage by stage (counts too).
impl std::ops::AddAssign for StageTimers {
    fn add_assign(&mut self, o: StageTimers) {
        self.neighbors += o.neighbors;
        self.pair_forces += o.pair_forces;
        self.geometry += o.geometry;
        self.gather += o.gather;
        self.integrate += o.integrate;
        self.steps += o.steps;
        self.rebuilds += o.rebuilds;
        self.reorders += o.reorders;
    }
}

#[cfg(test)]
mod tests {
    use super::StageTimers;
    use std::time::Duration;

    #[test]
    fn per_step_line_divides_each_stage_by_the_steps() {
        let t = StageTimers {
            neighbors: Duration::from_micros(30),
            pair_forces: Duration::from_micros(900),
            geometry: Duration::from_micros(150),
            gather: Duration::from_micros(60),
            integrate: Duration::from_micros(300),
            steps: 3,
            rebuilds: 2,
            reorders: 0,
        };
        assert_eq!(t.per_step_line(), "neighbours 10 (2 builds), pairs 300, geometry 50, gather 20, integrate 100");
        assert_eq!(t.total(), Duration::from_micros(1440));
        let mut sum = t;
        sum += t;
        assert_eq!(sum.total(), Duration::from_micros(2880));
        assert_eq!((sum.steps, sum.rebuilds, sum.reorders), (6, 4, 0));
        // Twice the time over twice the steps; the builds add up.
        assert_eq!(sum.per_step_line(), "neighbours 10 (4 builds), pairs 300, geometry 50, gather 20, integrate 100");
    }
}
