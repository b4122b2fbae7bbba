//! Calibration of the particle model's undetermined choices (`wheelsoil
//! calibrate`, README "Calibrating the particle model").
//!
//! The paper gives Table 2's coefficients but not its particle shape nor a
//! size distribution. A calibration file ([`config`]) names a base material
//! (kept literal), a search space ([`space`]) over those choices:
//! - the arrangement (`line`, `triangle`, `tetrahedron`, spheres of a line),
//! - the sphere distance (or the union volume), checked against the volume
//!   bound the paper's particle count sets (1.13–1.51 median-sphere volumes),
//! - non-equal radii: the last sphere's radius over the others'
//!   (`radius_ratio`, [`crate::bed::TemplateSpec::radius_ratio`]),
//! - a size distribution of the clump scale about the median
//!   ([`crate::bed::size`]),
//! - and, **only as a declared surrogate for shape**, a particle–particle
//!   rolling friction (flagged so in every output),
//!
//! and targets: the bulk density and angle of repose by a named protocol,
//! and the drawbar pull, gross traction and sinkage of wheel runs at given
//! slips and side slips. Every candidate is measured on several bed seeds
//! ([`evaluate`]), each measurement cached under a key of everything that
//! shapes it, and scored ([`score`]); the table of everything tried is
//! written as CSV and Markdown ([`table`]), the best candidate can be saved as
//! a named preset with its provenance ([`preset`]).

pub mod command;
pub mod config;
pub mod evaluate;
pub mod preset;
pub mod score;
pub mod space;
pub mod table;

pub use config::Config;
pub use evaluate::{DemEvaluator, Evaluator};
pub use score::{ReposeFigures, Score, SeedFigures, WheelFigures};
pub use space::Candidate;

use crate::dem::Material;
use crate::io::container::{self, Cache};
use crate::materials::{MaterialFile, Section};
use rayon::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Version of the measurement method: part of every cache key; bump it when a
/// change would measure the same candidate differently.
pub const CALIBRATE_VERSION: u32 = 2;
/// Container kind of the cached results.
pub const RESULT_KIND: &[u8; 8] = b"CALIB\0\0\0";
/// The bound on a particle's mean volume, in median-sphere volumes:
/// the paper's 97,152 particles in its bin at 1,500–2,000 kg/m³.
pub const VOLUME_BOUND: (f64, f64) = (1.13, 1.51);

/// A calibration file with its candidates.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The file.
    pub config: Config,
    /// The base material, resolved.
    pub base: Material,
    /// The base material's section (Table 2 and Table 4 keys).
    pub base_section: Section,
    /// The candidates.
    pub candidates: Vec<Candidate>,
}

/// One row of the table: a candidate, its seeds and its score.
#[derive(Debug, Clone)]
pub struct Row {
    /// The candidate.
    pub candidate: Candidate,
    /// Per seed.
    pub seeds: Vec<SeedFigures>,
    /// Against the targets.
    pub score: Score,
}

/// What a calibration run did.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Every candidate.
    pub rows: Vec<Row>,
    /// Index of the best row.
    pub best: Option<usize>,
    /// Measurements run.
    pub made: usize,
    /// Measurements taken from the cache.
    pub cached: usize,
}

impl Plan {
    /// The plan of a parsed file.
    pub fn new(config: Config) -> Result<Plan, String> {
        let (_, base_section) = MaterialFile::resolve(&config.material)?;
        let base = Material::resolve(&config.material)?;
        let candidates = space::candidates(&config.search, config.radius, base.density)?;
        if candidates.is_empty() {
            return Err("calibrate: the search space is empty".into());
        }
        Ok(Plan { config, base, base_section, candidates })
    }

    /// Measurements per candidate and seed: one repose run (when a density or
    /// repose target is given) and one wheel run per wheel target.
    pub fn runs_per_seed(&self) -> usize {
        self.config.needs_repose() as usize + self.config.wheel_targets.len()
    }

    /// Every measurement of the plan.
    pub fn runs(&self) -> usize {
        self.candidates.len() * self.config.seeds.len() * self.runs_per_seed()
    }

