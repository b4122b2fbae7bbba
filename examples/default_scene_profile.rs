//! Where the FMU's default DEM scene spends its time (issue 10 item 4).
//!
//!     cargo run --release --example default_scene_profile                 # 1 and 2 threads
//!     cargo run --release --example default_scene_profile -- --threads 2 --reps 3
//!     cargo run --release --example default_scene_profile -- --fidelity 3   # the standard preset
//!     cargo run --release --example default_scene_profile -- --balance      # each region's work balance
//!     cargo run --release --example default_scene_profile -- --balance --balance-threads 2   # as measured on 2
//!
//! The scene is the FMU's: every parameter at its start value (the default
//! bed, zone, step), built by the same code as `fmi2ExitInitializationMode`
//! (`soil::dem::DemSoil`), driven at 21.6 % slip and a rim speed of 0.3 m/s
//! with the main job's settle and ramp times and its communication step. It
//! prints wall seconds per simulated second and how that splits into the DEM
//! world's stages and what the scene does around them (wheel control, loads,
//! stress bins, zone, checks); `--json` prints one JSON object instead.

use clap::Parser;
use std::time::Instant;
use wheelsoil::dem::{PairParts, StageTimers};
use wheelsoil::fmi2::model::{IntVar, LogCategory, Values};
use wheelsoil::soil::dem::DemSoil;
use wheelsoil::soil::variables::*;

#[derive(Parser, Clone)]
struct Args {
    /// Thread counts to run (default: 1 and 2).
    #[arg(long, value_delimiter = ',')]
    threads: Vec<usize>,
    /// Simulated seconds per run.
    #[arg(long, default_value_t = 1.5)]
    t_end: f64,
    /// Communication step [s] (the main job's).
    #[arg(long, default_value_t = 0.02)]
    h: f64,
    /// Runs per thread count (the table shows medians).
    #[arg(long, default_value_t = 3)]
    reps: usize,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// `dem.fidelity` (1 custom = the default scene, 2 preview, 3 standard, 4 paper).
    #[arg(long, default_value_t = 1)]
    fidelity: i32,
    /// `material` (default: the FMU's, 1311; `1311-lit` for the earlier particle).
    #[arg(long)]
    material: Option<String>,
    /// Let the pool's threads sleep between parallel stages (as before
    /// 2026-12-17), instead of keeping them awake (`World::set_hot_workers`).
    #[arg(long)]
    cold_workers: bool,
    /// Run the integration stage's portable build even where the CPU has
    /// AVX2 (`World::set_wide_kernels`); the results are the same.
    #[arg(long)]
    portable: bool,
    /// Instead of the table: one run on one thread with every parallel
    /// region's chunks timed (`wheelsoil::dem::balance`), and what they
    /// predict for 2 workers: per region, its work, its chunks and the time
    /// a shared queue of them would take on 2 workers; the serial rest.
    #[arg(long)]
    balance: bool,
    /// With `--balance`: record the run on this many threads instead of one;
    /// then the table shows each region's measured efficiency (its chunks'
    /// work over threads × its wall time: what imbalance and hand-offs cost
    /// it), not a prediction
    #[arg(long, default_value_t = 1)]
    balance_threads: usize,
    /// After each thread count's first run: the pair stage timed by its
    /// parts on the state it ended in (the whole stage, without its law, the
    /// selection alone; this many calls each, 3 rounds), printed below the table
    #[arg(long, default_value_t = 0)]
    pair_parts: usize,
}

struct Run {
    wall: f64,
    sim: f64,
    stages: StageTimers,
    steps: u64,
    dt: f64,
    particles: usize,
    spheres: usize,
    pair_contacts: usize,
    /// Pairs in the Verlet list at the end (candidates, touching or not).
    listed_pairs: usize,
    geometry_contacts: usize,
    /// Fx, Fz and sinkage of the last communication step (to check that a
    /// change of speed changed no result).
    last: [f64; 3],
    /// `--pair-parts`.
    parts: Option<PairParts>,
}

