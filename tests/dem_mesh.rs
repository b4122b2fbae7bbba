//! A triangle-mesh body goes through the same particle–geometry path as a
//! plane wall: an oblique, sliding impact on a mesh floor must match the plane,
//! and a contact keeps its tangential history from facet to facet.

use nalgebra::{UnitQuaternion, Vector3};
use wheelsoil::dem::{ClumpTemplate, GeometryBody, Material, PlaneWall, World, WorldConfig};
use wheelsoil::geom::{box_mesh, MeshBody, Pose};

fn impact(floor: Box<dyn GeometryBody>) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let mut mat = Material::resolve("1311").unwrap();
    mat.friction_pg = 0.3;
    let r = 0.0095;
    let mut cfg = WorldConfig::new(mat, vec![ClumpTemplate::sphere(r, 3300.0).unwrap()]);
    cfg.gravity = Vector3::zeros();
    let mut w = World::new(cfg).unwrap();
    let g = w.add_geometry(floor);
    let s = w
        .add_body(
            0,
            Vector3::new(0.31, 0.02, r + 1e-4),
            Vector3::new(0.8, 0.1, -0.5),
            UnitQuaternion::identity(),
            Vector3::zeros(),
        )
        .unwrap();
    let mut peak = Vector3::zeros();
    for _ in 0..400 {
        w.step();
        let f = w.geometry_load(g).force;
        if f.norm() > peak.norm() {
            peak = f;
        }
    }
    let k = w.body(s);
    (k.vel, k.omega, peak)
}

#[test]
fn mesh_floor_matches_plane_wall() {
    let (vp, wp, fp) = impact(Box::new(PlaneWall::new(Vector3::zeros(), Vector3::z())));
    let mesh = box_mesh(1.0, 0.5, 0.0, 0.5).unwrap();
    let (vm, wm, fm) = impact(Box::new(MeshBody::new(mesh, Pose::identity())));
    // It bounced and slid (friction acted), and the load on the floor pushes down.
    assert!(vp.z > 0.1 && wp.norm() > 1.0 && fp.z < -1.0, "{vp} {wp} {fp}");
    let close = |a: Vector3<f64>, b: Vector3<f64>| (a - b).norm() <= 1e-9 * b.norm();
    assert!(close(vm, vp), "velocity: mesh {vm} vs plane {vp}");
    assert!(close(wm, wp), "spin: mesh {wm} vs plane {wp}");
    assert!(close(fm, fp), "peak load: mesh {fm} vs plane {fp}");
}

/// A sphere rolling without slipping down a tilted floor of four facets keeps
/// its tangential spring when its contact passes from one facet across an
/// edge onto the next: the friction force stays at the rolling value
/// (2/7) m g sin θ instead of dropping to zero at each new feature, as it did
/// when history was keyed by the feature alone. (The floor is flat: over a
/// convex edge the sphere lifts off and the friction changes for real.)
#[test]
fn tangential_history_survives_a_facet_edge() {
    let (l, wd, theta) = (0.1, 0.05, 10f64.to_radians());
    let zl = 0.0;
    let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
    let verts = vec![v(0.0, -wd, 0.0), v(l, -wd, 0.0), v(l, wd, 0.0), v(0.0, wd, 0.0), v(-l, -wd, zl), v(-l, wd, zl)];
    let mesh = wheelsoil::geom::TriMesh::new(verts, vec![[0, 1, 2], [0, 2, 3], [4, 0, 3], [4, 3, 5]]).unwrap();
    let mut mat = Material::resolve("1311").unwrap();
    mat.friction_pg = 0.5;
    mat.rolling_friction_pg = 0.0;
    let r = 0.0095;
    let rho = 2600.0;
    let mut cfg = WorldConfig::new(mat.clone(), vec![ClumpTemplate::sphere(r, rho).unwrap()]);
    let g = 9.81;
    cfg.gravity = Vector3::new(-g * theta.sin(), 0.0, -g * theta.cos());
    let mut w = World::new(cfg).unwrap();
    w.add_geometry(Box::new(MeshBody::new(mesh, Pose::identity())));
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let e_star = mat.pair_pg().e_star;
    let d_eq = (m * g * theta.cos() / (4.0 / 3.0 * e_star * r.sqrt())).powf(2.0 / 3.0);
    let s = w
        .add_body(0, v(0.03, 0.0123, r - d_eq), Vector3::zeros(), UnitQuaternion::identity(), Vector3::zeros())
        .unwrap();
    let want = 2.0 / 7.0 * m * g * theta.sin();
    let mut features = Vec::new();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    while w.body(s).pos.x > -0.045 {
        w.step();
        assert!(w.time() < 1.0, "sphere did not roll down");
        let cs = w.geometry_contacts();
        assert_eq!(cs.len(), 1, "one contact at a time on a convex floor");
        let c = cs[0];
        if features.last() != Some(&c.feature) {
            features.push(c.feature);
        }
        // After the start-up oscillation of the spring has died out.
        if w.time() > 0.05 {
            let ft = c.f_tangential.norm();
            lo = lo.min(ft);
            hi = hi.max(ft);
            assert!(ft < 0.5 * c.f_normal.norm(), "it should roll, not slide");
        }
    }
    // Face, (edge,) face, (edge,) face: two facet edges crossed.
    assert!(features.len() >= 3, "the contact crossed facets: {features:?}");
    assert!(lo > 0.9 * want && hi < 1.1 * want, "friction {lo}..{hi} N, rolling value {want} N");
}
