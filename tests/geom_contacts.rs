//! Sphere–mesh contacts: one contact per touch, continuity across edges,
//! valleys, the wheel rim, the grid against brute force, posed queries.

use std::f64::consts::PI;

use nalgebra::{UnitQuaternion, Vector3};
use wheelsoil::dem::{GeometryBody, PlaneWall};
use wheelsoil::geom::{box_mesh, faceting_error, wheel_mesh, Feature, MeshBody, Pose, SurfaceContact, TriMesh};

mod common;
use common::Lcg;

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn contacts(mesh: &TriMesh, c: Vector3<f64>, r: f64) -> Vec<SurfaceContact> {
    let mut out = Vec::new();
    mesh.sphere_contacts(c, r, &mut out);
    out
}

/// Checks the SurfaceContact invariants every contact must satisfy.
fn check_contact(c: &SurfaceContact, center: Vector3<f64>, r: f64) {
    assert!((c.normal.norm() - 1.0).abs() < 1e-12, "normal not unit: {c:?}");
    assert!(c.overlap > 0.0, "non-positive overlap {c:?}");
    // point = centre - (r - overlap) * normal
    let back = center - c.normal * (r - c.overlap);
    assert!((back - c.point).norm() < 1e-12, "point inconsistent with normal/overlap: {c:?}");
}

/// Flat unit square of two triangles sharing the diagonal (0,0)-(1,1).
fn square() -> TriMesh {
    TriMesh::new(
        vec![v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(1.0, 1.0, 0.0), v(0.0, 1.0, 0.0)],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap()
}

#[test]
fn sphere_on_large_triangle_equals_plane() {
    let tri =
        TriMesh::new(vec![v(-10.0, -10.0, 0.2), v(10.0, -10.0, 0.2), v(0.0, 10.0, 0.2)], vec![[0, 1, 2]]).unwrap();
    // The engine's own wall is the reference (no cohesion margin).
    let plane = PlaneWall::new(v(0.0, 0.0, 0.2), v(0.0, 0.0, 1.0));
    let mut rng = Lcg(7);
    for _ in 0..200 {
        let r = rng.range(0.001, 0.05);
        let c = v(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), 0.2 + r - rng.range(1e-6, 0.3 * r));
        let mut a = Vec::new();
        let mut b = Vec::new();
        tri.sphere_contacts(c, r, &mut a);
        plane.contacts(&c, r, 0.0, &mut b);
        assert_eq!(a.len(), 1);
        assert_eq!(b.len(), 1);
        assert!((a[0].overlap - b[0].overlap).abs() < 1e-15, "{:?} vs {:?}", a[0], b[0]);
        assert!((a[0].normal - b[0].normal).norm() < 1e-15);
        assert!((a[0].point - b[0].point).norm() < 1e-14);
        assert_eq!(a[0].feature, Feature::Face(0).id());
    }
    // Out of reach: neither.
    assert!(contacts(&tri, v(0.0, 0.0, 0.3), 0.05).is_empty());
}

#[test]
fn sweep_across_shared_edge_of_flat_square_is_one_smooth_contact() {
    let m = square();
    let r = 0.1;
    let h = 0.095;
    // Several crossing lines, including ones that hit the diagonal exactly
    // at sample points (x == y) and one running along the diagonal.
    let lines = [
        (v(0.3, 0.7, h), v(0.7, 0.3, h)),
        (v(0.2, 0.5, h), v(0.8, 0.5, h)),
        (v(0.5, 0.9, h), v(0.5, 0.1, h)),
        (v(0.15, 0.15, h), v(0.85, 0.85, h)),
    ];
    for (a, b) in lines {
        let steps = 2000;
        let mut prev: Option<SurfaceContact> = None;
        let mut features = std::collections::BTreeSet::new();
        for i in 0..=steps {
            let c = a + (b - a) * (i as f64 / steps as f64);
            let cs = contacts(&m, c, r);
            assert_eq!(cs.len(), 1, "at {c:?}: {cs:?}");
            let k = cs[0];
            check_contact(&k, c, r);
            assert!((k.overlap - (r - h)).abs() < 1e-12, "overlap {} at {c:?}", k.overlap);
            assert!((k.normal - Vector3::z()).norm() < 1e-12, "normal {:?} at {c:?}", k.normal);
            if let Some(p) = prev {
                assert!((p.overlap - k.overlap).abs() < 1e-12);
            }
            features.insert(k.feature);
            prev = Some(k);
        }
        // The crossing lines really went from one face to the other.
        if a.x + a.y == 1.0 || a.y == 0.5 || a.x == 0.5 {
            assert!(features.contains(&Feature::Face(0).id()) && features.contains(&Feature::Face(1).id()));
        }
    }
}

