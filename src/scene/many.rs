//! Several wheels in one scene: the API the soil layer drives them through
//! (`WheelScene::wheel_count`, `WheelScene::advance_placed_many`).
//!
//! TEMPORARY: this build's scene carries one wheel; this file forwards one
//! wheel to [`WheelScene::advance_placed`] and refuses more. The scene with
//! several wheels in one DEM soil (and `SceneConfig::starts` honoured)
//! replaces it.

use super::wheel::{Outputs, Placed, SceneError, WheelScene};

impl WheelScene {
    /// Number of wheels in the scene (this build: one; `SceneConfig::starts` is not yet honoured).
    pub fn wheel_count(&self) -> usize {
        1
    }

    /// Advance by `h` with wheel k following `p[k]`; `p.len()` must equal
    /// [`WheelScene::wheel_count`]; one [`Outputs`] per wheel.
    pub fn advance_placed_many(&mut self, h: f64, p: &[Placed]) -> Result<Vec<Outputs>, SceneError> {
        match p {
            [one] => Ok(vec![self.advance_placed(h, one)?]),
            _ => Err(SceneError {
                message: format!(
                    "the DEM scene of this build carries one wheel, but {} wheel states were given: several wheels in one DEM soil \
                     are not in this build. Remedy: wheels = 1, or soil_model = bekker_janosi (1) for several wheels",
                    p.len()
                ),
                fatal: false,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::wheel::{Bin, SceneConfig};
    use super::*;
    use crate::dem::{ClumpTemplate, Material};
    use nalgebra::Vector3;

    fn empty_scene() -> WheelScene {
        let cfg = SceneConfig {
            position_mode: true,
            settle_time: 0.0,
            ramp_time: 0.0,
            x0: 1.0,
            active_zone: f64::INFINITY,
            ..SceneConfig::paper()
        };
        let material = Material::resolve("1311").unwrap();
        let templates = vec![ClumpTemplate::sphere(0.015, 2600.0).unwrap()];
        WheelScene::new(cfg, material, templates, &[], Bin { length: 3.0, width: 1.2, depth: 0.2 }).unwrap()
    }

    fn placed(x: f64) -> Placed {
        Placed {
            pos: Vector3::new(x, 0.0, 0.25),
            vel: Vector3::new(0.5, 0.0, 0.0),
            heading: 0.0,
            camber: 0.0,
            heading_rate: 0.0,
            camber_rate: 0.0,
            omega: 2.0,
        }
    }

    #[test]
    fn one_wheel_through_many_is_advance_placed_and_two_are_refused() {
        let (mut a, mut b) = (empty_scene(), empty_scene());
        assert_eq!(a.wheel_count(), 1);
        for k in 1..4 {
            let p = placed(1.0 + 0.005 * k as f64);
            let one = a.advance_placed(0.01, &p).unwrap();
            let many = b.advance_placed_many(0.01, &[p]).unwrap();
            assert_eq!(many, vec![one]);
        }
        let e = b.advance_placed_many(0.01, &[placed(1.02), placed(0.3)]).unwrap_err();
        assert!(e.message.contains("carries one wheel") && !e.fatal, "{}", e.message);
    }
}
