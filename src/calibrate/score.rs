//! Scoring: each target's mean over seeds with its standard error, its
//! normalised miss, and the candidate's score.
//!
//! For a target of value v and tolerance τ = max(tolerance, tolerance_rel ×
//! |v|), a candidate whose seeds give the mean m misses by
//! `miss = |m − v| / τ`; its **score** is the largest miss over all targets,
//! and it **passes** when the score is at most 1 (every target within its
//! tolerance). The best candidate is the one of lowest score (the earlier on
//! a tie). The standard error of each mean is s/√n over the n seeds (s the
//! sample standard deviation; not defined for one seed); a miss within two
//! standard errors of the tolerance is marked as not resolved by the noise.
//! Wheel responses also carry the within-run standard error of that mean
//! (each run's AR(1) standard error, combined over the seeds), the noise
//! that a longer run would shrink.

use super::config::{Config, Target};
use serde::{Deserialize, Serialize};

/// Figures of one repose/density run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReposeFigures {
    /// Angle of repose [degrees].
    pub angle_deg: f64,
    /// Bulk density of the settled fill [kg/m³].
    pub bulk_density: f64,
    /// Particles in the heap or slope.
    pub particles: usize,
}

/// Figures of one wheel run (means over the window).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelFigures {
    /// Drawbar pull [N].
    pub drawbar_pull: f64,
    /// Gross traction [N].
    pub gross_traction: f64,
    /// Sinkage [m].
    pub sinkage: f64,
    /// Standard error of the drawbar pull within the run [N] (AR(1), `ar1_sem`).
    pub dbp_sem: f64,
    /// Standard error of the gross traction within the run [N].
    pub gte_sem: f64,
    /// Standard error of the sinkage within the run [m].
    pub sink_sem: f64,
    /// Particles in the bed.
    pub particles: usize,
}

/// Everything measured for one candidate and one seed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SeedFigures {
    /// The bed seed.
    pub seed: u64,
    /// The repose run, when a density or repose target is given.
    pub repose: Option<ReposeFigures>,
    /// One per wheel target, in the file's order.
    pub wheel: Vec<WheelFigures>,
}

/// Mean and standard error over seeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Standard error of the mean, s/√n (NaN for one value).
    pub sem: f64,
    /// Number of values.
    pub n: usize,
}

impl Stat {
    /// Of `x` (non-empty).
    pub fn of(x: &[f64]) -> Stat {
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        let sem = if n > 1 {
            (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64 / n as f64).sqrt()
        } else {
            f64::NAN
        };
        Stat { mean, sem, n }
    }
}

/// One target's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Miss {
    /// Short name (the table's column).
    pub name: String,
    /// The target.
    pub target: Target,
    /// Over the seeds.
    pub stat: Stat,
    /// |mean − value| / tolerance.
    pub miss: f64,
    /// Whether the pass/fail of this target is decided beyond 2 standard
    /// errors (false when |mean − value| lies within 2 sem of the tolerance).
    pub resolved: bool,
    /// Wheel targets: the within-run standard error of the mean over the
    /// seeds, combined as √(Σ sem²)/n (the noise of the run length alone,
    /// beside the seed spread of `stat.sem`); NaN for the other targets.
    pub run_sem: f64,
}

/// A candidate's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Score {
    /// Per target, in the file's order.
    pub misses: Vec<Miss>,
    /// Largest miss.
    pub score: f64,
    /// Every target within its tolerance (score ≤ 1).
    pub pass: bool,
}

/// Names of the targets in the file's order (the table's columns).
pub fn target_names(cfg: &Config) -> Vec<(String, Target)> {
    let mut out = Vec::new();
    if let Some(t) = cfg.bulk_density {
        out.push(("bulk_density".to_string(), t));
    }
    if let Some(t) = cfg.repose_angle {
        let p = cfg.repose.protocol.map(|p| p.name()).unwrap_or("?");
        out.push((format!("repose_{p}_deg"), t));
    }
    for w in &cfg.wheel_targets {
        // Slip in per cent, rounded to 1e-4 % so that 0.548 prints 54.8.
        let at = format!("s{}_b{}", (w.slip * 1e6).round() / 1e4, w.side_slip_deg);
        for (k, t) in [("dbp", w.drawbar_pull), ("gte", w.gross_traction), ("sink", w.sinkage)] {
            if let Some(t) = t {
                out.push((format!("{k}_{at}"), t));
            }
        }
    }
    out
}

/// Score one candidate's seeds against the file's targets.
pub fn score(cfg: &Config, seeds: &[SeedFigures]) -> Result<Score, String> {
    let mut values: Vec<Vec<f64>> = Vec::new();
    let mut run_sems: Vec<Vec<f64>> = Vec::new();
    let names = target_names(cfg);
    for (i, s) in seeds.iter().enumerate() {
        let mut v = Vec::new();
        let mut e = Vec::new();
        if cfg.bulk_density.is_some() || cfg.repose_angle.is_some() {
            let r = s.repose.ok_or_else(|| format!("calibrate: seed {} has no repose figures", s.seed))?;
            if cfg.bulk_density.is_some() {
                v.push(r.bulk_density);
                e.push(f64::NAN);
            }
            if cfg.repose_angle.is_some() {
                v.push(r.angle_deg);
                e.push(f64::NAN);
            }
        }
        if s.wheel.len() != cfg.wheel_targets.len() {
            return Err(format!(
                "calibrate: seed {} has {} wheel runs, expected {}",
                s.seed,
                s.wheel.len(),
                cfg.wheel_targets.len()
            ));
        }
        for (w, f) in cfg.wheel_targets.iter().zip(&s.wheel) {
            let responses = [
                (w.drawbar_pull, f.drawbar_pull, f.dbp_sem),
                (w.gross_traction, f.gross_traction, f.gte_sem),
                (w.sinkage, f.sinkage, f.sink_sem),
            ];
            for (t, x, se) in responses {
                if t.is_some() {
                    v.push(x);
                    e.push(se);
                }
            }
        }
        if i == 0 {
            values = vec![Vec::new(); v.len()];
            run_sems = vec![Vec::new(); v.len()];
        }
        for (k, (x, se)) in v.into_iter().zip(e).enumerate() {
            values[k].push(x);
            run_sems[k].push(se);
        }
    }
    if seeds.is_empty() {
        return Err("calibrate: no seeds to score".into());
    }
    let mut misses = Vec::new();
    for (((name, target), xs), es) in names.into_iter().zip(values).zip(run_sems) {
        let run_sem = (es.iter().map(|e| e * e).sum::<f64>()).sqrt() / es.len() as f64;
        let stat = Stat::of(&xs);
        let dev = (stat.mean - target.value).abs();
        let tol = target.tol();
        let miss = if dev.is_finite() { dev / tol } else { f64::INFINITY };
        let resolved = !stat.sem.is_finite() || (dev - tol).abs() > 2.0 * stat.sem;
        misses.push(Miss { name, target, stat, miss, resolved, run_sem });
    }
    let score = misses.iter().map(|m| m.miss).fold(0.0, f64::max);
    Ok(Score { pass: score <= 1.0, score, misses })
}

/// Index of the best (lowest-score, earliest on a tie) of `scores`.
pub fn best(scores: &[Score]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, s) in scores.iter().enumerate() {
        if best.is_none_or(|b| s.score < scores[b].score) {
            best = Some(i);
        }
    }
    best
}
