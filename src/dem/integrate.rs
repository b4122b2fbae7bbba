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

/// Rotate `v` by the unit quaternion (w, x, y, z): v + w·t + u × t with
/// t = 2 u × v. Spelled out (not nalgebra's) so that the batched rotation in
/// [`rotate_free_batch`] performs the same operations in the same order.
#[inline(always)]
pub fn quat_rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let [w, x, y, z] = q;
    let t = [2.0 * (y * v[2] - z * v[1]), 2.0 * (z * v[0] - x * v[2]), 2.0 * (x * v[1] - y * v[0])];
    [
        v[0] + w * t[0] + (y * t[2] - z * t[1]),
        v[1] + w * t[1] + (z * t[0] - x * t[2]),
        v[2] + w * t[2] + (x * t[1] - y * t[0]),
    ]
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
    let qq = q.quaternion();
    let (mut b, mut ls) = (RotBatch::default(), [[0.0; 3]; ROT_W]);
    b.q[0] = [qq.w, qq.i, qq.j, qq.k];
    b.inv_i[0] = [1.0 / inertia.x, 1.0 / inertia.y, 1.0 / inertia.z];
    ls[0] = [l.x, l.y, l.z];
    let w = rotate_free_batch::<1>(&mut b, &ls, dt);
    let [qw, qx, qy, qz] = b.q[0];
    *q = UnitQuaternion::new_unchecked(Quaternion::new(qw, qx, qy, qz));
    Vector3::new(w[0][0], w[0][1], w[0][2])
}

/// Bodies per batch of [`rotate_free_batch`].
pub const ROT_W: usize = 4;

/// Orientations (w, x, y, z) and inverse principal inertias of up to
/// [`ROT_W`] bodies.
#[derive(Clone, Copy, Default)]
pub struct RotBatch {
    /// Unit quaternions, updated in place.
    pub q: [[f64; 4]; ROT_W],
    /// 1/I about the principal axes.
    pub inv_i: [[f64; 3]; ROT_W],
}

/// [`rotate_free`] for the first `N` bodies of a batch at once; returns their
/// world angular velocities. The five sub-rotations are a chain of dependent
/// divisions, so one body at a time is bound by latency; `N` independent
/// chains interleave (and the compiler packs them into vector registers).
/// Each body's result is the same, bit for bit, whatever `N` and the other
/// lanes.
#[inline(always)]
pub fn rotate_free_batch<const N: usize>(b: &mut RotBatch, l: &[[f64; 3]; ROT_W], dt: f64) -> [[f64; 3]; ROT_W] {
    let mut p = [[0.0; 3]; ROT_W];
    let mut q = [[0.0; 4]; ROT_W];
    for k in 0..N {
        let [w, x, y, z] = b.q[k];
        p[k] = quat_rotate([w, -x, -y, -z], l[k]);
        q[k] = b.q[k];
    }
    // Sub-rotation about axis a (bi, ci the other two, cyclic) by "angle" 2u,
    // and q ⊗ (1, u e_a).
    #[inline(always)]
    fn sub(p: &mut [f64; 3], q: &mut [f64; 4], a: usize, inv_i: f64, h: f64) {
        let (bi, ci) = ((a + 1) % 3, (a + 2) % 3);
        let u = 0.5 * p[a] * inv_i * h;
        let d = 1.0 / (1.0 + u * u);
        let (c, s) = ((1.0 - u * u) * d, 2.0 * u * d);
        let (pb, pc) = (p[bi], p[ci]);
        p[bi] = c * pb + s * pc;
        p[ci] = -s * pb + c * pc;
        let [w, x, y, z] = *q;
        *q = match a {
            0 => [w - x * u, x + w * u, y + z * u, z - y * u],
            1 => [w - y * u, x - z * u, y + w * u, z + x * u],
            _ => [w - z * u, x + y * u, y - x * u, z + w * u],
        };
    }
    let h = 0.5 * dt;
    // NO_SQUISH ordering x–y–z–y–x, written out so every axis index is a
    // constant (a runtime index would go through memory and stall the chain).
    for k in 0..N {
        sub(&mut p[k], &mut q[k], 0, b.inv_i[k][0], h);
    }
    for k in 0..N {
        sub(&mut p[k], &mut q[k], 1, b.inv_i[k][1], h);
    }
    for k in 0..N {
        sub(&mut p[k], &mut q[k], 2, b.inv_i[k][2], dt);
    }
    for k in 0..N {
        sub(&mut p[k], &mut q[k], 1, b.inv_i[k][1], h);
    }
    for k in 0..N {
        sub(&mut p[k], &mut q[k], 0, b.inv_i[k][0], h);
    }
    let mut out = [[0.0; 3]; ROT_W];
    for k in 0..N {
        let [w, x, y, z] = q[k];
        let inv_n = 1.0 / (w * w + x * x + y * y + z * z).sqrt();
        let qn = [w * inv_n, x * inv_n, y * inv_n, z * inv_n];
        b.q[k] = qn;
        let wb = [p[k][0] * b.inv_i[k][0], p[k][1] * b.inv_i[k][1], p[k][2] * b.inv_i[k][2]];
        out[k] = quat_rotate(qn, wb);
    }
    out
}

