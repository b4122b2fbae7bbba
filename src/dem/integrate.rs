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
    let mut b = RotBatch::default();
    b.set(0, [qq.w, qq.i, qq.j, qq.k], [1.0 / inertia.x, 1.0 / inertia.y, 1.0 / inertia.z], [l.x, l.y, l.z]);
    rotate_free_batch::<1>(&mut b, dt);
    let [qw, qx, qy, qz] = b.quat(0);
    *q = UnitQuaternion::new_unchecked(Quaternion::new(qw, qx, qy, qz));
    let w = b.omega(0);
    Vector3::new(w[0], w[1], w[2])
}

/// Bodies per batch of [`rotate_free_batch`]. Why 16: the five sub-rotations
/// and the normalisation are one chain of dependent divisions per body, so a
/// batch costs about its chain's latency whatever its width; with four
/// bodies (one AVX2 register) the stage waited on that chain, and sixteen
/// spread it over four times the bodies (the first half 14 % and 8 % faster
/// at 8 and 16 on the default scene, issue 10; the same operations per lane,
/// so the same bits).
pub const ROT_W: usize = 16;

/// One number per body of a batch.
type Lanes = [f64; ROT_W];

/// Up to [`ROT_W`] bodies' orientations, inverse principal inertias and
/// angular momenta, stored component by component (all bodies' w, then all
/// x, ...) so that each operation of the rotation is one packed instruction
/// over the bodies: stored body by body, the compiler shuffled lanes between
/// every operation.
#[derive(Clone, Copy, Default)]
pub struct RotBatch {
    /// Unit quaternions (w, x, y, z), updated in place.
    q: [Lanes; 4],
    /// 1/I about the principal axes.
    inv_i: [Lanes; 3],
    /// World-frame angular momenta on input; world angular velocities on output.
    v: [Lanes; 3],
}

impl RotBatch {
    /// Body `k`: orientation (w, x, y, z), 1/I, world angular momentum.
    #[inline(always)]
    pub fn set(&mut self, k: usize, q: [f64; 4], inv_i: [f64; 3], l: [f64; 3]) {
        for c in 0..4 {
            self.q[c][k] = q[c];
        }
        for c in 0..3 {
            self.inv_i[c][k] = inv_i[c];
            self.v[c][k] = l[c];
        }
    }
    /// Body `k`'s orientation (w, x, y, z).
    #[inline(always)]
    pub fn quat(&self, k: usize) -> [f64; 4] {
        [self.q[0][k], self.q[1][k], self.q[2][k], self.q[3][k]]
    }
    /// Body `k`'s world angular velocity, after [`rotate_free_batch`].
    #[inline(always)]
    pub fn omega(&self, k: usize) -> [f64; 3] {
        [self.v[0][k], self.v[1][k], self.v[2][k]]
    }
}

/// [`quat_rotate`] for the first `N` lanes: `v` rotated by `q`, or by its
/// conjugate when `INV`. The same operations in the same order per lane.
#[inline(always)]
fn quat_rotate_lanes<const N: usize, const INV: bool>(q: &[Lanes; 4], v: &[Lanes; 3]) -> [Lanes; 3] {
    let mut o = [[0.0; ROT_W]; 3];
    for k in 0..N {
        let w = q[0][k];
        let (x, y, z) = if INV { (-q[1][k], -q[2][k], -q[3][k]) } else { (q[1][k], q[2][k], q[3][k]) };
        let r = quat_rotate([w, x, y, z], [v[0][k], v[1][k], v[2][k]]);
        for c in 0..3 {
            o[c][k] = r[c];
        }
    }
    o
}

/// Sub-rotation about principal axis `A` (`B`, `C` the other two, cyclic) by
/// "angle" 2u, and q ⊗ (1, u e_A), for the first `N` lanes.
#[inline(always)]
fn sub_rotation<const N: usize, const A: usize>(p: &mut [Lanes; 3], q: &mut [Lanes; 4], inv_i: &Lanes, h: f64) {
    let (bi, ci) = ((A + 1) % 3, (A + 2) % 3);
    for k in 0..N {
        let u = 0.5 * p[A][k] * inv_i[k] * h;
        let d = 1.0 / (1.0 + u * u);
        let (c, s) = ((1.0 - u * u) * d, 2.0 * u * d);
        let (pb, pc) = (p[bi][k], p[ci][k]);
        p[bi][k] = c * pb + s * pc;
        p[ci][k] = -s * pb + c * pc;
        let (w, x, y, z) = (q[0][k], q[1][k], q[2][k], q[3][k]);
        let n = match A {
            0 => [w - x * u, x + w * u, y + z * u, z - y * u],
            1 => [w - y * u, x - z * u, y + w * u, z + x * u],
            _ => [w - z * u, x + y * u, y - x * u, z + w * u],
        };
        for c in 0..4 {
            q[c][k] = n[c];
        }
    }
}

