//! Fill-and-settle benchmark: the LIGGGHTS peer scene (`peers/liggghts/in.fill`)
//! in our engine, plus a scaling sweep.
//!
//! Scene: 1.2 × 0.48 m box (x 0…1.2, y −0.24…0.24), five plane walls (no lid),
//! material 1311 (E = 25 MPa), dt = 1e-4 s, gravity −z, spheres of 9.5 mm
//! inserted at rest on a jittered lattice filling 0…0.34 m, like LIGGGHTS'
//! `insert/pack` (17,809 spheres there). `--clumps` uses 2-sphere clumps
//! (centre distance 0.7 r, 11,387 clumps like `in.fill_clump`).
//!
//!     cargo run --release --example dem_bench -- --steps 12000
//!     cargo run --release --example dem_bench -- --sweep --sweep-steps 100
//!     cargo run --release --example dem_bench -- --no-fill --sweep --json > sweep.json
//!     cargo run --release --example dem_bench -- --no-fill --sweep --sweep-rounds 7 --sweep-steps 40 --threads 1
//!     cargo run --release --example dem_bench -- --no-fill --sweep --sweep-warmup 2000 --sweep-rounds 5 --sweep-steps 40 --threads 1   # beds in contact
//!     cargo run --release --example dem_bench -- --steps 3000 --threads 2 --ab-blocks 8   # staged vs fused pass
//!     cargo run --release --example dem_bench -- --no-fill --balance --threads 1   # work balance, 200 k spheres
//!     cargo run --release --example dem_bench -- --balance --balance-sizes 0 --threads 1   # on the settled peer bed
//!
//! `--balance` (issue 10 item 2) times every chunk of every parallel region
//! on one thread (`wheelsoil::dem::balance`) and predicts the speed-up on 2
//! to 16 cores from the chunks' times and the serial remainder, beside a
//! two-thread world on the same bed, measured (module docs of
//! `dem::balance` for the two schedules and what the model leaves out).
//!
//! The sweep shows its progress on stderr where that is a terminal (a bar
//! per kind, in sphere-steps, cleared before the kind's rows are printed).
//!
//! Prints `RESULT key=value …` lines for `benches/liggghts/run.sh`. With
//! `--json` the report goes to stderr and stdout carries one JSON object:
//! `threads`, `fill` (the fill-and-settle run, or null), `sweep` (one row
//! per point: kind, bodies, spheres, steps, warmup, rounds, us_per_sphere_step
//! (the median over the rounds), us_per_sphere_step_min, ms_per_step,
//! pair_contacts_per_sphere and listed_pairs_per_sphere at the end,
//! rounds_us_per_sphere_step and the stage shares in per cent, of the last
//! round) and `balance` (with `--balance`, one row per
//! bed: kind, bodies, spheres, steps per block, ms_per_step_1t, the serial and
//! region costs per step, `workers` and the predicted speed-ups for each
//! (`predicted_queue`, `predicted_blocks`), measured_2t, recording_cost, and
//! per region its work per step and efficiency per worker count).

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::{UnitQuaternion, Vector3};
use std::io::IsTerminal;
use std::time::Instant;
use wheelsoil::dem::neighbor::Domain;
use wheelsoil::dem::{ClumpTemplate, Material, PairParts, PlaneWall, World, WorldConfig};
use wheelsoil::test_rng::Lcg;

