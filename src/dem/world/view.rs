//! What the pair stage reads of a partner sphere, packed in one cache line.
//!
//! The pair stage reads a row's partners in no order the hardware can
//! predict: on a bed larger than the cache each partner's position, radius,
//! velocity and inverse mass were four misses in four arrays (and the
//! position often straddled two lines). The view holds the four in one
//! 64-byte record per sphere, a copy of [`Particles`]' arrays: the
//! integration stage writes the moving spheres' records beside their arrays,
//! and anything else that changes those arrays sets `World::view_fresh` to
//! false (bodies added, removed, reordered, frozen, woken, given a velocity,
//! or a state restored), so the next force evaluation copies it afresh. The same numbers either way, so the
//! results are bitwise the same.

use super::chunks::{for_grains, Disjoint, GRAIN};
use super::World;
use crate::dem::particles::Particles;
use nalgebra::Vector3;

/// One sphere's position, radius, velocity and inverse mass (0 while frozen),
/// aligned to a cache line.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(64))]
pub(super) struct SphereView {
    pub(super) x: Vector3<f64>,
    pub(super) r: f64,
    pub(super) v: Vector3<f64>,
    pub(super) inv_m: f64,
}

impl SphereView {
    fn of(p: &Particles, s: usize) -> Self {
        SphereView { x: p.s_pos[s], r: p.s_radius[s], v: p.s_vel[s], inv_m: p.s_inv_mass[s] }
    }
}

impl World {
    /// Copy the view from the particle arrays if it is stale; call before any
    /// stage that reads it.
    pub(super) fn refresh_view(&mut self) {
        let p = &self.st.particles;
        let n = p.n_spheres();
        if self.view_fresh && self.view.len() == n {
            return;
        }
        self.view.resize(n, SphereView::default());
        let out = Disjoint::new(&mut self.view);
        for_grains("pair_forces/view", n, 4 * GRAIN, |a, b| {
            // SAFETY: the chunks are disjoint.
            let o = unsafe { out.range(a, b) };
            for (k, e) in o.iter_mut().enumerate() {
                *e = SphereView::of(p, a + k);
            }
        });
        self.view_fresh = true;
    }

    /// Whether the view, where it is marked fresh, equals the particle
    /// arrays bit for bit (true when stale: the next evaluation copies it).
    /// For tests.
    #[doc(hidden)]
    pub fn view_matches(&self) -> bool {
        let p = &self.st.particles;
        if !self.view_fresh || self.view.len() != p.n_spheres() {
            return true;
        }
        let bits = |v: &Vector3<f64>| v.map(f64::to_bits);
        self.view.iter().enumerate().all(|(s, e)| {
            let o = SphereView::of(p, s);
            bits(&e.x) == bits(&o.x)
                && bits(&e.v) == bits(&o.v)
                && e.r.to_bits() == o.r.to_bits()
                && e.inv_m.to_bits() == o.inv_m.to_bits()
        })
    }
}
