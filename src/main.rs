//! `wheelsoil`: command-line tools around the wheel–soil crate.
//!
//! - `wheelsoil bed`: make (or load through the cache) a soil bed, print its
//!   figures, optionally write it and VTK files.
//! - `wheelsoil repose`: the angle of repose, by the lifted-cylinder test or
//!   the draw-down box (`--protocol`); `--json` prints one JSON object.
//!
//! Examples:
//!
//!     wheelsoil bed --preset small
//!     wheelsoil bed --preset paper --vtk out/bed
//!     wheelsoil bed --preset paper --length 0.603 --blocks 1      # one paper block
//!     wheelsoil repose --material 1111
//!     wheelsoil repose --material 1311 --shape tetrahedron   # equal-volume tetrahedron
//!     wheelsoil repose --material 1311 --protocol drawdown --json
//!     wheelsoil calibrate resources/calibrate/example.toml --dry-run
//!
//! - `wheelsoil calibrate`: search the particle model's undetermined choices
//!   against named targets (README "Calibrating the particle model").

use clap::{Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;
use wheelsoil::bed::{self, BedSpec, MakeOptions, Shape, SizeSpec, TemplateSpec};
use wheelsoil::io::container::{Cache, CacheOutcome};

#[derive(Parser)]
#[command(name = "wheelsoil", version, about = "Wheel–soil DEM tools: soil beds and material tests")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Clone, Copy, ValueEnum)]
enum Preset {
    /// The paper's bed: 3.015 × 0.48 × 0.60 m, five blocks.
    Paper,
    /// A CI-sized bed: 0.9 × 0.3 × 0.12 m, 15 mm spheres.
    Small,
}

#[derive(clap::Args, Clone)]
struct TemplateArgs {
    /// Spheres per particle (1–4 in a line; a triangle has 3, a tetrahedron 4).
    #[arg(long)]
    spheres: Option<usize>,
    /// Sphere radius [m].
    #[arg(long)]
    radius: Option<f64>,
    /// Centre distance of neighbouring spheres [sphere radii]; with a
    /// non-line --shape and no --distance: the distance whose union volume
    /// equals the default template's at this radius (keeps the particle count).
    #[arg(long)]
    distance: Option<f64>,
    /// Arrangement of the spheres: line (default), triangle (3 spheres,
    /// equilateral, edge = distance) or tetrahedron (4 spheres, regular,
    /// edge = distance).
    #[arg(long, value_parser = Shape::parse)]
    shape: Option<Shape>,
    /// Radius of each particle's last sphere over --radius, in (0, 1]
    /// (1: equal spheres); the centre distances stay --distance radii.
    #[arg(long)]
    radius_ratio: Option<f64>,
    /// Width of the clump-scale distribution about the median (0: one size;
    /// part of the bed's key, so a line bed of several sizes is cached too).
    #[arg(long)]
    size_spread: Option<f64>,
    /// Shape of the size distribution: uniform (scale in 1 ± spread) or
    /// lognormal (σ of ln scale = spread).
    #[arg(long, value_parser = bed::SizeDistribution::parse)]
    size_distribution: Option<bed::SizeDistribution>,
    /// Size classes (odd; the middle one is the median).
    #[arg(long)]
    size_classes: Option<usize>,
}

impl TemplateArgs {
    /// Apply a calibrated preset's particle choices (when `material` names
    /// one) and then the flags to `t`; returns the shape and size. The
    /// preset's distance is in radii, so it applies at any radius.
    fn apply_for(&self, material: &str, t: &mut TemplateSpec) -> Result<(Shape, SizeSpec), String> {
        let mut size = SizeSpec::mono();
        let mut args = TemplateArgs { ..self.clone() };
        if let Some((shape, pt, ps)) = wheelsoil::calibrate::preset::choices_of(material)? {
            let given = self.shape.is_some()
                || self.spheres.is_some()
                || self.distance.is_some()
                || self.radius_ratio.is_some();
            if !given {
                args.shape = Some(shape);
                args.spheres = Some(pt.spheres);
                args.distance = Some(pt.distance);
                args.radius_ratio = Some(pt.radius_ratio);
            }
            size = ps;
        }
        if let Some(v) = self.size_spread {
            size.spread = v;
        }
        if let Some(v) = self.size_distribution {
            size.distribution = v;
        }
        if let Some(v) = self.size_classes {
            size.classes = v;
        }
        size.validate()?;
        Ok((args.apply(t)?, size))
    }

    /// Apply the flags to `t`; returns the shape.
    fn apply(&self, t: &mut TemplateSpec) -> Result<Shape, String> {
        let shape = self.shape.unwrap_or_default();
        if let Some(v) = self.radius {
            t.radius = v;
        }
        if let Some(v) = self.spheres {
            t.spheres = v;
        } else if let Some(n) = shape.spheres() {
            t.spheres = n;
        }
        if let Some(v) = self.radius_ratio {
            t.radius_ratio = v;
        }
        if let Some(v) = self.distance {
            t.distance = v;
        } else if shape != Shape::Line {
            let line = TemplateSpec { radius: t.radius, ..TemplateSpec::default() };
            let v = line.template(1.0)?.volume;
            t.distance = t.with_volume(shape, v)?.distance;
        }
        t.validate_shaped(shape)?;
        Ok(shape)
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// Make or load a soil bed and print its figures.
    Bed {
        /// Starting point; the options below override its fields.
        #[arg(long, value_enum, default_value = "paper")]
        preset: Preset,
        /// Bin length [m].
        #[arg(long)]
        length: Option<f64>,
        /// Bin width [m].
        #[arg(long)]
        width: Option<f64>,
        /// Soil depth [m].
        #[arg(long)]
        depth: Option<f64>,
        /// Blocks along x.
        #[arg(long)]
        blocks: Option<usize>,
        #[command(flatten)]
        template: TemplateArgs,
        /// Material: "1311", "1111" (their calibrated particle unless the
        /// particle flags are given), "1311-lit", "1111-lit" (the flags'
        /// particle), a preset or a material file.
        #[arg(long)]
        material: Option<String>,
        /// Seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Time step as a fraction of the Rayleigh step.
        #[arg(long)]
        dt_fraction: Option<f64>,
        /// Periodic along y instead of side walls.
        #[arg(long)]
        periodic_y: bool,
        /// Cache folder (default: $WHEELSOIL_CACHE, $XDG_CACHE_HOME/wheelsoil or ~/.cache/wheelsoil).
        #[arg(long)]
        cache_dir: Option<PathBuf>,
        /// Make the bed even when the cache holds it (the cache is still updated).
        #[arg(long)]
        remake: bool,
        /// Load this bed file instead of making one (refused unless made from the same spec).
        #[arg(long)]
        load: Option<PathBuf>,
        /// Also write the bed to this file.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write bed.vtk and box.vtk (and settling frames with --every) into this folder.
        #[arg(long)]
        vtk: Option<PathBuf>,
        /// With --vtk: a frame every N steps while settling (makes the bed).
        #[arg(long, default_value_t = 0)]
        every: usize,
        /// Rayon threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Angle of repose by the lifted-cylinder test or the draw-down box.
    Repose {
        /// Material(s): "1311", "1111" (their calibrated particle unless the
        /// particle flags are given), "1311-lit", "1111-lit" (the flags'
        /// particle), a preset or a material file; repeat for several
        /// (default: 1311 and 1111; with --json: 1311).
        #[arg(long)]
        material: Vec<String>,
        /// Protocol: cylinder (a cylinder lifted off a fill) or drawdown (a
        /// box's front gate removed, the slope left standing).
        #[arg(long, value_parser = bed::repose::Protocol::parse, default_value = "cylinder")]
        protocol: bed::repose::Protocol,
        #[command(flatten)]
        template: TemplateArgs,
        /// Cylinder inner diameter [m] (cylinder).
        #[arg(long)]
        diameter: Option<f64>,
        /// Box length from the back wall to the gate [m] (drawdown).
        #[arg(long)]
        box_length: Option<f64>,
        /// Box width across, periodic [m] (drawdown).
        #[arg(long)]
        box_depth: Option<f64>,
        /// Settled fill height [m].
        #[arg(long)]
        fill_height: Option<f64>,
        /// Lift speed [m/s] (cylinder).
        #[arg(long)]
        lift_speed: Option<f64>,
        /// Seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Print exactly one JSON object on stdout (one material only).
        #[arg(long)]
        json: bool,
        /// Write the final heap as VTK into this folder.
        #[arg(long)]
        vtk: Option<PathBuf>,
        /// Print the heap profile.
        #[arg(long)]
        profile: bool,
        /// Rayon threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Search the particle model's undetermined choices against named targets.
    Calibrate(CalibrateArgs),
}

/// Arguments of `wheelsoil calibrate`.
#[derive(clap::Args)]
struct CalibrateArgs {
    /// The calibration file (TOML; README "Calibrating the particle model").
    config: PathBuf,
    /// Candidate seeds run at once, one per thread (default: the cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Folder of the table (calibration.csv, calibration.md).
    #[arg(long, default_value = "calibration")]
    out: PathBuf,
    /// Cache folder: results under its calibrate/ (default: the beds' cache).
    #[arg(long)]
    cache_dir: Option<PathBuf>,
    /// List the candidates and the number of runs (and how many are cached); run nothing.
    #[arg(long)]
    dry_run: bool,
    /// Write the best candidate as a new named preset (never 1311 or 1111).
    #[arg(long)]
    save_preset: Option<String>,
    /// Folder of presets (default: $WHEELSOIL_PRESETS or the crate's resources/presets).
    #[arg(long)]
    presets_dir: Option<PathBuf>,
    /// Replace an existing preset of that name.
    #[arg(long)]
    force: bool,
    /// No progress output.
    #[arg(long, short)]
    quiet: bool,
}

/// Peak resident memory of this process [MiB] (Linux: VmHWM).
fn peak_memory_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Progress: a bar on a terminal, stage lines otherwise, nothing when quiet.
struct Progress {
    bar: Option<ProgressBar>,
    quiet: bool,
    stage: String,
}

impl Progress {
    fn new(quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(1000);
            b.set_style(
                ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {percent:>3}% {msg}")
                    .unwrap()
                    .progress_chars("=> "),
            );
            b
        });
        Progress { bar, quiet, stage: String::new() }
    }
    fn update(&mut self, msg: &str, f: f64) {
        if let Some(b) = &self.bar {
            b.set_position((f.clamp(0.0, 1.0) * 1000.0) as u64);
            b.set_message(msg.to_string());
        } else if !self.quiet {
            let stage = msg.split(':').next().unwrap_or("").to_string();
            if stage != self.stage {
                eprintln!("{msg}");
                self.stage = stage;
            }
        }
    }
    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.cmd {
        Cmd::Calibrate(a) => calibrate_cmd(a),
        Cmd::Bed {
            preset,
            length,
            width,
            depth,
            blocks,
            template,
            material,
            seed,
            dt_fraction,
            periodic_y,
            cache_dir,
            remake,
            load,
            out,
            vtk,
            every,
            threads,
            quiet,
        } => {
            let mut spec = match preset {
                Preset::Paper => BedSpec::paper(),
                Preset::Small => BedSpec::small(),
            };
            if let Some(v) = length {
                spec.length = v;
            }
            if let Some(v) = width {
                spec.width = v;
            }
            if let Some(v) = depth {
                spec.depth = v;
            }
            if let Some(v) = blocks {
                spec.blocks = v;
            }
            if let Some(v) = material {
                spec.material = v;
            }
            let (shape, size) = template.apply_for(&spec.material, &mut spec.template)?;
            if let Some(v) = seed {
                spec.seed = v;
            }
            if let Some(v) = dt_fraction {
                spec.dt_fraction = v;
            }
            if periodic_y {
                spec.side_walls = false;
            }
            spec.validate()?;
            with_threads(threads, || bed_cmd(spec, shape, size, cache_dir, remake, load, out, vtk, every, quiet))
        }
        Cmd::Repose {
            material,
            protocol,
            template,
            diameter,
            box_length,
            box_depth,
            fill_height,
            lift_speed,
            seed,
            json,
            vtk,
            profile,
            threads,
            quiet,
        } => {
            let materials = match (material.len(), json) {
                (0, true) => vec!["1311".to_string()],
                (0, false) => vec!["1311".to_string(), "1111".to_string()],
                (n, true) if n > 1 => {
                    return Err(format!("--json prints one object: give one --material, not {n}"));
                }
                _ => material,
            };
            with_threads(threads, || {
                for m in &materials {
                    let mut spec = bed::repose::ReposeSpec::standard(m);
                    spec.protocol = protocol;
                    (spec.shape, spec.size) = template.apply_for(m, &mut spec.template)?;
                    for (f, v) in [
                        (&mut spec.diameter, diameter),
                        (&mut spec.box_length, box_length),
                        (&mut spec.box_depth, box_depth),
                        (&mut spec.fill_height, fill_height),
                        (&mut spec.lift_speed, lift_speed),
                    ] {
                        if let Some(v) = v {
                            *f = v;
                        }
                    }
                    if let Some(v) = seed {
                        spec.seed = v;
                    }
                    let mut p = Progress::new(quiet);
                    let r = bed::repose::run(&spec, &mut |m, f| p.update(m, f))?;
                    p.finish();
                    if json {
                        println!("{}", r.to_json(&spec));
                    } else {
                        print_repose(m, &spec, &r, profile);
                    }
                    if let Some(d) = &vtk {
                        let path = repose_vtk(d, m, &r)?;
                        if !json {
                            println!("  vtk              = {}", path.display());
                        }
                    }
                    bed::repose::require_angle(&spec, r.angle_deg, r.fit.points)?;
                }
                Ok(())
            })
        }
    }
}

fn calibrate_cmd(a: CalibrateArgs) -> Result<(), String> {
    let mut argv: Vec<String> = std::env::args().collect();
    argv[0] = "wheelsoil".into();
    wheelsoil::calibrate::command::run(&wheelsoil::calibrate::command::Options {
        config: a.config,
        jobs: a.jobs,
        out: a.out,
        cache_dir: a.cache_dir,
        dry_run: a.dry_run,
        save_preset: a.save_preset,
        presets_dir: a.presets_dir,
        force: a.force,
        quiet: a.quiet,
        command: argv.join(" "),
    })
}

fn print_repose(m: &str, spec: &bed::repose::ReposeSpec, r: &bed::repose::ReposeResult, profile: bool) {
    println!("repose material = {m}");
    match r.protocol {
        bed::repose::Protocol::Cylinder => println!(
            "  test             = lifted cylinder, D = {} m, fill {} m, lift {} m/s",
            spec.diameter, spec.fill_height, spec.lift_speed
        ),
        bed::repose::Protocol::DrawDown => println!(
            "  test             = draw-down box, {} m long, {} m across (periodic), fill {} m",
            spec.box_length, spec.box_depth, spec.fill_height
        ),
    }
    println!(
        "  template         = {} {} spheres, r = {} m, distance {} r, last sphere {} r, volume {:.4e} m3",
        spec.shape.name(),
        spec.template.spheres,
        spec.template.radius,
        spec.template.distance,
        spec.template.radius_ratio,
        r.templates[0].volume
    );
    println!("  particles        = {} (of {} filled)", r.particles, r.filled);
    println!("  bulk density     = {:.0} kg/m3 (fill before release)", r.bulk_density);
    println!("  angle of repose  = {:.1} deg ({} profile points fitted)", r.angle_deg, r.fit.points);
    println!("  heap             = {:.3} m high, {:.3} m extent", r.fit.height, r.fit.extent);
    println!("  simulated        = {:.2} s in {:.1} s wall", r.simulated, r.seconds);
    if profile {
        for (x, z) in &r.fit.profile {
            println!("  profile {x:.4} {z:.4}");
        }
    }
}

fn repose_vtk(d: &std::path::Path, m: &str, r: &bed::repose::ReposeResult) -> Result<PathBuf, String> {
    let b = bed::Bed {
        spec: BedSpec::small(),
        templates: r.templates.clone(),
        bodies: r.bodies.clone(),
        stats: bed::BedStats {
            particles: r.particles,
            spheres: 0,
            bulk_density: r.bulk_density,
            solid_fraction: f64::NAN,
            surface_mean: f64::NAN,
            surface_std: f64::NAN,
            max_overlap_ratio: f64::NAN,
            make_seconds: r.seconds,
        },
    };
    let path = d.join(format!("repose-{}-{}.vtk", r.protocol.name(), m.replace(['/', '#'], "_")));
    wheelsoil::io::vtk::write(&path, &bed::vtk::bed_points(&b, "repose heap")?)?;
    Ok(path)
}

fn with_threads(threads: Option<usize>, f: impl FnOnce() -> Result<(), String> + Send) -> Result<(), String> {
    match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| format!("threads = {n}: {e}"))?
            .install(f),
        None => f(),
    }
}

