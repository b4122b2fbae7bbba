//! The geometry stage near the particles: plane walls and mesh bodies listed
//! at each Verlet build (and again when a mesh moves out of its box) against
//! the plain scan of every sphere, and the stage's batched law against the
//! scalar law; each bitwise.

use nalgebra::{UnitQuaternion, Vector3};
use wheelsoil::dem::neighbor::Domain;
use wheelsoil::dem::{ClumpTemplate, Material, PlaneWall, World, WorldConfig};
use wheelsoil::geom::{wheel_mesh, MeshBody, Pose};

mod common;
use common::{fingerprint, sphere_and_pair, Lcg};

fn zero() -> Vector3<f64> {
    Vector3::zeros()
}

/// Spheres resting in a row on a floor, and a side wall far from all of them.
fn row_on_floor() -> (World, usize) {
    let mat = Material::resolve("1311").unwrap();
    let r = 0.005;
    let mut cfg = WorldConfig::new(mat.clone(), vec![ClumpTemplate::sphere(r, mat.density).unwrap()]);
    cfg.dt = Some(2e-6);
    cfg.reorder_every = 0;
    let mut w = World::new(cfg).unwrap();
    w.add_geometry(Box::new(PlaneWall::new(zero(), Vector3::z())));
    let side = w.add_geometry(Box::new(PlaneWall::new(Vector3::new(1.0, 0.0, 0.0), -Vector3::x())));
    for k in 0..20 {
        w.add_body(0, Vector3::new(0.03 * k as f64, 0.0, r - 1e-6), zero(), UnitQuaternion::identity(), zero())
            .unwrap();
    }
    (w, side)
}

#[test]
fn plane_moved_by_the_caller_between_list_builds_is_still_touched() {
    // The engine skips plane queries for spheres that were far from a fixed
    // plane at the last list build; a plane that the caller moves must not be
    // skipped, even when no sphere moves and so no rebuild happens.
    let (mut w, side) = row_on_floor();
    w.step_n(50);
    let builds = w.neighbor_list().builds;
    assert!(w.geometry_contacts().iter().all(|c| c.geometry == 0), "only the floor touches at first");
    // Move the side wall onto the last sphere (x = 0.57 m) with 0.1 mm overlap.
    let wall = w.geometry_as::<PlaneWall>(side).unwrap();
    wall.point = Vector3::new(0.57 + 0.005 - 1e-4, 0.0, 0.0);
    wall.motion.reference = wall.point;
    w.step();
    assert_eq!(w.neighbor_list().builds, builds, "no list build was needed");
    let on_side: Vec<_> = w.geometry_contacts().iter().filter(|c| c.geometry == side as u32).collect();
    assert_eq!(on_side.len(), 1, "the moved wall touches the last sphere");
    assert!(on_side[0].f_normal.x < 0.0, "and pushes it back along -x");
}

#[test]
fn moving_plane_wall_is_queried_every_step() {
    // A wall with a velocity sweeps into spheres that were far at the last
    // build: it must be found on the step it arrives.
    let (mut w, side) = row_on_floor();
    // Start 10 mm from the last sphere's surface (beyond the near-plane
    // reach of r + skin/2 = 6 mm), closing at 0.1 mm per step.
    let wall = w.geometry_as::<PlaneWall>(side).unwrap();
    wall.point.x = 0.585;
    wall.motion.reference = wall.point;
    w.step_n(10);
    let builds = w.neighbor_list().builds;
    let wall = w.geometry_as::<PlaneWall>(side).unwrap();
    wall.motion.velocity = Vector3::new(-50.0, 0.0, 0.0);
    let mut first = None;
    for k in 0..200 {
        w.step();
        if w.geometry_contacts().iter().any(|c| c.geometry == side as u32) {
            first = Some(k);
            break;
        }
    }
    let wall = w.geometry_as::<PlaneWall>(side).unwrap();
    let x = wall.point.x;
    let k = first.expect("the moving wall reaches the last sphere");
    // It touches on the first step its plane is within r of the sphere centre.
    assert!(x < 0.575 && x > 0.575 - 1e-4 * 1.01, "touched at wall x = {x} (step {k})");
    assert_eq!(w.neighbor_list().builds, builds, "no list build was needed");
}

/// A walled bed (no periodic axis), settled, with a rolling wheel mesh
/// sinking into it as it moves.
fn ploughed_bed(near_lists: bool, steps: usize) -> (World, usize) {
    ploughed_bed_with(near_lists, true, steps)
}

