//! The table of everything tried: CSV (one row per candidate, machine
//! readable) and Markdown (for reading), the best candidate marked.

use super::score::target_names;
use super::{Outcome, Plan};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The note every output carries about the surrogate.
pub const SURROGATE_NOTE: &str = "rolling_friction_pp is a declared surrogate for particle shape, \
     not a Table 2 coefficient (Table 2 has 0 for particle-particle rolling friction)";

fn f(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

fn g(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "–".into()
    }
}

/// `x` to six significant digits, without float noise (52.8, not 52.800000000000004).
pub fn short(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let digits = (5 - x.abs().log10().floor() as i32).max(0) as usize;
    let t = format!("{x:.digits$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

fn size_name(c: &super::Candidate) -> &'static str {
    if c.size.is_mono() {
        "mono"
    } else {
        c.size.distribution.name()
    }
}

/// The CSV text: candidate choices, per target mean, sem and miss, score,
/// pass, best.
pub fn csv(plan: &Plan, out: &Outcome) -> String {
    let names = target_names(&plan.config);
    let mut s = String::from(
        "candidate,shape,spheres,radius_m,distance_r,radius_ratio,volume_ratio,mean_volume_ratio,size_distribution,size_spread,size_classes,rolling_friction_pp_surrogate,seeds",
    );
    for (n, _) in &names {
        let _ = write!(s, ",{n}_mean,{n}_sem,{n}_run_sem,{n}_target,{n}_tol,{n}_miss");
    }
    s.push_str(",score,pass,best\n");
    for (i, r) in out.rows.iter().enumerate() {
        let c = &r.candidate;
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            c.index,
            c.shape.name(),
            c.template.spheres,
            c.template.radius,
            c.template.distance,
            c.template.radius_ratio,
            c.volume_ratio,
            c.mean_volume_ratio,
            size_name(c),
            c.size.spread,
            if c.size.is_mono() { 1 } else { c.size.classes },
            c.rolling_friction_pp,
            r.seeds.iter().map(|s| s.seed.to_string()).collect::<Vec<_>>().join(" ")
        );
        for m in &r.score.misses {
            let (mean, sem, run) = (f(m.stat.mean), f(m.stat.sem), f(m.run_sem));
            let _ = write!(s, ",{mean},{sem},{run},{},{},{}", m.target.value, m.target.tol(), f(m.miss));
        }
        let _ = writeln!(s, ",{},{},{}", f(r.score.score), r.score.pass, out.best == Some(i));
    }
    s
}

/// The Markdown text: a header with the base material, protocol, seeds and
/// the score's definition, then one row per candidate.
pub fn markdown(plan: &Plan, out: &Outcome, command: &str) -> String {
    let names = target_names(&plan.config);
    let cfg = &plan.config;
    let mut s = String::from("# Calibration: everything tried\n\n");
    let _ = writeln!(s, "- command: `{command}`");
    let _ = writeln!(s, "- base material: {} (Table 2, unchanged except the searched surrogate)", cfg.material);
    let _ = writeln!(s, "- median sphere radius: {} m; seeds per candidate: {:?}", cfg.radius, cfg.seeds);
    if let Some(p) = cfg.repose.protocol {
        let _ = writeln!(s, "- repose protocol: {} (bulk density from the settled fill before release)", p.name());
    }
    if let Some(w) = &cfg.wheel {
        let _ = writeln!(
            s,
            "- wheel runs: bed {} x {} x {} m, rim speed {} m/s, {} s averaged over the last {} s",
            w.length, w.width, w.depth, w.rim_speed, w.time, w.window
        );
    }
    let _ = writeln!(
        s,
        "- score = max over targets of |mean - target| / tolerance (tolerance = max(tolerance, tolerance_rel x |target|)); \
         pass when score <= 1; mean ± standard error over the seeds; `?` marks a pass/fail within 2 standard errors; \
         wheel responses also give [the within-run standard error] (CSV: _run_sem)"
    );
    let _ = writeln!(s, "- note: {SURROGATE_NOTE}");
    let _ = writeln!(s, "- measurements: {} run, {} from the cache\n", out.made, out.cached);
    s.push_str("| # | shape | spheres | d [r] | last sphere [r] | V/V_sphere | size | spread | rolling_friction_pp (surrogate) |");
    for (n, t) in &names {
        let _ = write!(s, " {n} (target {} ± {}) |", short(t.value), short(t.tol()));
    }
    s.push_str(" score | pass |\n|");
    for _ in 0..(9 + names.len() + 2) {
        s.push_str("---|");
    }
    s.push('\n');
    for (i, r) in out.rows.iter().enumerate() {
        let c = &r.candidate;
        let best = if out.best == Some(i) { " **best**" } else { "" };
        let _ = write!(
            s,
            "| {}{best} | {} | {} | {:.4} | {} | {:.3} | {} | {} | {} |",
            c.index,
            c.shape.name(),
            c.template.spheres,
            c.template.distance,
            c.template.radius_ratio,
            c.mean_volume_ratio,
            size_name(c),
            c.size.spread,
            c.rolling_friction_pp
        );
        for m in &r.score.misses {
            let digits = if m.target.tol() < 0.1 { 4 } else { 1 };
            let q = if m.resolved { "" } else { " ?" };
            let run = if m.run_sem.is_finite() { format!(" [{}]", g(m.run_sem, digits)) } else { String::new() };
            let _ = write!(s, " {} ± {}{run} ({:.2}){q} |", g(m.stat.mean, digits), g(m.stat.sem, digits), m.miss);
        }
        let _ = writeln!(s, " {:.2} | {} |", r.score.score, if r.score.pass { "yes" } else { "no" });
    }
    s
}

/// Write `calibration.csv` and `calibration.md` into `dir`; returns their paths.
pub fn write(plan: &Plan, out: &Outcome, dir: &Path, command: &str) -> Result<(PathBuf, PathBuf), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("calibrate: --out {}: {e}", dir.display()))?;
    let (c, m) = (dir.join("calibration.csv"), dir.join("calibration.md"));
    crate::io::container::write_atomic(&c, csv(plan, out).as_bytes())?;
    crate::io::container::write_atomic(&m, markdown(plan, out, command).as_bytes())?;
    Ok((c, m))
}
