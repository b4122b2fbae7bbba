//! Frozen soil next to the geometry: the geometry stage neither tests nor
//! visits frozen spheres, so waking them must bring their wall and mesh
//! contacts back on the very next step.

use nalgebra::{UnitQuaternion, Vector3};
use wheelsoil::dem::neighbor::Domain;
use wheelsoil::dem::{Material, PlaneWall, World, WorldConfig};
use wheelsoil::geom::{wheel_mesh, MeshBody, Pose};

mod common;
use common::{fingerprint, sphere_and_pair, Lcg};

/// Geometry contacts per phase: all active, the far half frozen, one step
/// after waking it; and the end state.
struct Run {
    contacts: [usize; 3],
    frozen_records: usize,
    /// Wheel contacts while the soil under it is frozen, and one step after waking.
    mesh: [usize; 2],
    mesh_force: Vector3<f64>,
    state: Vec<u64>,
}

/// A walled bed of spheres and two-sphere clumps, settled; the half at
/// x > 0.1 m is frozen while a wheel mesh sinks into it, then woken.
fn run(near_lists: bool) -> Run {
    let mat = Material::resolve("1311").unwrap();
    let r = 0.005;
    let rho = mat.density;
    let templates = sphere_and_pair(r, rho);
    let mut cfg = WorldConfig::new(mat, templates);
    let (lx, ly) = (0.2, 0.1);
    cfg.domain = Domain { lo: Vector3::zeros(), hi: Vector3::new(lx, ly, 0.4), periodic: [false, false] };
    let mut w = World::new(cfg).unwrap();
    w.set_near_lists(near_lists);
    let z = Vector3::zeros();
    for (p, n) in [
        (z, Vector3::z()),
        (z, Vector3::x()),
        (Vector3::new(lx, 0.0, 0.0), -Vector3::x()),
        (z, Vector3::y()),
        (Vector3::new(0.0, ly, 0.0), -Vector3::y()),
    ] {
        w.add_geometry(Box::new(PlaneWall::new(p, n)));
    }
    let mut rng = Lcg(4242);
    let h = 2.3 * r;
    let (nx, ny) = ((lx / h) as usize - 1, (ly / h) as usize - 1);
    for k in 0..4 {
        for j in 0..ny {
            for i in 0..nx {
                let p = Vector3::new((i + 1) as f64 * h, (j + 1) as f64 * h, 1.6 * r + k as f64 * h) + rng.vec(0.1 * r);
                let q = UnitQuaternion::from_euler_angles(rng.range(0.0, 3.0), rng.range(0.0, 3.0), 0.0);
                w.add_body((i + j + k) % 2, p, z, q, z).unwrap();
            }
        }
    }
    w.step_n(2500);
    // Still the bed, so that its list builds are rare and the one after the
    // wake is the wake's own (the masks it makes are then the only way the
    // woken spheres find their walls).
    for t in 0..w.particles().n_bodies() as u32 {
        w.set_velocity(t, z, z);
    }
    let all = w.geometry_contacts().len();
    let far: Vec<u32> = (0..w.particles().n_bodies() as u32).filter(|&t| w.body(t).pos.x > 0.1).collect();
    for &t in &far {
        w.set_active(t, false);
    }
    // The wheel over the frozen half, sinking and rolling towards +x.
    // The surface: the 95th percentile of the sphere heights (a few spheres
    // thrown up by the fill may still fly).
    let mut zs: Vec<f64> = w.particles().s_pos.iter().map(|x| x.z).collect();
    zs.sort_by(f64::total_cmp);
    let top = zs[zs.len() * 95 / 100] + r;
    let mut wheel = MeshBody::new(
        wheel_mesh(0.08, 0.04, 24).unwrap(),
        Pose::from_translation(Vector3::new(0.12, 0.05, top + 0.038)),
    );
    wheel.linear_velocity = Vector3::new(0.3, 0.0, -0.3);
    wheel.angular_velocity = Vector3::new(0.0, 7.5, 0.0);
    let id = w.add_geometry(Box::new(wheel));
    w.step_n(300);
    let p = w.particles();
    let frozen_records = w.geometry_contacts().iter().filter(|c| !p.s_active[c.sphere as usize]).count();
    let during = w.geometry_contacts().len();
    let on_mesh = |w: &World| w.geometry_contacts().iter().filter(|c| c.geometry == id as u32).count();
    let mesh_during = on_mesh(&w);
    for &t in &far {
        w.set_active(t, true);
    }
    w.step();
    let woken = w.geometry_contacts().len();
    let mesh_woken = on_mesh(&w);
    w.step_n(300);
    Run {
        contacts: [all, during, woken],
        mesh: [mesh_during, mesh_woken],
        frozen_records,
        mesh_force: w.geometry_load(id).force,
        state: fingerprint(&w),
    }
}

