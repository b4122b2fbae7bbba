//! `wheelsoil calibrate`: the command behind the CLI's flags (kept in the
//! library so the binary stays small): parse, plan, dry run or run with
//! progress, write the table, save the preset.

use super::{preset, table, Config, DemEvaluator, Plan};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

/// The command's options (the CLI's flags).
#[derive(Debug, Clone)]
pub struct Options {
    /// The calibration file.
    pub config: PathBuf,
    /// Candidate seeds at once (None: the cores).
    pub jobs: Option<usize>,
    /// Folder of the table.
    pub out: PathBuf,
    /// Cache folder (None: the beds' cache); results go under its `calibrate/`.
    pub cache_dir: Option<PathBuf>,
    /// List only.
    pub dry_run: bool,
    /// Save the best candidate under this name.
    pub save_preset: Option<String>,
    /// Folder of presets (None: [`crate::materials::preset_dir`]).
    pub presets_dir: Option<PathBuf>,
    /// Replace an existing preset.
    pub force: bool,
    /// No progress output.
    pub quiet: bool,
    /// The command line, for the table and the provenance.
    pub command: String,
}

/// Run the command; prints its report on stdout.
pub fn run(a: &Options) -> Result<(), String> {
    let text = std::fs::read_to_string(&a.config).map_err(|e| format!("calibrate: {}: {e}", a.config.display()))?;
    let cfg = Config::parse(&text).map_err(|e| format!("{}: {e}", a.config.display()))?;
    let plan = Plan::new(cfg).map_err(|e| format!("{}: {e}", a.config.display()))?;
    let cache = a.cache_dir.clone().unwrap_or_else(crate::bed::default_cache_dir).join("calibrate");
    let presets = a.presets_dir.clone().unwrap_or_else(crate::materials::preset_dir);
    if let Some(name) = &a.save_preset {
        preset::check_name(name, &presets, a.force)?;
    }
    let command = &a.command;
    let jobs = a.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err("calibrate: --jobs 0 must be at least 1".into());
    }
    let cached = plan.cached_runs(&cache)?;
    println!("calibrate {}: base material {} ({})", a.config.display(), plan.config.material, table::SURROGATE_NOTE);
    println!(
        "  {} candidates x {} seeds x {} measurements = {} runs ({} cached, {} to run), {jobs} jobs",
        plan.candidates.len(),
        plan.config.seeds.len(),
        plan.runs_per_seed(),
        plan.runs(),
        cached,
        plan.runs() - cached
    );
    if a.dry_run {
        for c in &plan.candidates {
            println!(
                "  {}, V/V_sphere {:.3} (mean over sizes {:.3})",
                c.describe(),
                c.volume_ratio,
                c.mean_volume_ratio
            );
        }
        println!(
            "  material {}: friction_pp {}, rolling_friction_pp {}",
            plan.base.name, plan.base.friction_pp, plan.base.rolling_friction_pp
        );
        return Ok(());
    }
    let bar = (!a.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = ProgressBar::new((plan.candidates.len() * plan.config.seeds.len()) as u64);
        b.set_style(ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}").unwrap());
        b
    });
    let quiet = a.quiet;
    let ev = DemEvaluator { material_dir: cache.join("materials") };
    let out = super::run(&plan, &ev, &cache, jobs, &|k, n, m| match &bar {
        Some(b) => {
            b.set_position(k as u64);
            b.set_message(m.to_string());
        }
        None if !quiet => eprintln!("[{k}/{n}] {m}"),
        None => {}
    })?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let (csv, md) = table::write(&plan, &out, &a.out, command)?;
    println!("  {} runs made, {} from the cache", out.made, out.cached);
    if let Some(b) = out.best {
        let r = &out.rows[b];
        println!(
            "  best: {} score {:.3} ({})",
            r.candidate.describe(),
            r.score.score,
            if r.score.pass { "passes" } else { "misses" }
        );
        for m in &r.score.misses {
            println!(
                "    {:<28} {:>10} ± {:<8} target {} ± {} miss {:.2}",
                m.name,
                table::short(m.stat.mean),
                table::short(m.stat.sem),
                table::short(m.target.value),
                table::short(m.target.tol()),
                m.miss
            );
        }
        if let Some(name) = &a.save_preset {
            let (t, p) = preset::save(&presets, name, &plan, r, command, &text, a.force)?;
            println!("  preset {name}: {} and {}", t.display(), p.display());
        }
    }
    println!("  table: {} and {}", csv.display(), md.display());
    Ok(())
}
