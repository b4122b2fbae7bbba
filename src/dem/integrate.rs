//! Time integration: velocity Verlet (kick–drift–kick) for translation and,
//! for rotation, a half kick of the world-frame angular momentum around the
//! symplectic splitting of the free rigid-body rotation into exact rotations
//! about the principal axes (Dullweber, Leimkuhler & McLachlan 1997, "NO_SQUISH"
//! ordering x–y–z–y–x). The splitting conserves angular momentum exactly and
//! keeps the energy error bounded (second order), using the full principal
//! inertia of the union, not a scalar. Each sub-rotation by φ about a
//! principal axis uses the Cayley (rational) form, an exact rotation by
//! 2·atan(φ/2) = φ + O(φ³): no trigonometry, still orthogonal (so angular
//! momentum stays exact) and still second order.

use crate::dem::clump::ClumpTemplate;
use crate::dem::particles::BodyKin;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Angular velocity (world) from angular momentum (world), orientation and
/// principal inertia.
#[inline]
pub fn omega_of(q: &UnitQuaternion<f64>, l: &Vector3<f64>, inertia: &Vector3<f64>) -> Vector3<f64> {
    let pi = q.inverse_transform_vector(l);
    q.transform_vector(&pi.component_div(inertia))
}

/// Free rotation over `dt` with the angular momentum held fixed in space.
#[inline]
pub fn rotate_free(q: &mut UnitQuaternion<f64>, l: &Vector3<f64>, inertia: &Vector3<f64>, dt: f64) {
    let mut pi = q.inverse_transform_vector(l);
    let h = 0.5 * dt;
    for (axis, step) in [(0usize, h), (1, h), (2, dt), (1, h), (0, h)] {
        let half = 0.5 * pi[axis] / inertia[axis] * step;
        let c = 1.0 / (1.0 + half * half).sqrt();
        let mut v = Vector3::zeros();
        v[axis] = half * c;
        let r = UnitQuaternion::new_unchecked(Quaternion::from_parts(c, v));
        pi = r.inverse_transform_vector(&pi);
        *q *= r;
    }
    q.renormalize_fast();
}

/// First half of a step for one active body: half kick, drift, free rotation.
#[inline]
pub fn first_half(k: &mut BodyKin, t: &ClumpTemplate, f: &Vector3<f64>, tau: &Vector3<f64>, g: &Vector3<f64>, dt: f64) {
    k.vel += (f / t.mass + g) * (0.5 * dt);
    k.pos += k.vel * dt;
    k.angmom += tau * (0.5 * dt);
    if t.is_single() {
        k.omega = k.angmom / t.inertia.x;
    } else {
        rotate_free(&mut k.orient, &k.angmom, &t.inertia, dt);
        k.omega = omega_of(&k.orient, &k.angmom, &t.inertia);
    }
}

/// Second half: the closing half kick with the new forces.
#[inline]
pub fn second_half(k: &mut BodyKin, t: &ClumpTemplate, f: &Vector3<f64>, tau: &Vector3<f64>, g: &Vector3<f64>, dt: f64) {
    k.vel += (f / t.mass + g) * (0.5 * dt);
    k.angmom += tau * (0.5 * dt);
    k.omega = if t.is_single() { k.angmom / t.inertia.x } else { omega_of(&k.orient, &k.angmom, &t.inertia) };
}
