//! The wheel cross-check against LIGGGHTS 3.8.0 (benches/liggghts/wheel/):
//! our side of it. Reads the sphere dump of the bed LIGGGHTS settled
//! (`write_dump ... id x y z radius`, 2-sphere clumps of 9.5 mm spheres at a
//! centre distance of 0.7 r), pairs the spheres back into clumps (the two
//! spheres of a clump are the only pair at exactly 0.7 r), places our
//! template at each clump's centre and axis, and drives the paper's wheel
//! (position mode) through it at a fixed centre height.
//!
//!     cargo run --release --example liggghts_wheel -- --dump bed.dump surface
//!     cargo run --release --example liggghts_wheel -- --dump bed.dump run --sinkage 0.03 --out ours.csv
//!
//! Frames: LIGGGHTS has its floor at z = 0; ours has the floor at −depth and
//! the surface at 0, so every z is shifted by the measured mean surface height
//! `zero`: our z = 0 lies 2 mm below the wheel's start (the scene starts the
//! wheel 2 mm above its z = 0). The wheel centre is held at s + r − sinkage
//! (LIGGGHTS frame), s the mean of the column tops
//! ([`wheelsoil::bed::measure::surface`]); `surface` prints s and the heights
//! in.wheel needs.
//!
//! Protocol (the same in in.wheel): the wheel starts at rest with its lowest
//! point 2 mm above the highest sphere top (rounded up to whole steps of the
//! lowering), is lowered at 0.2 m/s to its height
//! (the scene's position-mode start-up), waits until `--settle`, then travels
//! at v = rim·(1 − slip) and spins at rim/r from that instant on (no ramp).
//! The CSV has one row per 0.01 s (100 DEM steps of 1e-4 s), the soil's force
//! and moment about the wheel centre averaged over the row's steps, world frame.

use clap::{Parser, Subcommand};
use nalgebra::{UnitQuaternion, Vector3};
use std::io::Write;
use wheelsoil::bed::{measure, BedBody, TemplateSpec};
use wheelsoil::dem::{ClumpTemplate, Material};
use wheelsoil::scene::wheel::{Bin, Inputs, SceneConfig, WheelScene};

#[derive(Parser)]
struct Args {
    /// LIGGGHTS sphere dump of the settled bed.
    #[arg(long)]
    dump: std::path::PathBuf,
    /// Box length along x [m] (LIGGGHTS walls at 0 and this).
    #[arg(long, default_value_t = 0.8)]
    length: f64,
    /// Box width along y [m] (walls at ± half).
    #[arg(long, default_value_t = 0.48)]
    width: f64,
    /// Particle–geometry friction (default: material 1311's 0.45).
    #[arg(long)]
    mu_pg: Option<f64>,
    /// Particle–geometry rolling friction (default: 1311's 0.15).
    #[arg(long)]
    mu_r_pg: Option<f64>,
    /// Particle–geometry restitution (default: 1311's 0.5).
    #[arg(long)]
    e_pg: Option<f64>,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Print the bed's clumps, mean surface height and overlaps.
    Surface,
    /// Run the wheel and write the force series.
    Run {
        /// Depth of the wheel's lowest point below the mean surface [m].
        #[arg(long)]
        sinkage: f64,
        /// Rim speed omega·r [m/s].
        #[arg(long, default_value_t = 0.3)]
        rim: f64,
        /// Slip ratio.
        #[arg(long, default_value_t = 0.216)]
        slip: f64,
        /// Start of travel [s] (the wheel is lowered before).
        #[arg(long, default_value_t = 0.3)]
        settle: f64,
        /// End of the run [s].
        #[arg(long, default_value_t = 1.1)]
        t_end: f64,
        /// Start position of the wheel centre [m].
        #[arg(long, default_value_t = 0.28)]
        x0: f64,
        /// Output CSV.
        #[arg(long)]
        out: std::path::PathBuf,
    },
}

const RADIUS: f64 = 0.0095;
const DT: f64 = 1e-4;
const WHEEL_D: f64 = 0.5349;