#[test]
fn sweep_off_the_square_corner_is_continuous() {
    // From over the face, out past the corner vertex (0,0): face -> edge/vertex
    // regions of the boundary; overlap and normal must not jump.
    let m = square();
    let r = 0.1;
    let h = 0.09;
    let (a, b) = (v(0.2, 0.1, h), v(-0.1, -0.05, h));
    let steps = 3000;
    let mut prev: Option<SurfaceContact> = None;
    for i in 0..=steps {
        let c = a + (b - a) * (i as f64 / steps as f64);
        let cs = contacts(&m, c, r);
        assert!(cs.len() <= 1, "{cs:?}");
        let Some(&k) = cs.first() else {
            // Only once the sphere is out of reach of the corner.
            assert!(c.norm() >= r - 1e-12, "lost contact at {c:?}");
            prev = None;
            continue;
        };
        check_contact(&k, c, r);
        if let Some(p) = prev {
            assert!((p.overlap - k.overlap).abs() < 1e-4, "overlap jump at {c:?}");
            assert!(p.normal.angle(&k.normal) < 0.01, "normal jump at {c:?}");
        }
        prev = Some(k);
    }
}

/// Two triangles forming a V (concave crease along y) with faces tilted by
/// `alpha` from horizontal; crease is edge between vertices 0 and 1.
fn vee(alpha: f64) -> TriMesh {
    let h = alpha.tan();
    let p = vec![v(0.0, -1.0, 0.0), v(0.0, 1.0, 0.0), v(-1.0, 0.0, h), v(1.0, 0.0, h)];
    let orient = |t: [u32; 3]| {
        let [a, b, c] = t.map(|i| p[i as usize]);
        if (b - a).cross(&(c - a)).z > 0.0 {
            t
        } else {
            [t[0], t[2], t[1]]
        }
    };
    TriMesh::new(p.clone(), vec![orient([0, 1, 2]), orient([0, 1, 3])]).unwrap()
}