/// [`rotate_free`] for the first `N` bodies of a batch at once: their
/// orientations are updated in place and their angular momenta replaced by
/// their world angular velocities. The five sub-rotations are a chain of
/// dependent divisions, so one body at a time is bound by latency; `N`
/// independent chains interleave in packed registers. Each body's result is
/// the same, bit for bit, whatever `N` and the other lanes.
#[inline(always)]
pub fn rotate_free_batch<const N: usize>(b: &mut RotBatch, dt: f64) {
    let mut p = quat_rotate_lanes::<N, true>(&b.q, &b.v);
    let mut q = b.q;
    let h = 0.5 * dt;
    // NO_SQUISH ordering x–y–z–y–x.
    sub_rotation::<N, 0>(&mut p, &mut q, &b.inv_i[0], h);
    sub_rotation::<N, 1>(&mut p, &mut q, &b.inv_i[1], h);
    sub_rotation::<N, 2>(&mut p, &mut q, &b.inv_i[2], dt);
    sub_rotation::<N, 1>(&mut p, &mut q, &b.inv_i[1], h);
    sub_rotation::<N, 0>(&mut p, &mut q, &b.inv_i[0], h);
    let mut wb = [[0.0; ROT_W]; 3];
    for k in 0..N {
        let (w, x, y, z) = (q[0][k], q[1][k], q[2][k], q[3][k]);
        let inv_n = 1.0 / (w * w + x * x + y * y + z * z).sqrt();
        let qn = [w * inv_n, x * inv_n, y * inv_n, z * inv_n];
        for c in 0..4 {
            b.q[c][k] = qn[c];
        }
        for c in 0..3 {
            wb[c][k] = p[c][k] * b.inv_i[c][k];
        }
    }
    b.v = quat_rotate_lanes::<N, false>(&b.q, &wb);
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

    /// The free rotation of one body written plainly, body-major, as the
    /// kernel was before its lanes were laid out component by component:
    /// the reference the packed kernel must match bit for bit.
    fn plain_rotation(q: [f64; 4], inv_i: [f64; 3], l: [f64; 3], dt: f64) -> ([f64; 4], [f64; 3]) {
        let [w, x, y, z] = q;
        let mut p = quat_rotate([w, -x, -y, -z], l);
        let mut q = q;
        let mut sub = |a: usize, h: f64| {
            let (bi, ci) = ((a + 1) % 3, (a + 2) % 3);
            let u = 0.5 * p[a] * inv_i[a] * h;
            let d = 1.0 / (1.0 + u * u);
            let (c, s) = ((1.0 - u * u) * d, 2.0 * u * d);
            let (pb, pc) = (p[bi], p[ci]);
            p[bi] = c * pb + s * pc;
            p[ci] = -s * pb + c * pc;
            let [w, x, y, z] = q;
            q = match a {
                0 => [w - x * u, x + w * u, y + z * u, z - y * u],
                1 => [w - y * u, x - z * u, y + w * u, z + x * u],
                _ => [w - z * u, x + y * u, y - x * u, z + w * u],
            };
        };
        let h = 0.5 * dt;
        for (a, hh) in [(0, h), (1, h), (2, dt), (1, h), (0, h)] {
            sub(a, hh);
        }
        let [w, x, y, z] = q;
        let inv_n = 1.0 / (w * w + x * x + y * y + z * z).sqrt();
        let qn = [w * inv_n, x * inv_n, y * inv_n, z * inv_n];
        (qn, quat_rotate(qn, [p[0] * inv_i[0], p[1] * inv_i[1], p[2] * inv_i[2]]))
    }

    #[test]
    fn batched_rotation_equals_one_body_at_a_time_bitwise() {
        // The world rotates clumps ROT_W at a time (unused lanes repeat lane 0);
        // each body must come out exactly as from the plain one-body code, and
        // as from `rotate_free` (a batch of one).
        let mut s = Lcg(5);
        let dt = 1e-3;
        for round in 0..500 {
            let mut b = RotBatch::default();
            let mut want = Vec::new();
            let n_used = 1 + round % ROT_W;
            for k in 0..ROT_W {
                let q = UnitQuaternion::from_euler_angles(6.0 * s.centered(), 6.0 * s.centered(), 6.0 * s.centered());
                let inertia = Vector3::new(1.0 + s.centered(), 1.5 + s.centered(), 2.0 + s.centered()) * 1e-6;
                let lw = Vector3::new(s.centered(), s.centered(), s.centered()) * 1e-3;
                let qa = [q.w, q.i, q.j, q.k];
                let inv_i = [1.0 / inertia.x, 1.0 / inertia.y, 1.0 / inertia.z];
                b.set(k, qa, inv_i, [lw.x, lw.y, lw.z]);
                let (q0, w0) = plain_rotation(qa, inv_i, [lw.x, lw.y, lw.z], dt);
                let mut q1 = q;
                let w1 = rotate_free(&mut q1, &lw, &inertia, dt);
                assert_eq!([q1.w, q1.i, q1.j, q1.k], q0, "rotate_free's orientation");
                assert_eq!([w1.x, w1.y, w1.z], w0, "rotate_free's angular velocity");
                want.push((q0, w0));
            }
            // A full batch, and a partial one whose unused lanes are left as set.
            rotate_free_batch::<ROT_W>(&mut b, dt);
            for (k, &(q0, w0)) in want.iter().enumerate() {
                assert_eq!(b.quat(k), q0, "orientation of lane {k}");
                assert_eq!(b.omega(k), w0, "angular velocity of lane {k}");
            }
            let mut c = RotBatch::default();
            for (k, &(q0, _)) in want.iter().enumerate().take(n_used) {
                // Rotate the results once more, through the short batch.
                c.set(k, q0, b.inv_i.map(|x| x[k]), [1e-3, -2e-3, 5e-4]);
            }
            match n_used {
                1 => rotate_free_batch::<1>(&mut c, dt),
                2 => rotate_free_batch::<2>(&mut c, dt),
                3 => rotate_free_batch::<3>(&mut c, dt),
                4 => rotate_free_batch::<4>(&mut c, dt),
                _ => rotate_free_batch::<ROT_W>(&mut c, dt),
            }
            for (k, &(q0, _)) in want.iter().enumerate().take(n_used) {
                let (q2, w2) = plain_rotation(q0, b.inv_i.map(|x| x[k]), [1e-3, -2e-3, 5e-4], dt);
                assert_eq!((c.quat(k), c.omega(k)), (q2, w2), "lane {k} of a batch of {n_used}");
            }
        }
    }
}
