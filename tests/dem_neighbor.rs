//! The Verlet list against brute force: every pair within r_i + r_j + skin is
//! listed exactly once, whatever the shape of the box (the grid numbers its
//! cells with the longest axis slowest) and across periodic boundaries.

mod common;

use common::Lcg;
use nalgebra::{UnitQuaternion, Vector3};
use std::collections::BTreeSet;
use wheelsoil::dem::neighbor::{Domain, NeighborList};
use wheelsoil::dem::particles::{BodyKin, Particles};
use wheelsoil::dem::ClumpTemplate;

fn pairs_of(list: &NeighborList) -> BTreeSet<(u32, u32)> {
    let mut set = BTreeSet::new();
    for (&i, &j) in list.pair_i.iter().zip(&list.pair_j) {
        assert!(i < j, "pair ({i}, {j}) not ordered");
        assert!(set.insert((i, j)), "pair ({i}, {j}) listed twice");
    }
    set
}

fn check(extent: Vector3<f64>, periodic: [bool; 2], n: usize, seed: u64) {
    check_frozen(extent, periodic, n, seed, false)
}

/// With `freeze`, every sphere is frozen but those in a slab across the
/// middle of the box, those near its low x face (next to a periodic seam)
/// and a scattered few: the list then holds exactly the pairs with an active
/// sphere, which far frozen soil must skip without losing one.
fn check_frozen(extent: Vector3<f64>, periodic: [bool; 2], n: usize, seed: u64, freeze: bool) {
    let templates = vec![ClumpTemplate::sphere(0.004, 2500.0).unwrap(), ClumpTemplate::sphere(0.007, 2500.0).unwrap()];
    let mut p = Particles::default();
    let mut g = Lcg(seed);
    let lo = Vector3::new(-0.1, 0.2, 0.0);
    for _ in 0..n {
        let x = lo + Vector3::new(g.next() * extent.x, g.next() * extent.y, g.next() * extent.z);
        let kin = BodyKin {
            pos: x,
            vel: Vector3::zeros(),
            angmom: Vector3::zeros(),
            omega: Vector3::zeros(),
            orient: UnitQuaternion::identity(),
        };
        p.push(&templates, (g.next() < 0.3) as u32, kin);
    }
    if freeze {
        let long = (0..3).max_by(|&a, &b| extent[a].total_cmp(&extent[b])).unwrap();
        for s in 0..n {
            let u = (p.s_pos[s] - lo).component_div(&extent);
            let slab = (u[long] - 0.5).abs() < 0.1;
            let seam = u.x < 0.05;
            p.s_active[s] = slab || seam || g.next() < 0.02;
        }
    }
    let dom = Domain { lo, hi: lo + extent, periodic };
    let skin = 0.002;
    let mut list = NeighborList { skin, ..Default::default() };
    list.rebuild(&p, &dom, None);
    let got = pairs_of(&list);
    let mut want = BTreeSet::new();
    for i in 0..n {
        for j in i + 1..n {
            let mut d = p.s_pos[i] - p.s_pos[j];
            dom.min_image(&mut d);
            let cut = p.s_radius[i] + p.s_radius[j] + skin;
            if d.norm_squared() < cut * cut && (p.s_active[i] || p.s_active[j]) {
                want.insert((i as u32, j as u32));
            }
        }
    }
    let dense = if freeze { n / 4 } else { n };
    assert!(want.len() > dense, "the test needs a dense set: {} pairs for {n} spheres", want.len());
    if freeze {
        let mixed = want.iter().filter(|&&(i, j)| p.s_active[i as usize] != p.s_active[j as usize]).count();
        assert!(mixed > 50, "the test needs frozen spheres next to active ones: {mixed} such pairs");
    }
    let missing: Vec<_> = want.difference(&got).take(5).collect();
    let extra: Vec<_> = got.difference(&want).take(5).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "box {extent:?} periodic {periodic:?}: missing {missing:?}, extra {extra:?}"
    );
}

#[test]
fn verlet_list_equals_brute_force_in_boxes_of_every_shape() {
    // Longest along x, along y, along z, and a cube; closed and periodic.
    for (k, ext) in [
        Vector3::new(0.6, 0.08, 0.05),
        Vector3::new(0.07, 0.5, 0.06),
        Vector3::new(0.06, 0.08, 0.45),
        Vector3::new(0.12, 0.12, 0.12),
    ]
    .into_iter()
    .enumerate()
    {
        for periodic in [[false, false], [true, false], [true, true]] {
            check(ext, periodic, 1500, 11 + k as u64);
        }
    }
}

/// issue 10: a frozen sphere whose 27 cells hold no active sphere skips its
/// search; the list must still hold every pair with an active sphere (and,
/// as before, none of two frozen ones), across periodic seams too.
#[test]
fn far_frozen_soil_skips_its_search_and_loses_no_pair() {
    for (k, ext) in [Vector3::new(0.6, 0.08, 0.05), Vector3::new(0.06, 0.08, 0.45), Vector3::new(0.12, 0.12, 0.12)]
        .into_iter()
        .enumerate()
    {
        for periodic in [[false, false], [true, true]] {
            check_frozen(ext, periodic, 1500, 31 + k as u64, true);
        }
    }
}
