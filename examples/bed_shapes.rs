//! Clump shapes at the default template's union volume (so the paper's
//! particle count is kept): for each [`Shape`] the centre distance, volume,
//! extent and principal inertia ratio; and, with `--block LENGTH`, the solid
//! fraction and bulk density of one settled periodic block of the paper's
//! cross-section (0.48 m wide with side walls, 0.60 m deep) of that length.
//!
//!     cargo run --release --example bed_shapes                      # the table
//!     cargo run --release --example bed_shapes -- --block 0.2 triangle
//!     cargo run --release --example bed_shapes -- --block 0.2 tetrahedron --distance 0.5 --material 1111
//!
//! The block's density box spans the whole (periodic) block length, one
//! particle length in from the side walls and the floor, and up to one
//! particle length below the block's mean surface; the figure is the
//! factory's stage 1 (before the bin relaxation and the trim).

use wheelsoil::bed::{self, measure, BedSpec, MakeOptions, Shape, TemplateSpec};

fn arg<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).map(|s| s.as_str())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("{e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let line = TemplateSpec::default();
    let target = line.template(1.0)?.volume;
    let sphere = 4.0 / 3.0 * std::f64::consts::PI * line.radius.powi(3);
    println!(
        "default template: {} spheres, distance {} r, union volume {target:.5e} m3 = {:.4} sphere volumes",
        line.spheres,
        line.distance,
        target / sphere
    );
    for shape in Shape::ALL {
        let t = if shape == Shape::Line { line.clone() } else { line.with_volume(shape, target)? };
        let c = t.template_shaped(shape, 1.0)?;
        let i = c.inertia;
        println!(
            "  {:<11} spheres {}  distance {:.4} r  volume {:.5e} m3 ({:+.3} %)  extent {:.2} r  bounding radius {:.3} r  inertia max/min {:.3}",
            shape.name(),
            t.spheres,
            t.distance,
            c.volume,
            100.0 * (c.volume / target - 1.0),
            t.extent_shaped(shape) / t.radius,
            c.bounding_radius / t.radius,
            i.max() / i.min()
        );
    }
    let Some(length) = arg(&args, "--block") else { return Ok(()) };
    let length: f64 = length.parse().map_err(|e| format!("--block {length}: {e}"))?;
    let shape = args.iter().find_map(|a| Shape::parse(a).ok()).unwrap_or(Shape::Line);
    let mut spec = BedSpec { length, blocks: 1, ..BedSpec::paper() };
    if let Some(m) = arg(&args, "--material") {
        spec.material = m.into();
    }
    spec.template = match arg(&args, "--distance") {
        Some(d) => TemplateSpec {
            spheres: shape.spheres().unwrap_or(line.spheres),
            distance: d.parse().map_err(|e| format!("--distance {d}: {e}"))?,
            ..line.clone()
        },
        None if shape == Shape::Line => line.clone(),
        None => line.with_volume(shape, target)?,
    };
    let mat = spec.material()?;
    let templates = vec![spec.template.template_shaped(shape, mat.density)?];
    let t0 = std::time::Instant::now();
    let (block, rep) = bed::settle_block(&spec, &templates, &mut MakeOptions::default(), &mut |m, f| {
        if f == 0.0 {
            eprintln!("{m}");
        }
    })?;
    let col = measure::column(&templates);
    let surf = measure::surface(&block, &templates, length, spec.width, col);
    let hw = 0.5 * spec.width;
    let lo = nalgebra::Vector3::new(0.0, -hw + col, -spec.depth + col);
    let hi = nalgebra::Vector3::new(length, hw - col, surf.mean.min(0.0) - col);
    let phi = measure::solid_fraction(&block, &templates, &lo, &hi);
    let paper = 3.015 * 0.48 * 0.60 * phi / templates[0].volume;
    println!(
        "block {} x {} x {} m, {} {} spheres distance {:.4} r, material {}: {} particles, settled {} ({:.2} s simulated), \
         solid fraction {phi:.4}, bulk density {:.0} kg/m3, surface {:.4} ± {:.4} m, largest overlap {:.3} r, \
         {paper:.0} particles in the paper's bed at this solid fraction; {:.0} s wall",
        length,
        spec.width,
        spec.depth,
        shape.name(),
        spec.template.spheres,
        spec.template.distance,
        spec.material,
        block.len(),
        rep.stage.settled,
        rep.stage.time,
        phi * mat.density,
        surf.mean,
        surf.std,
        rep.max_overlap,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
