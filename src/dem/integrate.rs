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
///
/// Each sub-rotation turns the body-frame momentum π by the Cayley rotation of
/// "angle" φ = π_k/I_k·h (cos = (1−u²)/(1+u²), sin = 2u/(1+u²), u = φ/2: one
/// division, no trigonometry) and appends the matching unnormalised quaternion
/// (1, u e_k); the orientation is normalised once at the end. Returns the new
/// angular velocity in the world frame.
#[inline]
pub fn rotate_free(q: &mut UnitQuaternion<f64>, l: &Vector3<f64>, inertia: &Vector3<f64>, dt: f64) -> Vector3<f64> {
    let (ix, iy, iz) = (1.0 / inertia.x, 1.0 / inertia.y, 1.0 / inertia.z);
    let pi = q.inverse_transform_vector(l);
    let (mut px, mut py, mut pz) = (pi.x, pi.y, pi.z);
    let qq = q.quaternion();
    let (mut w, mut x, mut y, mut z) = (qq.w, qq.i, qq.j, qq.k);
    // Cayley factors of "angle" 2u: (cos, sin).
    let cs = |u: f64| {
        let d = 1.0 / (1.0 + u * u);
        ((1.0 - u * u) * d, 2.0 * u * d)
    };
    // Scalar code with fixed axes: a dynamic axis index would go through
    // memory and stall store forwarding in this dependent chain.
    let rx = |h: f64, px: f64, py: &mut f64, pz: &mut f64, q: &mut (f64, f64, f64, f64)| {
        let u = 0.5 * px * ix * h;
        let (c, s) = cs(u);
        let (a, b) = (*py, *pz);
        *py = c * a + s * b;
        *pz = -s * a + c * b;
        let (w, x, y, z) = *q;
        *q = (w - x * u, x + w * u, y + z * u, z - y * u);
    };
    let ry = |h: f64, py: f64, pz: &mut f64, px: &mut f64, q: &mut (f64, f64, f64, f64)| {
        let u = 0.5 * py * iy * h;
        let (c, s) = cs(u);
        let (a, b) = (*pz, *px);
        *pz = c * a + s * b;
        *px = -s * a + c * b;
        let (w, x, y, z) = *q;
        *q = (w - y * u, x - z * u, y + w * u, z + x * u);
    };
    let rz = |h: f64, pz: f64, px: &mut f64, py: &mut f64, q: &mut (f64, f64, f64, f64)| {
        let u = 0.5 * pz * iz * h;
        let (c, s) = cs(u);
        let (a, b) = (*px, *py);
        *px = c * a + s * b;
        *py = -s * a + c * b;
        let (w, x, y, z) = *q;
        *q = (w - z * u, x + y * u, y - x * u, z + w * u);
    };
    let h = 0.5 * dt;
    let mut qt = (w, x, y, z);
    rx(h, px, &mut py, &mut pz, &mut qt);
    ry(h, py, &mut pz, &mut px, &mut qt);
    rz(dt, pz, &mut px, &mut py, &mut qt);
    ry(h, py, &mut pz, &mut px, &mut qt);
    rx(h, px, &mut py, &mut pz, &mut qt);
    (w, x, y, z) = qt;
    *q = UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z));
    q.transform_vector(&Vector3::new(px * ix, py * iy, pz * iz))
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
        k.omega = rotate_free(&mut k.orient, &k.angmom, &t.inertia, dt);
    }
}

/// Second half: the closing half kick with the new forces.
#[inline]
pub fn second_half(k: &mut BodyKin, t: &ClumpTemplate, f: &Vector3<f64>, tau: &Vector3<f64>, g: &Vector3<f64>, dt: f64) {
    k.vel += (f / t.mass + g) * (0.5 * dt);
    k.angmom += tau * (0.5 * dt);
    k.omega = if t.is_single() { k.angmom / t.inertia.x } else { omega_of(&k.orient, &k.angmom, &t.inertia) };
}
