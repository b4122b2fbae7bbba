//! The one random number generator of the tests and examples.
//!
//! For test inputs and example scenes only: a fixed, dependency-free sequence,
//! so that a failing case can be replayed from its seed and a test asserting
//! bitwise results sees the same inputs on every machine. Beds are not made
//! with it: `bed::factory` has its own generator, whose sequence the bed cache
//! keys depend on.

use nalgebra::Vector3;

/// Linear congruential generator with Knuth's MMIX constants; the field is the
/// state, and a new generator's field is its seed.
#[derive(Debug, Clone)]
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [0, 1): the top 53 bits of the next state.
    #[allow(clippy::should_implement_trait)]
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

    /// Uniform in [−0.5, 0.5): [`Lcg::next`] − 0.5.
    pub fn centered(&mut self) -> f64 {
        self.next() - 0.5
    }

    /// Three [`Lcg::centered`] numbers times `s`: components in
    /// [−s/2, s/2).
    pub fn centered_vec(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.centered(), self.centered(), self.centered()) * s
    }
}
