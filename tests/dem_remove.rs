//! Removing bodies from a running world (the moving soil patch drops the
//! soil behind the wheels): the others continue exactly as if the removed
//! ones had never been there, with their contact histories.

use nalgebra::{UnitQuaternion, Vector3};
use wheelsoil::dem::{ClumpTemplate, Material, PlaneWall, World, WorldConfig};
use wheelsoil::test_rng::Lcg;

/// Two piles of clumps settling on a floor, 0.5 m apart (they never touch);
/// returns the world and how many bodies pile A has (they come first).
fn two_piles(frozen_base: bool) -> (World, usize) {
    let mat = Material::resolve("1311").unwrap();
    let r = 0.005;
    let clump = ClumpTemplate::new(
        &[(Vector3::new(-0.35 * r, 0.0, 0.0), r), (Vector3::new(0.35 * r, 0.0, 0.0), r)],
        mat.density,
    )
    .unwrap();
    let templates = vec![ClumpTemplate::sphere(r, mat.density).unwrap(), clump];
    let mut cfg = WorldConfig::new(mat, templates);
    // Reordered at the first build only, so both worlds keep one memory order.
    cfg.reorder_every = 0;
    let mut w = World::new(cfg).unwrap();
    w.add_geometry(Box::new(PlaneWall::new(Vector3::zeros(), Vector3::z())));
    let mut rng = Lcg(77);
    let mut rnd = || rng.next();
    let h = 2.3 * r;
    let mut n_a = 0;
    for pile in 0..2 {
        let x0 = pile as f64 * 0.5;
        for k in 0..6 {
            for j in 0..6 {
                for i in 0..6 {
                    let p = Vector3::new(x0 + (i as f64 + 0.5) * h, (j as f64 + 0.5) * h, r + k as f64 * h)
                        + Vector3::new(rnd(), rnd(), rnd()) * 0.1 * r;
                    let q = UnitQuaternion::from_euler_angles(rnd() * 3.0, rnd() * 3.0, rnd() * 3.0);
                    let tag = w.add_body((i + j + k) % 2, p, Vector3::zeros(), q, Vector3::zeros()).unwrap();
                    if frozen_base && k == 0 {
                        w.set_active(tag, false);
                    }
                    if pile == 0 {
                        n_a += 1;
                    }
                }
            }
        }
    }
    (w, n_a)
}

fn fingerprint(w: &World, tags: impl Iterator<Item = u32>) -> Vec<u64> {
    let mut v = Vec::new();
    for tag in tags {
        let k = w.body(tag);
        for x in k.pos.iter().chain(k.vel.iter()).chain(k.angmom.iter()).chain(k.orient.coords.iter()) {
            v.push(x.to_bits());
        }
    }
    v
}

/// Freeze (or wake) pile B's bodies below `z` (tags from `first`, `count` of them).
fn set_low(w: &mut World, first: u32, count: usize, z: f64, active: bool) {
    for t in first..first + count as u32 {
        if w.body(t).pos.z < z {
            w.set_active(t, active);
        }
    }
}

#[test]
fn removed_bodies_leave_the_others_bitwise_as_if_they_were_never_there() {
    for frozen_base in [false, true] {
        let (mut w, n_a) = two_piles(frozen_base);
        let n = w.particles().n_bodies();
        let n_b = n - n_a;
        // Settling: the piles are in contact with sliding and sticking histories.
        w.step_n(300);
        // Pile B's settled bottom frozen: its touching frozen pairs leave the list
        // with their histories parked under their sphere tags.
        set_low(&mut w, n_a as u32, n_b, 0.02, false);
        w.step_n(50);
        let saved = w.save_bytes();
        w.step_n(100);
        set_low(&mut w, n_a as u32, n_b, 0.02, true);
        w.step_n(100);
        let want = fingerprint(&w, n_a as u32..n as u32);

        // Pile A goes: pile B's bodies and spheres move down in memory and in tags,
        // so its histories (listed and parked) must follow them.
        let (mut v, _) = two_piles(frozen_base);
        v.restore_bytes(&saved).unwrap();
        let gone: Vec<u32> = (0..n_a as u32).rev().collect();
        let map = v.remove_bodies(&gone).unwrap();
        assert_eq!(v.particles().n_bodies(), n_b);
        assert!(map[..n_a].iter().all(|m| m.is_none()));
        assert!(map[n_a..].iter().enumerate().all(|(t, m)| *m == Some(t as u32)), "pile B's tags move down densely");
        assert!(!v.neighbor_list().frozen_hist.is_empty(), "parked histories to carry");
        v.step_n(100);
        set_low(&mut v, 0, n_b, 0.02, true);
        v.step_n(100);
        assert!(
            fingerprint(&v, 0..n_b as u32) == want,
            "pile B diverged after pile A was removed (frozen base: {frozen_base})"
        );
    }
}

#[test]
fn removal_renumbers_tags_densely_and_keeps_save_restore_bitwise() {
    let (mut w, n_a) = two_piles(true);
    w.step_n(100);
    let n = w.particles().n_bodies();
    // Remove every third body of pile A and all of B but its last body.
    let mut gone: Vec<u32> = (0..n_a as u32).filter(|t| t % 3 == 0).collect();
    gone.extend(n_a as u32..n as u32 - 1);
    let last_pos = w.body(n as u32 - 1).pos;
    let map = w.remove_bodies(&gone).unwrap();
    let kept = n - gone.len();
    assert_eq!(w.particles().n_bodies(), kept);
    assert_eq!(map[n - 1], Some(kept as u32 - 1));
    assert_eq!(w.body(kept as u32 - 1).pos, last_pos);
    // Tags are dense: a new body gets the next one.
    let t = w.add_body(0, Vector3::new(2.0, 0.0, 0.1), Vector3::zeros(), UnitQuaternion::identity(), Vector3::zeros());
    assert_eq!(t.unwrap(), kept as u32);
    // The state after a removal saves and continues bitwise.
    w.step_n(50);
    let saved = w.save_bytes();
    w.step_n(100);
    let want = fingerprint(&w, 0..kept as u32 + 1);
    let (mut v, _) = two_piles(false);
    v.restore_bytes(&saved).unwrap();
    v.step_n(100);
    assert!(fingerprint(&v, 0..kept as u32 + 1) == want);
    // Bad tags are refused and change nothing.
    assert!(w.remove_bodies(&[0, 0]).unwrap_err().contains("twice"));
    assert!(w.remove_bodies(&[10_000]).unwrap_err().contains("10000"));
    assert_eq!(w.particles().n_bodies(), kept + 1);
}
