//! Mesh construction: generators, validation errors, STL round trips, bodies.

use std::f64::consts::PI;

use nalgebra::{UnitQuaternion, Vector3};
use wheelsoil::dem::contact::History;
use wheelsoil::dem::{GeoContact, GeometryBody, GeometryLoad};
use wheelsoil::geom::stl::{mesh_from_soup, parse_stl_soup};
use wheelsoil::geom::{
    box_mesh, faceting_error, paper, paper_box, read_stl, read_stl_with, wheel_mesh, write_stl_ascii, write_stl_binary,
    MeshBody, MeshError, Pose, StlError, StlReadOptions, TriMesh,
};

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

#[test]
fn wheel_is_watertight_outward_and_has_polygon_volume() {
    for n in [3, 8, 72, 144] {
        let r = 0.26745;
        let w = 0.1699;
        let m = wheel_mesh(2.0 * r, w, n).unwrap();
        assert_eq!(m.triangles().len(), 4 * n);
        assert_eq!(m.vertices().len(), 2 * n + 2);
        assert!(m.is_closed(), "every edge shared by two triangles");
        assert!(m.boundary_edges().is_empty());
        let nn = n as f64;
        let polygon = nn / 2.0 * r * r * (2.0 * PI / nn).sin() * w;
        let vol = m.signed_volume();
        assert!(vol > 0.0, "outward normals give positive volume");
        assert!((vol - polygon).abs() < 1e-13 * polygon, "volume {vol} vs polygon {polygon}");
        assert!(vol < PI * r * r * w);
        // Vertices on the circle, faces' normals outward.
        for p in m.vertices() {
            let rr = (p.x * p.x + p.z * p.z).sqrt();
            assert!(rr < 1e-15 || (rr - r).abs() < 1e-15);
            assert!((p.y.abs() - w / 2.0).abs() < 1e-15);
        }
        for (t, nrm) in m.triangles().iter().zip(m.face_normals()) {
            let c = t.iter().map(|&i| m.vertices()[i as usize]).sum::<Vector3<f64>>() / 3.0;
            assert!(nrm.dot(&c) > 0.0, "normal points away from the centre");
        }
    }
    let fe = faceting_error(0.26745, 72);
    assert!((fe.chord_sag - 0.26745 * (1.0 - (PI / 72.0).cos())).abs() < 1e-18);
    assert!((fe.chord_sag - 0.25e-3).abs() < 0.01e-3, "sag {}", fe.chord_sag);
    assert!((fe.mid_facet_radius + fe.chord_sag - 0.26745).abs() < 1e-15);
    assert!((fe.area_ratio - 72.0 * (2.0 * PI / 72.0).sin() / (2.0 * PI)).abs() < 1e-15);
}

#[test]
fn box_faces_point_into_the_soil() {
    let b = paper_box();
    assert_eq!(b.triangles().len(), 10);
    let [lo, hi] = b.aabb();
    assert_eq!(lo, v(0.0, -paper::BOX_WIDTH / 2.0, -paper::SOIL_DEPTH));
    assert!((hi - v(paper::BOX_LENGTH, paper::BOX_WIDTH / 2.0, paper::BOX_DEPTH - paper::SOIL_DEPTH)).norm() < 1e-15);
    let inside = v(1.5, 0.0, -0.3);
    for (t, n) in b.triangles().iter().zip(b.face_normals()) {
        let p = b.vertices()[t[0] as usize];
        assert!((inside - p).dot(n) > 0.0, "box normal must face the interior");
    }
    // Open top: the four rim edges are the boundary.
    assert_eq!(b.boundary_edges().len(), 4);
    // Every other edge (floor-wall, wall-wall, quad diagonals) is shared.
    assert_eq!(b.edges().len(), 4 + 4 + 4 + 5);
}