#[allow(clippy::too_many_arguments)]
fn bed_cmd(
    spec: BedSpec,
    shape: Shape,
    size: SizeSpec,
    cache_dir: Option<PathBuf>,
    remake: bool,
    load: Option<PathBuf>,
    out: Option<PathBuf>,
    vtk: Option<PathBuf>,
    every: usize,
    quiet: bool,
) -> Result<(), String> {
    let t0 = Instant::now();
    let mut p = Progress::new(quiet);
    let cache = Cache { dir: cache_dir.unwrap_or_else(bed::default_cache_dir) };
    // The size is part of the bed's spec and key; the shape is not.
    let spec = BedSpec { size, ..spec };
    let line = shape == Shape::Line;
    if !line && (load.is_some() || out.is_some()) {
        return Err(format!(
            "--shape {}: the shape is not part of the bed key, so such a bed is neither cached, loaded nor saved \
             (--load/--out); it is made, measured and optionally written as VTK",
            shape.name(),
        ));
    }
    let (bed, how) = if let Some(path) = &load {
        (bed::load(path, Some(&spec))?, format!("loaded {}", path.display()))
    } else if !line || remake || (every > 0 && vtk.is_some()) {
        let mut frame = 0usize;
        let dir = vtk.clone();
        let mut opts = MakeOptions {
            frame_every: if dir.is_some() { every } else { 0 },
            on_frame: dir.map(|d| {
                Box::new(move |stage: &str, w: &wheelsoil::dem::World| {
                    let path = d.join(format!("frame-{frame:05}.vtk"));
                    frame += 1;
                    let title = format!("{stage} t = {:.4} s", w.time());
                    if let Err(e) = bed::vtk::world_points(w, &title).and_then(|b| wheelsoil::io::vtk::write(&path, &b))
                    {
                        eprintln!("warning: {e}");
                    }
                }) as Box<dyn FnMut(&str, &wheelsoil::dem::World)>
            }),
        };
        let (bed, log) = bed::make_bed_sized(&spec, shape, &size, &mut opts, &mut |m, f| p.update(m, f))?;
        print_log(&log);
        if line {
            let path = cache.path_for("bed", &spec.key());
            bed::save(&bed, &path)?;
            (bed, format!("made and cached in {}", path.display()))
        } else {
            (bed, "made (not cached: non-line shape)".to_string())
        }
    } else {
        let (bed, outcome) = bed::load_or_make(&spec, &cache.dir, &mut |m, f| p.update(m, f))?;
        let how = match outcome {
            CacheOutcome::Loaded(path) => format!("loaded from cache {}", path.display()),
            CacheOutcome::Made(path, None) => format!("made and cached in {}", path.display()),
            CacheOutcome::Made(path, Some(why)) => {
                format!("made and cached in {} (cached file refused: {why})", path.display())
            }
        };
        (bed, how)
    };
    p.finish();
    let seconds = t0.elapsed().as_secs_f64();
    let s = &bed.stats;
    let t = &bed.spec.template;
    println!("bed {how}");
    println!(
        "  box              = {} x {} m, soil depth {} m, {} blocks, side walls {}",
        spec.length, spec.width, spec.depth, spec.blocks, spec.side_walls
    );
    println!(
        "  template         = {} {} spheres, r = {} m, distance {} r, last sphere {} r, volume {:.4e} m3",
        shape.name(),
        t.spheres,
        t.radius,
        t.distance,
        t.radius_ratio,
        bed.templates[0].volume
    );
    if !size.is_mono() {
        println!(
            "  size             = {} spread {}, {} classes (radii {:.4e} to {:.4e} m)",
            size.distribution.name(),
            size.spread,
            bed.templates.len(),
            bed.templates.iter().map(|t| t.radii[0]).fold(f64::INFINITY, f64::min),
            bed.templates.iter().map(|t| t.radii[0]).fold(0.0, f64::max)
        );
    }
    println!("  material         = {}, seed {}, dt_fraction {}", spec.material, spec.seed, spec.dt_fraction);
    println!("  particles        = {}", s.particles);
    println!("  spheres          = {}", s.spheres);
    println!("  bulk density     = {:.1} kg/m3", s.bulk_density);
    println!("  solid fraction   = {:.4}", s.solid_fraction);
    println!("  surface          = mean {:.5} m, std {:.5} m", s.surface_mean, s.surface_std);
    println!("  largest overlap  = {:.4} r", s.max_overlap_ratio);
    println!("  make time        = {:.1} s (when made)", s.make_seconds);
    println!("  this run         = {seconds:.3} s");
    if let Some(m) = peak_memory_mib() {
        println!("  peak memory      = {m:.1} MiB (VmHWM)");
    }
    if let Some(path) = &out {
        bed::save(&bed, path)?;
        println!("  written          = {}", path.display());
    }
    if let Some(d) = &vtk {
        bed::vtk::write_bed(&bed, d)?;
        println!("  vtk              = {}", d.display());
    }
    Ok(())
}

fn print_log(log: &bed::FactoryLog) {
    println!("factory: inserted {} in the block", log.inserted);
    for (name, r) in
        [("block settle", &log.block), ("relax bin", &log.relax_bin), ("relax trimmed", &log.relax_trimmed)]
    {
        if let Some(r) = r {
            println!(
                "  {name:<14}: {:.3} s simulated, {} steps, KE/particle {:.2e} J, {}, {:.1} s wall",
                r.time,
                r.steps,
                r.ke_per_particle,
                if r.settled { "settled" } else { "time cap" },
                r.seconds
            );
        }
    }
    println!(
        "  block overlap {:.4} r; removed: {} at the end walls, {} by the trim, {} by the final trim",
        log.block_max_overlap, log.removed_at_ends, log.trimmed, log.final_trimmed
    );
}
