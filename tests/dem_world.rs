//! World-level tests: rigid clump dynamics, friction on an incline, thread
//! determinism, history continuity across rebuilds and reorders, save/restore,
//! freezing and bad input.

use nalgebra::{UnitQuaternion, Vector3};
use wheelsoil::dem::neighbor::Domain;
use wheelsoil::dem::{ClumpTemplate, Material, PairParts, PairProbe, PlaneWall, World, WorldConfig};

mod common;
use common::{fingerprint, Lcg};

fn zero() -> Vector3<f64> {
    Vector3::zeros()
}

fn clump2(r: f64, rho: f64) -> ClumpTemplate {
    ClumpTemplate::new(&[(Vector3::new(-0.35 * r, 0.0, 0.0), r), (Vector3::new(0.35 * r, 0.0, 0.0), r)], rho).unwrap()
}

#[test]
fn asymmetric_clump_spinning_freely_conserves_energy_and_momentum() {
    let mat = Material::resolve("1311").unwrap();
    let t = ClumpTemplate::new(
        &[
            (Vector3::new(0.0, 0.0, 0.0), 0.0095),
            (Vector3::new(0.012, 0.0, 0.0), 0.007),
            (Vector3::new(0.002, 0.011, 0.003), 0.005),
        ],
        mat.density,
    )
    .unwrap();
    // Distinct principal moments: a genuinely asymmetric top.
    let i = t.inertia;
    assert!((i.x - i.y).abs() > 0.05 * i.max() && (i.y - i.z).abs() > 0.05 * i.max());
    let mut cfg = WorldConfig::new(mat, vec![t]);
    cfg.gravity = zero();
    let mut w = World::new(cfg).unwrap();
    let b = w
        .add_body(
            0,
            zero(),
            Vector3::new(0.01, 0.0, 0.0),
            UnitQuaternion::from_euler_angles(0.3, -0.2, 0.9),
            Vector3::new(8.0, -5.0, 12.0),
        )
        .unwrap();
    let l0 = w.body(b).angmom;
    let e0 = w.kinetic_energy();
    let mut emax = 0.0f64;
    for _ in 0..100 {
        w.step_n(1000);
        emax = emax.max(((w.kinetic_energy() - e0) / e0).abs());
    }
    let l1 = w.body(b).angmom;
    let q = w.body(b).orient;
    assert_eq!(w.steps(), 100_000);
    assert!(emax < 1e-3, "energy drift {emax}");
    assert!((l1 - l0).norm() / l0.norm() < 1e-3, "angular momentum drift {}", (l1 - l0).norm() / l0.norm());
    // Angular momentum recomputed from the integrated orientation and spin.
    let t = w.body_template(b).clone();
    let l_from_w = q.transform_vector(&q.inverse_transform_vector(&w.body(b).omega).component_mul(&t.inertia));
    assert!((l_from_w - l0).norm() / l0.norm() < 1e-3);
    // The orientation actually moved (a frozen orientation would conserve trivially).
    assert!(q.angle_to(&UnitQuaternion::from_euler_angles(0.3, -0.2, 0.9)) > 0.1);
}

/// A 2-sphere clump lying along x on a plane, gravity tilted by `deg` about y;
/// returns (displacement along the slope after 0.3 s, final speed).
fn incline(deg: f64) -> (f64, f64) {
    let mat = Material::resolve("1311").unwrap();
    let r = 0.0095;
    let t = clump2(r, mat.density);
    let mut cfg = WorldConfig::new(mat, vec![t]);
    cfg.gravity = Vector3::new(0.0, 0.0, -9.81);
    let mut w = World::new(cfg).unwrap();
    w.add_geometry(Box::new(PlaneWall::new(zero(), Vector3::z())));
    let b = w.add_body(0, Vector3::new(0.0, 0.0, r), zero(), UnitQuaternion::identity(), zero()).unwrap();
    // Settle under vertical gravity first.
    while w.time() < 0.2 {
        w.step();
    }
    let th = deg.to_radians();
    w.set_gravity(Vector3::new(9.81 * th.sin(), 0.0, -9.81 * th.cos()));
    let x0 = w.body(b).pos.x;
    let t0 = w.time();
    while w.time() < t0 + 0.3 {
        w.step();
    }
    (w.body(b).pos.x - x0, w.body(b).vel.x)
}

