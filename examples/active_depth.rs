//! How deep the wheel disturbs the bed, and what freezing the soil below a
//! depth (`dem.active_depth`) costs in accuracy and buys in time.
//!
//!     cargo run --release --example active_depth              # about 10 minutes on 2 idle cores
//!     cargo run --release --example active_depth -- --quick   # shorter runs, noisier means
//!     cargo run --release --example active_depth -- --t-end 6 --window 5   # the README's table
//!
//! Scene: the paper's wheel and load at 21.6 % slip, side slip 0, rim speed
//! 0.3 m/s, in a 2.4 × 0.3 × 0.40 m bed of two-sphere clumps of 15 mm spheres
//! (material 1311), active zone 2.5 wheel radii, DEM step 0.2 of the Rayleigh
//! step. First the whole depth is active; the bodies' displacement over the
//! run, by their starting depth, says how deep the wheel reaches. Then the
//! same run with the soil frozen below each depth of the table.
//!
//! Cost: wall seconds, and the process's CPU seconds (user + system, all
//! threads), which shared cores disturb less than wall time.
//!
//! Means over the window with standard errors from the lag-1 autocorrelation
//! of the communication-step series (`scene::run::ar1_sem`).

use clap::Parser;
use wheelsoil::bed::{self, BedSpec, TemplateSpec};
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
    /// Bed depth [m].
    #[arg(long, default_value_t = 0.40)]
    bed_depth: f64,
    /// Bed cache folder (default: the user's cache).
    #[arg(long)]
    cache: Option<std::path::PathBuf>,
}

fn main() -> Result<(), String> {
    let a = Args::parse();
    let (t_end, window): (f64, f64) = if a.quick { (1.5, 1.0) } else { (3.0, 2.0) };
    let (t_end, window) = (a.t_end.unwrap_or(t_end), a.window.unwrap_or(window));
    let cache = a.cache.clone().unwrap_or_else(bed::default_cache_dir);
    let spec = BedSpec {
        length: 2.4,
        width: 0.3,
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
    eprintln!("bed: making or loading {} x {} x {} m ...", spec.length, spec.width, spec.depth);
    let (b, _) = bed::load_or_make(&spec, &cache, &mut |_, _| {})?;
    println!("bed: {} particles", b.bodies.len());

    // 1. Whole depth active; displacement by starting depth along the track.
    let material = Material::resolve(&spec.material)?;
    let bodies: Vec<_> = b.bodies.iter().map(|x| (x.template, x.position(), x.rotation())).collect();
    let bin = Bin { length: spec.length, width: spec.width, depth: spec.depth };
    let mut scene = WheelScene::new(cfg.clone(), material, b.templates.clone(), &bodies, bin)?;
    let start = scene.body_positions();
    let h: f64 = 0.01;
    for _ in 0..(t_end / h).round() as usize {
        scene.advance(h, &inp).map_err(|e| e.message)?;
    }
    let end = scene.body_positions();
    let x_end = scene.outputs().x;
    // Bodies that started between the wheel's start and end positions, under its width.
    let (xa, xb) = (cfg.x0, x_end);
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
    println!(
        "scene: wheel D = {} m, W = {} N, slip {slip}, rim speed {vc} m/s, bed {} x {} x {} m of 15 mm clumps, {t_end} s run, mean over the last {window} s",
        cfg.diameter, cfg.load, spec.length, spec.width, spec.depth
    );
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

    // 2. The knob: frozen below each depth, against the whole depth.
    println!();
    println!(
        "{:<18} {:>8} {:>9} {:>7} {:>8} {:>7} {:>9} {:>7} {:>8} {:>8} {:>8} {:>8}",
        "active depth",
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
    let mut base: Option<(SteadyResult, f64)> = None;
    let mut rows: Vec<(String, f64)> =
        vec![("full (0.40 m)".replace("0.40", &format!("{:.2}", spec.depth)), f64::INFINITY)];
    rows.extend(a.depths.iter().map(|&d| (format!("{d} r ({:.3} m)", d * r), d)));
    for (name, d) in rows {
        let mut c = cfg.clone();
        c.active_depth = d;
        let cpu0 = cpu_seconds();
        let res = steady_run(&b, c, inp, t_end, window, h)?;
        let cpu = cpu_seconds() - cpu0;
        let m = &res.mean;
        let sp = base.as_ref().map(|b0| b0.1 / cpu).unwrap_or(1.0);
        println!(
            "{:<18} {:>8.0} {:>9.1} {:>7.1} {:>8.1} {:>7.1} {:>9.1} {:>7.2} {:>8.1} {:>8.1} {:>8.1} {:>8.2}",
            name,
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
            sp
        );
        let t = &res.stages;
        let us = |d: std::time::Duration| 1e6 * d.as_secs_f64() / t.steps.max(1) as f64;
        println!(
            "{:<18} stages, us/step: neighbours {:.0} ({} builds), pairs {:.0}, geometry {:.0}, gather {:.0}, integrate {:.0}",
            "",
            us(t.neighbors),
            t.rebuilds,
            us(t.pair_forces),
            us(t.geometry),
            us(t.gather),
            us(t.integrate)
        );
        if let Some((b0, _)) = &base {
            let z = |x: f64, x0: f64, s: f64, s0: f64| (x - x0) / (s * s + s0 * s0).sqrt().max(1e-12);
            println!(
                "{:<18} {:>8} {:>9.1} {:>7} {:>8.1} {:>7} {:>9.1}   (differences from full depth in standard errors)",
                "",
                "",
                z(m.drawbar_pull, b0.mean.drawbar_pull, res.dbp_sem, b0.dbp_sem),
                "",
                z(m.gross_traction, b0.mean.gross_traction, res.gte_sem, b0.gte_sem),
                "",
                z(m.sinkage, b0.mean.sinkage, res.sink_sem, b0.sink_sem)
            );
        } else {
            base = Some((res, cpu));
        }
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