/// First half of a step for one active body, without the rotation: the
/// translational half kick and drift, and the half kick of the angular
/// momentum. The world then rotates single spheres trivially and clumps with
/// [`rotate_free_batch`], several at a time.
#[inline]
pub fn kick_drift(k: &mut BodyKin, t: &ClumpTemplate, f: &Vector3<f64>, tau: &Vector3<f64>, g: &Vector3<f64>, dt: f64) {
    k.vel += (f / t.mass + g) * (0.5 * dt);
    k.pos += k.vel * dt;
    k.angmom += tau * (0.5 * dt);
}

/// Second half: the closing half kick with the new forces.
#[inline]
pub fn second_half(
    k: &mut BodyKin,
    t: &ClumpTemplate,
    f: &Vector3<f64>,
    tau: &Vector3<f64>,
    g: &Vector3<f64>,
    dt: f64,
) {
    k.vel += (f / t.mass + g) * (0.5 * dt);
    k.angmom += tau * (0.5 * dt);
    k.omega = if t.is_single() { k.angmom / t.inertia.x } else { omega_of(&k.orient, &k.angmom, &t.inertia) };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Lcg;

    #[test]
    fn quat_rotate_matches_nalgebra() {
        let mut s = Lcg(3);
        for _ in 0..1000 {
            let q = UnitQuaternion::from_euler_angles(6.0 * s.centered(), 6.0 * s.centered(), 6.0 * s.centered());
            let v = Vector3::new(s.centered(), s.centered(), s.centered());
            let a = q.transform_vector(&v);
            let b = quat_rotate([q.w, q.i, q.j, q.k], [v.x, v.y, v.z]);
            assert!((a - Vector3::from(b)).norm() < 1e-15, "{a} {b:?}");
            let ai = q.inverse_transform_vector(&v);
            let bi = quat_rotate([q.w, -q.i, -q.j, -q.k], [v.x, v.y, v.z]);
            assert!((ai - Vector3::from(bi)).norm() < 1e-15);
        }
    }

    #[test]
    fn batched_rotation_equals_one_body_at_a_time_bitwise() {
        // The world rotates clumps four at a time (unused lanes repeat lane 0);
        // each body must come out exactly as from `rotate_free` alone.
        let mut s = Lcg(5);
        let dt = 1e-3;
        for _ in 0..500 {
            let mut b = RotBatch::default();
            let mut l = [[0.0; 3]; ROT_W];
            let mut one = Vec::new();
            for k in 0..ROT_W {
                let q = UnitQuaternion::from_euler_angles(6.0 * s.centered(), 6.0 * s.centered(), 6.0 * s.centered());
                let inertia = Vector3::new(1.0 + s.centered(), 1.5 + s.centered(), 2.0 + s.centered()) * 1e-6;
                let lw = Vector3::new(s.centered(), s.centered(), s.centered()) * 1e-3;
                b.q[k] = [q.w, q.i, q.j, q.k];
                b.inv_i[k] = [1.0 / inertia.x, 1.0 / inertia.y, 1.0 / inertia.z];
                l[k] = [lw.x, lw.y, lw.z];
                let mut q1 = q;
                let w1 = rotate_free(&mut q1, &lw, &inertia, dt);
                one.push((q1, w1));
            }
            let w = rotate_free_batch::<ROT_W>(&mut b, &l, dt);
            for k in 0..ROT_W {
                let (q1, w1) = one[k];
                assert_eq!(b.q[k], [q1.w, q1.i, q1.j, q1.k], "orientation of lane {k}");
                assert_eq!(w[k], [w1.x, w1.y, w1.z], "angular velocity of lane {k}");
            }
        }
    }
}