/// [`ploughed_bed`] with the geometry stage's batched law on or off.
fn ploughed_bed_with(near_lists: bool, geometry_batches: bool, steps: usize) -> (World, usize) {
    let mat = Material::resolve("1311").unwrap();
    let r = 0.005;
    let templates = sphere_and_pair(r, mat.density);
    let mut cfg = WorldConfig::new(mat, templates);
    let (lx, ly) = (0.2, 0.1);
    cfg.domain = Domain { lo: Vector3::new(0.0, 0.0, 0.0), hi: Vector3::new(lx, ly, 0.4), periodic: [false, false] };
    let mut w = World::new(cfg).unwrap();
    w.set_near_lists(near_lists);
    w.set_geometry_batches(geometry_batches);
    for (p, n) in [
        (zero(), Vector3::z()),
        (zero(), Vector3::x()),
        (Vector3::new(lx, 0.0, 0.0), -Vector3::x()),
        (zero(), Vector3::y()),
        (Vector3::new(0.0, ly, 0.0), -Vector3::y()),
    ] {
        w.add_geometry(Box::new(PlaneWall::new(p, n)));
    }
    let mut rng = Lcg(777);
    let mut rnd = || rng.next();
    let h = 2.3 * r;
    // One spacing from each wall: a clump (1.5 r long) must not start in one.
    let (nx, ny) = ((lx / h) as usize - 1, (ly / h) as usize - 1);
    for k in 0..6 {
        for j in 0..ny {
            for i in 0..nx {
                let p = Vector3::new((i + 1) as f64 * h, (j + 1) as f64 * h, 1.6 * r + k as f64 * h)
                    + Vector3::new(rnd(), rnd(), rnd()) * 0.1 * r;
                let q = UnitQuaternion::from_euler_angles(rnd() * 3.0, rnd() * 3.0, rnd() * 3.0);
                w.add_body((i + j + k) % 2, p, zero(), q, zero()).unwrap();
            }
        }
    }
    // Settle first, so the bed is still and its list builds are rare.
    w.step_n(2500);
    // A few bodies thrown up by the fill still fly: still them, so that the
    // list is rebuilt because of the wheel, not of them.
    for t in 0..w.particles().n_bodies() as u32 {
        w.set_velocity(t, zero(), zero());
    }
    // The surface: the 95th percentile of the sphere heights (a few spheres
    // thrown up by the fill's first overlaps may still be in the air).
    let mut z: Vec<f64> = w.particles().s_pos.iter().map(|x| x.z).collect();
    z.sort_by(f64::total_cmp);
    let top = z[z.len() * 95 / 100];
    let c = Vector3::new(0.05, 0.05, top + 0.042);
    let mut wheel = MeshBody::new(wheel_mesh(0.08, 0.04, 24).unwrap(), Pose::from_translation(c));
    wheel.linear_velocity = Vector3::new(0.5, 0.0, -0.3);
    wheel.angular_velocity = Vector3::new(0.0, 12.5, 0.0);
    let id = w.add_geometry(Box::new(wheel));
    w.step_n(steps);
    (w, id)
}

/// With a moving mesh the geometry stage visits only the spheres listed near
/// a body at each list build. Against the plain scan of every sphere against
/// every body: bitwise the same state and mesh load, or a listing missed a
/// contact.
#[test]
fn moving_mesh_listing_and_full_scan_agree_bitwise() {
    let steps = 700;
    let (a, id) = ploughed_bed(true, steps);
    let (b, _) = ploughed_bed(false, steps);
    let on_mesh = a.geometry_contacts().iter().filter(|c| c.geometry == id as u32).count();
    assert!(on_mesh > 5, "the wheel ploughs the bed: {on_mesh} contacts at the end");
    let la = a.geometry_load(id);
    let lb = b.geometry_load(id);
    assert!(la.force.norm() > 1.0, "the mesh carries a load: {:?}", la.force);
    assert_eq!((la.force, la.moment), (lb.force, lb.moment), "mesh loads differ");
    assert_eq!(a.stability(), b.stability());
    assert!(fingerprint(&a) == fingerprint(&b), "the near-body listing and the full scan differ");
}

/// The geometry stage evaluates its contacts a batch at a time with the batched
/// law (issue 10); against the scalar law one contact at a time, on plane
/// walls and a rolling mesh wheel, with damping and rolling friction:
/// bitwise the same records, loads and state.
#[test]
fn geometry_batches_and_the_scalar_law_agree_bitwise() {
    let steps = 400;
    let (a, id) = ploughed_bed_with(true, true, steps);
    let (b, _) = ploughed_bed_with(true, false, steps);
    let parts = a.pair_coeffs().1.parts;
    assert!(parts.damping && parts.rolling && !parts.jkr, "{parts:?}");
    let on_mesh = a.geometry_contacts().iter().filter(|c| c.geometry == id as u32).count();
    assert!(on_mesh > 5 && a.geometry_contacts().len() > 100, "{on_mesh} on the mesh");
    assert!(a.geometry_contacts() == b.geometry_contacts(), "the records differ");
    let (la, lb) = (a.geometry_load(id), b.geometry_load(id));
    assert_eq!((la.force, la.moment), (lb.force, lb.moment), "mesh loads differ");
    assert!(fingerprint(&a) == fingerprint(&b), "the batched and the scalar law differ");
}