/// `--balance`: the regions of one recorded one-thread run, summed per name.
fn balance_report(a: &Args) -> Result<(), String> {
    use wheelsoil::dem::balance::{self, Schedule};
    balance::record(true);
    let r = run(a.balance_threads.max(1), a)?;
    balance::record(false);
    let regions = balance::take();
    if a.balance_threads > 1 {
        return measured_balance(a.balance_threads, &r, &regions);
    }
    let wall_ns = (r.wall * 1e9) as u64;
    // name -> (instances, chunks, work, makespan on 2, wall)
    type Sums = (usize, usize, u64, u64, u64);
    let mut sums: Vec<(&'static str, Sums)> = Vec::new();
    for g in &regions {
        let s = by_name(&mut sums, g.name);
        s.0 += 1;
        s.1 += g.chunks.len();
        s.2 += g.work_ns();
        s.3 += balance::makespan(&g.chunks, 2, Schedule::Shared);
        s.4 += g.wall_ns;
    }
    sums.sort_by_key(|s| std::cmp::Reverse(s.1 .2));
    let per_sim = |ns: u64| ns as f64 * 1e-9 / r.sim;
    println!(
        "one thread, {} s simulated ({} DEM steps), every region's chunks timed; wall/sim {:.3} (recording on)",
        r.sim,
        r.steps,
        r.wall / r.sim
    );
    println!("| region | per step | chunks per instance | work (s/sim) | region wall beyond its chunks (s/sim) | on 2 workers, shared queue (s/sim) | 2-worker efficiency |");
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let (mut inside, mut spans, mut fork) = (0u64, 0u64, 0u64);
    for (name, (n, ch, work, span2, wall)) in &sums {
        inside += wall;
        spans += span2;
        fork += wall.saturating_sub(*work);
        println!(
            "| {name} | {:.2} | {:.1} | {:.3} | {:.3} | {:.3} | {:.2} |",
            *n as f64 / r.steps as f64,
            *ch as f64 / *n as f64,
            per_sim(*work),
            per_sim(wall.saturating_sub(*work)),
            per_sim(*span2),
            *work as f64 / (2.0 * *span2 as f64).max(1.0)
        );
    }
    let serial = wall_ns.saturating_sub(inside);
    println!(
        "serial (outside every region): {:.3} s/sim; predicted 2-worker wall/sim {:.3} (serial + regions' own cost + makespans), {:.2}x the one-thread run",
        per_sim(serial),
        per_sim(serial + fork + spans),
        wall_ns as f64 / (serial + fork + spans).max(1) as f64
    );
    Ok(())
}

/// The sums of region `name` in `sums` (new ones start at zero), so the
/// regions' instances add up per name in the order they first ran.
fn by_name<'a, T: Default>(sums: &'a mut Vec<(&'static str, T)>, name: &'static str) -> &'a mut T {
    let k = match sums.iter().position(|s| s.0 == name) {
        Some(k) => k,
        None => {
            sums.push((name, T::default()));
            sums.len() - 1
        }
    };
    &mut sums[k].1
}

