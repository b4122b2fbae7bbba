//! A triangle-mesh body goes through the same particle–geometry path as a
//! plane wall: an oblique, sliding impact on a mesh floor must match the plane.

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
