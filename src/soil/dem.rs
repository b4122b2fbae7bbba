//! The DEM soil behind the FMU: parameters to a bed and a wheel scene, the
//! scene's outputs to the variable table, stress-profile CSV output.

use crate::bed::{self, BedSpec, TemplateSpec};
use crate::dem::Material;
use crate::io::container::CacheOutcome;
use crate::model::{Log, LogCategory, StepError, Values};
use crate::scene::wheel::{Bin, Drive, Inputs, SceneConfig, WheelScene};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Stress-profile output settings and progress.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct StressOut {
    path: PathBuf,
    interval: f64,
    next: f64,
    header_written: bool,
}

/// The DEM soil: the scene and what the FMU adds around it.
pub struct DemSoil {
    scene: WheelScene,
    stress: Option<StressOut>,
}

/// Everything of [`DemSoil`] as bytes.
#[derive(Serialize, Deserialize)]
struct Saved {
    scene: Vec<u8>,
    stress: Option<StressOut>,
}

/// The bed spec the parameters ask for.
pub fn bed_spec(values: &Values) -> BedSpec {
    BedSpec {
        length: values.real("dem.bed_length"),
        width: values.real("dem.bed_width"),
        depth: values.real("dem.bed_depth"),
        blocks: values.int("dem.bed_blocks").max(1) as usize,
        template: TemplateSpec {
            spheres: values.int("dem.clump_spheres").max(1) as usize,
            radius: values.real("dem.particle_radius"),
            distance: values.real("dem.clump_distance"),
        },
        material: values.string("material").to_string(),
        seed: values.int("dem.seed").max(0) as u64,
        dt_fraction: 0.2,
        side_walls: true,
    }
}

/// Find the bed: a prebuilt one in the FMU's resources (`resources/beds/`, read
/// only), else the cache folder (`dem.bed_cache`, or the default cache), made
/// there when missing or unusable.
/// File name of a prebuilt bed under the FMU's `resources/beds/` (the cache's name for it).
pub fn prebuilt_bed_name(spec: &BedSpec) -> PathBuf {
    crate::io::container::Cache { dir: PathBuf::new() }.path_for("bed", &spec.key())
}