/// Spheres (x, y, z) of the dump, in id order.
fn read_dump(path: &std::path::Path) -> Result<Vec<[f64; 3]>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    for l in lines.by_ref() {
        if l.starts_with("ITEM: ATOMS") {
            let cols: Vec<&str> = l.split_whitespace().skip(2).collect();
            if cols != ["id", "x", "y", "z", "radius"] {
                return Err(format!("{}: columns {cols:?}, expected id x y z radius", path.display()));
            }
            break;
        }
    }
    let mut rows: Vec<(u64, [f64; 3])> = Vec::new();
    for l in lines {
        let v: Vec<f64> = l
            .split_whitespace()
            .map(|s| s.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{l}: {e}"))?;
        if v.len() != 5 {
            return Err(format!("{}: row {l:?} has {} columns", path.display(), v.len()));
        }
        if (v[4] - RADIUS).abs() > 1e-9 {
            return Err(format!("{}: radius {} is not {RADIUS}", path.display(), v[4]));
        }
        rows.push((v[0] as u64, [v[1], v[2], v[3]]));
    }
    rows.sort_by_key(|r| r.0);
    Ok(rows.into_iter().map(|r| r.1).collect())
}

/// Pair the spheres into clumps: LIGGGHTS numbers a clump's spheres
/// consecutively; each pair is checked to sit at the template's centre
/// distance (to the dump's 15 digits), so a misnumbered dump is refused.
fn clumps(spheres: &[[f64; 3]], t: &ClumpTemplate, dist: f64) -> Result<Vec<BedBody>, String> {
    if !spheres.len().is_multiple_of(2) {
        return Err(format!("{} spheres: not pairs", spheres.len()));
    }
    let o0 = t.offsets[0];
    let mut out = Vec::with_capacity(spheres.len() / 2);
    for (k, p) in spheres.chunks(2).enumerate() {
        let a = Vector3::from(p[0]);
        let b = Vector3::from(p[1]);
        let d = (b - a).norm();
        if (d - dist).abs() > 1e-9 {
            return Err(format!("clump {k}: sphere distance {d} m, expected {dist} m"));
        }
        let mid = 0.5 * (a + b);
        let q = UnitQuaternion::rotation_between(&o0, &(a - mid))
            .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
        let err = ((mid + q * o0) - a).norm().max(((mid + q * t.offsets[1]) - b).norm());
        if err > 1e-9 {
            return Err(format!("clump {k}: template misplaced by {err} m"));
        }
        out.push(BedBody { template: 0, pos: [mid.x, mid.y, mid.z], orient: [q.w, q.i, q.j, q.k] });
    }
    Ok(out)
}

/// Heights of one run, LIGGGHTS frame (floor at 0).
struct Plan {
    /// Wheel centre while rolling: `sinkage` below the mean surface.
    wz: f64,
    /// Start height: the lowest point 2 mm above the highest sphere top
    /// (so the wheel starts touching nothing), rounded up to whole steps of
    /// the 0.2 m/s lowering.
    wzs: f64,
    /// DEM steps of the lowering.
    ndown: usize,
    /// Height of our frame's z = 0 (the scene starts the wheel's lowest
    /// point 2 mm above its z = 0).
    zero: f64,
}

fn plan(surf: &measure::Surface, r: f64, sinkage: f64) -> Plan {
    let wz = surf.mean + r - sinkage;
    let step = 0.2 * DT;
    let ndown = ((surf.max + 0.002 + r - wz) / step).ceil() as usize;
    let wzs = wz + ndown as f64 * step;
    Plan { wz, wzs, ndown, zero: wzs - r - 0.002 }
}