#[test]
fn clump_on_incline_sticks_below_friction_angle_and_slides_above() {
    let mu: f64 = 0.45; // particle-geometry friction of 1311
    let angle = mu.atan().to_degrees(); // 24.2 deg
    for deg in [10.0, angle - 3.0] {
        let (dx, v) = incline(deg);
        assert!(dx.abs() < 1e-4 && v.abs() < 1e-3, "{deg} deg: crept {dx} m, v {v}");
    }
    for deg in [angle + 3.0, 35.0f64] {
        let (dx, v) = incline(deg);
        let th = deg.to_radians();
        let a = 9.81 * (th.sin() - mu * th.cos());
        let t = 0.3;
        assert!(dx > 0.25 * a * t * t, "{deg} deg: slid only {dx} m");
        assert!((v - a * t).abs() < 0.05 * a * t, "{deg} deg: speed {v} vs sliding {}", a * t);
    }
}

/// A periodic bed of mixed spheres and clumps, falling on a floor.
fn mixed_bed(threads_seed: u64, reorder_every: u32) -> World {
    mixed_bed_rolling(threads_seed, reorder_every, 0.0)
}

/// [`mixed_bed`] with particle–particle rolling friction `mu_r` (the paper's
/// materials have none; eq. 11 then gives each sphere of a pair its own couple).
fn mixed_bed_rolling(threads_seed: u64, reorder_every: u32, mu_r: f64) -> World {
    mixed_bed_on(threads_seed, reorder_every, mu_r, None)
}

/// [`mixed_bed_rolling`] on a private pool of `threads` (`WorldConfig::threads`).
fn mixed_bed_on(threads_seed: u64, reorder_every: u32, mu_r: f64, threads: Option<usize>) -> World {
    let mut mat = Material::resolve("1311").unwrap();
    mat.rolling_friction_pp = mu_r;
    let r = 0.005;
    let templates = vec![ClumpTemplate::sphere(r, mat.density).unwrap(), clump2(r, mat.density)];
    let mut cfg = WorldConfig::new(mat, templates);
    let (lx, ly) = (0.16, 0.12);
    cfg.domain = Domain { lo: Vector3::new(0.0, 0.0, 0.0), hi: Vector3::new(lx, ly, 0.5), periodic: [true, true] };
    cfg.reorder_every = reorder_every;
    cfg.threads = threads;
    let mut w = World::new(cfg).unwrap();
    w.add_geometry(Box::new(PlaneWall::new(zero(), Vector3::z())));
    let mut rng = Lcg(12345u64 ^ threads_seed);
    let mut rnd = || rng.next();
    let h = 2.3 * r;
    let (nx, ny) = ((lx / h) as usize, (ly / h) as usize);
    for k in 0..14 {
        for j in 0..ny {
            for i in 0..nx {
                let p = Vector3::new((i as f64 + 0.5) * h, (j as f64 + 0.5) * h, r + k as f64 * h)
                    + Vector3::new(rnd(), rnd(), rnd()) * 0.1 * r;
                let v = Vector3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 0.2;
                let tpl = (i + j + k) % 2;
                let q = UnitQuaternion::from_euler_angles(rnd() * 3.0, rnd() * 3.0, rnd() * 3.0);
                w.add_body(tpl, p, v, q, zero()).unwrap();
            }
        }
    }
    w
}

#[test]
fn one_and_two_threads_give_bitwise_identical_results() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut w = mixed_bed(0, 5);
            assert!(w.particles().n_spheres() > 4 * 512, "big enough to split into chunks");
            w.step_n(400);
            assert!(w.neighbor_list().builds > 2 && w.timers().reorders > 0);
            (fingerprint(&w), w.stability())
        })
    };
    let (a, sa) = run(1);
    let (b, sb) = run(2);
    assert!(sa.pair_contacts > 100 && sa.geometry_contacts > 50, "{sa:?}");
    assert!(!sa.non_finite && sa.max_overlap_ratio < 0.05);
    assert_eq!(sa, sb);
    assert!(a == b, "1 and 2 threads differ");
}