/// `--balance --balance-threads T`: each region as it ran on T threads.
fn measured_balance(threads: usize, r: &Run, regions: &[wheelsoil::dem::balance::Region]) -> Result<(), String> {
    // name -> (instances, work, wall)
    let mut sums: Vec<(&'static str, (usize, u64, u64))> = Vec::new();
    for g in regions {
        let s = by_name(&mut sums, g.name);
        s.0 += 1;
        s.1 += g.work_ns();
        s.2 += g.wall_ns;
    }
    sums.sort_by_key(|s| std::cmp::Reverse(s.1 .1));
    let per_sim = |ns: u64| ns as f64 * 1e-9 / r.sim;
    println!(
        "{threads} threads, {} s simulated ({} DEM steps), every region's chunks timed; wall/sim {:.3} (recording on)",
        r.sim,
        r.steps,
        r.wall / r.sim
    );
    println!("| region | per step | work, all threads (s/sim) | wall (s/sim) | efficiency (work / threads × wall) | lost (s/sim) |");
    println!("| --- | --- | --- | --- | --- | --- |");
    let (mut inside, mut lost) = (0u64, 0.0);
    for (name, (n, work, wall)) in &sums {
        inside += wall;
        let l = per_sim(*wall) - per_sim(*work) / threads as f64;
        lost += l;
        println!(
            "| {name} | {:.2} | {:.3} | {:.3} | {:.2} | {:.3} |",
            *n as f64 / r.steps as f64,
            per_sim(*work),
            per_sim(*wall),
            *work as f64 / (threads as f64 * *wall as f64).max(1.0),
            l
        );
    }
    let wall_ns = (r.wall * 1e9) as u64;
    println!(
        "outside every region: {:.3} s/sim; the regions lost {lost:.3} s/sim to waiting (imbalance and hand-offs)",
        per_sim(wall_ns.saturating_sub(inside))
    );
    Ok(())
}

fn run(threads: usize, a: &Args) -> Result<Run, String> {
    let mut v = Values::from_table(VARIABLES);
    let r = v.real(WHEEL_DIAMETER) / 2.0;
    let (vc, slip) = (0.3, 0.216);
    v.set_real(V_TRAVEL, vc * (1.0 - slip));
    v.set_real(OMEGA, vc / r);
    v.set_real(DEM_SETTLE_TIME, 0.3);
    v.set_real(DEM_RAMP_TIME, 0.2);
    v.set_int(DEM_THREADS, threads as i32);
    v.set_int(IntVar(DEM_FIDELITY.0), a.fidelity);
    if let Some(m) = &a.material {
        v.values[MATERIAL.0] = wheelsoil::fmi2::model::Value::String(m.clone());
        v.set_by_user[MATERIAL.0] = true;
    }
    let mut log = |c: LogCategory, m: &str| {
        if matches!(c, LogCategory::Error | LogCategory::Warning) {
            eprintln!("{m}")
        }
    };
    let mut soil = DemSoil::new(&v, None, &[], &mut log)?;
    soil.scene_mut().world_mut().set_hot_workers(!a.cold_workers);
    soil.scene_mut().world_mut().set_wide_kernels(!a.portable);
    let n = (a.t_end / a.h).round() as usize;
    let t0 = Instant::now();
    let mut last = [f64::NAN; 3];
    for k in 0..n {
        let o = soil.step(&v, k as f64 * a.h, a.h).map_err(|e| e.message)?;
        last = [o.forces[0], o.forces[2], o.sinkage];
    }
    let wall = t0.elapsed().as_secs_f64();
    let parts = match a.pair_parts {
        0 => None,
        calls => Some(PairParts::measure(soil.scene_mut().world_mut(), calls, 3)?),
    };
    let w = soil.scene().world();
    let st = w.stability();
    Ok(Run {
        wall,
        sim: n as f64 * a.h,
        stages: *w.timers(),
        steps: w.timers().steps,
        dt: soil.scene().dt(),
        particles: w.particles().n_bodies(),
        spheres: w.particles().n_spheres(),
        pair_contacts: st.pair_contacts,
        listed_pairs: w.neighbor_list().pair_i.len(),
        geometry_contacts: st.geometry_contacts,
        last,
        parts,
    })
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(|a, b| a.total_cmp(b));
    x[x.len() / 2]
}

fn main() -> Result<(), String> {
    let mut a = Args::parse();
    if a.threads.is_empty() {
        a.threads = vec![1, 2];
    }
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if a.reps == 0 || !positive(a.t_end) || !positive(a.h) {
        return Err("--reps, --t-end and --h must be positive".into());
    }
    if a.balance {
        return balance_report(&a);
    }
    let mut rows = Vec::new();
    let mut reference: Option<[u64; 3]> = None;
    for &th in &a.threads {
        // Only the first run of a thread count times the pair stage's parts.
        let runs: Vec<Run> = (0..a.reps)
            .map(|k| run(th, &Args { pair_parts: if k == 0 { a.pair_parts } else { 0 }, ..a.clone() }))
            .collect::<Result<_, _>>()?;
        let per = |f: &dyn Fn(&Run) -> f64| median(runs.iter().map(f).collect());
        let s = |d: std::time::Duration, r: &Run| d.as_secs_f64() / r.sim;
        let wall = per(&|r| r.wall / r.sim);
        let stages = [
            ("neighbours", per(&|r| s(r.stages.neighbors, r))),
            ("pairs", per(&|r| s(r.stages.pair_forces, r))),
            ("geometry", per(&|r| s(r.stages.geometry, r))),
            ("gather", per(&|r| s(r.stages.gather, r))),
            ("integration", per(&|r| s(r.stages.integrate, r))),
            ("outside", per(&|r| (r.wall - r.stages.total().as_secs_f64()) / r.sim)),
        ];
        // Every run of every thread count must end in the same state.
        for r in &runs {
            let bits = r.last.map(f64::to_bits);
            match reference {
                None => reference = Some(bits),
                Some(b) if b != bits => {
                    return Err(format!(
                        "runs disagree: {:?} against {:?} (the outputs must not depend on the run or thread count)",
                        r.last,
                        b.map(f64::from_bits)
                    ))
                }
                Some(_) => {}
            }
        }
        let all: Vec<f64> = runs.iter().map(|r| r.wall / r.sim).collect();
        let r0 = runs.into_iter().next().expect("reps > 0");
        let us_step = wall / (r0.steps as f64 / r0.sim) * 1e6;
        rows.push((th, wall, us_step, (stages, all), r0));
    }
    let r0 = &rows[0].4;
    let last = r0.last;
    if a.json {
        let rs: Vec<String> = rows
            .iter()
            .map(|(th, wall, us, (st, all), r)| {
                let stj: Vec<String> = st.iter().map(|(k, x)| format!("\"{k}\": {x:.4}")).collect();
                format!(
                    "{{\"threads\": {th}, \"wall_per_sim\": {wall:.4}, \"us_per_step\": {us:.2}, \"stages_wall_per_sim\": {{{}}}, \"runs\": [{}]{}}}",
                    stj.join(", "),
                    all.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", "),
                    r.parts.map_or(String::new(), |p| format!(
                        ", \"pair_parts_s\": {{\"full\": {:e}, \"stand_in\": {:e}, \"selection\": {:e}, \"contacts\": {}, \"listed\": {}}}",
                        p.full, p.stand_in, p.selection, p.contacts, p.listed
                    ))
                )
            })
            .collect();
        println!(
            "{{\"fidelity\": {}, \"t_end\": {}, \"h\": {}, \"reps\": {}, \"dt\": {:.4e}, \"particles\": {}, \"spheres\": {}, \
             \"pair_contacts\": {}, \"listed_pairs\": {}, \"geometry_contacts\": {}, \"last_fx_fz_sinkage\": [{:e}, {:e}, {:e}], \"rows\": [{}]}}",
            a.fidelity,
            a.t_end,
            a.h,
            a.reps,
            r0.dt,
            r0.particles,
            r0.spheres,
            r0.pair_contacts,
            r0.listed_pairs,
            r0.geometry_contacts,
            last[0],
            last[1],
            last[2],
            rs.join(", ")
        );
        return Ok(());
    }
    println!(
        "dem.fidelity {}: {} particles ({} spheres), DEM step {:.3e} s, {} pair ({} listed) and {} geometry contacts at the end; 21.6 % slip, rim 0.3 m/s, \
         {} s in communication steps of {} s; medians of {} runs",
        a.fidelity, r0.particles, r0.spheres, r0.dt, r0.pair_contacts, r0.listed_pairs, r0.geometry_contacts, a.t_end, a.h, a.reps
    );
    println!("last step, every run alike: Fx {:e} N, Fz {:e} N, sinkage {:e} m", last[0], last[1], last[2]);
    println!("| threads | wall/sim | µs/DEM step | neighbours | pairs | geometry | gather | integration | outside the stages | runs (wall/sim) |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for (th, wall, us, (st, all), _) in &rows {
        let cells: Vec<String> = st.iter().map(|(_, x)| format!("{x:.3}")).collect();
        let runs: Vec<String> = all.iter().map(|x| format!("{x:.3}")).collect();
        println!("| {th} | {wall:.3} | {us:.1} | {} | {} |", cells.join(" | "), runs.join(", "));
    }
    println!("(stage columns: wall seconds per simulated second)");
    for (th, _, _, _, r) in &rows {
        if let Some(p) = r.parts {
            println!(
                "pair stage by its parts, {th} thread(s), on the state the first run ended in ({} calls each, medians of 3 rounds):",
                a.pair_parts
            );
            for l in p.lines("  ") {
                println!("{l}");
            }
        }
    }
    Ok(())
}