fn main() -> Result<(), String> {
    let a = Args::parse();
    let mut material = Material::resolve("1311")?;
    material.friction_pg = a.mu_pg.unwrap_or(material.friction_pg);
    material.rolling_friction_pg = a.mu_r_pg.unwrap_or(material.rolling_friction_pg);
    material.restitution_pg = a.e_pg.unwrap_or(material.restitution_pg);
    material.validate()?;
    let ts = TemplateSpec::default();
    let template = ts.template(material.density)?;
    let templates = vec![template.clone()];
    let spheres = read_dump(&a.dump)?;
    let mut bodies = clumps(&spheres, &template, ts.distance * ts.radius)?;
    let surf = measure::surface(&bodies, &templates, a.length, a.width, measure::column(&templates));
    let s = surf.mean;
    let r = WHEEL_D / 2.0;
    match a.cmd {
        Cmd::Surface => {
            let walls = measure::Walls { floor: 0.0, side: Some(a.width / 2.0), ends: Some(a.length) };
            let ov = measure::max_overlap(&bodies, &templates, [None, None], &walls);
            println!(
                "SURFACE clumps={} spheres={} surface_mean={s:.6} surface_std={:.6} min={:.6} max={:.6} columns={} max_overlap_ratio={ov:.4}",
                bodies.len(),
                spheres.len(),
                surf.std,
                surf.min,
                surf.max,
                surf.columns
            );
            // LIGGGHTS' heights (floor at 0) for the two sinkages of the issue.
            for d in [0.03, 0.045] {
                let p = plan(&surf, r, d);
                println!("PLAN sinkage={d} wz={:.9} wzs={:.9} ndown={} zero={:.9}", p.wz, p.wzs, p.ndown, p.zero);
            }
        }
        Cmd::Run { sinkage, rim, slip, settle, t_end, x0, out } => {
            let mut cfg = SceneConfig::paper();
            cfg.position_mode = true;
            cfg.active_zone = f64::INFINITY;
            cfg.active_depth = f64::INFINITY;
            cfg.threads = Some(1);
            cfg.x0 = x0;
            cfg.settle_time = settle;
            // One DEM step: the velocities jump, as move/mesh starts them in LIGGGHTS.
            cfg.ramp_time = DT;
            // dt = 1e-4 s exactly as LIGGGHTS (the fraction of our Rayleigh step).
            cfg.dt_fraction = DT / material.rayleigh_dt(RADIUS);
            let p = plan(&surf, r, sinkage);
            if p.ndown as f64 * DT > settle {
                return Err(format!("settle = {settle} s is shorter than the lowering ({} steps)", p.ndown));
            }
            for b in &mut bodies {
                b.pos[2] -= p.zero;
            }
            let bin = Bin { length: a.length, width: a.width, depth: p.zero };
            let list: Vec<_> = bodies.iter().map(|b| (b.template, b.position(), b.rotation())).collect();
            let mut scene = WheelScene::new(cfg, material, templates, &list, bin)?;
            eprintln!(
                "bed: {} clumps, surface {s:.5} m, wz {:.6}, zero {:.6}, {} steps down, dt {:.3e} s",
                list.len(),
                p.wz,
                p.zero,
                p.ndown,
                scene.dt()
            );
            let inp = Inputs { v_travel: rim * (1.0 - slip), omega: rim / r, beta: 0.0, z: p.wz - p.zero };
            let mut f = std::io::BufWriter::new(std::fs::File::create(&out).map_err(|e| e.to_string())?);
            writeln!(f, "t,x,z,fx,fy,fz,mx,my,mz").map_err(|e| e.to_string())?;
            let h = 100.0 * DT;
            let n = (t_end / h).round() as usize;
            let t0 = std::time::Instant::now();
            let start = scene.body_positions();
            for k in 0..n {
                let o = scene.advance(h, &inp).map_err(|e| e.message)?;
                if k == 0 || k == 3 {
                    // At 0.01 s the wheel reaches the highest sphere top, at 0.04 s it
                    // carries a few newtons: how far the bed moved in our engine, which
                    // starts it from positions alone, without LIGGGHTS' contact history.
                    let now = scene.body_positions();
                    let m = now.len() as f64;
                    let dz = now.iter().zip(&start).map(|(a, b)| a.z - b.z).sum::<f64>() / m;
                    let dmax = now.iter().zip(&start).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
                    eprintln!(
                        "BED t {:.2} s: mean dz {:.3e} m, largest displacement {:.3e} m, wheel Fz {:.2} N",
                        (k + 1) as f64 * h,
                        dz,
                        dmax,
                        o.force_world[2]
                    );
                }
                let (fw, mw) = (o.force_world, o.moment_world);
                writeln!(
                    f,
                    "{:.4},{:.6},{:.6},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4}",
                    (k + 1) as f64 * h,
                    o.x,
                    o.z,
                    fw[0],
                    fw[1],
                    fw[2],
                    mw[0],
                    mw[1],
                    mw[2]
                )
                .map_err(|e| e.to_string())?;
                if (k + 1) % 10 == 0 {
                    eprintln!(
                        "t {:.2} s  x {:.4}  Fx {:8.1}  Fz {:8.1}  My {:8.2}  wall {:.0} s",
                        (k + 1) as f64 * h,
                        o.x,
                        fw[0],
                        fw[2],
                        mw[1],
                        t0.elapsed().as_secs_f64()
                    );
                }
            }
        }
    }
    Ok(())
}