/// With particle–particle rolling friction the two spheres of a pair get
/// couples that are not opposite (eq. 11, each against its own spin); each is
/// still written by the pair's owner and summed in a fixed order.
#[test]
fn one_and_two_threads_agree_bitwise_with_per_object_rolling_couples() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut w = mixed_bed_rolling(0, 5, 0.1);
            w.step_n(300);
            (fingerprint(&w), w.stability())
        })
    };
    let (a, sa) = run(1);
    let (b, sb) = run(2);
    assert!(sa.pair_contacts > 100 && !sa.non_finite, "{sa:?}");
    assert_eq!(sa, sb);
    assert!(a == b, "1 and 2 threads differ with rolling friction");
    // And the couples act: the same bed without them ends elsewhere.
    let (c, _) = run_plain();
    assert!(a != c, "rolling friction changed nothing");
}

#[test]
fn hot_workers_change_no_result_and_a_panic_inside_ends_their_spinning() {
    // issue 10 item 4: the private pool's threads kept awake between stages.
    let run = |threads: usize, hot: bool| {
        let mut w = mixed_bed_on(0, 5, 0.0, Some(threads));
        w.set_hot_workers(hot);
        for _ in 0..4 {
            w.step_n(100);
        }
        (fingerprint(&w), w.stability())
    };
    let (a, sa) = run(1, true);
    assert!(sa.pair_contacts > 100 && !sa.non_finite, "{sa:?}");
    assert!(run(2, true) == (a.clone(), sa), "hot workers differ from 1 thread");
    assert!(run(2, false) == (a, sa), "2 threads differ from 1 thread");
    // A panic inside must not leave the other threads spinning on a flag
    // nobody sets: it comes back, and the pool works on.
    let mut w = mixed_bed_on(0, 5, 0.0, Some(2));
    let workers = w.workers();
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        workers.install_hot(|| -> () { panic!("inside install_hot") })
    }));
    assert!(caught.is_err());
    let hits = std::sync::atomic::AtomicUsize::new(0);
    workers.install_hot(|| {
        use rayon::prelude::*;
        (0..64).into_par_iter().for_each(|_| {
            hits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        })
    });
    assert_eq!(hits.into_inner(), 64);
    w.step_n(10);
    assert!(!w.stability().non_finite);
}

fn run_plain() -> (Vec<u64>, wheelsoil::dem::Stability) {
    let mut w = mixed_bed_rolling(0, 5, 0.0);
    w.step_n(300);
    (fingerprint(&w), w.stability())
}

#[test]
fn save_and_restore_continue_bitwise() {
    let mut w = mixed_bed(1, 3);
    w.step_n(150);
    let saved = w.save_bytes();
    w.step_n(150);
    let want = fingerprint(&w);
    let mut fresh = mixed_bed(99, 3); // different initial state, same geometry
    fresh.restore_bytes(&saved).unwrap();
    fresh.step_n(150);
    assert!(fingerprint(&fresh) == want, "restored world diverged");
}

