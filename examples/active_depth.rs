//! How deep the wheel disturbs the bed, and what freezing soil costs in
//! accuracy and buys in time: below a depth (`dem.active_depth`), behind the
//! wheel (`dem.active_behind`) and beyond a smaller zone (`dem.active_zone`).
//!
//!     cargo run --release --example active_depth              # about 10 minutes on 2 idle cores
//!     cargo run --release --example active_depth -- --quick   # shorter runs, noisier means
//!     cargo run --release --example active_depth -- --t-end 6 --window 5   # the README's first table
//!     cargo run --release --example active_depth -- --bed-depth 0.6 --t-end 6 --window 5 \
//!         --seeds 1,2,3 --depths 1.5,1.25 --variant 2.5:1:- --variant 1.5:1:1.25   # the paper's depth
//!
//! Scene: the paper's wheel and load at 21.6 % slip, side slip 0, rim speed
//! 0.3 m/s, in a 2.4 × 0.3 × 0.40 m bed (`--bed-depth`, `--bed-width`) of
//! two-sphere clumps of 15 mm spheres (material 1311), active zone 2.5 wheel
//! radii, DEM step 0.2 of the Rayleigh step. First the whole depth is active;
//! the bodies' displacement over the run, by their starting depth, says how
//! deep the wheel reaches. Then the same run with the soil frozen below each
//! depth of `--depths`, and each `--variant` (zone:behind:depth in wheel
//! radii, `-` for the default: 2.5, as far as the zone, the full depth).
//!
//! With several `--seeds` (one bed each) every variant runs on every bed and
//! its difference from the baseline is taken bed by bed (paired), so the
//! bed-to-bed scatter, which both runs share, drops out of the comparison.
//!
//! Cost: wall seconds, and the process's CPU seconds (user + system, all
//! threads), which shared cores disturb less than wall time.
//!
//! Means over the window with standard errors from the lag-1 autocorrelation
//! of the communication-step series (`scene::run::ar1_sem`).

use clap::Parser;
use wheelsoil::bed::{self, Bed, BedSpec, TemplateSpec};
use wheelsoil::dem::Material;
use wheelsoil::scene::run::{steady_run, SteadyResult};
use wheelsoil::scene::wheel::{Bin, Inputs, SceneConfig, WheelScene};

#[derive(Parser)]
struct Args {
    /// Shorter runs (1.5 s averaged over 1 s instead of 3 s over 2 s).
    #[arg(long)]
    quick: bool,
    /// Run length [s] (overrides --quick).
    #[arg(long)]
    t_end: Option<f64>,
    /// Averaging window at the end of the run [s].
    #[arg(long)]
    window: Option<f64>,
    /// Frozen-below depths to try, in wheel radii.
    #[arg(long, value_delimiter = ',', default_values_t = [1.0, 0.75, 0.5])]
    depths: Vec<f64>,
    /// Further variants, each `zone:behind:depth` in wheel radii (`-`: the
    /// default: zone 2.5, behind as far as the zone, the full depth).
    #[arg(long)]
    variant: Vec<String>,
    /// Bed depth [m].
    #[arg(long, default_value_t = 0.40)]
    bed_depth: f64,
    /// Bed width [m].
    #[arg(long, default_value_t = 0.3)]
    bed_width: f64,
    /// Bed seeds: one bed each; every variant runs on every bed.
    #[arg(long, value_delimiter = ',', default_values_t = [1u64])]
    seeds: Vec<u64>,
    /// Skip the displacement-by-depth run (it costs one extra baseline run).
    #[arg(long)]
    no_displacement: bool,
    /// Bed cache folder (default: the user's cache).
    #[arg(long)]
    cache: Option<std::path::PathBuf>,
}

/// One way of freezing soil: (zone, behind, depth) in wheel radii, infinite
/// where not frozen.
#[derive(Clone, Copy)]
struct Variant {
    zone: f64,
    behind: f64,
    depth: f64,
}

impl Variant {
    fn parse(s: &str) -> Result<Variant, String> {
        let parts: Vec<&str> = s.split(':').collect();
        if parts.len() != 3 {
            return Err(format!("--variant {s}: expected zone:behind:depth, e.g. 2.5:1:- or 1.5:1:1.25"));
        }
        let field = |k: usize, name: &str, default: f64| -> Result<f64, String> {
            match parts[k] {
                "-" => Ok(default),
                t => match t.parse::<f64>() {
                    Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
                    _ => Err(format!("--variant {s}: {name} = {t} must be a positive number of wheel radii or -")),
                },
            }
        };
        Ok(Variant {
            zone: field(0, "zone", 2.5)?,
            behind: field(1, "behind", f64::INFINITY)?,
            depth: field(2, "depth", f64::INFINITY)?,
        })
    }

