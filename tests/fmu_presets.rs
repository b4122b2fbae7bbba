//! Calibrated presets through the FMU (issue 9): the FMU takes presets from
//! its own resources, and a bed of a preset's size distribution is made,
//! cached under a key of its own and loaded back as made.

use std::path::PathBuf;
use wheelsoil::bed::{self, BedSpec, SizeDistribution, SizeSpec, TemplateSpec};
use wheelsoil::fmi2::model::{Model, Value, Values};
use wheelsoil::io::container::CacheOutcome;
use wheelsoil::materials::MaterialFile;
use wheelsoil::soil::variables::*;
use wheelsoil::soil::WheelSoil;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wheelsoil-fmu-presets-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn an_instance_takes_presets_from_the_fmu_resources() {
    // A preset that exists only in this "FMU's" resources, as on a machine
    // without the source tree (where the crate's resources/presets is missing).
    let res = tmp("resources");
    let presets = res.join("presets");
    std::fs::create_dir_all(&presets).unwrap();
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("resources/presets");
    let name = "fmu-only-preset";
    for ext in ["txt", "toml"] {
        let text = std::fs::read_to_string(src.join(format!("1311-cal.{ext}"))).unwrap();
        std::fs::write(presets.join(format!("{name}.{ext}")), text.replace("1311-cal", name)).unwrap();
    }
    if std::env::var_os("WHEELSOIL_PRESETS").is_some() {
        eprintln!("WHEELSOIL_PRESETS is set: it wins over the FMU's presets by design; nothing to check");
        return;
    }
    assert!(MaterialFile::resolve(name).is_err(), "{name} must not resolve before an instance names its resources");
    let _model = <WheelSoil as Model>::new(Some(res.clone()));
    let (n, section) = MaterialFile::resolve(name).unwrap();
    assert_eq!(n, name);
    assert_eq!(section["friction_pp"], 0.68);
    let mut v = Values::from_table(VARIABLES);
    v.values[MATERIAL.0] = Value::String(name.into());
    let spec = wheelsoil::soil::dem::bed_spec(&v).unwrap();
    // The preset's particle, not the literal one (whatever 1311-cal holds).
    let (_, f) = wheelsoil::calibrate::preset::load(&presets, name).unwrap();
    let (_, t, size) = f.template.choices().unwrap();
    assert_eq!((spec.template.distance, spec.template.radius_ratio, spec.size), (t.distance, t.radius_ratio, size));
    assert!(spec.template.distance != 0.7 || spec.template.radius_ratio != 1.0 || !spec.size.is_mono(), "{spec:?}");
    let _ = std::fs::remove_dir_all(&res);
}

#[test]
fn a_polydisperse_bed_is_cached_under_its_own_key_and_loads_as_made() {
    let cache = tmp("cache");
    let size = SizeSpec { distribution: SizeDistribution::Lognormal, spread: 0.15, classes: 5 };
    let spec = BedSpec {
        length: 0.45,
        width: 0.2,
        depth: 0.1,
        blocks: 3,
        template: TemplateSpec { spheres: 2, radius: 0.015, distance: 0.5, radius_ratio: 1.0 },
        seed: 3,
        size,
        ..BedSpec::small()
    };
    let mono = BedSpec { size: SizeSpec::mono(), ..spec.clone() };
    assert_ne!(spec.key(), mono.key());
    let (made, how) = bed::load_or_make(&spec, &cache, &mut |_, _| {}).unwrap();
    assert!(matches!(how, CacheOutcome::Made(_, None)), "{how:?}");
    assert_eq!(made.spec, spec);
    assert_eq!(made.templates.len(), 5, "one template per size class");
    let classes: std::collections::BTreeSet<u32> = made.bodies.iter().map(|b| b.template).collect();
    assert!(classes.len() >= 4, "the bed holds several classes: {classes:?}");
    let (loaded, how) = bed::load_or_make(&spec, &cache, &mut |_, _| {}).unwrap();
    assert!(matches!(how, CacheOutcome::Loaded(_)), "{how:?}");
    assert_eq!(loaded.bodies, made.bodies);
    assert_eq!(loaded.templates.len(), made.templates.len());
    // The monodisperse spec of the same bin is not served the polydisperse bed.
    let (m, how) = bed::load_or_make(&mono, &cache, &mut |_, _| {}).unwrap();
    assert!(matches!(how, CacheOutcome::Made(_, None)), "{how:?}");
    assert_eq!(m.templates.len(), 1);
    let _ = std::fs::remove_dir_all(&cache);
}