/// issue 10: the near-body masks skip frozen spheres. Against the plain scan
/// of every active sphere: bitwise the same, and the woken half's floor,
/// wall and wheel contacts are back one step after waking.
#[test]
fn woken_soil_finds_its_walls_and_the_wheel_on_the_next_step() {
    let a = run(true);
    let b = run(false);
    let [all, during, woken] = a.contacts;
    assert_eq!(a.frozen_records, 0, "frozen spheres made geometry contacts");
    // Half the bed frozen: about half its floor and wall contacts go.
    assert!(during < all * 3 / 4, "contacts: {all} all active, {during} with half frozen");
    assert!(woken > during + all / 4, "one step after waking: {woken} contacts ({during} while frozen)");
    assert_eq!(a.mesh[0], 0, "the wheel touched frozen soil");
    assert!(a.mesh[1] > 0, "one step after waking, the wheel touches no sphere");
    assert_eq!(a.mesh, b.mesh);
    assert_eq!(a.contacts, b.contacts, "listed {:?}, scanned {:?}", a.contacts, b.contacts);
    assert!(a.mesh_force.norm() > 1.0, "the wheel carries a load: {:?}", a.mesh_force);
    assert_eq!(a.mesh_force, b.mesh_force);
    assert!(a.state == b.state, "the near-body listing and the full scan differ");
}

/// A walled bed of spheres and two-sphere clumps dropped from a lattice,
/// not yet stepped (the same bed every call).
fn dropped_bed() -> World {
    lattice_bed(0.12, 99)
}

/// A walled bed `lx` long and 0.08 m wide, four layers of spheres and
/// two-sphere clumps on a jittered lattice (seed `seed`), not yet stepped.
fn lattice_bed(lx: f64, seed: u64) -> World {
    let mat = Material::resolve("1311").unwrap();
    let r = 0.005;
    let templates = sphere_and_pair(r, mat.density);
    let mut cfg = WorldConfig::new(mat, templates);
    let ly = 0.08;
    cfg.domain = Domain { lo: Vector3::zeros(), hi: Vector3::new(lx, ly, 0.4), periodic: [false, false] };
    let mut w = World::new(cfg).unwrap();
    let z = Vector3::zeros();
    for (p, n) in [(z, Vector3::z()), (z, Vector3::x()), (Vector3::new(lx, 0.0, 0.0), -Vector3::x())] {
        w.add_geometry(Box::new(PlaneWall::new(p, n)));
    }
    let mut rng = Lcg(seed);
    let h = 2.3 * r;
    for k in 0..4 {
        for j in 0..(ly / h) as usize {
            for i in 0..(lx / h) as usize - 1 {
                let p =
                    Vector3::new((i + 1) as f64 * h, (j as f64 + 0.5) * h, 1.2 * r + k as f64 * h) + rng.vec(0.1 * r);
                let q = UnitQuaternion::from_euler_angles(rng.range(0.0, 3.0), rng.range(0.0, 3.0), 0.0);
                w.add_body((i + j + k) % 2, p, z, q, z).unwrap();
            }
        }
    }
    w
}

