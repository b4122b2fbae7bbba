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