#[derive(Parser, Debug)]
struct Args {
    /// Steps of the fill-and-settle run (LIGGGHTS' `settle`, 12,000 in the peer).
    #[arg(long, default_value_t = 12000)]
    steps: usize,
    /// Number of bodies (default: 17,809 spheres or 11,387 clumps as LIGGGHTS inserted).
    #[arg(long)]
    n: Option<usize>,
    /// 2-sphere clumps (centre distance 0.7 r) instead of spheres.
    #[arg(long)]
    clumps: bool,
    /// Skip the fill-and-settle run.
    #[arg(long)]
    no_fill: bool,
    /// Run the scaling sweep (5k … 200k spheres, and clumps).
    #[arg(long)]
    sweep: bool,
    /// Timed steps per sweep point (after `--sweep-warmup` steps).
    #[arg(long, default_value_t = 100)]
    sweep_steps: usize,
    /// Untimed steps per sweep point before its timing. With 100 the beds
    /// are still falling into contact while they are timed (pair contacts per
    /// sphere after 2 rounds of 40 steps 0.27, after 5 rounds 0.7; clumps
    /// 0.007 and 0.03); some 2,000 let them settle (0.91, clumps about 0.9;
    /// see the contacts column).
    #[arg(long, default_value_t = 100)]
    sweep_warmup: usize,
    /// Rounds of the sweep: each round times every point once, in an order
    /// rotating by round; each point shows the median and the minimum over
    /// the rounds, and the sweep its dearest point over its cheapest.
    #[arg(long, default_value_t = 1)]
    sweep_rounds: usize,
    /// Rayon threads (default: RAYON_NUM_THREADS or all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Sphere counts of the sweep's points (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = [5_000usize, 20_000, 50_000, 100_000, 200_000])]
    sizes: Vec<usize>,
    /// One JSON object on stdout (the human report moves to stderr).
    #[arg(long)]
    json: bool,
    /// Pairs and gather in one fused pass, tile by tile, instead of the
    /// default two sweeps (the staged pass).
    #[arg(long)]
    fused: bool,
    /// After the fill: this many pairs of blocks, the staged and the fused
    /// pass alternating on the same bed (their states are bitwise equal, so
    /// both continue one trajectory), and their medians side by side.
    #[arg(long, default_value_t = 0)]
    ab_blocks: usize,
    /// Ranges of the fused pass (default: by thread count and bed size).
    #[arg(long)]
    fused_ranges: Option<usize>,
    /// Steps per block of `--ab-blocks`.
    #[arg(long, default_value_t = 200)]
    ab_steps: usize,
    /// Give each world a private pool of the threads (as the FMU does,
    /// `dem.threads`), whose threads stay awake between a step's stages,
    /// instead of rayon's global pool.
    #[arg(long)]
    private_pool: bool,
    /// With `--private-pool`: let its threads sleep between stages.
    #[arg(long)]
    cold_workers: bool,
    /// The pair stage's batched law in double precision (the bed factory's)
    /// instead of single (the wheel scene's, and the default here).
    #[arg(long)]
    double_law: bool,
    /// Work balance (issue 10 item 2): time every chunk of every parallel
    /// region on one thread, on the sweep's bed of each `--balance-sizes`,
    /// and predict the speed-up on `--balance-workers` cores; beside it, a
    /// two-thread world on the same bed, measured.
    #[arg(long)]
    balance: bool,
    /// Sphere counts of the sweep's beds for `--balance` (spheres and clumps
    /// each; 0: none, only the settled bed of the fill).
    #[arg(long, value_delimiter = ',', default_values_t = [200_000usize])]
    balance_sizes: Vec<usize>,
    /// Worker counts to predict.
    #[arg(long, value_delimiter = ',', default_values_t = [2usize, 4, 8, 16])]
    balance_workers: Vec<usize>,
    /// Steps before the balance is recorded (the lattice falls into contact).
    #[arg(long, default_value_t = 300)]
    balance_warmup: usize,
    /// Steps per block; each round runs a recorded one-thread block, a plain
    /// one-thread block and a two-thread block, in rotating order.
    #[arg(long, default_value_t = 50)]
    balance_steps: usize,
    /// Rounds of blocks (the figures are medians over them).
    #[arg(long, default_value_t = 3)]
    balance_rounds: usize,
    /// After the fill: the pair stage timed by its parts on the settled bed
    /// (the whole stage, without its law, the selection alone; this many calls
    /// each, in 3 rounds; `wheelsoil::dem::PairParts`)
    #[arg(long, default_value_t = 0)]
    pair_parts: usize,
}

/// `--private-pool`: (threads, hot) for every world made.
static POOL: std::sync::OnceLock<Option<(usize, bool)>> = std::sync::OnceLock::new();
/// Whether the worlds' pair law computes in single precision (`--double-law` clears it).
static SINGLE_LAW: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// A JSON object with number and string fields, written by hand: the fields
/// are plain keys, finite numbers and short ASCII strings.
#[derive(Default)]
struct Obj(Vec<(String, String)>);