/// issue 10: the pair stage leaves the contact sums of frozen spheres as
/// they are (only active bodies are gathered). A woken sphere must start
/// from zero: the world that froze and woke its soil in place continues
/// bitwise like a fresh world restored from its snapshot, whose sums are
/// all zero.
#[test]
fn waking_frozen_soil_reads_no_stale_contact_sums() {
    let mut w = dropped_bed();
    w.step_n(2000);
    let far: Vec<u32> = (0..w.particles().n_bodies() as u32).filter(|&t| w.body(t).pos.x > 0.06).collect();
    assert!(far.len() > 50 && far.len() < w.particles().n_bodies() - 50, "half the bed frozen");
    for &t in &far {
        w.set_active(t, false);
    }
    // The active half keeps pressing on the frozen one while it is frozen.
    w.step_n(1000);
    let mut fresh = dropped_bed();
    fresh.restore(&w.snapshot()).unwrap();
    for v in [&mut w, &mut fresh] {
        for &t in &far {
            v.set_active(t, true);
        }
        v.step_n(500);
    }
    let contacts = w.stability().pair_contacts;
    assert!(contacts > 100, "a bed in contact: {contacts} pair contacts");
    assert!(fingerprint(&w) == fingerprint(&fresh), "the woken soil saw the sums of its frozen steps");
}

/// A longer walled bed (some ten chunks of bodies), settled, not frozen.
fn long_bed(live: bool) -> World {
    let mut w = lattice_bed(0.6, 77);
    w.set_live_chunks(live);
    w.step_n(1500);
    w
}

/// Tags of the bodies whose x lies in `lo..hi`.
fn tags_in(w: &World, lo: f64, hi: f64) -> Vec<u32> {
    (0..w.particles().n_bodies() as u32).filter(|&t| (lo..hi).contains(&w.body(t).pos.x)).collect()
}

/// issue 10: the stages hand out only the chunks that hold work (active
/// bodies; active spheres or listed pairs). Against every chunk handed out,
/// bitwise the same: with bands of frozen soil (whole chunks frozen, and
/// frozen rows whose pairs reach active spheres), after a snapshot is
/// restored into a world that has frozen more since, and after the frozen
/// soil wakes.
#[test]
fn frozen_chunks_skipped_change_no_result() {
    let mut counts = Vec::new();
    let mut states = Vec::new();
    for live in [true, false] {
        let mut w = long_bed(live);
        // Bands of 9 cm frozen, 3 cm awake.
        for k in 0..5 {
            let x0 = 0.12 * k as f64;
            for t in tags_in(&w, x0, x0 + 0.09) {
                w.set_active(t, false);
            }
        }
        w.step_n(300);
        counts.push(w.live_chunk_counts());
        let frozen = w.snapshot();
        // Freeze more without a list build, then go back.
        for t in tags_in(&w, 0.0, 0.6) {
            w.set_active(t, false);
        }
        w.step();
        counts.push(w.live_chunk_counts());
        w.restore(&frozen).unwrap();
        w.step_n(300);
        let restored = fingerprint(&w);
        for t in tags_in(&w, 0.0, 0.6) {
            w.set_active(t, true);
        }
        w.step_n(200);
        counts.push(w.live_chunk_counts());
        assert!(w.stability().pair_contacts > 500, "a bed in contact");
        states.push([restored, fingerprint(&w)]);
    }
    assert!(states[0][0] == states[1][0], "skipping frozen chunks changed the restored run");
    assert!(states[0][1] == states[1][1], "skipping frozen chunks changed the woken run");
    let c = &counts[0];
    let ((lb, nb), (lr, nr)) = (c.bodies, c.rows);
    assert!(nb >= 8 && lb + 2 <= nb, "live body chunks {lb} of {nb} with 3/4 of the soil frozen in bands");
    assert!(lr < nr, "live row chunks {lr} of {nr}");
    assert!(c.frozen_rows_with_pairs > 0, "no frozen row chunk with pairs to active spheres: {c:?}");
    assert_eq!(counts[1].bodies.0, 0, "all frozen: {:?}", counts[1]);
    assert_eq!((counts[2].bodies, counts[2].rows), ((nb, nb), (nr, nr)), "all awake");
    for c in &counts[3..] {
        assert_eq!((c.bodies, c.rows), ((nb, nb), (nr, nr)), "every chunk handed out with the lists off");
    }
}
