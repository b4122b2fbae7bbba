//! The paper's scene (section 4): the 53.49 cm wheel at 980 N in the paper's
//! bed (3.015 × 0.48 × 0.60 m, 9.5 mm two-sphere clumps, five blocks) at
//! 21.6 % slip, side slip 0° and 12°, materials 1311 and 1111, compared with
//! the Bekker/Janosi model (Table 4) and the Wong–Reece sanity ranges.
//!
//!     cargo run --release --example paper_scene                       # the paper's speed: hours on 2 cores
//!     cargo run --release --example paper_scene -- --vc 0.3 --time 2.5 --window 1.0
//!
//! `--vc` is the rim speed (the paper: 0.0976 m/s; the paper averages after 7 s
//! of travel). Faster rim speeds reach a steady state in less simulated time.

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::Instant;
use wheelsoil::bed::{self, BedSpec};
use wheelsoil::scene::run::ar1_sem;
use wheelsoil::scene::wheel::{Bin, Inputs, Outputs, SceneConfig, WheelScene};
use wheelsoil::soil::bekker::{evaluate_load, BekkerParams, Wheel};

#[derive(Parser)]
struct Args {
    /// Rim speed omega·r [m/s].
    #[arg(long, default_value_t = 0.0976)]
    vc: f64,
    /// Simulated time [s] (start-up included).
    #[arg(long, default_value_t = 8.0)]
    time: f64,
    /// Averaging window at the end [s].
    #[arg(long, default_value_t = 1.0)]
    window: f64,
    /// Slip ratio.
    #[arg(long, default_value_t = 0.216)]
    slip: f64,
    /// Materials.
    #[arg(long, value_delimiter = ',', default_value = "1311,1111")]
    materials: Vec<String>,
    /// Side slips [deg].
    #[arg(long, value_delimiter = ',', default_value = "0,12")]
    betas: Vec<f64>,
    /// Sphere radius [m] (the paper: 9.5 mm).
    #[arg(long, default_value_t = 0.0095)]
    radius: f64,
    /// Active-zone half-size in wheel radii (0: the whole bed is active).
    #[arg(long, default_value_t = 2.5)]
    zone: f64,
    /// Active depth below the surface in wheel radii (0: the full depth is active).
    #[arg(long, default_value_t = 0.0)]
    active_depth: f64,
    /// How far the active zone reaches behind the wheel, in wheel radii (0: as far as `--zone`).
    #[arg(long, default_value_t = 0.0)]
    behind: f64,
    /// Bed cache folder.
    #[arg(long)]
    cache: Option<std::path::PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

fn main() -> Result<(), String> {
    let a = Args::parse();
    let cache = a.cache.clone().unwrap_or_else(bed::default_cache_dir);
    let mut rows = Vec::new();
    for mat in &a.materials {
        let mut spec = BedSpec::paper();
        spec.material = mat.clone();
        spec.template.radius = a.radius;
        let t0 = Instant::now();
        let (b, outcome) = bed::load_or_make(&spec, &cache, &mut |stage, f| {
            eprint!("\rbed {mat}: {stage} {:.0} %   ", 100.0 * f);
        })?;
        eprintln!("\rbed {mat}: {} particles, {:?}, {:.1} s", b.bodies.len(), outcome, t0.elapsed().as_secs_f64());
        for &beta_deg in &a.betas {
            let beta = beta_deg.to_radians();
            let mut cfg = SceneConfig::paper();
            cfg.x0 = 0.5;
            cfg.threads = a.threads;
            cfg.active_zone = if a.zone > 0.0 { a.zone } else { f64::INFINITY };
            cfg.active_depth = if a.active_depth > 0.0 { a.active_depth } else { f64::INFINITY };
            cfg.active_behind = if a.behind > 0.0 { a.behind } else { f64::INFINITY };
            let r = cfg.diameter / 2.0;
            let inp = Inputs { v_travel: a.vc * (1.0 - a.slip) / beta.cos(), omega: a.vc / r, beta, z: 0.0 };
            let material = wheelsoil::dem::Material::resolve(mat)?;
            let bodies: Vec<_> = b.bodies.iter().map(|x| (x.template, x.position(), x.rotation())).collect();
            let bin = Bin { length: spec.length, width: spec.width, depth: spec.depth };
            let mut scene = WheelScene::new(cfg.clone(), material, b.templates.clone(), &bodies, bin)?;
            let h = 0.01;
            let n = (a.time / h).round() as usize;
            let pb = if std::io::stderr().is_terminal() { ProgressBar::new(n as u64) } else { ProgressBar::hidden() };
            pb.set_style(ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} steps, eta {eta}").unwrap());
            pb.set_message(format!("{mat} beta {beta_deg}°"));
            let t1 = Instant::now();
            let mut win: Vec<Outputs> = Vec::new();
            for k in 0..n {
                let o = scene.advance(h, &inp).map_err(|e| e.message)?;
                if (k + 1) as f64 * h > a.time - a.window + 1e-9 {
                    win.push(o);
                }
                pb.inc(1);
                if !std::io::stderr().is_terminal() && k % 100 == 99 {
                    eprintln!(
                        "{mat} beta {beta_deg}: t = {:.2} s, wall {:.0} s, Fz {:.0} N, DBP {:.0} N",
                        (k + 1) as f64 * h,
                        t1.elapsed().as_secs_f64(),
                        o.force[2],
                        o.drawbar_pull
                    );
                }
            }
            pb.finish_and_clear();
            let wall = t1.elapsed().as_secs_f64();
            let t = scene.world().timers();
            eprintln!(
                "{mat} beta {beta_deg}: stages, us/step: {}; {:.0} us/step in all, {} steps",
                t.per_step_line(),
                1e6 * wall / t.steps.max(1) as f64,
                t.steps
            );
            let live = scene.world_mut().live_chunk_counts();
            let list = scene.world().neighbor_list();
            let ps = scene.world().particles();
            let active_spheres = ps.s_active.iter().filter(|&&a| a).count();
            eprintln!(
                "{mat} beta {beta_deg}: at the end {} active spheres of {}, {} listed pairs, {} touching; \
                 chunks handed out: bodies {} of {}, pair rows {} of {}",
                active_spheres,
                ps.n_spheres(),
                list.pair_i.len(),
                list.hist.iter().filter(|h| h.touching).count(),
                live.bodies.0,
                live.bodies.1,
                live.rows.0,
                live.rows.1
            );
            let m = win.len() as f64;
            let mean = |f: &dyn Fn(&Outputs) -> f64| win.iter().map(f).sum::<f64>() / m;
            let row = [
                mean(&|o| o.force[0]),
                mean(&|o| o.force[1]),
                mean(&|o| o.force[2]),
                mean(&|o| o.moment[0]),
                mean(&|o| o.moment[1]),
                mean(&|o| o.moment[2]),
                mean(&|o| o.drawbar_pull),
                mean(&|o| o.side_force),
                mean(&|o| o.sinkage),
                mean(&|o| o.gross_traction),
                mean(&|o| o.active as f64),
            ];
            let series = |f: &dyn Fn(&Outputs) -> f64| win.iter().map(f).collect::<Vec<f64>>();
            let sem = [
                ar1_sem(&series(&|o| o.drawbar_pull)),
                ar1_sem(&series(&|o| o.gross_traction)),
                ar1_sem(&series(&|o| o.sinkage)),
            ];
            let p = BekkerParams::preset(mat)?;
            let bj = evaluate_load(&p, &Wheel { radius: r, width: cfg.width }, cfg.load, a.slip, beta)?;
            rows.push((mat.clone(), beta_deg, row, wall, sem, b.bodies.len(), bj));
        }
    }
    println!(
        "paper scene: slip {}, rim speed {} m/s, {} s simulated, mean over the last {} s, spheres {} mm, active zone {}, behind {}, active depth {}",
        a.slip,
        a.vc,
        a.time,
        a.window,
        1000.0 * a.radius,
        if a.zone > 0.0 { format!("{} r", a.zone) } else { "off".into() },
        if a.behind > 0.0 { format!("{} r", a.behind) } else { "as the zone".into() },
        if a.active_depth > 0.0 { format!("{} r", a.active_depth) } else { "full".into() }
    );
    println!(
        "{:>5} {:>5} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9}",
        "mat", "beta", "Fx", "Fy", "Fz", "Mx", "My", "Mz", "DBP", "Fside", "sink[mm]", "GTE", "active", "wall[s]"
    );
    for (mat, beta, r, wall, _, _, _) in &rows {
        println!("{:>5} {:>5} {:>8.1} {:>8.1} {:>8.1} {:>8.2} {:>8.2} {:>8.2} {:>8.1} {:>8.1} {:>8.1} {:>8.1} {:>8.0} {:>9.0}",
                 mat, beta, r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], 1000.0 * r[8], r[9], r[10], wall);
    }
    println!("standard errors of the means (lag-1 autocorrelation corrected), and the cost:");
    for (mat, beta, _, wall, sem, _, _) in &rows {
        println!(
            "{:>5} {:>5} ±DBP {:>6.1} ±GTE {:>6.1} ±sink[mm] {:>5.2} wall/sim {:>7.1}",
            mat,
            beta,
            sem[0],
            sem[1],
            1000.0 * sem[2],
            wall / a.time
        );
    }
    println!("Bekker/Janosi (Table 4) at the same slip and side slip:");
    for (mat, beta, _, _, _, _, bj) in &rows {
        println!(
            "{:>5} {:>5} DBP {:>8.1} side {:>8.1} sink[mm] {:>6.1} GTE {:>8.1}",
            mat,
            beta,
            bj.drawbar_pull,
            bj.side_force,
            1000.0 * bj.sinkage,
            bj.gross_traction
        );
    }
    println!("Sanity (Wong–Reece estimates, docs/modelling.md): sinkage 40–50 mm, DBP/W ≈ 0.07 at 0 % slip to 0.35 at 55 %, |lateral|/W ≈ 0.1–0.4 at 3–12°");
    for (mat, beta, r, _, _, _, _) in &rows {
        println!("{:>5} {:>5} DBP/W {:>6.3} |side|/W {:>6.3}", mat, beta, r[6] / 980.33, r[7].abs() / 980.33);
    }
    Ok(())
}