#[test]
fn bad_input_is_rejected_with_clear_errors() {
    let sq = vec![v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(1.0, 1.0, 0.0), v(0.0, 1.0, 0.0)];
    assert_eq!(TriMesh::new(sq.clone(), vec![]).unwrap_err(), MeshError::NoTriangles);
    let e = TriMesh::new(sq.clone(), vec![[0, 1, 7]]).unwrap_err();
    assert_eq!(e, MeshError::IndexOutOfRange { triangle: 0, index: 7, n_vertices: 4 });
    assert!(e.to_string().contains("vertex 7"), "{e}");
    assert!(matches!(TriMesh::new(sq.clone(), vec![[0, 1, 1]]), Err(MeshError::RepeatedIndex { .. })));
    let line = vec![v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(2.0, 0.0, 0.0)];
    let e = TriMesh::new(line, vec![[0, 1, 2]]).unwrap_err();
    assert!(matches!(e, MeshError::DegenerateTriangle { triangle: 0, .. }), "{e}");
    assert!(e.to_string().contains("degenerate"));
    let mut nan = sq.clone();
    nan[2].z = f64::NAN;
    assert_eq!(TriMesh::new(nan, vec![[0, 1, 2]]).unwrap_err(), MeshError::NonFiniteVertex { vertex: 2 });
    let e = TriMesh::new(sq.clone(), vec![[0, 1, 2], [0, 3, 2]]).unwrap_err();
    assert!(matches!(e, MeshError::InconsistentOrientation { .. }), "{e}");
    assert!(e.to_string().contains("orientation"));
    assert!(matches!(TriMesh::new(sq.clone(), vec![[0, 1, 2], [1, 2, 0]]), Err(MeshError::DuplicateTriangle { .. })));
    assert!(matches!(TriMesh::from_flat(&[0.0; 8], &[0, 1, 2]), Err(MeshError::BadArrayLength { .. })));
    assert!(TriMesh::from_flat(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], &[0, 1, 2]).is_ok());
    assert!(matches!(wheel_mesh(0.5, 0.1, 2), Err(MeshError::InvalidParameter(_))));
    assert!(matches!(wheel_mesh(-0.5, 0.1, 72), Err(MeshError::InvalidParameter(_))));
    assert!(matches!(box_mesh(1.0, 0.0, 0.0, 1.0), Err(MeshError::InvalidParameter(_))));
    // STL garbage.
    assert!(matches!(read_stl(&b"hello world"[..]), Err(StlError::Parse { .. })));
    let bad = "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 zero\n";
    let e = read_stl(bad.as_bytes()).unwrap_err();
    assert!(matches!(e, StlError::Parse { line: 4, .. }), "{e}");
    let two = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid x\n";
    assert!(matches!(read_stl(two.as_bytes()), Err(StlError::Parse { .. })));
    let mut truncated = [0u8; 84];
    truncated[80] = 5;
    assert!(matches!(read_stl(&truncated[..]), Err(StlError::Truncated { .. })));
}

fn assert_same_triangles(a: &TriMesh, b: &TriMesh, f32_only: bool) {
    assert_eq!(a.triangles().len(), b.triangles().len());
    for (ta, tb) in a.triangles().iter().zip(b.triangles()) {
        for k in 0..3 {
            let pa = a.vertices()[ta[k] as usize];
            let pb = b.vertices()[tb[k] as usize];
            if f32_only {
                for d in 0..3 {
                    assert_eq!(pa[d] as f32, pb[d] as f32);
                    assert_eq!(pb[d], pb[d] as f32 as f64, "binary read is f32-exact");
                }
            } else {
                assert_eq!(pa, pb);
            }
        }
    }
}

