//! The moving soil patch (src/scene/patch.rs), measured: a wheel on a circle
//! for any distance, the force on steps where tiles are laid or dropped
//! against the others, two wheels in line (the rear one in the front one's
//! rut), and drawbar pull and sinkage against the patch size.
//!
//!     cargo run --release --example moving_patch -- circle --travel 20   # the 20 m circle
//!     cargo run --release --example moving_patch -- line --travel 4      # spike figures
//!     cargo run --release --example moving_patch -- rut                  # two wheels in line
//!     cargo run --release --example moving_patch -- size --sizes 0.45,0.8,1.2
//!
//! Soil: tiles of 0.48 × 0.48 m, 0.15 m deep, two-sphere clumps of 20 mm
//! spheres (the preview fidelity's particles and depth), material 1311,
//! DEM step 0.3 of the Rayleigh step, active zone 2 wheel radii (preview).
//! Wheel: the paper's (0.5349 × 0.1699 m, 980.33 N), driven along the path
//! by `scene::patch_run::drive` (height following the load). Means over the
//! second half of each run with standard errors from the lag-1
//! autocorrelation (`scene::run::ar1_sem`).

use clap::{Parser, Subcommand};
use wheelsoil::bed::{self, tile, BedSpec, TemplateSpec};
use wheelsoil::dem::Material;
use wheelsoil::scene::patch_run::{circle, drive, line, PathPoint, RunLog};
use wheelsoil::scene::run::ar1_sem;
use wheelsoil::scene::wheel::{Bin, PatchConfig, SceneConfig, WheelScene, WheelStart};

