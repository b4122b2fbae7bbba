//! The wheel-state interface's wheel in an empty bin (no particles: fast):
//! it follows a multibody state's pose, with its camber on the mesh.

use super::kinematics::wheel_frame;
use super::wheel::{Bin, Placed, SceneConfig, WheelScene};
use crate::dem::{ClumpTemplate, Material};
use nalgebra::Vector3;

fn empty_scene(heading0: f64, camber0: f64) -> WheelScene {
    let cfg = SceneConfig {
        position_mode: true,
        settle_time: 0.0,
        ramp_time: 0.0,
        x0: 1.0,
        y0: 0.1,
        heading0,
        camber0,
        active_zone: f64::INFINITY,
        ..SceneConfig::paper()
    };
    let material = Material::resolve("1311").unwrap();
    let templates = vec![ClumpTemplate::sphere(0.015, 2600.0).unwrap()];
    WheelScene::new(cfg, material, templates, &[], Bin { length: 3.0, width: 1.2, depth: 0.2 }).unwrap()
}

#[test]
fn placed_wheel_follows_a_curving_state_without_lag_or_drift() {
    // a circle of radius 2 m at 0.5 m/s, heading 5° into the turn, 3° of camber
    let (rc, v, beta, g) = (2.0, 0.5, 5f64.to_radians(), 3f64.to_radians());
    let centre = Vector3::new(1.0, 0.1 + rc, 0.0);
    let at = |t: f64| {
        let phi = v * t / rc;
        let pos = centre + Vector3::new(rc * phi.sin(), -rc * phi.cos(), 0.35);
        let vel = v * Vector3::new(phi.cos(), phi.sin(), 0.0);
        Placed { pos, vel, heading: phi + beta, camber: g, heading_rate: v / rc, camber_rate: 0.0, omega: 2.0 }
    };
    let mut s = empty_scene(beta, g);
    let h = 0.01;
    let dt = s.dt();
    for k in 0..150 {
        let p = at(k as f64 * h);
        s.advance_placed(h, &p).unwrap();
        let wb = s.wheel();
        let want = at((k + 1) as f64 * h);
        // the DEM covers the step in whole DEM steps: at most one DEM step behind or ahead
        let tol = 1.5 * v * dt + 1e-9;
        if k > 0 {
            let off = (wb.centre.xy() - want.pos.xy()).norm();
            assert!(off < tol, "step {k}: {off} m off the state's path (tolerance {tol})");
            assert!((wb.heading - want.heading).abs() < 1.5 * v / rc * dt + 1e-9, "step {k}: heading {}", wb.heading);
            // the start's 8 cm climb to pos.z is closed in the first step, up to the carried part of a DEM step
            assert!(
                (wb.centre.z - want.pos.z).abs() < if k > 2 { 1e-9 } else { 0.1 / h * dt },
                "step {k}: z {}",
                wb.centre.z
            );
        }
        assert!((wb.camber - g).abs() < 1e-12);
        // the mesh is the wheel frame of that heading and camber, and spins about its tilted axis
        assert!(wb.rotation().angle_to(&wheel_frame(wb.heading, wb.camber)) < 1e-12);
        let w = wb.angular_velocity();
        assert!((w.dot(&wb.axis()) - (2.0 + wb.heading_rate * g.sin())).abs() < 1e-12, "{w:?}");
        assert!((wb.heading_rate - v / rc).abs() < 0.05 * v / rc, "heading rate {}", wb.heading_rate);
    }
}

#[test]
fn camber_tilts_the_mesh_so_the_rim_edge_is_lowest() {
    let r = SceneConfig::paper().diameter / 2.0;
    let b = SceneConfig::paper().width;
    for g in [0.0f64, 4f64.to_radians(), -10f64.to_radians()] {
        let s = empty_scene(0.3, g);
        let wb = s.wheel();
        // a tilted cylinder's lowest point: r·cos γ + (b/2)·|sin γ| below the centre (the facets' chord sag aside)
        let depth = wb.centre.z - wb.lowest_z();
        let want = r * g.cos() + 0.5 * b * g.sin().abs();
        assert!((depth - want).abs() < 3e-4, "camber {g}: {depth} vs {want}");
        // the spin axis is lifted by the camber: positive lifts it (the top leans to the right)
        assert!((wb.axis().z - g.sin()).abs() < 1e-12);
    }
}