/// Step until geometry body `id` has a contact; the step index (from 0), or
/// `None` within `max` steps.
fn first_contact_with(w: &mut World, id: usize, max: usize) -> Option<usize> {
    (0..max).find(|_| {
        w.step();
        w.geometry_contacts().iter().any(|c| c.geometry == id as u32)
    })
}

/// A mesh that moves between list builds, while no sphere moves, must be
/// listed again whenever its box leaves the box it was listed in, and found
/// on the step it arrives: the same step, force and state as the plain scan.
#[test]
fn mesh_moving_between_list_builds_is_listed_again_and_found_on_arrival() {
    let run = |near_lists: bool| {
        let (mut w, _) = row_on_floor();
        w.set_near_lists(near_lists);
        // Its lowest point 1 mm above the floor, its centre 6 cm beyond the
        // last sphere (x = 0.57 m): it touches after 3.3 cm, closing at 5 m/s
        // (10 µm per step).
        let c = Vector3::new(0.57 + 0.06, 0.0, 0.041);
        let mut wheel = MeshBody::new(wheel_mesh(0.08, 0.04, 24).unwrap(), Pose::from_translation(c));
        wheel.linear_velocity = Vector3::new(-5.0, 0.0, 0.0);
        let id = w.add_geometry(Box::new(wheel));
        w.step_n(10);
        let builds = w.neighbor_list().builds;
        let first = first_contact_with(&mut w, id, 5000);
        assert_eq!(w.neighbor_list().builds, builds, "no list build was needed");
        w.step_n(20);
        (first.expect("the mesh reaches the last sphere"), w.near_relists(), w.geometry_load(id).force, fingerprint(&w))
    };
    let (k_a, relists, f_a, a) = run(true);
    let (k_b, _, f_b, b) = run(false);
    // 3.3 cm at 10 µm per step, against a skin of 2 mm: about 16 listings.
    assert!(relists >= 10, "the mesh was listed again {relists} times");
    assert!(k_a > 2500, "first contact after {k_a} steps");
    assert_eq!(k_a, k_b, "first contact: listed {k_a}, scanned {k_b}");
    // The sphere pushes back on the mesh, along +x.
    assert!(f_a.x > 0.0 && f_a == f_b, "mesh force listed {f_a:?}, scanned {f_b:?}");
    assert!(a == b, "the listing and the full scan differ");
}

/// A sphere flying at a mesh at rest reaches it between list builds: the
/// listing at the build must reach a skin beyond the mesh's box, so the
/// contact starts on the same step as with the plain scan.
#[test]
fn sphere_flying_at_a_resting_mesh_is_found_on_arrival() {
    let run = |near_lists: bool| {
        let (mut w, _) = row_on_floor();
        w.set_near_lists(near_lists);
        // The wheel's axis at the spheres' height, its leading vertex on its
        // box's face, 3 cm beyond the last sphere's surface.
        let c = Vector3::new(0.57 + 0.005 + 0.03 + 0.04, 0.0, 0.005);
        let id =
            w.add_geometry(Box::new(MeshBody::new(wheel_mesh(0.08, 0.04, 24).unwrap(), Pose::from_translation(c))));
        w.set_velocity(19, Vector3::new(5.0, 0.0, 0.0), zero());
        let builds = w.neighbor_list().builds;
        let first = first_contact_with(&mut w, id, 5000);
        let builds = w.neighbor_list().builds - builds;
        w.step_n(20);
        (first.expect("the sphere reaches the mesh"), builds, w.geometry_load(id).force, fingerprint(&w))
    };
    let (k_a, builds, f_a, a) = run(true);
    let (k_b, _, f_b, b) = run(false);
    // 3 cm at 10 µm per step: 3,000 steps, a list build every skin/2 = 1 mm.
    assert!(k_a > 2500 && builds > 10, "first contact after {k_a} steps and {builds} builds");
    assert_eq!(k_a, k_b, "first contact: listed {k_a}, scanned {k_b}");
    assert!(f_a.x > 0.0 && f_a == f_b, "mesh force listed {f_a:?}, scanned {f_b:?}");
    assert!(a == b, "the listing and the full scan differ");
}