#[derive(Parser)]
struct Args {
    #[command(subcommand)]
    what: What,
    /// Half-size of the live square around each wheel [m].
    #[arg(long, default_value_t = 0.8)]
    patch_size: f64,
    /// Travel speed [m/s].
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Slip ratio.
    #[arg(long, default_value_t = 0.2)]
    slip: f64,
    /// Communication step [s].
    #[arg(long, default_value_t = 0.005)]
    h: f64,
    /// Hold the wheel centres at this height [m] instead of following the load.
    #[arg(long)]
    z: Option<f64>,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

#[derive(Subcommand)]
enum What {
    /// A wheel on a 5 m-radius circle, 8° into the turn.
    Circle {
        /// Distance travelled [m].
        #[arg(long, default_value_t = 20.0)]
        travel: f64,
    },
    /// A wheel on a straight line: the force where tiles change against elsewhere.
    Line {
        /// Distance travelled [m].
        #[arg(long, default_value_t = 4.0)]
        travel: f64,
    },
    /// Two wheels in line, 1.2 m apart.
    Rut {
        /// Distance travelled [m].
        #[arg(long, default_value_t = 3.0)]
        travel: f64,
    },
    /// Drawbar pull and sinkage against the patch size on a straight line.
    Size {
        /// Patch sizes [m].
        #[arg(long, value_delimiter = ',', default_values_t = [0.45, 0.8, 1.2])]
        sizes: Vec<f64>,
        /// Distance travelled [m].
        #[arg(long, default_value_t = 2.0)]
        travel: f64,
    },
}

const SETTLE: f64 = 0.4;

fn scene(a: &Args, size: f64, starts: Vec<WheelStart>) -> Result<WheelScene, String> {
    let spec = BedSpec {
        length: 0.48,
        width: 0.48,
        depth: 0.15,
        blocks: 1,
        template: TemplateSpec { radius: 0.020, ..TemplateSpec::default() },
        side_walls: false,
        ..BedSpec::paper()
    };
    let t0 = std::time::Instant::now();
    let (t, _) = tile::load_or_make_tile(&spec, &bed::default_cache_dir(), &mut |_, _| {})?;
    eprintln!("tile: {} particles ({:.1} s to load or make)", t.bodies.len(), t0.elapsed().as_secs_f64());
    let (templates, bodies) = tile::tile_bodies(&t);
    let cfg = SceneConfig {
        position_mode: true,
        dt_fraction: 0.3,
        active_zone: 2.0,
        threads: (a.threads > 0).then_some(a.threads),
        settle_time: 0.2,
        ramp_time: 0.0,
        starts,
        patch: Some(PatchConfig { size, track_length: 3.0 }),
        ..SceneConfig::paper()
    };
    WheelScene::new(cfg, Material::resolve("1311")?, templates, &bodies, Bin { length: 0.48, width: 0.48, depth: 0.15 })
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

fn report(name: &str, x: &[f64]) {
    println!("  {name}: {:.4} ± {:.4}", mean(x), ar1_sem(x));
}

fn run(a: &Args, s: &mut WheelScene, paths: &[&dyn Fn(f64) -> PathPoint], travel: f64) -> Result<RunLog, String> {
    let steps = ((SETTLE + travel / a.speed) / a.h).round() as usize;
    let t0 = std::time::Instant::now();
    let log = drive(s, paths, a.slip, SETTLE, a.h, steps, a.z, &mut |_, _| {}).map_err(|e| e.message)?;
    let p = s.patch().expect("patch");
    println!(
        "{travel} m in {:.0} s wall ({} DEM steps of {:.2e} s); tiles laid {}, dropped {}, now {} tiles, {} particles",
        t0.elapsed().as_secs_f64(),
        (steps as f64 * a.h / s.dt()).round(),
        s.dt(),
        p.st.laid,
        p.st.dropped,
        p.st.tiles.len(),
        s.world().particles().n_bodies()
    );
    Ok(log)
}

fn main() -> Result<(), String> {
    let a = Args::parse();
    let beta = 8f64.to_radians();
    match &a.what {
        What::Circle { travel } => {
            let path = circle(0.0, 5.0, 5.0, a.speed, -std::f64::consts::FRAC_PI_2, beta);
            let p0 = path(0.0);
            let mut s =
                scene(&a, a.patch_size, vec![WheelStart { x: p0.x, y: p0.y, heading: p0.heading, camber: 0.0 }])?;
            let log = run(&a, &mut s, &[&path], *travel)?;
            let from = log.outs.len() / 2;
            // Lateral force: the world force along the unit vector to the centre.
            let to_centre: Vec<f64> = log.outs[from..]
                .iter()
                .map(|o| {
                    let (dx, dy) = (0.0 - o[0].x, 5.0 - o[0].y);
                    (o[0].force_world[0] * dx + o[0].force_world[1] * dy) / dx.hypot(dy)
                })
                .collect();
            println!("second half (wheel 8° into the turn, slip {}):", a.slip);
            report("Fz [N]", &log.series(0, from, |o| o.force_world[2]));
            report("force towards the centre [N]", &to_centre);
            report("sinkage [m]", &log.series(0, from, |o| o.sinkage));
        }
        What::Line { travel } => {
            let path = line(0.0, 0.0, 0.3, a.speed, 0.2);
            let mut s = scene(&a, a.patch_size, vec![WheelStart { x: 0.0, y: 0.0, heading: 0.3, camber: 0.0 }])?;
            let log = run(&a, &mut s, &[&path], *travel)?;
            spikes(&log);
        }
        What::Rut { travel } => {
            let gap = 1.2;
            let front = line(gap, 0.0, 0.0, a.speed, 0.2);
            let rear = line(0.0, 0.0, 0.0, a.speed, 0.2);
            let starts = vec![
                WheelStart { x: gap, y: 0.0, heading: 0.0, camber: 0.0 },
                WheelStart { x: 0.0, y: 0.0, heading: 0.0, camber: 0.0 },
            ];
            let mut s = scene(&a, a.patch_size, starts)?;
            let log = run(&a, &mut s, &[&front, &rear], *travel)?;
            // The rear wheel is in the rut once it has passed the front wheel's start.
            let from = ((SETTLE + (gap + 0.6) / a.speed) / a.h) as usize;
            for (k, name) in [(0, "front"), (1, "rear")] {
                println!("{name} wheel (from {:.1} s):", from as f64 * a.h);
                report("sinkage below the original surface [m]", &log.series(k, from, |o| o.sinkage));
                report("drawbar pull [N]", &log.series(k, from, |o| o.force_world[0]));
                report("Fz [N]", &log.series(k, from, |o| o.force_world[2]));
            }
        }
        What::Size { sizes, travel } => {
            for &size in sizes {
                let path = line(0.0, 0.0, 0.0, a.speed, 0.2);
                let mut s = scene(&a, size, vec![WheelStart { x: 0.0, y: 0.0, heading: 0.0, camber: 0.0 }])?;
                println!("dem.patch_size = {size} m:");
                let log = run(&a, &mut s, &[&path], *travel)?;
                let from = log.outs.len() / 2;
                report("drawbar pull [N]", &log.series(0, from, |o| o.force_world[0]));
                report("sinkage [m]", &log.series(0, from, |o| o.sinkage));
                report("Fz [N]", &log.series(0, from, |o| o.force_world[2]));
            }
        }
    }
    Ok(())
}

/// The force on steps where the patch changed against the others: each
/// step's deviation from the mean of its ±10 neighbours.
fn spikes(log: &RunLog) {
    let from = log.outs.len() / 4;
    for (name, f) in [("Fx", 0usize), ("Fz", 2)] {
        let x: Vec<f64> = log.outs.iter().map(|o| o[0].force_world[f]).collect();
        let (mut on, mut off) = (Vec::new(), Vec::new());
        for n in from.max(10)..x.len().saturating_sub(10) {
            let local = (mean(&x[n - 10..n]) + mean(&x[n + 1..n + 11])) / 2.0;
            let d = (x[n] - local).abs();
            if log.changed[n] {
                on.push(d)
            } else {
                off.push(d)
            }
        }
        println!(
            "{name}: |deviation from the neighbours' mean| on {} steps with tile changes {:.1} ± {:.1} N (max {:.1}), on {} steps without {:.1} ± {:.1} N (max {:.1})",
            on.len(),
            mean(&on),
            ar1_sem(&on),
            on.iter().copied().fold(0.0, f64::max),
            off.len(),
            mean(&off),
            ar1_sem(&off),
            off.iter().copied().fold(0.0, f64::max)
        );
    }
}