fn find_bed(spec: &BedSpec, values: &Values, resources: Option<&Path>, log: &mut dyn FnMut(LogCategory, &str)) -> Result<bed::Bed, String> {
    if let Some(res) = resources {
        let p = res.join("beds").join(prebuilt_bed_name(spec));
        if p.exists() {
            match bed::load(&p, Some(spec)) {
                Ok(b) => {
                    log(LogCategory::Event, &format!("bed loaded from the FMU's resources ({} particles)", b.bodies.len()));
                    return Ok(b);
                }
                Err(e) => log(LogCategory::Warning, &format!("prebuilt bed not used: {e}")),
            }
        }
    }
    let dir = match values.string("dem.bed_cache") {
        "" => bed::default_cache_dir(),
        d => PathBuf::from(d),
    };
    let mut last = -1.0;
    let mut progress = |stage: &str, f: f64| {
        if f >= last + 0.1 || f >= 1.0 && last < 1.0 {
            last = f;
            log(LogCategory::Event, &format!("making the bed: {stage} {:.0} %", 100.0 * f));
        }
    };
    let (b, outcome) = bed::load_or_make(spec, &dir, &mut progress)?;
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

impl DemSoil {
    /// Build the scene from the parameters.
    pub fn new(values: &Values, resources: Option<&Path>, log: Log) -> Result<DemSoil, String> {
        let spec = bed_spec(values);
        spec.validate()?;
        let material = Material::resolve(values.string("material"))?;
        let r = values.real("wheel.diameter") / 2.0;
        let x0 = match values.real("dem.wheel_x0") {
            x if x > 0.0 => x,
            _ => (spec.length / 3.0).min(0.5).max(r + 0.05),
        };
        let zone = values.real("dem.active_zone");
        let cfg = SceneConfig {
            diameter: 2.0 * r,
            width: values.real("wheel.width"),
            facets: values.int("dem.wheel_facets") as usize,
            load: values.real("wheel.load"),
            drive: match values.int("drive_mode") {
                1 => Drive::Prescribed,
                2 => Drive::Towed,
                _ => Drive::SelfPropelled,
            },
            position_mode: values.int("vertical_mode") == 2,
            dt_fraction: values.real("dem.dt_fraction"),
            threads: match values.int("dem.threads") {
                0 => None,
                n => Some(n as usize),
            },
            active_zone: if zone == 0.0 { f64::INFINITY } else { zone },
            x0,
            settle_time: values.real("dem.settle_time"),
            ramp_time: values.real("dem.ramp_time"),
            stress_bins: 36,
            max_overlap_ratio: 0.6,
        };
        let bin = Bin { length: spec.length, width: spec.width, depth: spec.depth };
        cfg.validate(&bin)?;
        let bed = find_bed(&spec, values, resources, log)?;
        let bodies: Vec<_> = bed.bodies.iter().map(|b| (b.template, b.position(), b.rotation())).collect();
        let scene = WheelScene::new(cfg, material, bed.templates.clone(), &bodies, bin)?;
        log(
            LogCategory::Event,
            &format!(
                "DEM scene: {} particles, DEM step {:.3e} s, wheel at x = {x0:.3} m, active zone {}",
                bodies.len(),
                scene.dt(),
                if zone == 0.0 { "off (whole bed)".to_string() } else { format!("{zone} wheel radii") }
            ),
        );
        let stress = match values.string("dem.stress_csv") {
            "" => None,
            p => Some(StressOut { path: PathBuf::from(p), interval: values.real("dem.stress_interval"), next: values.real("dem.stress_interval"), header_written: false }),
        };
        Ok(DemSoil { scene, stress })
    }

    /// Outputs at the start (before any step): all zero, the wheel above the bed.
    pub fn initial_outputs(&self, values: &mut Values) -> [f64; 10] {
        self.write(values, &self.scene.outputs());
        [0.0; 10]
    }

    fn write(&self, values: &mut Values, o: &crate::scene::wheel::Outputs) {
        values.set_real("sinkage", o.sinkage);
        values.set_real("slip_ratio", o.slip);
        values.set_real("omega_wheel", o.omega);
        values.set_real("v_wheel", o.v_travel);
        values.set_real("entry_angle", o.entry_angle);
        values.set_real("exit_angle", o.exit_angle);
        values.set_int("dem.contacts", o.contacts as i32);
        values.set_int("dem.active_particles", o.active as i32);
        values.set_real("dem.kinetic_energy", o.kinetic_energy);
        values.set_real("dem.max_overlap_ratio", o.max_overlap_ratio);
    }

    /// One communication step; returns the force outputs for the filter.
    pub fn step(&mut self, values: &mut Values, t: f64, h: f64) -> Result<[f64; 10], StepError> {
        let inp = Inputs {
            v_travel: values.real("v_travel"),
            omega: values.real("omega"),
            beta: values.real("slip_angle"),
            z: values.real("z"),
        };
        let o = self.scene.advance(h, &inp).map_err(|e| StepError { message: e.message, fatal: e.fatal })?;
        self.write(values, &o);
        if let Some(s) = &mut self.stress {
            if t + h >= s.next - 1e-12 {
                let prof = self.scene.take_stress();
                let r = self.scene.radius();
                let (sig, tau) = prof.stresses(r, values.real("wheel.width"));
                let res = (|| -> std::io::Result<()> {
                    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(&s.path)?;
                    if !s.header_written {
                        writeln!(f, "time_s,theta_deg,normal_stress_pa,shear_stress_pa,steps")?;
                    }
                    for ((th, a), b) in prof.angles().iter().zip(&sig).zip(&tau) {
                        writeln!(f, "{:.6},{:.3},{:.6e},{:.6e},{}", t + h, th.to_degrees(), a, b, prof.steps)?;
                    }
                    Ok(())
                })();
                res.map_err(|e| StepError { message: format!("cannot write dem.stress_csv {}: {e}", s.path.display()), fatal: false })?;
                s.header_written = true;
                s.next += s.interval;
            }
        }
        let m = o.moment;
        Ok([o.force[0], o.force[1], o.force[2], m[0], m[1], m[2], o.drawbar_pull, o.side_force, o.gross_traction, o.gross_traction_eq16])
    }

    /// The whole state.
    pub fn save(&self) -> Vec<u8> {
        bincode::serialize(&Saved { scene: self.scene.save(), stress: self.stress.clone() }).expect("serialises")
    }

    /// From [`DemSoil::save`].
    pub fn from_bytes(b: &[u8]) -> Result<DemSoil, String> {
        let s: Saved = bincode::deserialize(b).map_err(|e| format!("DEM state is corrupt: {e}"))?;
        Ok(DemSoil { scene: WheelScene::from_bytes(&s.scene)?, stress: s.stress })
    }
}