impl Obj {
    fn num(mut self, k: &str, v: f64) -> Self {
        // JSON has no NaN or infinity: null says "not measured".
        self.0.push((k.into(), if v.is_finite() { format!("{v}") } else { "null".into() }));
        self
    }
    fn int(mut self, k: &str, v: usize) -> Self {
        self.0.push((k.into(), v.to_string()));
        self
    }
    fn str(mut self, k: &str, v: &str) -> Self {
        self.0.push((k.into(), format!("\"{}\"", v.replace('\\', "\\\\").replace('"', "\\\""))));
        self
    }
    fn raw(mut self, k: &str, v: String) -> Self {
        self.0.push((k.into(), v));
        self
    }
    fn stages(self, t: &wheelsoil::dem::StageTimers) -> Self {
        let tot = t.total().as_secs_f64().max(1e-300);
        let pc = |d: std::time::Duration| 100.0 * d.as_secs_f64() / tot;
        self.num("neighbors_pct", pc(t.neighbors))
            .num("pair_forces_pct", pc(t.pair_forces))
            .num("geometry_pct", pc(t.geometry))
            .num("gather_pct", pc(t.gather))
            .num("integrate_pct", pc(t.integrate))
            .int("rebuilds", t.rebuilds as usize)
    }
    fn text(&self) -> String {
        let f: Vec<String> = self.0.iter().map(|(k, v)| format!("\"{k}\": {v}")).collect();
        format!("{{{}}}", f.join(", "))
    }
}

/// Human report: stdout, or stderr when stdout carries the JSON.
macro_rules! say {
    ($json:expr, $($t:tt)*) => {
        if $json { eprintln!($($t)*) } else { println!($($t)*) }
    };
}

mod balance;
use balance::{balance_point, balance_worlds};

const R: f64 = 0.0095;

fn templates(mat: &Material) -> Vec<ClumpTemplate> {
    vec![
        ClumpTemplate::sphere(R, mat.density).unwrap(),
        ClumpTemplate::new(
            &[(Vector3::new(-0.35 * R, 0.0, 0.0), R), (Vector3::new(0.35 * R, 0.0, 0.0), R)],
            mat.density,
        )
        .unwrap(),
    ]
}

/// `n` lattice sites in the box with spacing ≥ `min_gap` (the largest spacing
/// that still gives n sites), jittered by the free space; returns the sites.
fn lattice(
    n: usize,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    body_r: f64,
    min_gap: f64,
    rng: &mut Lcg,
) -> Vec<Vector3<f64>> {
    let ext = hi - lo - Vector3::repeat(2.0 * body_r);
    let count = |s: f64| {
        let c = |l: f64| (l / s).floor() as usize + 1;
        (c(ext.x), c(ext.y), c(ext.z))
    };
    let mut s = (ext.x * ext.y * ext.z / n as f64).cbrt() * 1.5;
    loop {
        let (a, b, c) = count(s);
        if a * b * c >= n || s <= min_gap {
            break;
        }
        s *= 0.995;
    }
    let s = s.max(min_gap);
    let (a, b, _) = count(s);
    let jit = 0.5 * (s - min_gap).max(0.0);
    (0..n)
        .map(|k| {
            let (i, j, l) = (k % a, (k / a) % b, k / (a * b));
            let p = lo + Vector3::repeat(body_r) + Vector3::new(i as f64, j as f64, l as f64) * s;
            p + Vector3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * (2.0 * jit)
        })
        .collect()
}

/// The peer box scaled along x by `xscale`, filled with `n` bodies up to `fill_z`.
fn scene(n: usize, clumps: bool, xscale: f64, fill_z: f64, gap: f64, fused: bool) -> World {
    scene_on(n, clumps, (xscale, fill_z, gap), fused, POOL.get().copied().flatten())
}

