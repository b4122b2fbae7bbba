//! Template shapes: the triangle's and tetrahedron's sphere centres, the
//! equal-volume centre distances (checked against an independent voxel count
//! of the union), refused sphere counts, and a tiny bed and repose spec of a
//! non-line shape.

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

/// Union volume of equal spheres by counting the centres of an n³ voxel grid.
fn voxel_volume(c: &[Vector3<f64>], r: f64, n: usize) -> f64 {
    let lo = c.iter().fold(Vector3::repeat(f64::MAX), |m, p| m.inf(p)) - Vector3::repeat(r);
    let hi = c.iter().fold(Vector3::repeat(f64::MIN), |m, p| m.sup(p)) + Vector3::repeat(r);
    let h = (hi - lo) / n as f64;
    let mut inside = 0usize;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let p = lo + Vector3::new((i as f64 + 0.5) * h.x, (j as f64 + 0.5) * h.y, (k as f64 + 0.5) * h.z);
                if c.iter().any(|q| (p - q).norm_squared() < r * r) {
                    inside += 1;
                }
            }
        }
    }
    inside as f64 * h.product()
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