#[test]
fn stl_round_trips_ascii_exact_and_binary_f32() {
    let w = wheel_mesh(0.5349, 0.1699, 72).unwrap();
    let mut ascii = Vec::new();
    write_stl_ascii(&w, "wheel", &mut ascii).unwrap();
    assert!(ascii.starts_with(b"solid wheel"));
    let back = read_stl(&ascii[..]).unwrap();
    assert_same_triangles(&w, &back, false);
    assert_eq!(back.vertices().len(), w.vertices().len(), "duplicates merged");
    assert_eq!(back.edges().len(), w.edges().len());
    assert!(back.is_closed());

    let mut bin = Vec::new();
    write_stl_binary(&w, &mut bin).unwrap();
    assert_eq!(bin.len(), 84 + 50 * w.triangles().len());
    let back = read_stl(&bin[..]).unwrap();
    assert_same_triangles(&w, &back, true);
    assert_eq!(back.vertices().len(), w.vertices().len());
    assert!(back.is_closed());
    assert!((back.signed_volume() - w.signed_volume()).abs() < 1e-6 * w.signed_volume());

    // A binary file whose header begins with "solid" is still detected by size.
    let mut tricky = bin.clone();
    tricky[..5].copy_from_slice(b"solid");
    assert_same_triangles(&w, &read_stl(&tricky[..]).unwrap(), true);

    // Box too, and through files.
    let b = paper_box();
    let dir = std::env::temp_dir().join(format!("wheelsoil-geom-stl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let pa = dir.join("box_ascii.stl");
    let pb = dir.join("box_bin.stl");
    wheelsoil::geom::write_stl_file(&b, &pa, wheelsoil::geom::StlFormat::Ascii).unwrap();
    wheelsoil::geom::write_stl_file(&b, &pb, wheelsoil::geom::StlFormat::Binary).unwrap();
    let opts = StlReadOptions::default();
    assert_same_triangles(&b, &wheelsoil::geom::read_stl_file(&pa, &opts).unwrap(), false);
    assert_same_triangles(&b, &wheelsoil::geom::read_stl_file(&pb, &opts).unwrap(), true);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn stl_merge_tolerance_joins_near_duplicates() {
    // Two triangles of a square whose shared corners differ by 1e-12.
    let e = 1e-12;
    let soup = vec![
        [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(1.0, 1.0, 0.0)],
        [v(e, -e, 0.0), v(1.0 + e, 1.0, 0.0), v(0.0, 1.0, 0.0)],
    ];
    let m = mesh_from_soup(&soup, &StlReadOptions::default()).unwrap();
    assert_eq!(m.vertices().len(), 4);
    assert_eq!(m.boundary_edges().len(), 4, "diagonal shared");
    let exact = StlReadOptions { merge_tolerance: Some(0.0), ..Default::default() };
    assert_eq!(mesh_from_soup(&soup, &exact).unwrap().vertices().len(), 6);
    // Millimetre file scaled to metres; a sliver collapsed by merging dropped.
    let mut soup_mm: Vec<_> = soup.iter().map(|t| t.map(|p| p * 1000.0)).collect();
    soup_mm.push([v(0.0, 0.0, 0.0), v(1e-9, 0.0, 0.0), v(0.0, 1000.0, 0.0)]);
    let opts = StlReadOptions { scale: 1e-3, merge_tolerance: Some(1e-9), skip_degenerate: true };
    let m = mesh_from_soup(&soup_mm, &opts).unwrap();
    assert_eq!(m.triangles().len(), 2);
    assert!((m.area() - 1.0).abs() < 1e-9);
    let strict = StlReadOptions { skip_degenerate: false, ..opts };
    assert!(mesh_from_soup(&soup_mm, &strict).is_err());
    // Soup parse of our own ASCII keeps the triangle count.
    let mut buf = Vec::new();
    write_stl_ascii(&m, "sq", &mut buf).unwrap();
    assert_eq!(parse_stl_soup(&buf).unwrap().len(), 2);
    let back = read_stl_with(&buf[..], &StlReadOptions::default()).unwrap();
    assert_eq!(back.vertices().len(), 4);
}

#[test]
fn mesh_body_velocity_wrench_and_prescribed_motion() {
    let wheel = wheel_mesh(0.5349, 0.1699, 72).unwrap();
    let mut body = MeshBody::new(wheel, Pose::from_translation(v(1.0, 0.0, 0.3)));
    body.linear_velocity = v(0.1, 0.0, 0.0);
    body.angular_velocity = v(0.0, 0.5, 0.0);
    // Contact patch at the bottom of the wheel: v + w x (p - c).
    let bottom = v(1.0, 0.0, 0.3 - 0.26745);
    let vel = body.velocity_at(&bottom);
    assert!((vel - v(0.1 - 0.5 * 0.26745, 0.0, 0.0)).norm() < 1e-15);
    // Moment about the wheel centre of a tangential force at the bottom, summed
    // as the world sums its loads: the contact holds the force on the sphere,
    // the load gets the reaction (here (-10, 0, 100) on the wheel).
    let rec = GeoContact {
        sphere: 0,
        geometry: 0,
        feature: 0,
        point: bottom,
        normal: v(0.0, 0.0, -1.0),
        overlap: 1e-4,
        f_normal: v(0.0, 0.0, -100.0),
        f_tangential: v(10.0, 0.0, 0.0),
        torque: Vector3::zeros(),
        roll: 0.0,
        hist: History::default(),
    };
    let reference = body.motion().reference;
    assert_eq!(reference, body.reference_point_world());
    let load = |recs: &[GeoContact]| {
        let mut l = GeometryLoad::default();
        for r in recs {
            l.add_contact(r, &reference);
        }
        l
    };
    let w = load(&[rec, rec]);
    assert!((w.force - v(-20.0, 0.0, 200.0)).norm() < 1e-12);
    // r = (0,0,-R), F = (-10,0,100): r x F = (0, 10 R, 0) per record.
    assert!((w.moment - v(0.0, 2.0 * 10.0 * 0.26745, 0.0)).norm() < 1e-12);
    let (h1, h2) = (load(&[rec]), load(&[rec]));
    let halves = GeometryLoad { force: h1.force + h2.force, moment: h1.moment + h2.moment };
    assert!((halves.force - w.force).norm() < 1e-12 && (halves.moment - w.moment).norm() < 1e-12);
    // Prescribed motion: after t, centre moved by v t, wheel turned by w t.
    let dt = 1e-3;
    for _ in 0..1000 {
        body.integrate_prescribed(dt);
    }
    assert!((body.reference_point_world() - v(1.1, 0.0, 0.3)).norm() < 1e-12);
    let expect = UnitQuaternion::from_scaled_axis(v(0.0, 0.5, 0.0));
    assert!(body.pose.rotation.angle_to(&expect) < 1e-12);
    let [lo, hi] = body.world_aabb();
    assert!(lo.x < 1.1 - 0.26 && hi.x > 1.1 + 0.26 && lo.z < 0.3 - 0.26);
    // Pose algebra.
    let p = Pose::new(UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0), v(1.0, 2.0, 3.0));
    let x = v(0.3, -0.7, 0.2);
    assert!((p.inverse_transform_point(&p.transform_point(&x)) - x).norm() < 1e-15);
    assert!((p.inverse().transform_point(&p.transform_point(&x)) - x).norm() < 1e-14);
    assert!((p.compose(&p.inverse()).transform_point(&x) - x).norm() < 1e-14);
    assert!((Pose::from_isometry(&p.to_isometry()).transform_point(&x) - p.transform_point(&x)).norm() < 1e-15);
}

#[test]
fn mesh_body_survives_bincode_round_trip() {
    // FMU state saving serialises bodies; the copy must answer queries alike.
    let body = MeshBody::new(wheel_mesh(0.5349, 0.1699, 72).unwrap(), Pose::from_translation(v(0.5, 0.0, 0.3)));
    let bytes = bincode::serialize(&body).unwrap();
    let back: MeshBody = bincode::deserialize(&bytes).unwrap();
    let c = v(0.5, 0.01, 0.3 - 0.26745 - 0.009);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    body.sphere_contacts(c, 0.0095, &mut a);
    back.sphere_contacts(c, 0.0095, &mut b);
    assert_eq!(a.len(), 1);
    assert_eq!(a, b);
}
