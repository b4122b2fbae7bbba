//! Helpers shared by the integration tests.

use nalgebra::Vector3;

/// Tiny LCG (Knuth's MMIX constants) so tests are deterministic without deps.
pub struct Lcg(pub u64);

#[allow(dead_code)]
impl Lcg {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    /// A vector with components uniform in [−s, s).
    pub fn vec(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.range(-s, s), self.range(-s, s), self.range(-s, s))
    }
}