    /// The candidate's material: the base with its rolling friction.
    pub fn material_of(&self, c: &Candidate) -> Material {
        Material { rolling_friction_pp: c.rolling_friction_pp, ..self.base.clone() }
    }

    /// Name of the candidate's material file section.
    pub fn candidate_material_name(&self, c: &Candidate) -> String {
        let mut h = crate::io::checksum::Fnv::new();
        h.write(self.material_key(c).as_bytes());
        format!("{}-rf-{:016x}", self.config.material, h.finish())
    }

    /// A material file of one section `name`: the base section with the
    /// candidate's rolling friction.
    pub fn material_file_text(&self, name: &str, c: &Candidate) -> String {
        let mut s = self.base_section.clone();
        s.insert("rolling_friction_pp".into(), c.rolling_friction_pp);
        section_text(name, &s)
    }

    /// The candidate material's coefficients as key text.
    fn material_key(&self, c: &Candidate) -> String {
        let m = Material { name: self.config.material.clone(), ..self.material_of(c) };
        format!("{m:?}")
    }

    fn key_common(&self, c: &Candidate, seed: u64) -> String {
        format!(
            "wheelsoil-calibrate v{CALIBRATE_VERSION}; factory={}; material={}; {}; seed={seed}; dt_fraction={:?}",
            crate::bed::FACTORY_VERSION,
            self.material_key(c),
            c.key(),
            self.config.dt_fraction
        )
    }

    /// Cache key of the repose run of `c` at `seed`.
    pub fn repose_key(&self, c: &Candidate, seed: u64) -> Result<String, String> {
        let mut s = evaluate::repose_spec(self, c, seed, "")?;
        s.material = String::new();
        Ok(format!("{}; repose={s:?}", self.key_common(c, seed)))
    }

    /// Cache key of wheel run `i` of `c` at `seed`.
    pub fn wheel_key(&self, c: &Candidate, seed: u64, i: usize) -> Result<String, String> {
        let w = self.config.wheel.as_ref().ok_or("calibrate: no [wheel] section")?;
        let bed = evaluate::wheel_bed_spec(self, c, seed, &self.config.material)?;
        let t = &self.config.wheel_targets[i];
        Ok(format!(
            "{}; wheel={w:?}; bed=length={:?},width={:?},depth={:?},blocks={}; scene={:?}; slip={:?}; side_slip_deg={:?}",
            self.key_common(c, seed),
            bed.length,
            bed.width,
            bed.depth,
            bed.blocks,
            evaluate::scene_config(self),
            t.slip,
            t.side_slip_deg
        ))
    }

    /// How many of the plan's measurements are in the cache in `dir`.
    pub fn cached_runs(&self, dir: &Path) -> Result<usize, String> {
        let cache = Cache { dir: dir.to_path_buf() };
        let mut n = 0;
        for c in &self.candidates {
            for &seed in &self.config.seeds {
                if self.config.needs_repose()
                    && load::<ReposeFigures>(&cache, "calib-repose", &self.repose_key(c, seed)?).is_some()
                {
                    n += 1;
                }
                for i in 0..self.config.wheel_targets.len() {
                    if load::<WheelFigures>(&cache, "calib-wheel", &self.wheel_key(c, seed, i)?).is_some() {
                        n += 1;
                    }
                }
            }
        }
        Ok(n)
    }
}

/// The text of a material file of one section.
pub fn section_text(name: &str, s: &Section) -> String {
    let mut out = format!("[{name}]\n");
    for (k, v) in s {
        out.push_str(&format!("{k} = {v:?}\n"));
    }
    out
}

fn load<T: serde::de::DeserializeOwned>(cache: &Cache, prefix: &str, key: &str) -> Option<T> {
    let bytes = std::fs::read(cache.path_for(prefix, key)).ok()?;
    container::decode::<T>(&bytes, RESULT_KIND, CALIBRATE_VERSION, Some(key)).ok().map(|(_, t)| t)
}

