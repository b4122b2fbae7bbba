//! The work-balance recorder (`dem::balance`, issue 10 item 2) and the
//! parallel concatenation of the geometry records it led to.
//!
//! The recorder is process-wide: every test of this file holds `RECORDER`,
//! so no other test's world steps while one records.

mod common;
use common::{fingerprint, sphere_and_pair, Lcg};
use nalgebra::{UnitQuaternion, Vector3};
use std::sync::Mutex;
use wheelsoil::dem::balance::{self, Region};
use wheelsoil::dem::neighbor::Domain;
use wheelsoil::dem::{GeometryLoad, Material, PlaneWall, World, WorldConfig};

static RECORDER: Mutex<()> = Mutex::new(());

/// Spheres and two-sphere clumps dropped into a box (floor and four walls) on
/// `threads` private threads: several chunks of every stage, wall contacts
/// in many chunks, some chunks with none.
fn boxed_bed(threads: usize) -> World {
    let mat = Material::resolve("1311").unwrap();
    let r = 0.005;
    let templates = sphere_and_pair(r, mat.density);
    let mut cfg = WorldConfig::new(mat, templates);
    let (lx, ly) = (0.2, 0.1);
    cfg.domain = Domain { lo: Vector3::zeros(), hi: Vector3::new(lx, ly, 0.5), periodic: [false, false] };
    cfg.threads = Some(threads);
    let mut w = World::new(cfg).unwrap();
    for (p, n) in [
        (Vector3::zeros(), Vector3::z()),
        (Vector3::zeros(), Vector3::x()),
        (Vector3::new(lx, 0.0, 0.0), -Vector3::x()),
        (Vector3::zeros(), Vector3::y()),
        (Vector3::new(0.0, ly, 0.0), -Vector3::y()),
    ] {
        w.add_geometry(Box::new(PlaneWall::new(p, n)));
    }
    let mut rng = Lcg(777);
    let h = 2.4 * r;
    let (nx, ny) = ((lx / h) as usize, (ly / h) as usize);
    for k in 0..6 {
        for j in 0..ny {
            for i in 0..nx {
                // Spheres along the floor and the walls at x = 0 and y = 0,
                // within a jitter of touching them, all moving towards those walls.
                let p = Vector3::new(i as f64 * h + 0.99 * r, j as f64 * h + 0.99 * r, 0.99 * r + k as f64 * h)
                    + Vector3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 0.1 * r;
                let q = UnitQuaternion::from_euler_angles(rng.next() * 3.0, rng.next() * 3.0, rng.next() * 3.0);
                let tpl = if i == 0 || j == 0 || k == 0 { 0 } else { (i + j + k) % 2 };
                w.add_body(tpl, p, Vector3::new(-0.1, -0.1, 0.0), q, Vector3::zeros()).unwrap();
            }
        }
    }
    w
}

fn named<'a>(log: &'a [Region], name: &str) -> Vec<&'a Region> {
    log.iter().filter(|r| r.name == name).collect()
}

#[test]
fn recording_times_every_chunk_of_every_stage_and_changes_no_result() {
    let _g = RECORDER.lock().unwrap_or_else(|e| e.into_inner());
    let (mut plain, mut rec) = (boxed_bed(1), boxed_bed(1));
    let (ns, nb) = (rec.particles().n_spheres(), rec.particles().n_bodies());
    assert!(ns > 4 * 128 && nb > 4 * 128, "several chunks per stage ({ns} spheres, {nb} bodies)");
    plain.step_n(5);
    rec.step_n(5);
    let steps = 40;
    balance::record(true);
    rec.step_n(steps);
    balance::record(false);
    let log = balance::take();
    plain.step_n(steps);
    assert_eq!(fingerprint(&rec), fingerprint(&plain), "recording changed the trajectory");
    // One region per step for the stages that run every step, each with
    // its fixed chunks.
    for (name, chunks) in [
        ("pair_forces/rows", ns.div_ceil(128)),
        ("gather/bodies", nb.div_ceil(128)),
        ("integrate/bodies", nb.div_ceil(128)),
    ] {
        let rs = named(&log, name);
        assert_eq!(rs.len(), steps, "{name}: one region per step");
        assert!(rs.iter().all(|r| r.chunks.len() == chunks), "{name}: {chunks} chunks each");
    }
    let (contacts, records) = (named(&log, "geometry/contacts"), named(&log, "geometry/records"));
    assert_eq!(contacts.len(), steps);
    assert_eq!(records.len(), steps);
    // The record index is filled beside the records, chunk by chunk, not
    // in a pass of its own each step.
    assert!(contacts.iter().zip(&records).all(|(c, r)| c.chunks.len() == r.chunks.len()));
    assert!(named(&log, "geometry/index").len() < steps, "the index has no region of its own each step");
    let builds = named(&log, "neighbors/rows").len();
    assert!(builds >= 1, "the falling bed rebuilds its list within {steps} steps");
    assert_eq!(named(&log, "neighbors/history").len(), builds);
    // On one thread the chunks run one after another inside their region.
    for r in &log {
        assert!(r.work_ns() <= r.wall_ns, "{}: chunks {} ns in a region of {} ns", r.name, r.work_ns(), r.wall_ns);
    }
    assert!(named(&log, "pair_forces/rows").iter().all(|r| r.work_ns() > 0));
    // Off: nothing more is logged.
    rec.step_n(3);
    assert!(balance::take().is_empty());
}

#[test]
fn loads_summed_from_the_parallel_shares_equal_the_record_by_record_sum_bitwise() {
    // issue 10 item 2: the records are concatenated and their load shares
    // made chunk by chunk in parallel; the loads must be what the public
    // rule gives over the records in order, and the same on two threads.
    let _g = RECORDER.lock().unwrap_or_else(|e| e.into_inner());
    let (mut one, mut two) = (boxed_bed(1), boxed_bed(2));
    let mut touched = std::collections::BTreeSet::new();
    for _ in 0..6 {
        one.step_n(15);
        two.step_n(15);
        assert_eq!(fingerprint(&one), fingerprint(&two));
        let recs = one.geometry_contacts();
        assert!(recs.windows(2).all(|w| w[0].sphere <= w[1].sphere), "records sorted by sphere");
        assert_eq!(recs, two.geometry_contacts());
        touched.extend(recs.iter().map(|c| c.geometry));
        let chunks: std::collections::BTreeSet<u32> = recs.iter().map(|c| c.sphere / 128).collect();
        assert!(chunks.len() >= 3, "records from several chunks: {chunks:?}");
        for g in 0..5 {
            let mut want = GeometryLoad::default();
            let reference = one.geometry(g).motion().reference;
            for c in recs.iter().filter(|c| c.geometry as usize == g) {
                want.add_contact(c, &reference);
            }
            let (a, b) = (one.geometry_load(g), two.geometry_load(g));
            let bits =
                |l: &GeometryLoad| l.force.iter().chain(l.moment.iter()).map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&want), "body {g}");
            assert_eq!(bits(&b), bits(&want), "body {g}, two threads");
        }
    }
    assert!(touched.len() >= 3, "the floor and walls touched: {touched:?}");
}
