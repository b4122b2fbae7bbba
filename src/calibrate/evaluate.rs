//! Measuring a candidate: the repose/density protocol and the wheel runs on
//! the DEM ([`DemEvaluator`]), behind a trait so that the driver's caching
//! and scoring are tested without the DEM.

use super::score::{ReposeFigures, WheelFigures};
use super::space::Candidate;
use super::Plan;
use crate::bed::repose::{self, ReposeSpec};
use crate::bed::{BedSpec, MakeOptions};
use crate::dem::Material;
use crate::scene::run::steady_run;
use crate::scene::wheel::{Inputs, SceneConfig};
use std::path::PathBuf;

/// What measures a candidate for one seed.
pub trait Evaluator: Sync {
    /// The repose protocol: angle and the fill's bulk density.
    fn repose(&self, plan: &Plan, c: &Candidate, seed: u64) -> Result<ReposeFigures, String>;
    /// The wheel runs at the wheel targets `points` (indices into the file's
    /// list), in that order, on one bed of this seed.
    fn wheel(&self, plan: &Plan, c: &Candidate, seed: u64, points: &[usize]) -> Result<Vec<WheelFigures>, String>;
}

/// The DEM: `wheelsoil repose`'s protocols and `steady_run` wheel runs.
pub struct DemEvaluator {
    /// Where the candidates' material files are written (under the cache).
    pub material_dir: PathBuf,
}

impl DemEvaluator {
    /// The material spec of `c`: the base material's name when its rolling
    /// friction is the base's own, else a material file (the base section with
    /// the candidate's `rolling_friction_pp`) written under `material_dir`.
    pub fn material_spec(&self, plan: &Plan, c: &Candidate) -> Result<String, String> {
        if c.rolling_friction_pp == plan.base.rolling_friction_pp {
            return Ok(plan.config.material.clone());
        }
        let name = plan.candidate_material_name(c);
        let path = self.material_dir.join(format!("{name}.txt"));
        let text = plan.material_file_text(&name, c);
        if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
            std::fs::create_dir_all(&self.material_dir)
                .map_err(|e| format!("calibrate: cannot create {}: {e}", self.material_dir.display()))?;
            crate::io::container::write_atomic(&path, text.as_bytes())?;
        }
        let spec = format!("{}#{name}", path.display());
        Material::resolve(&spec)?;
        Ok(spec)
    }
}

/// The repose spec of a candidate and seed with material spec `material`.
pub fn repose_spec(plan: &Plan, c: &Candidate, seed: u64, material: &str) -> Result<ReposeSpec, String> {
    let mut s = ReposeSpec::standard(material);
    s.template = c.template.clone();
    s.shape = c.shape;
    s.size = c.size;
    s.seed = seed;
    s.dt_fraction = plan.config.dt_fraction;
    s.protocol = plan.config.repose.protocol.unwrap_or_default();
    for (k, v) in &plan.config.repose.overrides {
        let f = match k.as_str() {
            "diameter" => &mut s.diameter,
            "box_length" => &mut s.box_length,
            "box_depth" => &mut s.box_depth,
            "fill_height" => &mut s.fill_height,
            "lift_speed" => &mut s.lift_speed,
            _ => return Err(format!("calibrate: repose.{k} is not a repose setting")),
        };
        *f = *v;
    }
    s.validate().map_err(|e| format!("calibrate: [repose] with {}: {e}", c.describe()))?;
    Ok(s)
}

/// The wheel bed of a candidate and seed with material spec `material`.
pub fn wheel_bed_spec(plan: &Plan, c: &Candidate, seed: u64, material: &str) -> Result<BedSpec, String> {
    let w = plan.config.wheel.as_ref().ok_or("calibrate: no [wheel] section")?;
    let spec = BedSpec {
        length: w.length,
        width: w.width,
        depth: w.depth,
        blocks: w.blocks,
        template: c.template.clone(),
        material: material.to_string(),
        seed,
        dt_fraction: plan.config.dt_fraction,
        side_walls: true,
        size: c.size,
    };
    spec.validate().map_err(|e| format!("calibrate: [wheel] with {}: {e}", c.describe()))?;
    Ok(spec)
}

/// The scene of the wheel runs: the paper's wheel and load, the file's
/// settle and ramp times, starting 0.5 m into the bin.
pub fn scene_config(plan: &Plan) -> SceneConfig {
    let mut cfg = SceneConfig::paper();
    if let Some(w) = &plan.config.wheel {
        cfg.settle_time = w.settle_time;
        cfg.ramp_time = w.ramp_time;
    }
    cfg.dt_fraction = plan.config.dt_fraction;
    cfg.x0 = 0.5;
    cfg
}

/// Inputs of wheel target `i`: rim speed ω r, travel speed along the
/// wheel's heading (1 − s) ω r, so along ground x (1 − s) ω r / cos β.
pub fn wheel_inputs(plan: &Plan, i: usize) -> Inputs {
    let cfg = SceneConfig::paper();
    let r = 0.5 * cfg.diameter;
    let vc = plan.config.wheel.as_ref().map_or(0.3, |w| w.rim_speed);
    let t = &plan.config.wheel_targets[i];
    let beta = t.side_slip_deg.to_radians();
    Inputs { v_travel: vc * (1.0 - t.slip) / beta.cos(), omega: vc / r, beta, z: 0.0 }
}

impl Evaluator for DemEvaluator {
    fn repose(&self, plan: &Plan, c: &Candidate, seed: u64) -> Result<ReposeFigures, String> {
        let spec = repose_spec(plan, c, seed, &self.material_spec(plan, c)?)?;
        let r = repose::run(&spec, &mut |_, _| {})?;
        Ok(ReposeFigures { angle_deg: r.angle_deg, bulk_density: r.bulk_density, particles: r.particles })
    }

    fn wheel(&self, plan: &Plan, c: &Candidate, seed: u64, points: &[usize]) -> Result<Vec<WheelFigures>, String> {
        let w = plan.config.wheel.as_ref().ok_or("calibrate: no [wheel] section")?;
        let spec = wheel_bed_spec(plan, c, seed, &self.material_spec(plan, c)?)?;
        let (bed, _) =
            crate::bed::make_bed_sized(&spec, c.shape, &c.size, &mut MakeOptions::default(), &mut |_, _| {})?;
        let cfg = scene_config(plan);
        let mut out = Vec::with_capacity(points.len());
        for &i in points {
            let inp = wheel_inputs(plan, i);
            let travel = cfg.x0 + inp.v_travel * w.time + cfg.diameter;
            if travel > w.length {
                return Err(format!(
                    "calibrate: wheel.length = {} m is shorter than the wheel's travel ({travel:.2} m at slip {}, \
                     {} s); lengthen the bed or shorten wheel.time",
                    w.length, plan.config.wheel_targets[i].slip, w.time
                ));
            }
            let r = steady_run(&bed, cfg.clone(), inp, w.time, w.window, w.step)?;
            out.push(WheelFigures {
                drawbar_pull: r.mean.drawbar_pull,
                gross_traction: r.mean.gross_traction,
                sinkage: r.mean.sinkage,
                dbp_sem: r.dbp_sem,
                gte_sem: r.gte_sem,
                sink_sem: r.sink_sem,
                particles: r.particles,
            });
        }
        Ok(out)
    }
}
