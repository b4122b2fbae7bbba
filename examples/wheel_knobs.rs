//! What each speed knob costs in accuracy, measured on one scene.
//!
//!     cargo run --release --example wheel_knobs            # about 5 minutes on 2 cores
//!     cargo run --release --example wheel_knobs -- --quick # shorter runs, noisier means
//!     cargo run --release --example wheel_knobs -- --lateral # bin width at 12° side slip
//!
//! Base scene: the paper's wheel and load at 21.6 % slip, side slip 0, rim speed
//! 0.3 m/s, in a 2.4 × 0.3 × 0.15 m bed of two-sphere clumps of 15 mm spheres
//! (material 1311), active zone 2.5 wheel radii, DEM step 0.2 of the Rayleigh
//! step. Each variant changes one knob; the table gives the means over the
//! last seconds of the run, the standard error of the drawbar pull, the wall
//! time and the change against the base.

use clap::Parser;
use wheelsoil::bed::{self, BedSpec, TemplateSpec};
use wheelsoil::scene::run::{steady_run, SteadyResult};
use wheelsoil::scene::wheel::{Inputs, SceneConfig};
use wheelsoil::soil::bekker::{evaluate_load, BekkerParams, Wheel};

#[derive(Parser)]
struct Args {
    /// Shorter runs (1.5 s averaged over 1 s instead of 3 s over 2 s).
    #[arg(long)]
    quick: bool,
    /// Material.
    #[arg(long, default_value = "1311")]
    material: String,
    /// Instead of the sweep: the bin-width knob at 12° side slip (0.3 m against the
    /// paper's 0.48 m), for the lateral force and moments.
    #[arg(long)]
    lateral: bool,
    /// Bed cache folder (default: the user's cache).
    #[arg(long)]
    cache: Option<std::path::PathBuf>,
}

fn main() -> Result<(), String> {
    let a = Args::parse();
    let (t_end, window) = if a.quick { (1.5, 1.0) } else { (3.0, 2.0) };
    let cache = a.cache.clone().unwrap_or_else(bed::default_cache_dir);
    let base_spec = BedSpec {
        length: 2.4,
        width: 0.3,
        depth: 0.15,
        blocks: 8,
        template: TemplateSpec { radius: 0.015, ..TemplateSpec::default() },
        material: a.material.clone(),
        ..BedSpec::paper()
    };
    let mut base_cfg = SceneConfig::paper();
    base_cfg.settle_time = 0.3;
    base_cfg.ramp_time = 0.2;
    base_cfg.x0 = 0.5;
    let r = base_cfg.diameter / 2.0;
    let vc = 0.3;
    let slip = 0.216;
    let inp = Inputs { v_travel: vc * (1.0 - slip), omega: vc / r, beta: 0.0, z: 0.0 };

    type Variant = (&'static str, Box<dyn Fn(&mut BedSpec, &mut SceneConfig)>);
    let beta = if a.lateral { 12f64.to_radians() } else { 0.0 };
    let inp = Inputs { v_travel: inp.v_travel / beta.cos(), beta, ..inp };
    let variants: Vec<Variant> = if a.lateral {
        vec![("width 0.30 m, 12°", Box::new(|_, _| {})), ("width 0.48 m, 12°", Box::new(|s, _| s.width = 0.48))]
    } else {
        vec![
            ("base", Box::new(|_, _| {})),
            ("zone off (whole bed)", Box::new(|_, c| c.active_zone = f64::INFINITY)),
            ("zone 1.25 r", Box::new(|_, c| c.active_zone = 1.25)),
            ("zone 3.5 r", Box::new(|_, c| c.active_zone = 3.5)),
            ("dt 0.1 dt_R", Box::new(|_, c| c.dt_fraction = 0.1)),
            ("dt 0.3 dt_R", Box::new(|_, c| c.dt_fraction = 0.3)),
            ("spheres 20 mm", Box::new(|s, _| s.template.radius = 0.020)),
            ("spheres 12 mm", Box::new(|s, _| s.template.radius = 0.012)),
            ("depth 0.10 m", Box::new(|s, _| s.depth = 0.10)),
            ("depth 0.20 m", Box::new(|s, _| s.depth = 0.20)),
        ]
    };
    println!("scene: wheel D = {} m, W = {} N, slip {slip}, rim speed {vc} m/s, material {}, {t_end} s run, mean over the last {window} s", base_cfg.diameter, base_cfg.load, a.material);
    println!(
        "{:<22} {:>7} {:>8} {:>9} {:>7} {:>8} {:>8} {:>7} {:>8} {:>7} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "variant",
        "parts",
        "active",
        "DBP[N]",
        "±sem",
        "GTE[N]",
        "Fz[N]",
        "sink[mm]",
        "wall[s]",
        "dDBP%",
        "dsink%",
        "speedup",
        "Fside[N]",
        "Mx[Nm]",
        "Mz[Nm]"
    );
    let mut base: Option<SteadyResult> = None;
    for (name, f) in &variants {
        let mut spec = base_spec.clone();
        let mut cfg = base_cfg.clone();
        f(&mut spec, &mut cfg);
        let (b, _) = bed::load_or_make(&spec, &cache, &mut |_, _| {})?;
        let res = steady_run(&b, cfg, inp, t_end, window, 0.01)?;
        let m = &res.mean;
        let (dd, ds, sp) = match &base {
            Some(b0) => (
                100.0 * (m.drawbar_pull - b0.mean.drawbar_pull) / b0.mean.drawbar_pull.abs().max(1e-9),
                100.0 * (m.sinkage - b0.mean.sinkage) / b0.mean.sinkage,
                b0.wall / res.wall,
            ),
            None => (0.0, 0.0, 1.0),
        };
        println!("{:<22} {:>7} {:>8.0} {:>9.1} {:>7.1} {:>8.1} {:>8.1} {:>7.1} {:>8.1} {:>7.1} {:>8.1} {:>8.2} {:>8.1} {:>8.1} {:>8.1}",
                 name, res.particles, res.active_mean, m.drawbar_pull, res.dbp_sem, m.gross_traction, m.force[2],
                 1000.0 * m.sinkage, res.wall, dd, ds, sp, m.side_force, m.moment[0], m.moment[2]);
        if base.is_none() {
            base = Some(res);
        }
    }
    let p = BekkerParams::preset(&a.material)?;
    let o = evaluate_load(&p, &Wheel { radius: r, width: base_cfg.width }, base_cfg.load, slip, beta)?;
    println!(
        "{:<22} {:>7} {:>8} {:>9.1} {:>7} {:>8.1} {:>8.1} {:>7.1} {:>8} {:>7} {:>8} {:>8} {:>8.1}",
        "bekker_janosi (Tab. 4)",
        "-",
        "-",
        o.drawbar_pull,
        "-",
        o.gross_traction,
        o.fz,
        1000.0 * o.sinkage,
        "",
        "",
        "",
        "",
        o.side_force
    );
    Ok(())
}
