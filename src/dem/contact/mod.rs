//! Contact laws composed from parts over one shared contact-data struct (the
//! LIGGGHTS `contact_models` idea): Hertz normal with damping (eqs. 1–7), Mindlin
//! tangential spring with history (eqs. 8–10), type-A rolling friction (eq. 11)
//! and JKR cohesion (eqs. 12–13).
//!
//! [`interact`] is generic over which optional parts are on (`DAMP`, `ROLL`,
//! `JKR`); callers pick the instantiation once per pair type with
//! [`dispatch_parts!`](crate::dispatch_parts), so a part that is zero for a
//! pair costs nothing in the inner loop.

use crate::dem::material::PairCoeffs;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Per-contact history: what survives from one step to the next.
///
/// The displacement is stored in single precision (issue 10 item 1): the
/// list holds one history per candidate pair and the pair stage streams them
/// all every step, so halving its 32 bytes to 16 halves that traffic. The law
/// itself computes in double precision; the stored value loses only relative
/// 6e-8, far below the step's own increment `v_t dt` (see
/// [`History::xi`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct History {
    /// Accumulated tangential displacement δ_t of body i relative to j, kept in
    /// the current tangent plane (world frame) [m], rounded to `f32`.
    pub xi: [f32; 3],
    /// Whether the contact is established (needed by JKR, whose necks survive
    /// at negative overlap; for the others it mirrors overlap > 0).
    pub touching: bool,
}

impl History {
    /// The stored displacement, widened for the law.
    #[inline(always)]
    pub fn xi(&self) -> Vector3<f64> {
        Vector3::new(self.xi[0] as f64, self.xi[1] as f64, self.xi[2] as f64)
    }
    /// Store a displacement (rounded to the nearest `f32`).
    #[inline(always)]
    pub fn set_xi(&mut self, v: &Vector3<f64>) {
        self.xi = [v.x as f32, v.y as f32, v.z as f32];
    }
}

/// Kinematics of one contact, from the point of view of body i.
#[derive(Debug, Clone, Copy)]
pub struct ContactData {
    /// Unit normal from the partner towards i.
    pub n: Vector3<f64>,
    /// Overlap (> 0 when pressed; JKR contacts may be negative).
    pub delta: f64,
    /// Equivalent radius R*.
    pub r_star: f64,
    /// Equivalent mass m*.
    pub m_star: f64,
    /// Velocity of i's material point at the contact minus the partner's.
    pub v_rel: Vector3<f64>,
}

/// Result of a contact evaluation (forces on body i; the partner gets the
/// opposite force, and its own rolling couple).
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactForce {
    /// Total normal force on i, signed along `n` (negative: attraction).
    pub f_n: f64,
    /// Tangential force on i.
    pub f_t: Vector3<f64>,
    /// Eq. 11's rolling couple per unit lever, μ_r F_n (0 without rolling):
    /// each object of the contact gets −`roll` d Ω̂ against its *own* spin
    /// (lever d, spin Ω), so the two couples are not opposite. The couples
    /// are applied per body, where the guard acts on their sum
    /// ([`rolling_couple`]).
    pub roll: f64,
}

/// Force on sphere i and the torques on i and on its partner j about their
/// centres from the contact forces, from a contact result: `n` the unit
/// normal j → i, `ai`, `aj` the distances from the centres to the contact
/// point. Rolling couples are not in these torques (see [`ContactForce::roll`]).
#[inline(always)]
pub fn pair_wrench(
    n: &Vector3<f64>,
    cf: &ContactForce,
    (ai, aj): (f64, f64),
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let f = n * cf.f_n + cf.f_t;
    let nxf = n.cross(&cf.f_t);
    (f, -nxf * ai, -nxf * aj)
}

/// Equivalent mass of two bodies (eq. 5); `inv_mj = 0` for a geometry.
#[inline(always)]
pub fn equivalent_mass(inv_mi: f64, inv_mj: f64) -> f64 {
    1.0 / (inv_mi + inv_mj)
}

/// JKR contact radius for an overlap (eq. 13 solved for a on the stable branch).
///
/// f(a) = a²/R* − c·sqrt(a) − δ is convex, and the start below is proven to lie
/// right of the root, so Newton converges monotonically.
#[inline]
pub fn jkr_radius(delta: f64, r_star: f64, c: f64) -> f64 {
    let dp = delta.max(0.0);
    let mut a = (r_star * dp).sqrt() + 2.0 * (r_star * c).powf(2.0 / 3.0);
    for _ in 0..50 {
        let sa = a.sqrt();
        let f = a * a / r_star - c * sa - delta;
        let fp = 2.0 * a / r_star - 0.5 * c / sa;
        let step = f / fp;
        a -= step;
        if step.abs() <= 1e-14 * a {
            break;
        }
    }
    a
}

