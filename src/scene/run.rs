//! Steady-state runs of the wheel scene: drive a wheel at fixed inputs, average
//! the outputs over a window at the end, and time it. Used by the examples
//! that measure what each speed knob costs in accuracy.

use super::wheel::{Bin, Inputs, Outputs, SceneConfig, WheelScene};
use crate::bed::Bed;
use crate::dem::Material;
use std::time::Instant;

/// Means (and the spread of the drawbar pull) over the averaging window.
#[derive(Debug, Clone, Copy, Default)]
pub struct SteadyResult {
    /// Mean outputs over the window (counts as means too).
    pub mean: Outputs,
    /// Standard deviation of the drawbar pull over the window's samples.
    pub dbp_std: f64,
    /// Standard error of the mean drawbar pull, with the samples' lag-1
    /// autocorrelation taken into account.
    pub dbp_sem: f64,
    /// Standard error of the mean gross traction (as `dbp_sem`).
    pub gte_sem: f64,
    /// Standard error of the mean sinkage (as `dbp_sem`).
    pub sink_sem: f64,
    /// Samples in the window.
    pub samples: usize,
    /// Wall-clock seconds of the whole run (bed loading not included).
    pub wall: f64,
    /// Simulated seconds.
    pub sim: f64,
    /// Particles in the bed.
    pub particles: usize,
    /// Mean number of active particles over the run.
    pub active_mean: f64,
    /// DEM step.
    pub dt: f64,
    /// The DEM's stage timers over the whole run.
    pub stages: crate::dem::StageTimers,
}

/// Run `bed` with `cfg` at `inp` for `t_end` simulated seconds in communication
/// steps of `h`, averaging over the last `window` seconds.
pub fn steady_run(
    bed: &Bed,
    cfg: SceneConfig,
    inp: Inputs,
    t_end: f64,
    window: f64,
    h: f64,
) -> Result<SteadyResult, String> {
    let material = Material::resolve(&bed.spec.material)?;
    let bodies: Vec<_> = bed.bodies.iter().map(|b| (b.template, b.position(), b.rotation())).collect();
    let bin = Bin { length: bed.spec.length, width: bed.spec.width, depth: bed.spec.depth };
    let mut scene = WheelScene::new(cfg, material, bed.templates.clone(), &bodies, bin)?;
    let t0 = Instant::now();
    let n = (t_end / h).round() as usize;
    let mut win: Vec<Outputs> = Vec::new();
    let mut active = 0.0;
    for k in 0..n {
        let o = scene.advance(h, &inp).map_err(|e| e.message)?;
        active += o.active as f64;
        if (k + 1) as f64 * h > t_end - window + 1e-9 {
            win.push(o);
        }
    }
    let m = win.len().max(1) as f64;
    let mut mean = Outputs::default();
    for o in &win {
        for k in 0..3 {
            mean.force[k] += o.force[k] / m;
            mean.moment[k] += o.moment[k] / m;
        }
        mean.drawbar_pull += o.drawbar_pull / m;
        mean.side_force += o.side_force / m;
        mean.sinkage += o.sinkage / m;
        mean.slip += o.slip / m;
        mean.omega += o.omega / m;
        mean.v_travel += o.v_travel / m;
        mean.gross_traction += o.gross_traction / m;
        mean.gross_traction_eq16 += o.gross_traction_eq16 / m;
        mean.entry_angle += o.entry_angle / m;
        mean.exit_angle += o.exit_angle / m;
        mean.kinetic_energy += o.kinetic_energy / m;
        mean.max_overlap_ratio = mean.max_overlap_ratio.max(o.max_overlap_ratio);
        mean.z += o.z / m;
        mean.x += o.x / m;
    }
    mean.contacts = (win.iter().map(|o| o.contacts).sum::<usize>() as f64 / m).round() as usize;
    mean.active = (win.iter().map(|o| o.active).sum::<usize>() as f64 / m).round() as usize;
    let series = |f: fn(&Outputs) -> f64| win.iter().map(f).collect::<Vec<f64>>();
    let dbp = series(|o| o.drawbar_pull);
    Ok(SteadyResult {
        mean,
        dbp_std: std_dev(&dbp),
        dbp_sem: ar1_sem(&dbp),
        gte_sem: ar1_sem(&series(|o| o.gross_traction)),
        sink_sem: ar1_sem(&series(|o| o.sinkage)),
        samples: win.len(),
        wall: t0.elapsed().as_secs_f64(),
        sim: n as f64 * h,
        particles: bodies.len(),
        active_mean: active / n.max(1) as f64,
        dt: scene.dt(),
        stages: *scene.world().timers(),
    })
}

fn std_dev(x: &[f64]) -> f64 {
    let m = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / m;
    (x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / m).sqrt()
}

/// Standard error of the mean of a correlated series: the variance over an
/// effective sample count m (1 − ρ)/(1 + ρ), ρ the lag-1 autocorrelation
/// (an AR(1) model; ρ clamped to [0, 0.99], so a series that is nearly
/// constant over the window still gets a finite, conservative error).
pub fn ar1_sem(x: &[f64]) -> f64 {
    let m = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / m;
    let d: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let var = d.iter().map(|v| v * v).sum::<f64>() / m;
    let rho = if d.len() > 2 && var > 0.0 {
        (d.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (m - 1.0) / var).clamp(0.0, 0.99)
    } else {
        0.0
    };
    let n_eff = m * (1.0 - rho) / (1.0 + rho);
    (var / n_eff.max(1.0)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::ar1_sem;
    use crate::test_rng::Lcg;

    /// On an AR(1) series with known ρ, the standard error of the mean is
    /// σ_x sqrt((1 + ρ)/(m (1 − ρ))) for long series; the naive σ/√m is
    /// too small by sqrt((1 + ρ)/(1 − ρ)) = 3 at ρ = 0.8.
    #[test]
    fn ar1_sem_matches_the_analytic_error_of_an_ar1_mean() {
        let (rho, m) = (0.8, 20_000usize);
        let mut rng = Lcg(7);
        let mut x = 0.0;
        let mut xs = Vec::with_capacity(m);
        for _ in 0..m {
            // A Gaussian-like innovation of unit variance: a sum of 12 uniforms.
            let e: f64 = (0..12).map(|_| rng.next()).sum::<f64>() - 6.0;
            x = rho * x + e;
            xs.push(x);
        }
        let sigma_x = (1.0 / (1.0 - rho * rho)).sqrt();
        let expect = sigma_x * ((1.0 + rho) / (m as f64 * (1.0 - rho))).sqrt();
        let got = ar1_sem(&xs);
        assert!((got / expect - 1.0).abs() < 0.1, "sem {got} against analytic {expect}");
        let naive = sigma_x / (m as f64).sqrt();
        assert!(got > 2.5 * naive);
    }
}
