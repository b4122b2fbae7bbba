//! Template shapes: the triangle's and tetrahedron's sphere centres, the
//! equal-volume centre distances (checked against an independent voxel count
//! of the union), refused sphere counts, and a tiny bed and repose spec of a
//! non-line shape; particles with a smaller last sphere (the union against the
//! closed-form lens and the voxel count, refused inputs, bed keys, a tiny bed).

use nalgebra::Vector3;
use wheelsoil::bed::repose::ReposeSpec;
use wheelsoil::bed::{self, BedSpec, MakeOptions, Shape, TemplateSpec};

fn distances(c: &[Vector3<f64>]) -> Vec<f64> {
    let mut d = Vec::new();
    for i in 0..c.len() {
        for j in i + 1..c.len() {
            d.push((c[i] - c[j]).norm());
        }
    }
    d
}

/// Union volume of spheres (centre, radius) by counting the centres of an n³ voxel grid.
fn voxel_volume_of(s: &[(Vector3<f64>, f64)], n: usize) -> f64 {
    let rmax = s.iter().map(|x| x.1).fold(0.0, f64::max);
    let lo = s.iter().fold(Vector3::repeat(f64::MAX), |m, p| m.inf(&p.0)) - Vector3::repeat(rmax);
    let hi = s.iter().fold(Vector3::repeat(f64::MIN), |m, p| m.sup(&p.0)) + Vector3::repeat(rmax);
    let h = (hi - lo) / n as f64;
    let mut inside = 0usize;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let p = lo + Vector3::new((i as f64 + 0.5) * h.x, (j as f64 + 0.5) * h.y, (k as f64 + 0.5) * h.z);
                if s.iter().any(|(c, r)| (p - c).norm_squared() < r * r) {
                    inside += 1;
                }
            }
        }
    }
    inside as f64 * h.product()
}

/// [`voxel_volume_of`] for equal spheres of radius `r`.
fn voxel_volume(c: &[Vector3<f64>], r: f64, n: usize) -> f64 {
    voxel_volume_of(&c.iter().map(|&p| (p, r)).collect::<Vec<_>>(), n)
}

#[test]
fn triangle_and_tetrahedron_have_equal_edges_about_the_origin() {
    let t = TemplateSpec { spheres: 3, radius: 0.01, distance: 0.9, radius_ratio: 1.0 };
    let c = t.centres_shaped(Shape::Triangle);
    assert_eq!(c.len(), 3);
    for d in distances(&c) {
        assert!((d - 0.009).abs() < 1e-12, "{d}");
    }
    assert!(c.iter().all(|p| p.z == 0.0), "triangle in the xy plane");
    assert!(c.iter().sum::<Vector3<f64>>().norm() < 1e-15);

    let t = TemplateSpec { spheres: 4, ..t };
    let c = t.centres_shaped(Shape::Tetrahedron);
    assert_eq!(c.len(), 4);
    let d = distances(&c);
    assert_eq!(d.len(), 6);
    for d in d {
        assert!((d - 0.009).abs() < 1e-12, "{d}");
    }
    assert!(c.iter().sum::<Vector3<f64>>().norm() < 1e-15);
    // Extent: the edge plus a diameter for both.
    assert!((t.extent_shaped(Shape::Tetrahedron) - 0.029).abs() < 1e-12);

    // A line is the existing template, unchanged.
    let l = TemplateSpec::default();
    assert_eq!(l, TemplateSpec { spheres: 2, radius: 0.0095, distance: 0.7, radius_ratio: 1.0 });
    assert_eq!(l.centres_shaped(Shape::Line), l.sphere_centres());
    assert_eq!(l.template_shaped(Shape::Line, 3300.0).unwrap().volume, l.template(3300.0).unwrap().volume);
}

