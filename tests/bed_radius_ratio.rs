//! Particles whose last sphere is smaller (`TemplateSpec::radius_ratio`, a
//! shape choice the paper leaves open; issue 9): the union's volume against
//! the closed-form lens of two spheres and an independent voxel count, the
//! radii and extent, the refused inputs, the bed keys, and a tiny bed.

use nalgebra::Vector3;
use wheelsoil::bed::{self, BedSpec, MakeOptions, Shape, TemplateSpec};

/// Union volume of two spheres (radii a, b, centres c apart, overlapping and
/// neither inside the other): both minus their lens.
fn two_sphere_union(a: f64, b: f64, c: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let lens = pi * (a + b - c).powi(2) * (c * c + 2.0 * c * b - 3.0 * b * b + 2.0 * c * a + 6.0 * a * b - 3.0 * a * a)
        / (12.0 * c);
    4.0 / 3.0 * pi * (a.powi(3) + b.powi(3)) - lens
}

/// Union volume of spheres (centre, radius) by counting the centres of an n³ voxel grid.
fn voxel_volume(s: &[(Vector3<f64>, f64)], n: usize) -> f64 {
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
        let vv = voxel_volume(&spheres, 120);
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