/// Evaluate the contact law composed of Hertz + Mindlin and the parts selected
/// by the const parameters. Returns `None` when the pair is not in contact
/// (history is then reset).
#[inline(always)]
pub fn interact<const DAMP: bool, const ROLL: bool, const JKR: bool>(
    p: &PairCoeffs,
    c: &ContactData,
    h: &mut History,
    dt: f64,
) -> Option<ContactForce> {
    let n = c.n;
    // --- normal part -----------------------------------------------------
    let (f_elastic, stiff_len, f_n_limit) = if JKR {
        if !h.touching {
            if c.delta <= 0.0 {
                return None;
            }
        } else if c.delta < p.jkr_break_overlap(c.r_star) {
            *h = History::default();
            return None;
        }
        let a = jkr_radius(c.delta, c.r_star, p.jkr_c);
        let a32 = a * a.sqrt();
        let hertz = 4.0 * p.e_star * a * a * a / (3.0 * c.r_star);
        let f = -4.0 * (std::f64::consts::PI * p.gamma * p.e_star).sqrt() * a32 + hertz;
        // Friction and rolling limits use the Hertzian (repulsive) part: it is
        // positive in every established contact, so sticking necks keep friction.
        (f, a, hertz)
    } else {
        if c.delta <= 0.0 {
            *h = History::default();
            return None;
        }
        let sd = (c.r_star * c.delta).sqrt();
        // eq. 1; sqrt(R* δ) is the Hertz contact radius a.
        let f = 4.0 / 3.0 * p.e_star * sd * c.delta;
        (f, sd, 0.0)
    };
    h.touching = true;
    let vn = c.v_rel.dot(&n);
    let vt = c.v_rel - n * vn;
    let s_t = 8.0 * p.g_star * stiff_len; // eq. 9
    let mut f_n = f_elastic;
    let mut eta_t = 0.0;
    if DAMP {
        // eqs. 4, 7 and 10 with s_n = 2 E* a and s_t = 8 G* a share sqrt(a m*):
        // one square root instead of two (the constants' roots are hoisted).
        let sm = (stiff_len * c.m_star).sqrt();
        f_n -= p.damp * (2.0 * p.e_star).sqrt() * sm * vn;
        eta_t = p.damp * (8.0 * p.g_star).sqrt() * sm;
    }
    let f_lim = if JKR { f_n_limit } else { f_n.max(0.0) };
    // --- tangential part ---------------------------------------------------
    // Rotate the stored displacement into the current tangent plane, keeping its length.
    let mut xi = h.xi();
    let xn = xi.dot(&n);
    if xn != 0.0 {
        let len2 = xi.norm_squared();
        xi -= n * xn;
        let l2 = xi.norm_squared();
        if l2 > 0.0 {
            xi *= (len2 / l2).sqrt();
        }
    }
    xi += vt * dt;
    let mut f_t = -xi * s_t; // eq. 8
    if DAMP {
        f_t -= vt * eta_t;
    }
    let ft2 = f_t.norm_squared();
    let fmax = p.mu_s * f_lim;
    // Coulomb: slide at μ F_n; the spring holds exactly the sliding force so
    // that the force is continuous when sticking resumes. Written with masks
    // rather than a branch: in a granular bed whether a contact slides is
    // unpredictable, and a mispredicted branch costs more than the arithmetic.
    let slide = (ft2 > fmax * fmax) as u8 as f64;
    // ≥ 1 when sticking (min gives exactly 1), fmax/|f_t| when sliding.
    let scale = (fmax / ft2.sqrt().max(f64::MIN_POSITIVE)).min(1.0);
    f_t *= scale;
    let xi_slide = if s_t > 0.0 { -f_t * (1.0 / s_t) } else { Vector3::zeros() };
    xi = xi * (1.0 - slide) + xi_slide * slide;
    h.set_xi(&xi);
    // --- rolling part (type A, eq. 11): the magnitude; direction and guard per body
    let roll = if ROLL { p.mu_r * f_lim } else { 0.0 };
    Some(ContactForce { f_n, f_t, roll })
}

/// The sum of eq. 11's couples on one body spinning at `w`: −`mag` Ω̂, where
/// `mag` = Σ μ_r F_n d over the body's contacts, limited so that together
/// they cannot reverse the body's spin within one step (`dw`: the change of
/// |Ω| the full couple would make in a step, dt `mag` / I_min). Below
/// |Ω| = `dw` the couple is `mag` |Ω|/`dw`, proportional to the spin, so it
/// goes to zero with Ω instead of flipping direction every step (the chatter
/// of lethe#1433); at Ω = 0 there is no direction and no couple
/// (docs/modelling.md, "Rolling friction"). The guard acts on the sum: a
/// guard per contact let n contacts change the spin by n times its size in a
/// step, which reverses and grows it for n ≥ 3 (a bed that never came to rest).
#[inline(always)]
pub fn rolling_couple(w: &Vector3<f64>, mag: f64, dw: f64) -> Vector3<f64> {
    let w2 = w.norm_squared();
    if w2 > 0.0 {
        let wn = w2.sqrt();
        let scale = if dw > wn { wn / dw } else { 1.0 };
        w * (-mag * scale / wn)
    } else {
        Vector3::zeros()
    }
}

/// Call `f(args)` as `f::<D, R, J>(args)` with the const parameters matching `$parts`
/// (a [`LawParts`](crate::dem::material::LawParts)); the body is monomorphised
/// eight times and the branch is taken once.
#[macro_export]
macro_rules! dispatch_parts {
    ($parts:expr, $f:ident($($arg:expr),* $(,)?)) => {{
        let p = $parts;
        match (p.damping, p.rolling, p.jkr) {
            (false, false, false) => $f::<false, false, false>($($arg),*),
            (false, false, true) => $f::<false, false, true>($($arg),*),
            (false, true, false) => $f::<false, true, false>($($arg),*),
            (false, true, true) => $f::<false, true, true>($($arg),*),
            (true, false, false) => $f::<true, false, false>($($arg),*),
            (true, false, true) => $f::<true, false, true>($($arg),*),
            (true, true, false) => $f::<true, true, false>($($arg),*),
            (true, true, true) => $f::<true, true, true>($($arg),*),
        }
    }};
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jkr_radius_solves_eq13() {
        let (r, c) = (0.005, 1e-4);
        for &d in &[-1e-7, 0.0, 1e-6, 1e-4] {
            let a = jkr_radius(d, r, c);
            let back = a * a / r - c * a.sqrt();
            assert!((back - d).abs() < 1e-12 + 1e-9 * d.abs(), "{d} {back}");
        }
    }
}