#[test]
fn equal_volume_distances_match_the_default_template() {
    let line = TemplateSpec::default();
    let target = line.template(1.0).unwrap().volume;
    // Voxel count of the line template agrees with its closed form.
    let vl = voxel_volume(&line.sphere_centres(), line.radius, 120);
    assert!((vl / target - 1.0).abs() < 0.01, "line: voxels {vl:e}, closed form {target:e}");
    // The figures quoted in the bed docs.
    for (shape, d_doc) in [(Shape::Triangle, 0.4216), (Shape::Tetrahedron, 0.3365)] {
        let t = line.with_volume(shape, target).unwrap();
        assert_eq!(t.spheres, shape.spheres().unwrap());
        assert_eq!(t.radius, line.radius);
        assert!((t.distance - d_doc).abs() < 1e-3, "{}: d = {}", shape.name(), t.distance);
        let v = t.template_shaped(shape, 1.0).unwrap().volume;
        assert!((v / target - 1.0).abs() < 1e-3, "{}: template volume {v:e} vs {target:e}", shape.name());
        let vv = voxel_volume(&t.centres_shaped(shape), t.radius, 120);
        assert!((vv / target - 1.0).abs() < 0.01, "{}: voxel volume {vv:e} vs {target:e}", shape.name());
    }
    // Out of reach: a tetrahedron of 9.5 mm spheres cannot be as small as one sphere.
    let one = TemplateSpec { spheres: 1, ..line.clone() }.template(1.0).unwrap().volume;
    let e = line.with_volume(Shape::Tetrahedron, 0.9 * one).unwrap_err();
    assert!(e.contains("out of reach"), "{e}");
}

#[test]
fn shapes_refuse_the_wrong_sphere_count_and_parse_their_names() {
    let t = TemplateSpec { spheres: 2, radius: 0.01, distance: 0.5, radius_ratio: 1.0 };
    let e = t.template_shaped(Shape::Triangle, 3300.0).unwrap_err();
    assert!(e.contains("template.spheres = 2") && e.contains("triangle"), "{e}");
    let e = TemplateSpec { spheres: 3, ..t.clone() }.validate_shaped(Shape::Tetrahedron).unwrap_err();
    assert!(e.contains("tetrahedron"), "{e}");
    for s in Shape::ALL {
        assert_eq!(Shape::parse(s.name()).unwrap(), s);
    }
    assert!(Shape::parse("cube").unwrap_err().contains("line, triangle, tetrahedron"));
    assert_eq!(Shape::default(), Shape::Line);

    let mut r = ReposeSpec::standard("1311");
    assert_eq!(r.shape, Shape::Line);
    r.shape = Shape::Triangle;
    assert!(r.validate().unwrap_err().contains("triangle"));
    r.template.spheres = 3;
    r.validate().unwrap();
}

#[test]
fn a_tiny_triangle_bed_settles_with_three_sphere_clumps() {
    let line = TemplateSpec { radius: 0.015, ..TemplateSpec::default() };
    let template = line.with_volume(Shape::Triangle, line.template(1.0).unwrap().volume).unwrap();
    let spec = BedSpec { length: 0.3, width: 0.2, depth: 0.1, blocks: 2, template, ..BedSpec::small() };
    let (b, _) = bed::make_bed_shaped(&spec, Shape::Triangle, &mut MakeOptions::default(), &mut |_, _| {}).unwrap();
    assert_eq!(b.templates[0].radii.len(), 3);
    assert!(b.bodies.len() > 50, "{} bodies", b.bodies.len());
    assert!(b.bodies.iter().all(|x| x.top(&b.templates) <= 0.0));
    assert!(b.stats.solid_fraction > 0.3 && b.stats.solid_fraction < 0.75, "{}", b.stats.solid_fraction);
    assert!(b.stats.max_overlap_ratio < 0.2, "{}", b.stats.max_overlap_ratio);
}

// Particles whose last sphere is smaller (`TemplateSpec::radius_ratio`, a
// shape choice the paper leaves open; issue 9).

/// Union volume of two spheres (radii a, b, centres c apart, overlapping and
/// neither inside the other): both minus their lens.
fn two_sphere_union(a: f64, b: f64, c: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let lens = pi * (a + b - c).powi(2) * (c * c + 2.0 * c * b - 3.0 * b * b + 2.0 * c * a + 6.0 * a * b - 3.0 * a * a)
        / (12.0 * c);
    4.0 / 3.0 * pi * (a.powi(3) + b.powi(3)) - lens
}