/// [`scene`] on a private pool of (threads, kept awake), or rayon's global one.
fn scene_on(
    n: usize,
    clumps: bool,
    (xscale, fill_z, gap): (f64, f64, f64),
    fused: bool,
    pool: Option<(usize, bool)>,
) -> World {
    let mat = Material::resolve("1311").unwrap();
    let mut cfg = WorldConfig::new(mat.clone(), templates(&mat));
    cfg.dt = Some(1e-4);
    // LIGGGHTS' neighbor skin in the peer input.
    cfg.skin = Some(0.004);
    cfg.fused = fused;
    cfg.threads = pool.map(|p| p.0);
    let lx = 1.2 * xscale;
    cfg.domain =
        Domain { lo: Vector3::new(0.0, -0.24, 0.0), hi: Vector3::new(lx, 0.24, 0.6), periodic: [false, false] };
    let mut w = World::new(cfg).unwrap();
    w.set_hot_workers(pool.is_some_and(|p| p.1));
    w.set_single_precision_law(SINGLE_LAW.load(std::sync::atomic::Ordering::Relaxed));
    for (p, nrm) in [
        (Vector3::new(0.0, 0.0, 0.0), Vector3::x()),
        (Vector3::new(lx, 0.0, 0.0), -Vector3::x()),
        (Vector3::new(0.0, -0.24, 0.0), Vector3::y()),
        (Vector3::new(0.0, 0.24, 0.0), -Vector3::y()),
        (Vector3::new(0.0, 0.0, 0.0), Vector3::z()),
    ] {
        w.add_geometry(Box::new(PlaneWall::new(p, nrm)));
    }
    let mut rng = Lcg(32452867);
    let body_r = if clumps { 1.35 * R } else { R };
    let sites =
        lattice(n, Vector3::new(0.0, -0.24, 0.0), Vector3::new(lx, 0.24, fill_z), body_r, 2.0 * body_r * gap, &mut rng);
    for p in sites {
        let q = if clumps {
            UnitQuaternion::from_euler_angles(rng.next() * 6.3, rng.next() * 6.3, rng.next() * 6.3)
        } else {
            UnitQuaternion::identity()
        };
        w.add_body(clumps as usize, p, Vector3::zeros(), q, Vector3::zeros()).unwrap();
    }
    w
}

fn split(t: &wheelsoil::dem::StageTimers) -> String {
    let tot = t.total().as_secs_f64();
    let pc = |d: std::time::Duration| 100.0 * d.as_secs_f64() / tot;
    format!(
        "neighbors {:.1} % ({} builds, {} reorders), pair forces {:.1} %, geometry {:.1} %, gather {:.1} %, integrate {:.1} %",
        pc(t.neighbors),
        t.rebuilds,
        t.reorders,
        pc(t.pair_forces),
        pc(t.geometry),
        pc(t.gather),
        pc(t.integrate)
    )
}

