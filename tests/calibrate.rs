//! The calibration tool and the polydisperse bed: spread 0 is today's bed
//! bitwise, a spread gives the requested median and width, the cache,
//! the score, presets, and the CLI (dry run, bad input, a tiny end-to-end
//! run). The DEM runs are tiny beds and boxes of 15 mm clumps.

use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use wheelsoil::bed::repose::{self, Protocol, ReposeSpec};
use wheelsoil::bed::{self, BedBody, BedSpec, MakeOptions, Shape, SizeDistribution, SizeSpec, TemplateSpec};
use wheelsoil::calibrate::{self as cal, preset, Candidate, Config, Evaluator, Plan, ReposeFigures, WheelFigures};
use wheelsoil::dem::Material;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wheelsoil-calibrate-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// FNV-1a over the bits of the bodies' positions and orientations.
fn fingerprint(bodies: &[BedBody]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bodies {
        for v in b.pos.iter().chain(b.orient.iter()) {
            let x = v.to_bits();
            for k in 0..8 {
                h ^= (x >> (8 * k)) & 0xff;
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    h
}

/// The tiny bed of tests/bed_factory.rs: 173 clumps.
fn tiny_bed() -> BedSpec {
    BedSpec {
        length: 0.45,
        width: 0.2,
        depth: 0.1,
        blocks: 3,
        template: TemplateSpec { spheres: 2, radius: 0.015, distance: 0.7, radius_ratio: 1.0 },
        seed: 1,
        ..BedSpec::small()
    }
}

/// A draw-down box of about 80 clumps (0.2 m long left too few profile
/// points to fit, some seeds and contact laws).
fn tiny_box() -> ReposeSpec {
    let mut s = ReposeSpec::standard("1311");
    s.protocol = Protocol::DrawDown;
    s.template.radius = 0.015;
    (s.box_length, s.box_depth, s.fill_height) = (0.3, 0.16, 0.1);
    s
}

fn one_thread<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(f)
}

/// A spread of 0 of any distribution must make the monodisperse bed and
/// draw-down heap bit for bit (one thread). Until the rolling guard moved to
/// the body (issue 9) this compared fingerprints taken from the code before
/// the size option existed; a change of the contact law changes both sides.
#[test]
fn a_spread_of_zero_makes_the_monodisperse_bed_and_heap_of_before_bitwise() {
    let mono = SizeSpec { distribution: SizeDistribution::Lognormal, spread: 0.0, classes: 9 };
    let (b, _) = one_thread(|| {
        bed::make_bed_sized(&tiny_bed(), Shape::Line, &mono, &mut MakeOptions::default(), &mut |_, _| {})
    })
    .unwrap();
    let plain = one_thread(|| bed::make_bed(&tiny_bed(), &mut |_, _| {})).unwrap();
    assert_eq!(b.templates.len(), 1);
    assert!(b.bodies.len() > 100, "{}", b.bodies.len());
    assert_eq!((b.bodies.len(), fingerprint(&b.bodies)), (plain.bodies.len(), fingerprint(&plain.bodies)));
    let r = one_thread(|| repose::run(&ReposeSpec { size: mono, ..tiny_box() }, &mut |_, _| {})).unwrap();
    let r0 = one_thread(|| repose::run(&tiny_box(), &mut |_, _| {})).unwrap();
    assert_eq!(tiny_box().size.spread, 0.0, "the plain heap is monodisperse");
    assert_eq!((r.particles, fingerprint(&r.bodies)), (r0.particles, fingerprint(&r0.bodies)));
    assert!(r0.angle_deg.is_finite(), "{}", r0.angle_deg);
    assert_eq!(r.angle_deg.to_bits(), r0.angle_deg.to_bits());
}

/// Over 20,001 generated particles: the median radius is the template's,
/// and the spread is the requested width (σ of ln r for lognormal, the
/// standard deviation spread/√3 of a uniform scale), within 3 %.
#[test]
fn a_spread_gives_the_requested_median_and_width() {
    let r0 = 0.0095;
    let t = TemplateSpec { radius: r0, ..TemplateSpec::default() };
    for (distribution, spread) in [(SizeDistribution::Lognormal, 0.2), (SizeDistribution::Uniform, 0.3)] {
        let size = SizeSpec { distribution, spread, classes: 7 };
        let tpl = size.templates(&t, Shape::Line, 3300.0).unwrap();
        assert_eq!(tpl.len(), 7);
        let mut bodies = vec![BedBody { template: 0, pos: [0.0; 3], orient: [1.0, 0.0, 0.0, 0.0] }; 20_001];
        size.assign(&mut bodies, 5);
        let mut radii: Vec<f64> = bodies.iter().map(|b| tpl[b.template as usize].radii[0]).collect();
        radii.sort_by(f64::total_cmp);
        assert_eq!(radii[radii.len() / 2], r0, "{distribution:?}: median");
        let x: Vec<f64> = match distribution {
            SizeDistribution::Lognormal => radii.iter().map(|r| (r / r0).ln()).collect(),
            SizeDistribution::Uniform => radii.iter().map(|r| r / r0).collect(),
        };
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let sd = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
        let want = match distribution {
            SizeDistribution::Lognormal => spread,
            SizeDistribution::Uniform => spread / 3f64.sqrt(),
        };
        assert!((sd / want - 1.0).abs() < 0.03, "{distribution:?}: width {sd} against {want}");
        // Every class is drawn, about equally often.
        for k in 0..7 {
            let n = bodies.iter().filter(|b| b.template == k).count() as f64;
            assert!((n / 20_001.0 - 1.0 / 7.0).abs() < 0.01, "class {k}: {n}");
        }
    }
    // A real bed: its templates are the classes, the bodies use them all.
    let size = SizeSpec { distribution: SizeDistribution::Uniform, spread: 0.2, classes: 5 };
    let (b, _) = one_thread(|| {
        bed::make_bed_sized(&tiny_bed(), Shape::Line, &size, &mut MakeOptions::default(), &mut |_, _| {})
    })
    .unwrap();
    let scales = size.scales();
    for (t, s) in b.templates.iter().zip(&scales) {
        assert!((t.radii[0] / 0.015 - s).abs() < 1e-12);
    }
    for k in 0..5 {
        assert!(b.bodies.iter().any(|x| x.template == k), "class {k} missing from the bed");
    }
    assert!(b.stats.max_overlap_ratio < 0.2, "overlap {}", b.stats.max_overlap_ratio);
}

const SMALL: &str = r#"
[base]
material = "1311"
radius = 0.015
seeds = [1, 2]
[search]
rolling_friction_pp = [0.0, 0.1]
volume_ratio = [1.40]
[repose]
protocol = "drawdown"
box_length = 0.3
box_depth = 0.16
fill_height = 0.1
[targets.bulk_density]
value = 1750.0
tolerance = 250.0
[targets.repose]
value = 34.0
tolerance = 2.0
"#;

/// Figures that depend on the candidate and seed only, and a count of calls.
struct Fake {
    calls: AtomicUsize,
    figures: fn(&Candidate, u64) -> ReposeFigures,
}

impl Evaluator for Fake {
    fn repose(&self, _: &Plan, c: &Candidate, seed: u64) -> Result<ReposeFigures, String> {
        self.calls.fetch_add(1, Ordering::SeqCst);
        Ok((self.figures)(c, seed))
    }
    fn wheel(&self, _: &Plan, _: &Candidate, _: u64, _: &[usize]) -> Result<Vec<WheelFigures>, String> {
        Err("no wheel targets here".into())
    }
}

fn on_target(_: &Candidate, _: u64) -> ReposeFigures {
    ReposeFigures { angle_deg: 34.0, bulk_density: 1750.0, particles: 1 }
}

/// Candidate 2 (rolling friction 0.1) misses: density 2100 and 2200 over
/// the seeds (mean 2150, 400 over the target: 1.6 tolerances), repose 33
/// and 35 (mean 34: 0).
fn second_misses(c: &Candidate, seed: u64) -> ReposeFigures {
    if c.rolling_friction_pp == 0.0 {
        return on_target(c, seed);
    }
    let k = seed as f64 - 1.0;
    ReposeFigures { angle_deg: 33.0 + 2.0 * k, bulk_density: 2100.0 + 100.0 * k, particles: 1 }
}

fn plan() -> Plan {
    Plan::new(Config::parse(SMALL).unwrap()).unwrap()
}

#[test]
fn the_cache_returns_the_same_results_without_rerunning_and_resumes() {
    let (p, dir) = (plan(), tmp("cache"));
    let ev = Fake { calls: AtomicUsize::new(0), figures: second_misses };
    let a = cal::run(&p, &ev, &dir, 2, &|_, _, _| {}).unwrap();
    assert_eq!((ev.calls.load(Ordering::SeqCst), a.made, a.cached), (4, 4, 0));
    let b = cal::run(&p, &ev, &dir, 2, &|_, _, _| {}).unwrap();
    assert_eq!((ev.calls.load(Ordering::SeqCst), b.made, b.cached), (4, 0, 4));
    assert_eq!(
        a.rows.iter().map(|r| &r.seeds).collect::<Vec<_>>(),
        b.rows.iter().map(|r| &r.seeds).collect::<Vec<_>>()
    );
    assert_eq!(p.cached_runs(&dir).unwrap(), 4);
    // An interrupted run: one result lost, only that one is measured again.
    let key = p.repose_key(&p.candidates[1], 2).unwrap();
    std::fs::remove_file(wheelsoil::io::container::Cache { dir: dir.clone() }.path_for("calib-repose", &key)).unwrap();
    let c = cal::run(&p, &ev, &dir, 1, &|_, _, _| {}).unwrap();
    assert_eq!((ev.calls.load(Ordering::SeqCst), c.made, c.cached), (5, 1, 3));
    // Another seed list is another key for the new seed only.
    let mut q = plan();
    q.config.seeds = vec![1, 3];
    assert_eq!(q.cached_runs(&dir).unwrap(), 2);
}

#[test]
fn a_candidate_on_every_target_scores_zero_and_a_miss_by_the_largest_normalised_miss() {
    let p = plan();
    let ev = Fake { calls: AtomicUsize::new(0), figures: second_misses };
    let o = cal::run(&p, &ev, &tmp("score"), 2, &|_, _, _| {}).unwrap();
    let (good, bad) = (&o.rows[0].score, &o.rows[1].score);
    assert_eq!((good.score, good.pass), (0.0, true));
    assert_eq!(bad.misses[0].name, "bulk_density");
    assert!((bad.misses[0].stat.mean - 2150.0).abs() < 1e-9);
    // Standard error over the two seeds: s/√2 with s = 70.71: 50.
    assert!((bad.misses[0].stat.sem - 50.0).abs() < 1e-9);
    assert!((bad.misses[0].miss - 1.6).abs() < 1e-12);
    assert!(bad.misses[1].miss.abs() < 1e-12);
    assert!((bad.score - 1.6).abs() < 1e-12 && !bad.pass);
    assert_eq!(o.best, Some(0));
    // The table marks the best and flags the surrogate.
    let csv = cal::table::csv(&p, &o);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[0].contains("rolling_friction_pp_surrogate") && lines[1].ends_with(",0,true,true"));
    assert!(lines[2].ends_with(",1.6,false,false"), "{}", lines[2]);
    let md = cal::table::markdown(&p, &o, "wheelsoil calibrate x.toml");
    assert!(md.contains("| 1 **best** |") && md.contains("surrogate"));
}

#[test]
fn a_saved_preset_reloads_its_coefficients_and_provenance_and_the_literal_materials_stay() {
    let p = plan();
    let ev = Fake { calls: AtomicUsize::new(0), figures: second_misses };
    let o = cal::run(&p, &ev, &tmp("preset-cache"), 1, &|_, _, _| {}).unwrap();
    let dir = tmp("presets");
    let row = &o.rows[1];
    preset::save(&dir, "1311-test", &p, row, "wheelsoil calibrate x.toml --save-preset 1311-test", SMALL, false)
        .unwrap();
    let (m, f) = preset::load(&dir, "1311-test").unwrap();
    let lit = Material::resolve("1311").unwrap();
    assert_eq!(m, Material { name: "1311-test".into(), rolling_friction_pp: 0.1, ..lit.clone() });
    assert_eq!(f.base_material, "1311");
    assert_eq!(f.rolling_friction_pp, 0.1);
    assert_eq!(f.provenance.command, "wheelsoil calibrate x.toml --save-preset 1311-test");
    assert_eq!(f.provenance.config_text, SMALL);
    assert_eq!(f.provenance.protocol.as_deref(), Some("drawdown"));
    assert_eq!(f.provenance.seeds, vec![1, 2]);
    assert_eq!((f.provenance.score, f.provenance.pass), (row.score.score, false));
    assert_eq!(f.provenance.targets[0].mean, 2150.0);
    assert_eq!(f.provenance.targets[0].sem, Some(50.0));
    let (shape, t, size) = f.template.choices().unwrap();
    assert_eq!((shape, t, size), (row.candidate.shape, row.candidate.template.clone(), row.candidate.size));
    // Table 2, literally.
    for name in ["1311", "1111"] {
        let m = Material::resolve(name).unwrap();
        let mu = if name == "1311" { 0.68 } else { 0.44 };
        assert_eq!(
            (m.friction_pp, m.rolling_friction_pp, m.restitution_pp, m.shear_modulus, m.density),
            (mu, 0.0, 0.55, 1.0e7, 3300.0)
        );
        assert_eq!((m.friction_pg, m.rolling_friction_pg, m.restitution_pg, m.poisson), (0.45, 0.15, 0.5, 0.25));
        // Refused as a preset name; a file of that name in the presets cannot shadow it.
        assert!(preset::check_name(name, &dir, true).unwrap_err().contains("literal Table 2"));
        std::fs::write(dir.join(format!("{name}.txt")), format!("[{name}]\nfriction_pp = 9\n")).unwrap();
        let (_, s) = wheelsoil::materials::MaterialFile::resolve_in(name, &dir).unwrap();
        assert_eq!(s["friction_pp"], mu);
    }
    // Not replaced without --force.
    assert!(preset::check_name("1311-test", &dir, false).unwrap_err().contains("--force"));
}

fn wheelsoil(args: &[&str], env: &[(&str, &std::path::Path)]) -> (bool, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_wheelsoil"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    let o = c.output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

#[test]
fn the_cli_dry_runs_the_example_and_names_bad_input() {
    let root = env!("CARGO_MANIFEST_DIR");
    let cache = tmp("dry");
    let ex = format!("{root}/resources/calibrate/example.toml");
    let (ok, out, err) = wheelsoil(&["calibrate", &ex, "--dry-run", "--cache-dir", cache.to_str().unwrap()], &[]);
    assert!(ok, "{err}");
    assert!(out.contains("4 candidates x 2 seeds x 1 measurements = 8 runs (0 cached, 8 to run)"), "{out}");
    assert_eq!(out.lines().filter(|l| l.trim_start().starts_with('#')).count(), 4, "{out}");
    assert!(out.contains("surrogate"));
    for (edit, want) in [
        (("size_spread = [0.0, 0.1]", "size_spread = [0.7]"), "size_spread = 0.7 must lie in [0, 0.5]"),
        (("size_classes = 7", "size_clases = 7"), "unknown key search.size_clases"),
        (("value = 34.0", "value = \"34\""), "targets.repose.value = \"34\" must be a finite number"),
        (("protocol = \"drawdown\"", "protocol = \"heap\""), "protocol = \"heap\" is not one of cylinder, drawdown"),
        (("volume_ratio = [1.40]", "volume_ratio = [1.9]"), "outside search.volume_bound = [1.13, 1.51]"),
        (("seeds = [1, 2]", "seeds = [1, 1]"), "lists seed 1 twice"),
        (("method = \"grid\"", "method = \"grid\"\nsamples = 4"), "search.samples is for method = \"lhs\""),
    ] {
        let text = std::fs::read_to_string(&ex).unwrap();
        assert!(text.contains(edit.0), "{}", edit.0);
        let bad = cache.join("bad.toml");
        std::fs::write(&bad, text.replacen(edit.0, edit.1, 1)).unwrap();
        let (ok, _, err) = wheelsoil(&["calibrate", bad.to_str().unwrap(), "--dry-run"], &[]);
        assert!(!ok && err.contains(want), "{want}: {err}");
    }
}

/// Two candidates (rolling friction 0 and 0.1) of one seed on a tiny
/// draw-down box: the CSV and Markdown tables are written, a preset is
/// saved and a new file resolves it by name.
#[test]
fn a_tiny_calibration_writes_the_tables_and_a_preset_that_loads_by_name() {
    let d = tmp("e2e");
    let cfg = d.join("tiny.toml");
    std::fs::write(&cfg, SMALL.replace("seeds = [1, 2]", "seeds = [1]")).unwrap();
    let (cache, out, presets) = (d.join("cache"), d.join("out"), d.join("presets"));
    let args = [
        "calibrate",
        cfg.to_str().unwrap(),
        "--jobs",
        "2",
        "--quiet",
        "--cache-dir",
        cache.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--save-preset",
        "tiny-cal",
        "--presets-dir",
        presets.to_str().unwrap(),
    ];
    let (ok, stdout, err) = wheelsoil(&args, &[]);
    assert!(ok, "{err}");
    assert!(stdout.contains("2 runs made, 0 from the cache"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("calibration.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "{csv}");
    let col = |name: &str| rows[0].iter().position(|h| *h == name).unwrap();
    let (rho, ang, best) = (col("bulk_density_mean"), col("repose_drawdown_deg_mean"), col("best"));
    for r in &rows[1..] {
        let (rho, ang): (f64, f64) = (r[rho].parse().unwrap(), r[ang].parse().unwrap());
        assert!(rho > 1000.0 && rho < 2600.0 && ang > 5.0 && ang < 60.0, "{r:?}");
    }
    assert_eq!(rows[1..].iter().filter(|r| r[best] == "true").count(), 1);
    let md = std::fs::read_to_string(out.join("calibration.md")).unwrap();
    assert!(md.contains("**best**") && md.lines().filter(|l| l.starts_with("| ")).count() == 3, "{md}");
    // A file whose base is the preset: resolved by name through WHEELSOIL_PRESETS.
    let f = preset::load(&presets, "tiny-cal").unwrap().1;
    let cfg2 = d.join("from-preset.toml");
    std::fs::write(&cfg2, SMALL.replace("material = \"1311\"", "material = \"tiny-cal\"")).unwrap();
    let (ok, stdout, err) =
        wheelsoil(&["calibrate", cfg2.to_str().unwrap(), "--dry-run"], &[("WHEELSOIL_PRESETS", &presets)]);
    assert!(ok, "{err}");
    assert!(stdout.contains(&format!("rolling_friction_pp {}", f.rolling_friction_pp)), "{stdout}");
    // A rerun takes both from the cache.
    let (ok, stdout, _) = wheelsoil(&args[..9], &[]);
    assert!(ok && stdout.contains("0 runs made, 2 from the cache"), "{stdout}");
}

const WHEEL: &str = r#"
[base]
material = "1111"
radius = 0.015
seeds = [4, 5, 6]
[search]
method = "lhs"
samples = 3
seed = 2
shape = ["line", "triangle"]
volume_ratio = [1.2, 1.5]
[wheel]
length = 2.4
[[targets.wheel]]
slip = 0.216
side_slip_deg = 12.0
drawbar_pull = { value = 61.0, tolerance = 40.0, tolerance_rel = 0.25 }
sinkage = { value = 0.032, tolerance_rel = 0.3 }
[[targets.wheel]]
slip = 0.548
gross_traction = { value = 300.0, tolerance_rel = 0.2 }
"#;

/// Wheel figures from the seed and the point's slip, and a count of the
/// points asked for.
struct FakeWheel(AtomicUsize);

impl Evaluator for FakeWheel {
    fn repose(&self, _: &Plan, _: &Candidate, _: u64) -> Result<ReposeFigures, String> {
        Err("no repose target here".into())
    }
    fn wheel(&self, p: &Plan, _: &Candidate, seed: u64, points: &[usize]) -> Result<Vec<WheelFigures>, String> {
        self.0.fetch_add(points.len(), Ordering::SeqCst);
        Ok(points
            .iter()
            .map(|&i| {
                let s = p.config.wheel_targets[i].slip;
                WheelFigures {
                    drawbar_pull: 61.0 + seed as f64 - 5.0,
                    gross_traction: 1000.0 * s,
                    sinkage: 0.032,
                    dbp_sem: 1.0,
                    gte_sem: 2.0,
                    sink_sem: 0.001,
                    particles: 1,
                }
            })
            .collect())
    }
}

/// A Latin hypercube of 3 over two shapes and a volume range, scored on wheel
/// targets: one stratum per sample in the volume, the tolerance
/// max(40 N, 25 %) and the relative ones as stated.
#[test]
fn wheel_targets_of_a_latin_hypercube_are_scored_and_cached_per_point() {
    let p = Plan::new(Config::parse(WHEEL).unwrap()).unwrap();
    assert_eq!(p.candidates.len(), 3);
    let mut strata: Vec<usize> = p.candidates.iter().map(|c| ((c.volume_ratio - 1.2) / 0.1) as usize).collect();
    strata.sort();
    assert_eq!(strata, vec![0, 1, 2], "{:?}", p.candidates);
    assert!(
        p.candidates.iter().any(|c| c.shape == Shape::Triangle) && p.candidates.iter().any(|c| c.shape == Shape::Line)
    );
    assert_eq!(p.runs(), 3 * 3 * 2);
    let ev = FakeWheel(AtomicUsize::new(0));
    let dir = tmp("wheel");
    let o = cal::run(&p, &ev, &dir, 2, &|_, _, _| {}).unwrap();
    assert_eq!((ev.0.load(Ordering::SeqCst), o.made), (18, 18));
    let s = &o.rows[0].score;
    let names: Vec<&str> = s.misses.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["dbp_s21.6_b12", "sink_s21.6_b12", "gte_s54.8_b0"]);
    // Drawbar pull 60, 61, 62 over seeds 4-6: mean 61, miss 0, standard error 1/√3.
    assert!(s.misses[0].miss.abs() < 1e-12 && (s.misses[0].stat.sem - 1.0 / 3f64.sqrt()).abs() < 1e-12);
    assert_eq!(s.misses[0].target.tol(), 40.0);
    // The within-run noise of the mean over 3 seeds of sem 1 N: √3/3 N.
    assert!((s.misses[0].run_sem - 3f64.sqrt() / 3.0).abs() < 1e-12 && s.misses[2].run_sem > 0.0);
    // Gross traction 548 against 300 ± 60: miss 248/60.
    assert!((s.misses[2].miss - 248.0 / 60.0).abs() < 1e-9 && (s.score - 248.0 / 60.0).abs() < 1e-9);
    let again = cal::run(&p, &ev, &dir, 2, &|_, _, _| {}).unwrap();
    assert_eq!((ev.0.load(Ordering::SeqCst), again.made, again.cached), (18, 0, 18));
}

/// `wheelsoil repose --material NAME` takes a preset's particle choices and
/// coefficients: the JSON shows its shape and distance.
#[test]
fn repose_takes_a_presets_particle_choices() {
    let p =
        Plan::new(Config::parse(&SMALL.replace("volume_ratio = [1.40]", "volume_ratio = [1.25]")).unwrap()).unwrap();
    let ev = Fake { calls: AtomicUsize::new(0), figures: second_misses };
    let o = cal::run(&p, &ev, &tmp("repose-preset-cache"), 1, &|_, _, _| {}).unwrap();
    let dir = tmp("repose-presets");
    preset::save(&dir, "rp-cal", &p, &o.rows[1], "test", SMALL, false).unwrap();
    let args = ["repose", "--material", "rp-cal", "--json", "--quiet", "--threads", "1", "--radius", "0.015"];
    // 0.3 m long: a 0.2 m box can leave one profile point, no angle, and
    // (since 2026-12-16) an error.
    let tiny = ["--protocol", "drawdown", "--box-length", "0.3", "--box-depth", "0.16", "--fill-height", "0.1"];
    let (ok, out, err) = wheelsoil(&[&args[..], &tiny[..]].concat(), &[("WHEELSOIL_PRESETS", &dir)]);
    assert!(ok, "{err}");
    let d = o.rows[1].candidate.template.distance;
    assert!(out.contains(&format!("\"distance\":{d:?}")) && out.contains("\"material\":\"rp-cal\""), "{out}");
    assert!((d - 0.7).abs() > 0.1, "the preset's distance {d} must differ from the default's");
}

/// Every CSV row has as many fields as the header (one run_sem column per target included).
#[test]
fn csv_rows_have_the_header_s_fields() {
    let p = Plan::new(Config::parse(WHEEL).unwrap()).unwrap();
    let o = cal::run(&p, &FakeWheel(AtomicUsize::new(0)), &tmp("csv"), 1, &|_, _, _| {}).unwrap();
    let csv = cal::table::csv(&p, &o);
    let n: Vec<usize> = csv.lines().map(|l| l.split(',').count()).collect();
    assert!(n.len() == 4 && n.iter().all(|&k| k == n[0]), "{n:?}\n{csv}");
    assert!(csv.lines().next().unwrap().contains("dbp_s21.6_b12_run_sem"));
}

/// Every calibration file shipped under resources/calibrate/ (the example and
/// issue 9's 1311 fit, its variants and the 1111 hold-out) parses and plans:
/// the README's commands for them cannot rot unnoticed.
#[test]
fn every_shipped_calibration_file_dry_runs() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources").join("calibrate");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let (ok, stdout, err) = wheelsoil(&["calibrate", p.to_str().unwrap(), "--dry-run"], &[]);
            assert!(ok && stdout.contains("candidates x"), "{}: {err}", p.display());
            n += 1;
        }
    }
    assert!(n >= 7, "{n} calibration files");
}

/// `search.radius_ratio` (issue 9: non-equal radii) multiplies a grid's
/// candidates, gives each its smaller last sphere and its own cache key, is
/// drawn inside its range by a Latin hypercube without moving the other
/// coordinates, and out of (0, 1] is refused.
#[test]
fn radius_ratio_is_searched_by_grid_and_latin_hypercube() {
    let base = SMALL.replace("volume_ratio = [1.40]", "distance = [0.7]");
    let p1 = Plan::new(Config::parse(&base).unwrap()).unwrap();
    let p2 =
        Plan::new(Config::parse(&base.replace("[search]", "[search]\nradius_ratio = [1.0, 0.9]")).unwrap()).unwrap();
    assert_eq!(p2.candidates.len(), 2 * p1.candidates.len());
    let q: Vec<f64> = p2.candidates.iter().map(|c| c.template.radius_ratio).collect();
    assert_eq!(q.iter().filter(|&&x| x == 0.9).count(), p1.candidates.len(), "{q:?}");
    for c in &p2.candidates {
        assert!(c.template.radius_ratio == 1.0 || c.volume_ratio < p1.candidates[0].volume_ratio, "{}", c.describe());
    }
    // Equal spheres keep the keys of before; a ratio has its own.
    assert_eq!(p1.candidates[0].key(), p2.candidates[0].key());
    let small = p2.candidates.iter().find(|c| c.template.radius_ratio == 0.9).unwrap();
    assert!(small.key().contains("radius_ratio=0.9") && small.describe().contains("last sphere 0.9 r"));

    // A Latin hypercube: the ratio in its range, the other draws as without it.
    let lhs = WHEEL.to_string();
    let a = Plan::new(Config::parse(&lhs).unwrap()).unwrap();
    let b =
        Plan::new(Config::parse(&lhs.replace("seed = 2", "seed = 2\nradius_ratio = [0.85, 0.95]")).unwrap()).unwrap();
    assert_eq!(a.candidates.len(), b.candidates.len());
    for (x, y) in a.candidates.iter().zip(&b.candidates) {
        assert_eq!((x.shape, x.size.spread, x.rolling_friction_pp), (y.shape, y.size.spread, y.rolling_friction_pp));
        let q = y.template.radius_ratio;
        assert!(q > 0.85 && q < 0.95, "{q}");
        // The volume is searched as before: the distance makes up for the smaller sphere.
        assert!((x.volume_ratio - y.volume_ratio).abs() < 1e-6, "{} {}", x.volume_ratio, y.volume_ratio);
    }
    let qs: Vec<f64> = b.candidates.iter().map(|c| c.template.radius_ratio).collect();
    let mut strata: Vec<usize> = qs.iter().map(|q| ((q - 0.85) / (0.1 / 3.0)) as usize).collect();
    strata.sort();
    assert_eq!(strata, vec![0, 1, 2], "one stratum per sample: {qs:?}");

    for bad in ["[0.0]", "[1.2]", "[-0.5, 1.0]"] {
        let e = Config::parse(&base.replace("[search]", &format!("[search]\nradius_ratio = {bad}"))).unwrap_err();
        assert!(e.contains("search.radius_ratio"), "{bad}: {e}");
    }
}