/// Sphere B slides tangentially over frozen sphere A, pressed on by gravity.
/// Returns the tangential force on B per step.
fn sliding_pair(force_events: bool) -> Vec<Vector3<f64>> {
    let mut mat = Material::resolve("1311").unwrap();
    mat.friction_pp = 0.5;
    let r = 0.0095;
    let mut cfg = WorldConfig::new(mat, vec![ClumpTemplate::sphere(r, 3300.0).unwrap()]);
    cfg.gravity = Vector3::new(-9.81, 0.0, 0.0);
    // Large skin: without forced events the list is never rebuilt.
    cfg.skin = Some(0.03);
    cfg.reorder_every = 0;
    let mut w = World::new(cfg).unwrap();
    // Extra far-away bodies so a reorder really permutes indices.
    for k in 0..6 {
        w.add_body(0, Vector3::new(1.0, 0.1 * k as f64, 0.0), zero(), UnitQuaternion::identity(), zero()).unwrap();
    }
    let a = w.add_body(0, zero(), zero(), UnitQuaternion::identity(), zero()).unwrap();
    let b = w
        .add_body(
            0,
            Vector3::new(2.0 * r - 1e-5, 0.0, 0.0),
            Vector3::new(0.0, 0.3, 0.0),
            UnitQuaternion::identity(),
            zero(),
        )
        .unwrap();
    for k in 0..6 {
        w.set_active(k, false);
    }
    w.set_active(a, false);
    let mut out = Vec::new();
    for step in 0..300 {
        if force_events && step == 100 {
            w.request_rebuild();
        }
        if force_events && step == 200 {
            w.request_reorder();
        }
        w.step();
        let c = w.pair_contacts();
        let (_, tb, f, n) = c.into_iter().find(|c| c.0 == b || c.1 == b).expect("A and B stay in contact");
        let f_on_b = if tb == b { -f } else { f };
        out.push(f_on_b - n * n.dot(&f_on_b));
    }
    let builds = w.neighbor_list().builds;
    assert_eq!(builds, if force_events { 3 } else { 1 });
    out
}

#[test]
fn sliding_tangential_force_is_continuous_across_rebuild_and_reorder() {
    let plain = sliding_pair(false);
    let events = sliding_pair(true);
    // Sliding: the tangential force is the Coulomb force, large and smooth.
    assert!(plain[150].norm() > 1e-3);
    for k in 0..plain.len() {
        let d = (plain[k] - events[k]).norm();
        assert!(d <= 1e-9 * plain[k].norm(), "step {k}: {} vs {}", events[k], plain[k]);
    }
    // Step-to-step change stays small right across the events.
    for k in [100, 101, 200, 201] {
        let jump = (events[k] - events[k - 1]).norm();
        assert!(jump < 0.02 * events[k].norm(), "jump {jump} at step {k}");
    }
}

#[test]
fn frozen_particles_are_not_integrated_but_push() {
    let mat = Material::resolve("1311").unwrap();
    let r = 0.0095;
    let mut cfg = WorldConfig::new(mat, vec![ClumpTemplate::sphere(r, 3300.0).unwrap()]);
    cfg.gravity = Vector3::new(0.0, 0.0, -9.81);
    let mut w = World::new(cfg).unwrap();
    let base = w.add_body(0, zero(), zero(), UnitQuaternion::identity(), zero()).unwrap();
    let top =
        w.add_body(0, Vector3::new(0.0, 0.0, 2.0 * r + 1e-3), zero(), UnitQuaternion::identity(), zero()).unwrap();
    w.set_active(base, false);
    while w.time() < 0.5 {
        w.step();
    }
    assert_eq!(w.body(base).pos, zero());
    // The top sphere rests on the frozen one instead of falling through.
    let z = w.body(top).pos.z;
    assert!(z > 2.0 * r - 1e-3 && z < 2.0 * r, "{z}");
    // Waking it lets it fall (nothing below).
    w.set_active(base, true);
    w.step_n(100);
    assert!(w.body(base).pos.z < -1e-4);
}