/// Median of a list.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Staged against fused pass on one bed, in alternating blocks (the order
/// within a pair alternates too, so a slow drift of the machine falls on both).
fn ab(w: &mut World, blocks: usize, steps: usize, json: bool) {
    let (mut st, mut fu, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for b in 0..blocks {
        let mut one = |fused: bool| {
            w.set_fused(fused);
            w.reset_timers();
            let t0 = Instant::now();
            w.step_n(steps);
            let ms = 1e3 * t0.elapsed().as_secs_f64() / steps as f64;
            let t = *w.timers();
            let us = |d: std::time::Duration| 1e6 * d.as_secs_f64() / steps as f64;
            say!(
                json,
                "  ab block {b} {}: {ms:.3} ms/step (pairs {:.0}, geometry {:.0}, gather {:.0}, integrate {:.0}, neighbors {:.0} us)",
                if fused { "fused " } else { "staged" },
                us(t.pair_forces),
                us(t.geometry),
                us(t.gather),
                us(t.integrate),
                us(t.neighbors)
            );
            ms
        };
        let (s, f) = if b % 2 == 0 {
            let s = one(false);
            (s, one(true))
        } else {
            let f = one(true);
            (one(false), f)
        };
        st.push(s);
        fu.push(f);
        ratio.push(s / f);
    }
    w.set_fused(false);
    say!(
        json,
        "AB staged {:.3} ms/step, fused {:.3} ms/step (medians of {blocks} blocks of {steps} steps); staged/fused {:.3} (median of paired ratios)",
        median(st),
        median(fu),
        median(ratio)
    );
}

fn main() {
    let args = Args::parse();
    let json = args.json;
    let mut fill_json = "null".to_string();
    // The settled bed, for the balance measurement (with `--balance`).
    let (mut settled, mut settled_n) = (None, 0);
    let mut sweep_json: Vec<String> = Vec::new();
    if let Some(t) = args.threads {
        rayon::ThreadPoolBuilder::new().num_threads(t).build_global().unwrap();
    }
    let threads = rayon::current_num_threads();
    POOL.set(args.private_pool.then_some((threads, !args.cold_workers))).unwrap();
    SINGLE_LAW.store(!args.double_law, std::sync::atomic::Ordering::Relaxed);
    say!(
        json,
        "threads: {threads}{}",
        match (args.private_pool, args.cold_workers) {
            (false, _) => " (rayon's global pool)",
            (true, false) => " (a private pool, kept awake)",
            (true, true) => " (a private pool, asleep between stages)",
        }
    );
    if !args.no_fill {
        let n = args.n.unwrap_or(if args.clumps { 11_387 } else { 17_809 });
        settled_n = n;
        let mut w = scene(n, args.clumps, 1.0, 0.34, 1.0, args.fused);
        let ns = w.particles().n_spheres();
        let t0 = Instant::now();
        let mut done = 0;
        let mut total = wheelsoil::dem::StageTimers::default();
        while done < args.steps {
            let k = (args.steps - done).min(1000);
            w.reset_timers();
            w.step_n(k);
            done += k;
            let s = w.stability();
            let t = *w.timers();
            say!(json,
                "step {done:6}  KE {:.4e} J  pair contacts {:6} of {:6} listed  wall contacts {:5}  max overlap/r {:.4}  {:.2} s",
                s.kinetic_energy,
                s.pair_contacts,
                w.neighbor_list().pair_i.len(),
                s.geometry_contacts,
                s.max_overlap_ratio,
                t0.elapsed().as_secs_f64()
            );
            say!(json, "    us/step: {}", t.per_step_line());
            total += t;
        }
        let wall = t0.elapsed().as_secs_f64();
        let ms = 1e3 * wall / args.steps as f64;
        let us = 1e6 * wall / (args.steps as f64 * ns as f64);
        let zmax = w.particles().s_pos.iter().map(|p| p.z).fold(0.0, f64::max);
        let zmean = w.particles().s_pos.iter().map(|p| p.z).sum::<f64>() / ns as f64;
        say!(
            json,
            "fill-and-settle: {} bodies, {ns} spheres, {} steps, {wall:.2} s",
            w.particles().n_bodies(),
            args.steps
        );
        say!(json, "  {ms:.3} ms/step, {us:.4} us per sphere-step; z_max {zmax:.3} m, mean z {zmean:.3} m");
        say!(json, "  stages: {}", split(&total));
        say!(
            json,
            "RESULT kind={} threads={threads} spheres={ns} steps={} ms_per_step={ms:.4} us_per_particle_step={us:.5}",
            if args.clumps { "clumps" } else { "spheres" },
            args.steps
        );
        if args.balance {
            settled = Some(w.snapshot());
        }
        if args.pair_parts > 0 {
            match PairParts::measure(&mut w, args.pair_parts, 3) {
                Ok(p) => {
                    say!(json, "pair stage by its parts ({} calls each, medians of 3 rounds):", args.pair_parts);
                    for l in p.lines("  ") {
                        say!(json, "{l}");
                    }
                }
                Err(e) => {
                    eprintln!("{e}");
                    std::process::exit(2);
                }
            }
        }
        w.set_fused_ranges(args.fused_ranges);
        if args.ab_blocks > 0 {
            ab(&mut w, args.ab_blocks, args.ab_steps, json);
        }
        fill_json = Obj::default()
            .str("kind", if args.clumps { "clumps" } else { "spheres" })
            .int("bodies", w.particles().n_bodies())
            .int("spheres", ns)
            .int("steps", args.steps)
            .num("wall_s", wall)
            .num("ms_per_step", ms)
            .num("us_per_sphere_step", us)
            .stages(&total)
            .text();
    }
    if args.sweep {
        if args.sweep_rounds == 0 || args.sweep_steps == 0 || args.sizes.is_empty() {
            eprintln!("--sweep-rounds and --sweep-steps must be positive and --sizes not empty");
            std::process::exit(2);
        }
        say!(
            json,
            "scaling sweep: dense jittered lattice at rest (gap 2 % of 2r) in the peer box scaled along x; {} warm-up steps, \
             then {} round(s) of {} timed steps per point (the points' order rotating by round)",
            args.sweep_warmup,
            args.sweep_rounds,
            args.sweep_steps
        );
        say!(
            json,
            "{:>8} {:>8} {:>9} {:>12} {:>12} {:>10} {:>9} {:>9}  stages (last round)",
            "kind",
            "bodies",
            "spheres",
            "us/sph-step",
            "min",
            "ms/step",
            "contacts",
            "listed"
        );
        // Progress in sphere-steps (the work), on stderr where it is a
        // terminal; drawn between timed blocks, never inside one, and cleared
        // before a kind's rows are printed.
        let work: usize = args.sizes.iter().sum::<usize>() * (args.sweep_warmup + args.sweep_rounds * args.sweep_steps);
        for clumps in [false, true] {
            let kind = if clumps { "clumps" } else { "spheres" };
            let pb =
                if std::io::stderr().is_terminal() { ProgressBar::new(work as u64) } else { ProgressBar::hidden() };
            pb.set_style(
                ProgressStyle::with_template("{msg} [{bar:30}] {percent} % of the sphere-steps, eta {eta}").unwrap(),
            );
            // Every point's world at once, so that the rounds interleave the
            // points: a spell of load on the shared machine then slows one
            // block of one point, not one point's whole measurement.
            let mut worlds: Vec<World> = args
                .sizes
                .iter()
                .map(|&n| {
                    let nb = if clumps { n / 2 } else { n };
                    // Depth fixed at 0.2 m (the settled peer bed): the box grows along x.
                    let per_len = if clumps { 8_000.0 } else { 16_500.0 };
                    let mut w = scene(nb, clumps, nb as f64 / per_len, 0.2, 1.02, args.fused);
                    pb.set_message(format!("{kind} {n}: warm-up"));
                    let mut left = args.sweep_warmup;
                    while left > 0 {
                        let k = left.min(100);
                        w.step_n(k);
                        pb.inc((k * w.particles().n_spheres()) as u64);
                        left -= k;
                    }
                    w
                })
                .collect();
            let np = worlds.len();
            let mut us = vec![Vec::new(); np];
            for round in 0..args.sweep_rounds {
                pb.set_message(format!("{kind}: round {} of {}", round + 1, args.sweep_rounds));
                for k in (0..np).map(|k| (k + round) % np) {
                    let w = &mut worlds[k];
                    w.reset_timers();
                    let t0 = Instant::now();
                    w.step_n(args.sweep_steps);
                    let wall = t0.elapsed().as_secs_f64();
                    us[k].push(1e6 * wall / (args.sweep_steps * w.particles().n_spheres()) as f64);
                    pb.inc((args.sweep_steps * w.particles().n_spheres()) as u64);
                }
            }
            pb.finish_and_clear();
            let (mut meds, mut mins) = (Vec::new(), Vec::new());
            for (k, w) in worlds.iter().enumerate() {
                let ns = w.particles().n_spheres();
                let (u, umin) = (median(us[k].clone()), us[k].iter().copied().fold(f64::INFINITY, f64::min));
                // The stage split of the last round: the timers were reset
                // before each of the point's blocks.
                let (t, m) = (*w.timers(), 1e-3 * u * ns as f64);
                meds.push(u);
                mins.push(umin);
                // The work per sphere at the end of the last round: a point
                // with more contacts or listed pairs per sphere costs more per
                // sphere-step for that reason alone, not for its size.
                let (cps, lps) =
                    (w.stability().pair_contacts as f64 / ns as f64, w.neighbor_list().pair_i.len() as f64 / ns as f64);
                say!(
                    json,
                    "{:>8} {:>8} {:>9} {:>12.4} {:>12.4} {:>10.3} {:>9.3} {:>9.3}  {}",
                    kind,
                    w.particles().n_bodies(),
                    ns,
                    u,
                    umin,
                    m,
                    cps,
                    lps,
                    split(&t)
                );
                say!(json, "RESULT kind=sweep_{kind} threads={threads} spheres={ns} us_per_particle_step={u:.5}");
                let runs: Vec<String> = us[k].iter().map(|x| format!("{x}")).collect();
                sweep_json.push(
                    Obj::default()
                        .str("kind", kind)
                        .int("bodies", w.particles().n_bodies())
                        .int("spheres", ns)
                        .int("steps", args.sweep_steps)
                        .int("warmup", args.sweep_warmup)
                        .int("rounds", args.sweep_rounds)
                        .num("us_per_sphere_step", u)
                        .num("us_per_sphere_step_min", umin)
                        .num("ms_per_step", m)
                        .num("pair_contacts_per_sphere", cps)
                        .num("listed_pairs_per_sphere", lps)
                        .raw("rounds_us_per_sphere_step", format!("[{}]", runs.join(", ")))
                        .stages(&t)
                        .text(),
                );
            }
            if np > 1 {
                // Flatness: the dearest point over the cheapest, of the medians
                // and of the minima, and per round (the points of one round
                // ran within seconds of each other).
                let spread =
                    |v: &[f64]| v.iter().copied().fold(0.0, f64::max) / v.iter().copied().fold(f64::INFINITY, f64::min);
                let per_round: Vec<f64> =
                    (0..args.sweep_rounds).map(|r| spread(&us.iter().map(|u| u[r]).collect::<Vec<_>>())).collect();
                say!(
                    json,
                    "{kind}: dearest over cheapest point {:.3} (medians), {:.3} (minima); per round: median {:.3}, range {:.3}–{:.3}",
                    spread(&meds),
                    spread(&mins),
                    median(per_round.clone()),
                    per_round.iter().copied().fold(f64::INFINITY, f64::min),
                    per_round.iter().copied().fold(0.0, f64::max)
                );
            }
        }
    }
    let mut balance_json: Vec<String> = Vec::new();
    if args.balance {
        say!(json, "work balance: the settled bed of the fill (unless --no-fill), then the sweep's beds (dense lattice, gap 2 % of 2r, depth 0.2 m) after {} steps to fall into contact; eff@P = work / (P x makespan) for the shared queue (q) and fixed blocks (b)", args.balance_warmup);
        if let Some(bed) = &settled {
            let (n, clumps) = (settled_n, args.clumps);
            let make = |p| scene_on(n, clumps, (1.0, 0.34, 1.0), args.fused, p);
            let kind = if clumps { "peer_clumps" } else { "peer_spheres" };
            balance_json.push(balance_point(kind, balance_worlds(&make, Some(bed), 0), &args, json));
        }
        for clumps in [false, true] {
            for &n in args.balance_sizes.iter().filter(|&&n| n > 0) {
                let nb = if clumps { n / 2 } else { n };
                let per_len = if clumps { 8_000.0 } else { 16_500.0 };
                let make = |p| scene_on(nb, clumps, (nb as f64 / per_len, 0.2, 1.02), false, p);
                let worlds = balance_worlds(&make, None, args.balance_warmup);
                balance_json.push(balance_point(if clumps { "clumps" } else { "spheres" }, worlds, &args, json));
            }
        }
    }
    if json {
        let out = Obj::default()
            .str("bench", "dem_bench")
            .int("threads", threads)
            .raw("fill", fill_json)
            .raw("sweep", format!("[{}]", sweep_json.join(", ")))
            .raw("balance", format!("[{}]", balance_json.join(", ")))
            .text();
        println!("{out}");
    }
}
