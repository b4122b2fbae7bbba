//! The stress profile along the wheel's contact patch, accumulated over DEM
//! steps (the paper's figures 6–8).

use serde::{Deserialize, Serialize};

/// Normal and shear stress along the contact patch, accumulated over DEM steps.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct StressProfile {
    /// Sum of normal force per bin over the accumulated steps.
    pub normal: Vec<f64>,
    /// Sum of rim-tangential force per bin (positive where it resists the spin).
    pub shear: Vec<f64>,
    /// DEM steps accumulated.
    pub steps: u64,
}

impl StressProfile {
    /// Bin centres [rad] (0 = bottom, positive = forward, the entry side).
    pub fn angles(&self) -> Vec<f64> {
        let n = self.normal.len();
        (0..n).map(|k| -std::f64::consts::FRAC_PI_2 + (k as f64 + 0.5) * std::f64::consts::PI / n as f64).collect()
    }
    /// Mean stresses [Pa] per bin: force per step over the bin's rim area r·dθ·b.
    pub fn stresses(&self, r: f64, b: f64) -> (Vec<f64>, Vec<f64>) {
        let n = self.normal.len();
        let area = r * std::f64::consts::PI / n as f64 * b;
        let k = 1.0 / (area * self.steps.max(1) as f64);
        (self.normal.iter().map(|x| x * k).collect(), self.shear.iter().map(|x| x * k).collect())
    }
}