#[test]
fn bad_inputs_are_refused_with_field_and_value() {
    use wheelsoil::materials::MaterialFile;
    let text = "[bad]\npoisson = 0.25\ndensity = 3300\nshear_modulus = -1e7\nrestitution_pp = 0.5\nfriction_pp = 0.5\n\
                rolling_friction_pp = 0\nsurface_energy_pp = 0\nrestitution_pg = 0.5\nfriction_pg = 0.5\n\
                rolling_friction_pg = 0\nsurface_energy_pg = 0\n";
    let f = MaterialFile::parse(text).unwrap();
    let e = Material::from_section("bad", &f.sections["bad"]).unwrap_err();
    assert!(e.contains("shear_modulus = -10000000"), "{e}");
    for (k, v, want) in [
        ("poisson", "0.7", "poisson = 0.7"),
        ("restitution_pg", "0", "restitution_pg = 0"),
        ("friction_pg", "-0.2", "friction_pg = -0.2"),
        ("density", "-5", "density = -5"),
    ] {
        let t = text
            .replace("shear_modulus = -1e7", "shear_modulus = 1e7")
            .replace(&format!("{k} = "), &format!("{k} = {v} #"));
        let f = MaterialFile::parse(&t).unwrap();
        let e = Material::from_section("bad", &f.sections["bad"]).unwrap_err();
        assert!(e.contains(want), "{e} should name {want}");
    }
    let e = ClumpTemplate::new(&[], 3300.0).unwrap_err();
    assert!(e.contains("spheres"), "{e}");
    // A time step above the stable (Rayleigh) bound.
    let mat = Material::resolve("1311").unwrap();
    let mut cfg = WorldConfig::new(mat.clone(), vec![ClumpTemplate::sphere(0.0095, 3300.0).unwrap()]);
    cfg.dt = Some(1e-3);
    let e = World::new(cfg).err().unwrap();
    assert!(e.contains("dt = 1e-3") && e.contains("Rayleigh"), "{e}");
    let cfg = WorldConfig::new(mat, vec![ClumpTemplate::sphere(0.0095, 3300.0).unwrap()]);
    let w = World::new(cfg).unwrap();
    assert!((w.dt() - 0.2 * 5.9e-4).abs() < 0.01e-4, "default dt {}", w.dt());
}

#[test]
fn bodies_that_start_far_apart_still_collide() {
    // Neither pair is in the first Verlet list (10 skins apart): the
    // displacement check during the drift must trigger the builds that find
    // them. A missed build lets them pass through each other.
    let mat = Material::resolve("1311").unwrap();
    let r = 0.005;
    let mut cfg =
        WorldConfig::new(mat.clone(), vec![ClumpTemplate::sphere(r, mat.density).unwrap(), clump2(r, mat.density)]);
    cfg.gravity = zero();
    cfg.dt = Some(2e-5);
    let mut w = World::new(cfg).unwrap();
    let gap = 10.0 * 0.4 * r;
    let a = w
        .add_body(0, Vector3::new(-r - gap, 0.0, 0.0), Vector3::new(2.0, 0.0, 0.0), UnitQuaternion::identity(), zero())
        .unwrap();
    let b = w
        .add_body(0, Vector3::new(r + gap, 0.0, 0.0), Vector3::new(-2.0, 0.0, 0.0), UnitQuaternion::identity(), zero())
        .unwrap();
    let c = w
        .add_body(
            1,
            Vector3::new(-2.0 * r - gap, 0.1, 0.0),
            Vector3::new(2.0, 0.0, 0.0),
            UnitQuaternion::identity(),
            zero(),
        )
        .unwrap();
    let d = w
        .add_body(
            1,
            Vector3::new(2.0 * r + gap, 0.1, 0.0),
            Vector3::new(-2.0, 0.0, 0.0),
            UnitQuaternion::identity(),
            zero(),
        )
        .unwrap();
    w.step();
    let builds0 = w.neighbor_list().builds;
    // Closing at 4 m/s over two gaps (40 mm): 500 steps to touch, then rebound.
    w.step_n(1000);
    assert!(w.neighbor_list().builds > builds0, "the drift triggered rebuilds");
    for (l, rgt) in [(a, b), (c, d)] {
        assert!(
            w.body(l).vel.x < -0.5 && w.body(rgt).vel.x > 0.5,
            "bodies {l} and {rgt} rebounded: {} {}",
            w.body(l).vel.x,
            w.body(rgt).vel.x
        );
        assert!(w.body(l).pos.x < w.body(rgt).pos.x, "and did not pass through each other");
    }
}

