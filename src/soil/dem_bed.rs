//! The DEM soil's bed as the FMU asks for it: the spec from the parameters
//! (with a calibrated preset's particle choices), and where the bed comes
//! from (prebuilt in the FMU, the cache, or the factory).

use super::variables::*;
use crate::bed::{self, BedSpec, TemplateSpec};
use crate::fmi2::model::{LogCategory, Values};
use crate::io::container::CacheOutcome;
use std::path::{Path, PathBuf};

/// The bed spec the parameters ask for. When `material` names a calibrated
/// preset (`resources/presets/NAME.toml`, [`crate::calibrate::preset`]), or
/// is a built-in name (`1311`, `1111`: their presets `NAME-cal`, since
/// 2026-12-17), the preset's particle choices apply: the sphere count and distance (unless
/// `dem.clump_spheres` / `dem.clump_distance` are set as well: a knob set
/// wins) and its size distribution. Both are relative to the sphere radius,
/// which stays `dem.particle_radius`. Until 2026-12-16 the FMU took only the
/// preset's coefficients and made the literal particle (issue 9). `NAME-lit`
/// makes the knobs' particle with Table 2's coefficients, in beds keyed as
/// the built-in name's were before.
pub fn bed_spec(values: &Values) -> Result<BedSpec, String> {
    let material = values.string(MATERIAL);
    let mut template = TemplateSpec {
        spheres: values.int(DEM_CLUMP_SPHERES).max(1) as usize,
        radius: values.real(DEM_PARTICLE_RADIUS),
        distance: values.real(DEM_CLUMP_DISTANCE),
        radius_ratio: 1.0,
    };
    let mut size = bed::SizeSpec::mono();
    if let Some((shape, pt, ps)) = crate::calibrate::preset::choices_of(material)
        .map_err(|e| format!("material = {material:?}: {e}. Remedy: repair or remove the preset's files"))?
    {
        if shape != bed::Shape::Line {
            return Err(format!(
                "material = {material:?} is a calibrated preset of {} particles, and the FMU's beds hold lines of 1 to 4 \
                 spheres. Remedy: a preset of line particles, or the literal material ({})",
                shape.name(),
                crate::calibrate::preset::base_of(material).unwrap_or_else(|| "1311 or 1111".into())
            ));
        }
        if !values.was_set(DEM_CLUMP_SPHERES.0) {
            template.spheres = pt.spheres;
        }
        if !values.was_set(DEM_CLUMP_DISTANCE.0) {
            template.distance = pt.distance;
        }
        // The FMU has no knob for it: a preset's unequal spheres always apply.
        template.radius_ratio = pt.radius_ratio;
        size = ps;
    }
    Ok(BedSpec {
        length: values.real(DEM_BED_LENGTH),
        width: values.real(DEM_BED_WIDTH),
        depth: values.real(DEM_BED_DEPTH),
        blocks: values.int(DEM_BED_BLOCKS).max(1) as usize,
        template,
        material: crate::materials::coefficient_name(material).to_string(),
        seed: values.int(DEM_SEED).max(0) as u64,
        // The bed is always made at the default step: a bed does not depend on
        // the run's dem.dt_fraction, so one cached bed serves every run.
        dt_fraction: crate::dem::DT_FRACTION_DEFAULT,
        side_walls: true,
        size,
    })
}

/// File name of a prebuilt bed under the FMU's `resources/beds/` (the cache's name for it).
pub fn prebuilt_bed_name(spec: &BedSpec) -> PathBuf {
    crate::io::container::Cache { dir: PathBuf::new() }.path_for("bed", &spec.key())
}

/// Find the bed: a prebuilt one in the FMU's resources (`resources/beds/`, read
/// only), else the cache folder (`dem.bed_cache`, or the default cache), made
/// there when missing or unusable.
pub(super) fn find_bed(
    spec: &BedSpec,
    values: &Values,
    resources: Option<&Path>,
    log: &mut dyn FnMut(LogCategory, &str),
) -> Result<bed::Bed, String> {
    if let Some(res) = resources {
        let p = res.join("beds").join(prebuilt_bed_name(spec));
        if p.exists() {
            match bed::load(&p, Some(spec)) {
                Ok(b) => {
                    log(
                        LogCategory::Event,
                        &format!("bed loaded from the FMU's resources ({} particles)", b.bodies.len()),
                    );
                    return Ok(b);
                }
                Err(e) => log(LogCategory::Warning, &format!("prebuilt bed not used: {e}")),
            }
        }
    }
    let dir = match values.string(DEM_BED_CACHE) {
        "" => bed::default_cache_dir(),
        d => PathBuf::from(d),
    };
    let start = std::time::Instant::now();
    let mut throttle = Throttle::default();
    let mut progress = |stage: &str, f: f64| {
        let wall = start.elapsed().as_secs_f64();
        if throttle.due(f, wall) {
            log(LogCategory::Event, &format!("making the bed: {stage} {:.0} % after {wall:.0} s", 100.0 * f));
        }
    };
    let (b, outcome) = bed::load_or_make(spec, &dir, &mut progress).map_err(|e| {
        if values.string(DEM_BED_CACHE).is_empty() {
            format!("{e}. Remedy: set dem.bed_cache to a folder you can write to")
        } else {
            format!(
                "dem.bed_cache = {:?}: {e}. Remedy: a folder you can write to, or \"\" for the default cache",
                values.string(DEM_BED_CACHE)
            )
        }
    })?;
    match outcome {
        CacheOutcome::Loaded(p) => log(LogCategory::Event, &format!("bed loaded from {}", p.display())),
        CacheOutcome::Made(p, why) => {
            if let Some(w) = why {
                log(LogCategory::Warning, &format!("cached bed remade: {w}"));
            }
            log(LogCategory::Event, &format!("bed made ({} particles) and cached in {}", b.bodies.len(), p.display()));
        }
    }
    Ok(b)
}

/// When to log progress of long work: every tenth of it, at its end, and at
/// least every [`Throttle::EVERY_SECONDS`] of wall time, so a long make
/// never looks like a hang.
#[derive(Debug, Default)]
pub(super) struct Throttle {
    last_fraction: Option<f64>,
    last_wall: f64,
}

impl Throttle {
    pub(super) const EVERY_SECONDS: f64 = 10.0;

    /// Whether to log at fraction `f` done and `wall` seconds since the start.
    pub(super) fn due(&mut self, f: f64, wall: f64) -> bool {
        let due = match self.last_fraction {
            None => true,
            Some(last) => f >= last + 0.1 || (f >= 1.0 && last < 1.0) || wall >= self.last_wall + Self::EVERY_SECONDS,
        };
        if due {
            self.last_fraction = Some(f);
            self.last_wall = wall;
        }
        due
    }
}