#[test]
fn sphere_resting_in_shallow_valley_gets_one_merged_contact() {
    let alpha = 10f64.to_radians(); // normals 20° apart: below the 30° merge angle
    let m = vee(alpha);
    let r = 0.1;
    let delta = 0.002; // overlap with each face
    let z = (r - delta) / alpha.cos();
    let c = v(0.0, 0.0, z);
    let cs = contacts(&m, c, r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    let k = cs[0];
    check_contact(&k, c, r);
    assert!((k.normal - Vector3::z()).norm() < 1e-12);
    // Smallest lift that clears both planes.
    assert!((k.overlap - delta / alpha.cos()).abs() < 1e-12, "{}", k.overlap);
    let crease = m.edges().iter().position(|e| *e == [0, 1]).unwrap() as u32;
    assert_eq!(k.feature, Feature::Edge(crease).id());

    // Rolling across the valley at constant height: one contact all the way,
    // no jump in overlap or normal.
    let steps = 8000;
    let mut prev: Option<SurfaceContact> = None;
    for i in 0..=steps {
        let c = v(-0.05 + 0.1 * i as f64 / steps as f64, 0.1, z);
        let cs = contacts(&m, c, r);
        assert_eq!(cs.len(), 1, "at {c:?}: {cs:?}");
        let k = cs[0];
        check_contact(&k, c, r);
        if let Some(p) = prev {
            // Over a face the overlap changes at dx·sin(alpha) per step; a jump
            // would be of the order of the overlap itself (0.002).
            let dx = 0.1 / steps as f64;
            assert!(
                (p.overlap - k.overlap).abs() < 2.0 * dx * alpha.tan(),
                "overlap jump at {c:?}: {} -> {}",
                p.overlap,
                k.overlap
            );
            // The merged normal turns through the 20° between the faces over
            // ~0.7 mm of travel (~0.006 rad per step); a jump would be >= 10°.
            assert!(p.normal.angle(&k.normal) < 0.02, "normal jump at {c:?}");
        }
        prev = Some(k);
    }
}

#[test]
fn sphere_in_box_corner_sharp_valley_rule() {
    let mut b = box_mesh(1.0, 0.4, -0.5, 0.6).unwrap();
    let r = 0.01;
    let (df, dw) = (0.0003, 0.0002);
    // Floor at z=-0.5, wall at y=-0.2 (normal +y).
    let c = v(0.5, -0.2 + r - dw, -0.5 + r - df);
    let cs = contacts(&b, c, r);
    // Default rule: a sharp (90°) valley is two real contacts, one per face.
    assert_eq!(cs.len(), 2, "{cs:?}");
    let mut ns: Vec<_> = cs.iter().map(|k| (k.normal, k.overlap)).collect();
    ns.sort_by(|a, b| a.0.z.total_cmp(&b.0.z));
    assert!((ns[0].0 - Vector3::y()).norm() < 1e-12 && (ns[0].1 - dw).abs() < 1e-12);
    assert!((ns[1].0 - Vector3::z()).norm() < 1e-12 && (ns[1].1 - df).abs() < 1e-12);
    for k in &cs {
        check_contact(k, c, r);
    }
    // With the merge angle opened past 90° the corner merges into one contact
    // along the clearing direction.
    b.set_merge_angle(100f64.to_radians());
    let cs = contacts(&b, c, r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    check_contact(&cs[0], c, r);
    assert!((cs[0].overlap - (df * df + dw * dw).sqrt()).abs() < 1e-12);
    assert!((cs[0].normal - v(0.0, dw, df).normalize()).norm() < 1e-12);
    // A sphere on the floor only, away from walls: one floor contact.
    let cs = contacts(&b, v(0.5, 0.0, -0.5 + r - df), r);
    assert_eq!(cs.len(), 1);
    assert!((cs[0].normal - Vector3::z()).norm() < 1e-12);
}

#[test]
fn sphere_on_convex_wheel_edge_gets_one_contact() {
    let n = 72;
    let rw = 0.26745;
    let w = wheel_mesh(2.0 * rw, 0.1699, n).unwrap();
    let r = 0.0095;
    // Exactly over the rim edge at vertex angle 2π·5/N, mid-width.
    let a = 2.0 * PI * 5.0 / n as f64;
    let radial = v(a.cos(), 0.0, a.sin());
    let c = radial * (rw + r - 0.0004);
    let cs = contacts(&w, c, r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    check_contact(&cs[0], c, r);
    assert!(matches!(Feature::from_id(cs[0].feature), Some(Feature::Edge(_))));
    assert!((cs[0].normal - radial).norm() < 1e-9);
    assert!((cs[0].overlap - 0.0004).abs() < 1e-12);
    // Over the rim–side ring edge, diagonally outward: one (edge) contact.
    let c = radial * (rw + 0.005) + v(0.0, 0.1699 / 2.0 + 0.005, 0.0);
    let cs = contacts(&w, c, r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    check_contact(&cs[0], c, r);
    // At the corner vertex (rim ∩ side ∩ rim edge): one contact.
    let c = radial * (rw + 0.004) + v(0.0, 0.1699 / 2.0 + 0.004, 0.0) + v(0.0, 0.0, 0.0);
    let cs = contacts(&w, c, r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!(matches!(Feature::from_id(cs[0].feature), Some(Feature::Vertex(_)) | Some(Feature::Edge(_))));
    // Beside the wheel, below the rim: side-disc face only.
    let c = v(0.1, 0.1699 / 2.0 + r - 0.001, 0.05);
    let cs = contacts(&w, c, r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!((cs[0].normal - Vector3::y()).norm() < 1e-12);
    // At the side-disc centre vertex, where 72 fan triangles meet.
    let c = v(0.0, 0.1699 / 2.0 + r - 0.001, 0.0);
    let cs = contacts(&w, c, r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!((cs[0].normal - Vector3::y()).norm() < 1e-12);
    assert!((cs[0].overlap - 0.001).abs() < 1e-12);
}

#[test]
fn sphere_around_wheel_rim_feels_smooth_surface() {
    let n = 72;
    let rw = 0.26745;
    let width = 0.1699;
    let w = wheel_mesh(2.0 * rw, width, n).unwrap();
    let fe = faceting_error(rw, n);
    let r = 0.0095;
    let d0 = 0.0005; // overlap where the sphere is over a rim vertex line
    let rc = rw + r - d0;
    // Mid-width, and near the side where the side discs are within reach.
    for y in [0.0, width / 2.0 - 0.002, -width / 2.0 + 0.001] {
        let steps = 40_000;
        let mut prev: Option<(SurfaceContact, Vector3<f64>)> = None;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..=steps {
            let a = 2.0 * PI * i as f64 / steps as f64;
            let radial = v(a.cos(), 0.0, a.sin());
            let c = radial * rc + v(0.0, y, 0.0);
            let cs = contacts(&w, c, r);
            assert_eq!(cs.len(), 1, "y={y} angle {a}: {cs:?}");
            let k = cs[0];
            check_contact(&k, c, r);
            lo = lo.min(k.overlap);
            hi = hi.max(k.overlap);
            // Normal stays within half a facet angle of the radial direction.
            assert!(k.normal.angle(&radial) <= PI / n as f64 + 1e-9, "normal off radial at {a}");
            if let Some((p, _)) = prev {
                assert!((p.overlap - k.overlap).abs() < 2e-6, "overlap jump at {a}: {} -> {}", p.overlap, k.overlap);
                assert!(p.normal.angle(&k.normal) < 0.01, "normal jump at {a}");
            }
            prev = Some((k, radial));
        }
        // Overlap varies within the faceting sag: d0 over the vertex lines,
        // d0 - sag at mid-facet.
        assert!((hi - d0).abs() < 1e-12, "max overlap {hi}");
        assert!((lo - (d0 - fe.chord_sag)).abs() < 1e-8, "min overlap {lo}, expected {}", d0 - fe.chord_sag);
    }
}

fn sorted(mut cs: Vec<SurfaceContact>) -> Vec<SurfaceContact> {
    cs.sort_by_key(|c| c.feature);
    cs
}

#[test]
fn grid_query_equals_brute_force() {
    let wheel = wheel_mesh(0.5349, 0.1699, 72).unwrap();
    let bx = box_mesh(3.015, 0.48, -0.6, 0.605).unwrap();
    let mut fine_box = bx.clone();
    fine_box.set_grid_cell(0.05);
    let mut rng = Lcg(42);
    let mut total = 0;
    for (mesh, lo, hi) in [
        (&wheel, v(-0.3, -0.1, -0.3), v(0.3, 0.1, 0.3)),
        (&bx, v(-0.02, -0.26, -0.62), v(3.04, 0.26, 0.02)),
        (&fine_box, v(-0.02, -0.26, -0.62), v(3.04, 0.26, 0.02)),
    ] {
        for _ in 0..20_000 {
            let c = v(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y), rng.range(lo.z, hi.z));
            let r = rng.range(0.005, 0.03);
            let mut a = Vec::new();
            let mut b = Vec::new();
            mesh.sphere_contacts(c, r, &mut a);
            mesh.sphere_contacts_brute_force(c, r, &mut b);
            assert_eq!(sorted(a.clone()), sorted(b), "at {c:?} r={r}");
            total += a.len();
        }
    }
    assert!(total > 1000, "test should see contacts, saw {total}");
    // The grid really prunes: a particle-sized query near the rim sees a few
    // of the 288 triangles, not all of them.
    let g = wheel.grid();
    let mut cands = Vec::new();
    let mut seen = 0;
    let queries = 10_000;
    for _ in 0..queries {
        let a = rng.range(0.0, 2.0 * PI);
        let rr = 0.26745 + rng.range(-0.02, 0.01);
        let c = v(rr * a.cos(), rng.range(-0.1, 0.1), rr * a.sin());
        cands.clear();
        let h = Vector3::repeat(0.0095);
        g.query_aabb(&(c - h), &(c + h), &mut cands);
        seen += cands.len();
    }
    let mean = seen as f64 / queries as f64;
    assert!(mean < 20.0, "mean candidates per query {mean} of {}", wheel.triangles().len());
}

#[test]
fn posed_query_matches_transformed_mesh() {
    let wheel = wheel_mesh(0.5349, 0.1699, 72).unwrap();
    let pose = Pose::new(UnitQuaternion::from_euler_angles(0.1, 0.7, -0.3), v(1.2, -0.05, 0.22));
    let moved = wheel.transformed(&pose);
    let body = MeshBody::new(wheel.clone(), pose);
    let mut rng = Lcg(99);
    let mut n = 0;
    for _ in 0..5000 {
        let local = v(rng.range(-0.3, 0.3), rng.range(-0.1, 0.1), rng.range(-0.3, 0.3));
        let c = pose.transform_point(&local);
        let r = 0.0095;
        let mut a = Vec::new();
        let mut b = Vec::new();
        body.sphere_contacts(c, r, &mut a);
        moved.sphere_contacts(c, r, &mut b);
        let (a, b) = (sorted(a), sorted(b));
        assert_eq!(a.len(), b.len(), "at {local:?}");
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.feature, y.feature);
            assert!((x.point - y.point).norm() < 1e-12);
            assert!((x.normal - y.normal).norm() < 1e-9);
            assert!((x.overlap - y.overlap).abs() < 1e-12);
            check_contact(x, c, r);
        }
        n += a.len();
    }
    assert!(n > 100);
}

#[test]
fn centre_behind_a_face_is_pushed_out_not_through() {
    // One-sided faces: a centre just behind the floor (deep penetration) is
    // still pushed up; a centre far behind is no contact.
    let b = box_mesh(1.0, 1.0, 0.0, 1.0).unwrap();
    let r = 0.01;
    let cs = contacts(&b, v(0.5, 0.0, -0.002), r);
    assert_eq!(cs.len(), 1);
    assert!((cs[0].normal - Vector3::z()).norm() < 1e-12);
    assert!((cs[0].overlap - 0.012).abs() < 1e-12);
    assert!(contacts(&b, v(0.5, 0.0, -0.02), r).is_empty());
    // The same off the floor's diagonal (x = 0.5 - y lies on it): behind a
    // flat edge the contact continues the face contact.
    for x in [0.5, 0.5 + 1e-9, 0.5 - 1e-9, 0.3] {
        let cs = contacts(&b, v(x, 0.0, -0.002), r);
        assert_eq!(cs.len(), 1, "x={x}: {cs:?}");
        assert!((cs[0].normal - Vector3::z()).norm() < 1e-12);
        assert!((cs[0].overlap - 0.012).abs() < 1e-12);
    }
    // Outside the box beyond a wall, away from the rim: nothing.
    assert!(contacts(&b, v(-0.05, 0.0, 0.5), r).is_empty());
}

#[test]
fn feature_ids_are_distinct_and_decode() {
    for f in [Feature::Face(3), Feature::Edge(3), Feature::Vertex(3), Feature::Face(u32::MAX)] {
        assert_eq!(Feature::from_id(f.id()), Some(f));
        // Engine tag bits are ignored.
        assert_eq!(Feature::from_id(f.id() | (17u64 << 32)), Some(f));
    }
    assert_ne!(Feature::Face(3).id(), Feature::Edge(3).id());
    assert_ne!(Feature::Edge(3).id(), Feature::Vertex(3).id());
    let m = square();
    let diag = m.edges().iter().position(|e| *e == [0, 2]).unwrap() as u32;
    assert!(m.features_adjacent(Feature::Face(0), Feature::Edge(diag)));
    assert!(m.features_adjacent(Feature::Face(0), Feature::Face(1)));
    assert!(m.features_adjacent(Feature::Edge(diag), Feature::Vertex(2)));
    assert!(!m.features_adjacent(Feature::Face(0), Feature::Vertex(3)));
}

#[test]
fn convex_wheel_gives_exactly_the_true_nearest_contact() {
    // Outside a convex body the true contact is unique: its overlap is r minus
    // the distance to the nearest surface point. Random centres everywhere
    // around the wheel (rim, side discs, rim-side corners) must get exactly
    // that one contact.
    use wheelsoil::geom::closest_point_on_triangle;
    let w = wheel_mesh(0.5349, 0.1699, 24).unwrap();
    let r = 0.0095;
    let mut rng = Lcg(2024);
    let mut checked = 0;
    for _ in 0..60_000 {
        let c = v(rng.range(-0.29, 0.29), rng.range(-0.1, 0.1), rng.range(-0.29, 0.29));
        // Inside test for the convex polyhedron: behind every face plane.
        let inside =
            w.triangles().iter().zip(w.face_normals()).all(|(t, n)| (c - w.vertices()[t[0] as usize]).dot(n) < 0.0);
        if inside {
            continue;
        }
        let (dist, p) = w
            .triangles()
            .iter()
            .map(|t| {
                let [a, b, cc] = t.map(|i| w.vertices()[i as usize]);
                let q = closest_point_on_triangle(&c, &a, &b, &cc);
                (q.distance, q.point)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        let cs = contacts(&w, c, r);
        if dist >= r {
            assert!(cs.is_empty(), "at {c:?}: {cs:?}");
            continue;
        }
        assert_eq!(cs.len(), 1, "at {c:?} (dist {dist}): {cs:?}");
        check_contact(&cs[0], c, r);
        assert!((cs[0].overlap - (r - dist)).abs() < 1e-12, "at {c:?}");
        assert!((cs[0].point - p).norm() < 1e-9, "at {c:?}");
        checked += 1;
    }
    assert!(checked > 3000, "{checked}");
}

#[test]
fn inside_the_box_each_wall_within_reach_is_one_contact() {
    // The box interior is convex (an intersection of half-spaces), so a sphere
    // inside touches each wall plane within reach once, however the walls are
    // split into triangles.
    let (l, wd, zf, h) = (1.0, 0.4, -0.5, 0.6);
    let b = box_mesh(l, wd, zf, h).unwrap();
    let r = 0.03;
    let mut rng = Lcg(77);
    let planes = [
        (Vector3::z(), zf),         // floor: n·x >= zf
        (Vector3::x(), 0.0),        // x = 0
        (-Vector3::x(), -l),        // x = l
        (Vector3::y(), -wd / 2.0),  // y = -w/2
        (-Vector3::y(), -wd / 2.0), // y = +w/2
    ];
    let mut multi = 0;
    for _ in 0..50_000 {
        // Bias towards walls and corners.
        let pick = |rng: &mut Lcg, a: f64, b: f64| {
            if rng.next() < 0.5 {
                rng.range(a + r * 0.2, a + 1.5 * r)
            } else if rng.next() < 0.5 {
                rng.range(b - 1.5 * r, b - r * 0.2)
            } else {
                rng.range(a, b)
            }
        };
        let c = v(pick(&mut rng, 0.0, l), pick(&mut rng, -wd / 2.0, wd / 2.0), pick(&mut rng, zf, zf + h - 2.0 * r));
        let mut expect: Vec<(Vector3<f64>, f64)> = planes
            .iter()
            .filter_map(|(n, off)| {
                let d = n.dot(&c) - off;
                (d < r).then_some((*n, r - d))
            })
            .collect();
        let mut got: Vec<(Vector3<f64>, f64)> = contacts(&b, c, r).iter().map(|k| (k.normal, k.overlap)).collect();
        let key = |x: &(Vector3<f64>, f64)| (x.0.x * 4.0 + x.0.y * 2.0 + x.0.z) as i64;
        expect.sort_by_key(key);
        got.sort_by_key(key);
        assert_eq!(got.len(), expect.len(), "at {c:?}: {got:?} vs {expect:?}");
        for (g, e) in got.iter().zip(&expect) {
            assert!((g.0 - e.0).norm() < 1e-12 && (g.1 - e.1).abs() < 1e-12, "at {c:?}: {got:?} vs {expect:?}");
        }
        if got.len() > 1 {
            multi += 1;
        }
    }
    assert!(multi > 100, "corners exercised: {multi}");
}