#[test]
fn a_smaller_last_sphere_gives_the_lens_formula_volume_and_its_own_radius() {
    let r = 0.0095;
    for (q, d) in [(0.6, 0.7), (0.8, 1.0), (0.5, 1.2), (1.0, 0.7)] {
        let t = TemplateSpec { spheres: 2, radius: r, distance: d, radius_ratio: q };
        let c = t.template_shaped(Shape::Line, 1.0).unwrap();
        let mut radii = c.radii.clone();
        radii.sort_by(f64::total_cmp);
        assert_eq!(radii, vec![q * r, r], "q {q}: radii {:?}", c.radii);
        let want = two_sphere_union(r, q * r, d * r);
        assert!((c.volume / want - 1.0).abs() < 1e-3, "q {q} d {d}: union {:e}, lens formula {want:e}", c.volume);
        // The extent: the centre distance plus both radii.
        assert!((t.extent_shaped(Shape::Line) - (d + 1.0 + q) * r).abs() < 1e-12);
    }
    // Three and four spheres: only the last is smaller, against a voxel count.
    for (shape, n) in [(Shape::Line, 3), (Shape::Triangle, 3), (Shape::Tetrahedron, 4)] {
        let t = TemplateSpec { spheres: n, radius: r, distance: 0.8, radius_ratio: 0.7 };
        let c = t.template_shaped(shape, 1.0).unwrap();
        let spheres: Vec<_> = t.centres_shaped(shape).into_iter().zip(t.radii(n)).collect();
        assert_eq!(spheres.iter().filter(|s| s.1 == r).count(), n - 1);
        let vv = voxel_volume_of(&spheres, 120);
        assert!((c.volume / vv - 1.0).abs() < 0.01, "{}: union {:e}, voxels {vv:e}", shape.name(), c.volume);
    }
}

#[test]
fn radius_ratio_and_distance_outside_their_range_are_refused() {
    let t = TemplateSpec { radius_ratio: 0.5, ..TemplateSpec::default() };
    t.validate().unwrap();
    for q in [0.0, -0.2, 1.2, f64::NAN] {
        let e = TemplateSpec { radius_ratio: q, ..t.clone() }.validate().unwrap_err();
        assert!(e.contains("template.radius_ratio") && e.contains("(0, 1]"), "{e}");
    }
    // With q = 0.5 the distance must lie in (0.5, 1.5): the small sphere inside
    // the large one, or apart from it, is refused.
    for d in [0.3, 1.6] {
        let e = TemplateSpec { distance: d, ..t.clone() }.validate().unwrap_err();
        assert!(e.contains("template.distance") && e.contains("(0.5, 1.5)"), "{e}");
    }
    // One sphere ignores the distance, as before.
    TemplateSpec { spheres: 1, distance: 5.0, ..t.clone() }.validate().unwrap();
    // The equal-volume distance stays inside the range.
    let v = TemplateSpec::default().template(1.0).unwrap().volume;
    let e = t.with_volume(Shape::Line, v).unwrap_err();
    assert!(e.contains("out of reach") && e.contains("radius_ratio 0.5"), "{e}");
    let tv = TemplateSpec { radius_ratio: 0.8, ..TemplateSpec::default() }.with_volume(Shape::Line, 0.8 * v).unwrap();
    assert!(tv.distance > 0.2 && tv.distance < 1.8, "{}", tv.distance);
    assert!((tv.template(1.0).unwrap().volume / (0.8 * v) - 1.0).abs() < 1e-6);
}

#[test]
fn equal_sphere_bed_keys_are_unchanged_and_a_ratio_makes_its_own_key() {
    // Equal spheres: the key says nothing of the ratio, so beds cached before
    // the ratio existed keep their keys (the factory version is the same).
    let spec = BedSpec::small();
    assert_eq!(spec.template.radius_ratio, 1.0);
    let key = spec.key();
    assert!(!key.contains("radius_ratio"), "{key}");
    assert!(key.contains(&format!("distance={:?};", spec.template.distance)), "{key}");
    let mut other = spec.clone();
    other.template.radius_ratio = 0.75;
    let k2 = other.key();
    assert_ne!(k2, key);
    assert!(k2.contains("radius_ratio=0.75"), "{k2}");
}

#[test]
fn a_tiny_bed_of_two_lobed_particles_settles() {
    let template = TemplateSpec { radius: 0.015, distance: 0.9, radius_ratio: 0.6, ..TemplateSpec::default() };
    let spec = BedSpec { length: 0.3, width: 0.2, depth: 0.1, blocks: 2, template, ..BedSpec::small() };
    let (b, _) = bed::make_bed_shaped(&spec, Shape::Line, &mut MakeOptions::default(), &mut |_, _| {}).unwrap();
    let mut radii = b.templates[0].radii.clone();
    radii.sort_by(f64::total_cmp);
    assert_eq!(radii, vec![0.009, 0.015]);
    assert!(b.bodies.len() > 50, "{} bodies", b.bodies.len());
    assert!(b.bodies.iter().all(|x| x.top(&b.templates) <= 0.0));
    assert!(b.stats.solid_fraction > 0.3 && b.stats.solid_fraction < 0.75, "{}", b.stats.solid_fraction);
    assert!(b.stats.max_overlap_ratio < 0.2, "{}", b.stats.max_overlap_ratio);
}