    fn name(&self, r: f64) -> String {
        let mut parts = Vec::new();
        if self.zone != 2.5 {
            parts.push(format!("zone {} r", self.zone));
        }
        if self.behind < self.zone {
            parts.push(format!("behind {} r", self.behind));
        }
        if self.depth.is_finite() {
            parts.push(format!("depth {} r ({:.3} m)", self.depth, self.depth * r));
        }
        if parts.is_empty() {
            "baseline".into()
        } else {
            parts.join(", ")
        }
    }
}

/// A run's mean and standard error of drawbar pull, gross traction, sinkage.
type Triple = [(f64, f64); 3];

fn triple(res: &SteadyResult) -> Triple {
    let m = &res.mean;
    [(m.drawbar_pull, res.dbp_sem), (m.gross_traction, res.gte_sem), (1e3 * m.sinkage, 1e3 * res.sink_sem)]
}

/// Mean of per-bed values with its standard error: the larger of the one
/// from the runs' own errors and, with three beds or more, the one from the
/// scatter between beds.
fn combine(v: &[(f64, f64)]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().map(|x| x.0).sum::<f64>() / n;
    let own = v.iter().map(|x| x.1 * x.1).sum::<f64>().sqrt() / n;
    let scatter =
        if v.len() >= 3 { (v.iter().map(|x| (x.0 - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt() } else { 0.0 };
    (mean, own.max(scatter))
}

fn main() -> Result<(), String> {
    let a = Args::parse();
    let (t_end, window): (f64, f64) = if a.quick { (1.5, 1.0) } else { (3.0, 2.0) };
    let (t_end, window) = (a.t_end.unwrap_or(t_end), a.window.unwrap_or(window));
    if a.seeds.is_empty() {
        return Err("--seeds: at least one bed seed is needed".into());
    }
    let cache = a.cache.clone().unwrap_or_else(bed::default_cache_dir);
    let spec0 = BedSpec {
        length: 2.4,
        width: a.bed_width,
        depth: a.bed_depth,
        blocks: 8,
        template: TemplateSpec { radius: 0.015, ..TemplateSpec::default() },
        ..BedSpec::paper()
    };
    let mut cfg = SceneConfig::paper();
    cfg.settle_time = 0.3;
    cfg.ramp_time = 0.2;
    cfg.x0 = 0.5;
    let r = cfg.diameter / 2.0;
    let (vc, slip) = (0.3, 0.216);
    let inp = Inputs { v_travel: vc * (1.0 - slip), omega: vc / r, beta: 0.0, z: 0.0 };
    let mut variants = vec![Variant { zone: 2.5, behind: f64::INFINITY, depth: f64::INFINITY }];
    variants.extend(a.depths.iter().map(|&d| Variant { zone: 2.5, behind: f64::INFINITY, depth: d }));
    for v in &a.variant {
        variants.push(Variant::parse(v)?);
    }
    println!(
        "scene: wheel D = {} m, W = {} N, slip {slip}, rim speed {vc} m/s, bed {} x {} x {} m of 15 mm clumps, {t_end} s run, mean over the last {window} s, beds of seeds {:?}",
        cfg.diameter, cfg.load, spec0.length, spec0.width, spec0.depth, a.seeds
    );
    // results[variant][bed]: (DBP, GTE, sinkage) with errors, active mean, cpu seconds.
    let mut results: Vec<Vec<(Triple, f64, f64)>> = vec![Vec::new(); variants.len()];
    for (bi, &seed) in a.seeds.iter().enumerate() {
        let spec = BedSpec { seed, ..spec0.clone() };
        eprintln!("bed: making or loading {} x {} x {} m, seed {seed} ...", spec.length, spec.width, spec.depth);
        let (b, _) = bed::load_or_make(&spec, &cache, &mut |_, _| {})?;
        println!("bed of seed {seed}: {} particles", b.bodies.len());
        if bi == 0 && !a.no_displacement {
            displacement(&b, &cfg, &inp, t_end)?;
        }
        println!();
        println!(
            "{:<34} {:>8} {:>9} {:>7} {:>8} {:>7} {:>9} {:>7} {:>8} {:>8} {:>8} {:>8}",
            format!("seed {seed}: variant"),
            "active",
            "DBP[N]",
            "±sem",
            "GTE[N]",
            "±sem",
            "sink[mm]",
            "±sem",
            "Fz[N]",
            "wall[s]",
            "cpu[s]",
            "cpu gain"
        );
        for (vi, v) in variants.iter().enumerate() {
            let mut c = cfg.clone();
            c.active_zone = v.zone;
            c.active_behind = v.behind;
            c.active_depth = v.depth;
            let cpu0 = cpu_seconds();
            let res = steady_run(&b, c, inp, t_end, window, 0.01)?;
            let cpu = cpu_seconds() - cpu0;
            let m = &res.mean;
            let base_cpu = results[0].get(bi).map(|x| x.2).unwrap_or(cpu);
            println!(
                "{:<34} {:>8.0} {:>9.1} {:>7.1} {:>8.1} {:>7.1} {:>9.1} {:>7.2} {:>8.1} {:>8.1} {:>8.1} {:>8.2}",
                v.name(r),
                res.active_mean,
                m.drawbar_pull,
                res.dbp_sem,
                m.gross_traction,
                res.gte_sem,
                1e3 * m.sinkage,
                1e3 * res.sink_sem,
                m.force[2],
                res.wall,
                cpu,
                base_cpu / cpu
            );
            println!("{:<34} stages, us/step: {}", "", res.stages.per_step_line());
            results[vi].push((triple(&res), res.active_mean, cpu));
        }
    }
    // Over all beds: each variant's mean, and its difference from the
    // baseline taken bed by bed.
    println!();
    println!(
        "over {} bed(s): mean ± standard error; Δ = the variant minus the baseline on the same bed, paired over beds (in standard errors in brackets)",
        a.seeds.len()
    );
    println!(
        "| variant | active | DBP [N] | GTE [N] | sinkage [mm] | Δ DBP [N] | Δ GTE [N] | Δ sinkage [mm] | cpu [s] | cpu gain |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    let nb = a.seeds.len() as f64;
    let base = &results[0];
    let base_cpu = base.iter().map(|x| x.2).sum::<f64>();
    for (vi, v) in variants.iter().enumerate() {
        let rs = &results[vi];
        let cell = |k: usize| {
            let (m, e) = combine(&rs.iter().map(|x| x.0[k]).collect::<Vec<_>>());
            format!("{m:.1} ± {e:.1}")
        };
        let delta = |k: usize| {
            if vi == 0 {
                return "–".to_string();
            }
            let d: Vec<(f64, f64)> = rs
                .iter()
                .zip(base)
                .map(|(x, b)| (x.0[k].0 - b.0[k].0, (x.0[k].1.powi(2) + b.0[k].1.powi(2)).sqrt()))
                .collect();
            let (m, e) = combine(&d);
            format!("{m:+.1} ± {e:.1} ({:+.1})", m / e.max(1e-12))
        };
        let active = rs.iter().map(|x| x.1).sum::<f64>() / nb;
        let cpu = rs.iter().map(|x| x.2).sum::<f64>();
        println!(
            "| {} | {:.0} | {} | {} | {} | {} | {} | {} | {:.1} | {:.2} |",
            v.name(r),
            active,
            cell(0),
            cell(1),
            cell(2),
            delta(0),
            delta(1),
            delta(2),
            cpu / nb,
            base_cpu / cpu
        );
    }
    Ok(())
}

/// Run the whole depth once and print how far the bodies under the track
/// moved over the run, by their starting depth.
fn displacement(b: &Bed, cfg: &SceneConfig, inp: &Inputs, t_end: f64) -> Result<(), String> {
    let spec = &b.spec;
    let material = Material::resolve(&spec.material)?;
    let bodies: Vec<_> = b.bodies.iter().map(|x| (x.template, x.position(), x.rotation())).collect();
    let bin = Bin { length: spec.length, width: spec.width, depth: spec.depth };
    let mut scene = WheelScene::new(cfg.clone(), material, b.templates.clone(), &bodies, bin)?;
    let start = scene.body_positions();
    let h: f64 = 0.01;
    for _ in 0..(t_end / h).round() as usize {
        scene.advance(h, inp).map_err(|e| e.message)?;
    }
    let end = scene.body_positions();
    let x_end = scene.outputs().x;
    // Bodies that started between the wheel's start and end positions, under its width.
    let (xa, xb) = (cfg.x0, x_end);
    let r = cfg.diameter / 2.0;
    let layer = 0.02;
    let layers = (spec.depth / layer).ceil() as usize;
    let mut sum = vec![0.0; layers];
    let mut count = vec![0usize; layers];
    for (p0, p1) in start.iter().zip(&end) {
        if p0.x < xa || p0.x > xb || p0.y.abs() > cfg.width / 2.0 {
            continue;
        }
        let k = ((-p0.z / layer).floor().max(0.0) as usize).min(layers - 1);
        sum[k] += (p1 - p0).norm();
        count[k] += 1;
    }
    println!("displacement over the run of the bodies under the track (x {xa:.2} … {xb:.2} m, |y| < wheel width / 2), by starting depth:");
    println!("{:>12} {:>8} {:>8} {:>14}", "depth [m]", "[r]", "bodies", "mean |dx| [mm]");
    for k in 0..layers {
        if count[k] == 0 {
            continue;
        }
        let z0 = k as f64 * layer;
        println!(
            "{:>5.2}–{:<5.2} {:>8.2} {:>8} {:>14.2}",
            z0,
            z0 + layer,
            (z0 + 0.5 * layer) / r,
            count[k],
            1e3 * sum[k] / count[k] as f64
        );
    }
    Ok(())
}

/// User + system CPU seconds of this process so far (all threads).
fn cpu_seconds() -> f64 {
    // SAFETY: getrusage writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let t = |v: libc::timeval| v.tv_sec as f64 + 1e-6 * v.tv_usec as f64;
    t(u.ru_utime) + t(u.ru_stime)
}