fn store<T: serde::Serialize>(cache: &Cache, prefix: &str, key: &str, t: &T) -> Result<(), String> {
    std::fs::create_dir_all(&cache.dir)
        .map_err(|e| format!("calibrate: cannot create {}: {e}", cache.dir.display()))?;
    container::write_atomic(&cache.path_for(prefix, key), &container::encode(RESULT_KIND, CALIBRATE_VERSION, key, t)?)
}

/// Run the plan: every candidate and seed, `jobs` at a time (one per
/// thread), each measurement from the cache in `cache_dir` when it holds it,
/// else measured by `ev` and stored at once (so an interrupted run resumes).
/// `progress` gets (done, total, message) after each candidate and seed.
pub fn run(
    plan: &Plan,
    ev: &dyn Evaluator,
    cache_dir: &Path,
    jobs: usize,
    progress: &(dyn Fn(usize, usize, &str) + Sync),
) -> Result<Outcome, String> {
    let cache = Cache { dir: cache_dir.to_path_buf() };
    let (made, cached, done) = (AtomicUsize::new(0), AtomicUsize::new(0), AtomicUsize::new(0));
    let work: Vec<(usize, u64)> =
        (0..plan.candidates.len()).flat_map(|c| plan.config.seeds.iter().map(move |&s| (c, s))).collect();
    let total = work.len();
    let one = |&(ci, seed): &(usize, u64)| -> Result<SeedFigures, String> {
        let c = &plan.candidates[ci];
        let at = |e: String| format!("{} seed {seed}: {e}", c.describe());
        let mut f = SeedFigures { seed, ..Default::default() };
        if plan.config.needs_repose() {
            let key = plan.repose_key(c, seed)?;
            f.repose = Some(match load(&cache, "calib-repose", &key) {
                Some(r) => {
                    cached.fetch_add(1, Ordering::Relaxed);
                    r
                }
                None => {
                    let r = ev.repose(plan, c, seed).map_err(at)?;
                    made.fetch_add(1, Ordering::Relaxed);
                    store(&cache, "calib-repose", &key, &r)?;
                    r
                }
            });
        }
        let n = plan.config.wheel_targets.len();
        let keys = (0..n).map(|i| plan.wheel_key(c, seed, i)).collect::<Result<Vec<_>, _>>()?;
        let mut wheel: Vec<Option<WheelFigures>> = keys.iter().map(|k| load(&cache, "calib-wheel", k)).collect();
        cached.fetch_add(wheel.iter().filter(|w| w.is_some()).count(), Ordering::Relaxed);
        let missing: Vec<usize> = (0..n).filter(|&i| wheel[i].is_none()).collect();
        if !missing.is_empty() {
            let got = ev.wheel(plan, c, seed, &missing).map_err(at)?;
            for (&i, w) in missing.iter().zip(got) {
                store(&cache, "calib-wheel", &keys[i], &w)?;
                made.fetch_add(1, Ordering::Relaxed);
                wheel[i] = Some(w);
            }
        }
        f.wheel = wheel.into_iter().map(|w| w.expect("every wheel run measured")).collect();
        let k = done.fetch_add(1, Ordering::Relaxed) + 1;
        progress(k, total, &format!("{} seed {seed}", c.describe()));
        Ok(f)
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| format!("calibrate: --jobs {jobs}: {e}"))?;
    let results: Vec<Result<SeedFigures, String>> = pool.install(|| work.par_iter().with_max_len(1).map(one).collect());
    let mut rows = Vec::with_capacity(plan.candidates.len());
    let mut it = results.into_iter();
    for c in &plan.candidates {
        let seeds = (0..plan.config.seeds.len())
            .map(|_| it.next().expect("one result per job"))
            .collect::<Result<Vec<_>, _>>()?;
        let score = score::score(&plan.config, &seeds)?;
        rows.push(Row { candidate: c.clone(), seeds, score });
    }
    let scores: Vec<Score> = rows.iter().map(|r| r.score.clone()).collect();
    Ok(Outcome { best: score::best(&scores), rows, made: made.into_inner(), cached: cached.into_inner() })
}
