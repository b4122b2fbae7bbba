//! Unit tests of src/soil/dem.rs (own file: dem.rs stays under the size limit).

use super::*;

#[test]
fn long_bed_make_logs_progress_at_regular_wall_intervals() {
    // issue 11: a 3 mm bed ran for minutes with one log line, because the
    // factory's fraction moves slowly while each stage runs.
    let mut t = Throttle::default();
    let mut logged = Vec::new();
    for k in 0..=600 {
        let wall = k as f64; // one call a second, for ten minutes
        let f = 0.05 * wall / 600.0; // 5 % of the work in all
        if t.due(f, wall) {
            logged.push(wall);
        }
    }
    assert_eq!(logged.first(), Some(&0.0));
    let gaps: Vec<f64> = logged.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(gaps.iter().all(|g| *g <= Throttle::EVERY_SECONDS), "{gaps:?}");
    assert!(logged.len() >= 60, "{} lines in ten minutes", logged.len());
    // and fast work is logged by tenths, not flooded
    let mut t = Throttle::default();
    let n = (0..=1000).filter(|k| t.due(*k as f64 / 1000.0, 0.001 * *k as f64)).count();
    assert_eq!(n, 11);
}

#[test]
fn auto_start_mirrors_for_a_wheel_that_starts_reversing() {
    let r = 0.26745;
    assert!((auto_x0(1.2, r, false) - 0.4).abs() < 1e-12);
    assert!((auto_x0(1.2, r, true) - 0.8).abs() < 1e-12);
    assert_eq!(auto_x0(3.015, r, false), 0.5);
    assert!((auto_x0(3.015, r, true) - 2.515).abs() < 1e-12);
    // a short bin still keeps r + 5 cm from the start end
    assert_eq!(auto_x0(0.6, r, false), r + 0.05);
}

fn values_with(material: &str) -> Values {
    let mut v = Values::from_table(VARIABLES);
    v.values[MATERIAL.0] = crate::fmi2::model::Value::String(material.into());
    v.set_by_user[MATERIAL.0] = true;
    v
}

#[test]
fn fmu_material_preset_applies_its_particle_choices() {
    // issue 9: material = "1311-cal" gave the FMU the preset's coefficients
    // but the literal particle (one size at 0.7 r), silently.
    let (_, f) = crate::calibrate::preset::load(&crate::materials::preset_dir(), "1311-cal").unwrap();
    let spec = bed_spec(&values_with("1311-cal")).unwrap();
    assert_eq!(spec.template.spheres, f.template.spheres);
    assert_eq!(spec.template.distance, f.template.distance);
    assert_eq!(spec.template.radius_ratio, f.template.radius_ratio);
    assert_eq!(spec.size.distribution.name(), f.template.size_distribution);
    assert_eq!(spec.size.spread, f.template.size_spread);
    assert_eq!(spec.size.classes, f.template.size_classes);
    // The radius stays the knob's: the preset's choices are relative to it.
    let v = Values::from_table(VARIABLES);
    assert_eq!(spec.template.radius, v.real(DEM_PARTICLE_RADIUS));
    let lit = bed_spec(&values_with("1311-lit")).unwrap();
    assert!(lit.size.is_mono() && lit.template.radius_ratio == 1.0);
    assert_eq!(lit.template.distance, v.real(DEM_CLUMP_DISTANCE));
    // The preset's particle is not the literal one, and the two beds are
    // cached under different keys; the literal key has no size or ratio part.
    assert!(spec.template != lit.template || spec.size != lit.size);
    assert_ne!(spec.key(), lit.key());
    assert!(!lit.key().contains("size=") && !lit.key().contains("radius_ratio"));
}

#[test]
fn builtin_names_make_the_calibrated_particle_and_lit_names_the_knobs_one() {
    // issue 9 item 6: 1311 and 1111 make their presets' particles; 1311-lit
    // and 1111-lit the knobs' particle, in beds keyed as 1311's were before.
    let v = Values::from_table(VARIABLES);
    assert_eq!(v.string(MATERIAL), "1311", "the default material");
    for m in ["1311", "1111"] {
        let cal = bed_spec(&values_with(&format!("{m}-cal"))).unwrap();
        let def = bed_spec(&values_with(m)).unwrap();
        assert_eq!((&def.template, &def.size), (&cal.template, &cal.size), "{m}");
        assert_eq!(def.material, m);
        // And the same coefficients: a default run is the preset's run (the
        // trends test runs the presets by name).
        let sec = |n: &str| crate::materials::MaterialFile::resolve(n).unwrap().1;
        assert_eq!(sec(m), sec(&format!("{m}-cal")), "{m}");
        let lit = bed_spec(&values_with(&format!("{m}-lit"))).unwrap();
        assert_eq!(lit.material, m, "the literal bed has the built-in coefficients' name");
        assert_eq!(
            (lit.template.spheres, lit.template.distance, lit.template.radius_ratio),
            (v.int(DEM_CLUMP_SPHERES) as usize, v.real(DEM_CLUMP_DISTANCE), 1.0)
        );
        assert!(lit.size.is_mono());
        assert_ne!(lit.key(), def.key());
        // Both materials' presets are the same particle (the hold-out), in
        // beds of their own coefficients.
        assert_ne!(def.key(), bed_spec(&values_with(if m == "1311" { "1111" } else { "1311" })).unwrap().key());
    }
    // The default scene's bed is the calibrated particle's.
    assert!(bed_spec(&v).unwrap().template.radius_ratio < 1.0);
}

#[test]
fn a_clump_knob_set_beside_a_preset_wins_over_the_preset() {
    let mut v = values_with("1311-cal");
    v.set_real(DEM_CLUMP_DISTANCE, 0.6);
    v.set_by_user[DEM_CLUMP_DISTANCE.0] = true;
    let spec = bed_spec(&v).unwrap();
    assert_eq!(spec.template.distance, 0.6);
    // The rest still comes from the preset.
    let (_, f) = crate::calibrate::preset::load(&crate::materials::preset_dir(), "1311-cal").unwrap();
    let (_, t, size) = f.template.choices().unwrap();
    assert_eq!((spec.template.spheres, spec.template.radius_ratio, spec.size), (t.spheres, t.radius_ratio, size));
}