/// The fused pass (pairs and gather tile by tile) against the staged one
/// (two sweeps): bitwise the same state for any split into ranges, including
/// splits finer than a range's head, where every boundary case occurs.
#[test]
fn fused_and_staged_passes_agree_bitwise_for_any_range_split() {
    for mu_r in [0.0, 0.1] {
        let run = |fused: bool, ranges: Option<usize>, threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut w = mixed_bed_rolling(0, 5, mu_r);
                w.set_fused(fused);
                w.set_fused_ranges(ranges);
                w.step_n(400);
                (fingerprint(&w), w.stability())
            })
        };
        let (want, s0) = run(false, None, 1);
        assert!(s0.pair_contacts > 100 && s0.geometry_contacts > 50 && !s0.non_finite, "{s0:?}");
        for (ranges, threads) in [(None, 1), (None, 2), (Some(1), 1), (Some(3), 2), (Some(7), 2), (Some(64), 2)] {
            let (got, s) = run(true, ranges, threads);
            assert_eq!(s, s0, "mu_r {mu_r}, ranges {ranges:?}, {threads} threads");
            assert!(got == want, "fused pass differs: mu_r {mu_r}, ranges {ranges:?}, {threads} threads");
        }
    }
}

/// When every geometry body is a fixed plane, the geometry stage visits only
/// the spheres listed near a plane at the last build; otherwise it scans every
/// sphere. A far-away moving plane (never touched) forces the scan: the two
/// must give bitwise the same state, or the list misses a contact.
#[test]
fn plane_only_sphere_list_and_full_scan_agree_bitwise() {
    let run = |scan: bool| {
        let mut w = mixed_bed(0, 5);
        if scan {
            let mut far = PlaneWall::new(Vector3::new(0.0, 0.0, 10.0), -Vector3::z());
            far.motion.velocity = Vector3::new(0.0, 0.0, 1e-6);
            w.add_geometry(Box::new(far));
        }
        w.step_n(400);
        let s = w.stability();
        (fingerprint(&w), s.geometry_contacts, s.pair_contacts)
    };
    let (a, ga, pa) = run(false);
    let (b, gb, pb) = run(true);
    assert!(ga > 50 && pa > 100, "{ga} wall and {pa} pair contacts");
    assert_eq!((ga, pa), (gb, pb));
    assert!(a == b, "the near-plane list and the full scan differ");
}

#[test]
fn timing_the_pair_stage_by_its_parts_leaves_the_world_as_it_was() {
    // issue 10: `time_pair_stage` runs the stage (or a part of it, with the
    // law replaced by a stand-in whose histories are not physics) many times
    // on the current state; the world must continue bitwise as if it had not.
    let (mut a, mut b) = (mixed_bed(7, 5), mixed_bed(7, 5));
    assert!(b.time_pair_stage(PairProbe::Full, 1).is_err(), "a world that has not stepped is refused");
    a.step_n(250);
    b.step_n(250);
    let stepped = a.stability().pair_contacts;
    assert!(stepped > 200, "the bed is in contact: {stepped}");
    assert!(b.time_pair_stage(PairProbe::Full, 0).is_err());
    let full = b.time_pair_stage(PairProbe::Full, 3).unwrap();
    // Same positions and list as the step's own stage: the same contacts.
    assert_eq!(full.contacts, stepped);
    assert_eq!(full.listed, b.neighbor_list().pair_i.len());
    let stand_in = b.time_pair_stage(PairProbe::LawStandIn, 3).unwrap();
    assert_eq!(stand_in.contacts, stepped, "the stand-in takes every selected pair as touching");
    assert_eq!(b.time_pair_stage(PairProbe::SelectionOnly, 3).unwrap().contacts, 0);
    let parts = PairParts::measure(&mut b, 2, 2).unwrap();
    assert_eq!((parts.contacts, parts.listed), (stepped, full.listed));
    assert!(parts.full > 0.0 && parts.stand_in > 0.0 && parts.selection > 0.0);
    assert_eq!(parts.lines("").len(), 4);
    a.step_n(200);
    b.step_n(200);
    assert!(fingerprint(&a) == fingerprint(&b), "timing the pair stage changed the trajectory");
}
