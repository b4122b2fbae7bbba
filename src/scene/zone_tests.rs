//! The active zone's extent behind the wheel (`active_behind`): which soil it
//! freezes, for a wheel travelling either way along x, on a lattice of
//! separate spheres resting on the floor (no contacts between them: fast).

use super::wheel::{Bin, Placed, SceneConfig, WheelScene};
use crate::dem::{ClumpTemplate, Material};
use nalgebra::{UnitQuaternion, Vector3};

const R: f64 = 0.5349 / 2.0;

fn lattice_scene(zone: f64, behind: f64) -> WheelScene {
    let cfg = SceneConfig {
        position_mode: true,
        settle_time: 0.0,
        ramp_time: 0.0,
        x0: 1.5,
        active_zone: zone,
        active_behind: behind,
        ..SceneConfig::paper()
    };
    let material = Material::resolve("1311").unwrap();
    let templates = vec![ClumpTemplate::sphere(0.015, 2600.0).unwrap()];
    let mut bodies = Vec::new();
    for i in 0..75 {
        for j in 0..12 {
            let p = Vector3::new(0.02 + 0.04 * i as f64, -0.22 + 0.04 * j as f64, -0.2 + 0.015);
            bodies.push((0u32, p, UnitQuaternion::identity()));
        }
    }
    WheelScene::new(cfg, material, templates, &bodies, Bin { length: 3.0, width: 0.48, depth: 0.2 }).unwrap()
}

/// Drive the wheel clear of the soil at `v` along x for 0.2 s; then check
/// every body against the zone [c − back, c + ahead] along x. The zone is
/// moved only after the wheel has gone a tenth of a radius, so its centre
/// lags the wheel's by up to that: bodies within the lag of an edge are
/// not judged.
fn check(zone: f64, behind: f64, v: f64, back: f64, ahead: f64) {
    let mut s = lattice_scene(zone, behind);
    let (h, x0) = (0.01, 1.5);
    for k in 0..20 {
        let x = x0 + v * k as f64 * h;
        let p = Placed {
            pos: Vector3::new(x, 0.0, 0.35),
            vel: Vector3::new(v, 0.0, 0.0),
            heading: 0.0,
            camber: 0.0,
            heading_rate: 0.0,
            camber_rate: 0.0,
            omega: 0.0,
        };
        s.advance_placed(h, &p).unwrap();
    }
    let c = s.wheel().centre.x;
    assert!((c - (x0 + 0.2 * v)).abs() < 0.01, "the wheel is at x = {c}");
    let lag = 0.1 * R;
    let p = s.world().particles();
    let (mut on, mut off) = (0, 0);
    for b in 0..p.n_bodies() {
        let dx = p.body[b].pos.x - c;
        // The zone's centre lies between c − lag·sign(v) and c.
        let (lo, hi) = if v > 0.0 { (-back, ahead - lag) } else { (-back + lag, ahead) };
        let (out_lo, out_hi) = if v > 0.0 { (-back - lag, ahead) } else { (-back, ahead + lag) };
        if dx >= lo && dx <= hi {
            assert!(p.body_active[b], "body at dx = {dx:.3} m should be active (zone −{back:.3} … +{ahead:.3} m)");
            on += 1;
        } else if dx < out_lo || dx > out_hi {
            assert!(!p.body_active[b], "body at dx = {dx:.3} m should be frozen (zone −{back:.3} … +{ahead:.3} m)");
            off += 1;
        }
    }
    assert!(on > 50 && off > 50, "{on} bodies judged active, {off} frozen");
}

#[test]
fn zone_behind_the_wheel_is_cut_on_the_side_it_comes_from() {
    // Forward: 1 r ahead, 0.25 r behind.
    check(1.0, 0.25, 0.5, 0.25 * R, R);
    // Backward: behind is now towards +x.
    check(1.0, 0.25, -0.5, R, 0.25 * R);
}

#[test]
fn zone_behind_defaults_to_the_zone_and_never_exceeds_it() {
    check(1.0, f64::INFINITY, 0.5, R, R);
    check(1.0, 3.0, -0.5, R, R);
}
