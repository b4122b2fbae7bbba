//! The particle–particle law of [`interact`](crate::dem::contact::interact)
//! (Hertz + damping + Mindlin with history + Coulomb + type-A rolling; not
//! JKR) evaluated for several contacts at once, in double or single
//! precision ([`Real`]).
//!
//! Why: one contact is a chain of dependent square roots and divisions, and
//! the core can keep only about one such chain in flight, so the scalar law is
//! bound by latency, not arithmetic. Written as straight-line operations over
//! fixed-size lane arrays without data-dependent branches, the compiler emits
//! packed instructions, and the chains of the lanes overlap.
//!
//! Every lane performs the same IEEE operations in the same order whatever
//! the other lanes hold, so a contact's result does not depend on which batch
//! it falls in. In double precision ([`W`] lanes) the operations are the
//! scalar law's, one for one (bitwise its results); `tests` checks both
//! precisions against the scalar law.

use crate::dem::contact::History;
use crate::dem::material::PairCoeffs;
use nalgebra::Vector3;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Contacts per batch in double precision. Why 8, two AVX2 registers per
/// quantity: a batch is one chain of dependent square roots and divisions,
/// and with four contacts the stage waited on that chain; eight spread it
/// over twice the contacts (the default scene's pair stage 6 % faster on one
/// thread, issue 10), sixteen spilled more than they overlapped (7 % slower
/// than eight).
pub const W: usize = 8;

/// Contacts per batch of the single-precision pair law: sixteen, again two
/// AVX2 registers per quantity. In a loop over prepared batches (issue 10,
/// 2026-12-18) the law took 15.2 ns per contact in double precision with
/// eight lanes, 11.9 in single with eight (one register: one chain again)
/// and 6.1 in single with sixteen.
pub const W32: usize = 16;

/// The lane arithmetic: `f64` or `f32`.
pub trait Real:
    Copy
    + Default
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The smallest positive normal value.
    const MIN_POS: Self;
    /// `x` rounded to this type (exact for `f64`).
    fn of(x: f64) -> Self;
    /// Widened to `f64` (exact).
    fn wide(self) -> f64;
    /// Square root (IEEE, correctly rounded).
    fn sqrt(self) -> Self;
    /// The larger (`f64::max` semantics).
    fn max(self, o: Self) -> Self;
    /// The smaller (`f64::min` semantics).
    fn min(self, o: Self) -> Self;
    /// 1 for true, 0 for false.
    fn flag(b: bool) -> Self;
}

macro_rules! real {
    ($t:ident) => {
        impl Real for $t {
            const MIN_POS: $t = $t::MIN_POSITIVE;
            #[inline(always)]
            fn of(x: f64) -> $t {
                x as $t
            }
            #[inline(always)]
            fn wide(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn sqrt(self) -> $t {
                $t::sqrt(self)
            }
            #[inline(always)]
            fn max(self, o: $t) -> $t {
                $t::max(self, o)
            }
            #[inline(always)]
            fn min(self, o: $t) -> $t {
                $t::min(self, o)
            }
            #[inline(always)]
            fn flag(b: bool) -> $t {
                b as u8 as $t
            }
        }
    };
}
real!(f64);
real!(f32);

#[inline(always)]
fn map<T: Copy + Default, const N: usize>(f: impl Fn(usize) -> T) -> [T; N] {
    let mut o = [T::default(); N];
    for (l, v) in o.iter_mut().enumerate() {
        *v = f(l);
    }
    o
}

/// Lanes `a` rounded to `T` (the identity for `f64`).
#[inline(always)]
fn narrow<T: Real, const N: usize>(a: &[f64; N]) -> [T; N] {
    map(|l| T::of(a[l]))
}

/// A lane vector: three lane arrays.
#[derive(Clone, Copy)]
pub struct V3<T, const N: usize> {
    /// x of each lane.
    pub x: [T; N],
    /// y of each lane.
    pub y: [T; N],
    /// z of each lane.
    pub z: [T; N],
}

impl<T: Real, const N: usize> Default for V3<T, N> {
    fn default() -> Self {
        V3 { x: [T::default(); N], y: [T::default(); N], z: [T::default(); N] }
    }
}

impl<T: Real, const N: usize> V3<T, N> {
    /// Lane `l` set to `v` (rounded to `T`).
    #[inline(always)]
    pub fn set(&mut self, l: usize, v: &Vector3<f64>) {
        self.x[l] = T::of(v.x);
        self.y[l] = T::of(v.y);
        self.z[l] = T::of(v.z);
    }
    /// Lane `from` copied to lane `to`.
    #[inline(always)]
    fn copy_lane(&mut self, from: usize, to: usize) {
        self.x[to] = self.x[from];
        self.y[to] = self.y[from];
        self.z[to] = self.z[from];
    }
    /// Lane `l` as a vector (widened).
    #[inline(always)]
    pub fn get(&self, l: usize) -> Vector3<f64> {
        Vector3::new(self.x[l].wide(), self.y[l].wide(), self.z[l].wide())
    }
    #[inline(always)]
    fn zip(&self, o: &Self, f: impl Fn(T, T) -> T) -> Self {
        V3 { x: map(|l| f(self.x[l], o.x[l])), y: map(|l| f(self.y[l], o.y[l])), z: map(|l| f(self.z[l], o.z[l])) }
    }
    #[inline(always)]
    fn add(&self, o: &Self) -> Self {
        self.zip(o, |a, b| a + b)
    }
    #[inline(always)]
    fn sub(&self, o: &Self) -> Self {
        self.zip(o, |a, b| a - b)
    }
    #[inline(always)]
    fn scale(&self, s: &[T; N]) -> Self {
        V3 { x: map(|l| self.x[l] * s[l]), y: map(|l| self.y[l] * s[l]), z: map(|l| self.z[l] * s[l]) }
    }
    #[inline(always)]
    fn neg(&self) -> Self {
        V3 { x: map(|l| -self.x[l]), y: map(|l| -self.y[l]), z: map(|l| -self.z[l]) }
    }
    // The same association as nalgebra's: (x·x' + y·y') + z·z'.
    #[inline(always)]
    fn dot(&self, o: &Self) -> [T; N] {
        map(|l| self.x[l] * o.x[l] + self.y[l] * o.y[l] + self.z[l] * o.z[l])
    }
    #[inline(always)]
    fn cross(&self, o: &Self) -> Self {
        V3 {
            x: map(|l| self.y[l] * o.z[l] - self.z[l] * o.y[l]),
            y: map(|l| self.z[l] * o.x[l] - self.x[l] * o.z[l]),
            z: map(|l| self.x[l] * o.y[l] - self.y[l] * o.x[l]),
        }
    }
    /// `m ? b : self` per lane, with m ∈ {0, 1} (exact for finite values).
    #[inline(always)]
    fn blend(&self, b: &Self, m: &[T; N]) -> Self {
        let one = T::of(1.0);
        V3 {
            x: map(|l| self.x[l] * (one - m[l]) + b.x[l] * m[l]),
            y: map(|l| self.y[l] * (one - m[l]) + b.y[l] * m[l]),
            z: map(|l| self.z[l] * (one - m[l]) + b.z[l] * m[l]),
        }
    }
}

impl<const N: usize> V3<f64, N> {
    /// Each lane rounded to `T`.
    #[inline(always)]
    fn narrow<T: Real>(&self) -> V3<T, N> {
        V3 { x: narrow(&self.x), y: narrow(&self.y), z: narrow(&self.z) }
    }
}

/// One batch of pair contacts as seen from sphere i (partner j). The centre
/// distance and the radii stay in double precision: the overlap is their
/// small difference (some 1e-5 m out of 2e-2), which single precision would
/// give to only about 1e-9 m.
#[derive(Clone, Copy)]
pub struct Batch<T, const N: usize> {
    /// x_i − x_j (minimum image).
    pub d: V3<f64, N>,
    /// Radii.
    pub ri: [f64; N],
    /// Partner radii.
    pub rj: [f64; N],
    /// 1/m_i + 1/m_j (> 0).
    pub inv_m: [T; N],
    /// Centre velocities.
    pub vi: V3<T, N>,
    /// Partner centre velocities.
    pub vj: V3<T, N>,
    /// Angular velocities.
    pub wi: V3<T, N>,
    /// Partner angular velocities.
    pub wj: V3<T, N>,
    /// Stored tangential displacement.
    pub xi: V3<T, N>,
    /// Sphere centre minus body centre of mass (rolling only).
    pub arm_i: V3<T, N>,
    /// The partner's.
    pub arm_j: V3<T, N>,
}

impl<T: Real, const N: usize> Default for Batch<T, N> {
    fn default() -> Self {
        let v = V3::default();
        Batch {
            d: V3::default(),
            ri: [0.0; N],
            rj: [0.0; N],
            inv_m: [T::default(); N],
            vi: v,
            vj: v,
            wi: v,
            wj: v,
            xi: v,
            arm_i: v,
            arm_j: v,
        }
    }
}

impl<T: Real, const N: usize> Batch<T, N> {
    /// Copy every input of lane `from` to lane `to`.
    #[inline(always)]
    pub fn copy_lane(&mut self, from: usize, to: usize) {
        self.d.copy_lane(from, to);
        for v in
            [&mut self.vi, &mut self.vj, &mut self.wi, &mut self.wj, &mut self.xi, &mut self.arm_i, &mut self.arm_j]
        {
            v.copy_lane(from, to);
        }
        for s in [&mut self.ri, &mut self.rj] {
            s[to] = s[from];
        }
        self.inv_m[to] = self.inv_m[from];
    }
}

/// Results of a batch.
#[derive(Clone, Copy)]
pub struct BatchOut<T, const N: usize> {
    /// Whether the lane is in contact (overlap > 0).
    pub touching: [bool; N],
    /// Overlap over the smaller radius (a packed division here instead of
    /// a scalar one per contact in the caller).
    pub ovl: [T; N],
    /// Force on i.
    pub f: V3<T, N>,
    /// Torque on i about its centre.
    pub ti: V3<T, N>,
    /// Torque on j about its centre.
    pub tj: V3<T, N>,
    /// Eq. 11's couple magnitude on i, μ_r F_n d_i (direction and guard per body).
    pub roll_i: [T; N],
    /// The same on j.
    pub roll_j: [T; N],
    /// New tangential displacement.
    pub xi: V3<T, N>,
}

/// The damping prefactors of eqs. 4 and 10, c_n = 2·sqrt(5/6)·β·sqrt(2E*)
/// and c_t = 2·sqrt(5/6)·β·sqrt(8G*): derived once per stage, not per batch
/// (two scalar square roots a batch, which the compiler could not hoist).
#[derive(Clone, Copy, Debug)]
pub struct Damping {
    c_n: f64,
    c_t: f64,
}

impl Damping {
    /// The prefactors of `p`, computed as the scalar law computes them.
    pub fn of(p: &PairCoeffs) -> Self {
        Damping { c_n: p.damp * (2.0 * p.e_star).sqrt(), c_t: p.damp * (8.0 * p.g_star).sqrt() }
    }
}

/// The coefficients the law reads, in its precision: made once per stage
/// from a [`PairCoeffs`], its [`Damping`] and the step.
#[derive(Clone, Copy, Debug)]
pub struct Coeffs<T> {
    e_star: T,
    g_star: T,
    mu_s: T,
    mu_r: T,
    c_n: T,
    c_t: T,
    dt: T,
}

impl<T: Real> Coeffs<T> {
    /// `p`'s coefficients with `dmp` (= [`Damping::of`] `p`) and step `dt`.
    pub fn of(p: &PairCoeffs, dmp: &Damping, dt: f64) -> Self {
        Coeffs {
            e_star: T::of(p.e_star),
            g_star: T::of(p.g_star),
            mu_s: T::of(p.mu_s),
            mu_r: T::of(p.mu_r),
            c_n: T::of(dmp.c_n),
            c_t: T::of(dmp.c_t),
            dt: T::of(dt),
        }
    }
}

/// Evaluate a batch (`DAMP`, `ROLL` as in [`interact`](crate::dem::contact::interact)).
#[inline(always)]
pub fn pair_batch<T: Real, const N: usize, const DAMP: bool, const ROLL: bool>(
    p: &Coeffs<T>,
    b: &Batch<T, N>,
) -> BatchOut<T, N> {
    // Distance, normal and overlap in double precision.
    let d2 = b.d.dot(&b.d);
    let dist: [f64; N] = map(|l| d2[l].sqrt());
    let inv: [f64; N] = map(|l| 1.0 / dist[l]);
    let n = b.d.scale(&inv).narrow::<T>();
    let sum64: [f64; N] = map(|l| b.ri[l] + b.rj[l]);
    let delta_raw: [f64; N] = map(|l| sum64[l] - dist[l]);
    // Rounding can leave a just-touching lane at δ ≤ 0: it is not in contact
    // (the scalar law returns no force there), and δ = 0 keeps its lane finite.
    let on: [T; N] = map(|l| T::flag(delta_raw[l] > 0.0));
    let delta: [T; N] = map(|l| T::of(delta_raw[l].max(0.0)));
    let (ri, rj, sum) = (narrow::<T, N>(&b.ri), narrow::<T, N>(&b.rj), narrow::<T, N>(&sum64));
    let half = T::of(0.5);
    let ai: [T; N] = map(|l| ri[l] - half * delta[l]);
    let aj: [T; N] = map(|l| rj[l] - half * delta[l]);
    let vi = b.vi.sub(&b.wi.cross(&n).scale(&ai));
    let vj = b.vj.add(&b.wj.cross(&n).scale(&aj));
    let v = vi.sub(&vj);
    let r_star: [T; N] = map(|l| ri[l] * rj[l] / sum[l]);
    let one = T::of(1.0);
    let m_star: [T; N] = map(|l| one / b.inv_m[l]);
    let c = LawIn { n, delta, r_star, m_star, v, xi: b.xi };
    let LawOut { f_n, f_t, xi, f_lim } = law::<T, N, DAMP>(p, &c);
    // --- torques (tangential lever, and type-A rolling, eq. 11) ---
    let f = n.scale(&f_n).add(&f_t);
    let nxf = n.cross(&f_t);
    let ti = nxf.neg().scale(&ai);
    let tj = nxf.neg().scale(&aj);
    let zero = [T::default(); N];
    let (mut roll_i, mut roll_j) = (zero, zero);
    if ROLL {
        let di_v = b.arm_i.sub(&n.scale(&ai));
        let dj_v = b.arm_j.add(&n.scale(&aj));
        let mag: [T; N] = map(|l| p.mu_r * f_lim[l]);
        roll_i = map(|l| mag[l] * di_v.dot(&di_v)[l].sqrt() * on[l]);
        roll_j = map(|l| mag[l] * dj_v.dot(&dj_v)[l].sqrt() * on[l]);
    }
    BatchOut {
        touching: map(|l| on[l] > T::default()),
        ovl: map(|l| delta[l] / ri[l].min(rj[l])),
        f: f.scale(&on),
        ti: ti.scale(&on),
        tj: tj.scale(&on),
        roll_i,
        roll_j,
        xi: xi.scale(&on),
    }
}

/// In place of [`pair_batch`], for timing the pair stage without its law
/// (`World::time_pair_stage`): every input is read and every output written,
/// by a few additions each, so what is left of the stage's time is its data
/// movement. Every lane counts as touching. Not physics.
#[inline(always)]
pub(crate) fn stand_in<T: Real, const N: usize>(b: &Batch<T, N>) -> BatchOut<T, N> {
    let n = b.d.narrow::<T>();
    let ri = narrow::<T, N>(&b.ri);
    BatchOut {
        touching: [true; N],
        ovl: map(|l| ri[l] + T::of(b.rj[l])),
        f: n.add(&b.vi),
        ti: b.wi.add(&b.arm_i),
        tj: b.wj.sub(&b.vj),
        roll_i: b.inv_m,
        roll_j: b.inv_m,
        xi: b.xi.add(&b.arm_j),
    }
}

/// The law's inputs for `N` contacts, as [`ContactData`](crate::dem::contact::ContactData)
/// holds them for one: unit normal (towards the sphere), overlap (≥ 0; a
/// lane at 0 gives finite values that the caller drops), effective radius
/// and mass, relative velocity at the contact, and the stored tangential
/// displacement.
#[derive(Clone, Copy)]
pub struct LawIn<T, const N: usize> {
    /// Unit normal.
    pub n: V3<T, N>,
    /// Overlap.
    pub delta: [T; N],
    /// Effective radius R*.
    pub r_star: [T; N],
    /// Effective mass m*.
    pub m_star: [T; N],
    /// Relative velocity at the contact point.
    pub v: V3<T, N>,
    /// Stored tangential displacement.
    pub xi: V3<T, N>,
}

impl<T: Real, const N: usize> Default for LawIn<T, N> {
    fn default() -> Self {
        let (v, z) = (V3::default(), [T::default(); N]);
        LawIn { n: v, delta: z, r_star: z, m_star: z, v, xi: v }
    }
}

impl<T: Real, const N: usize> LawIn<T, N> {
    /// Copy every input of lane `from` to lane `to`.
    #[inline(always)]
    pub fn copy_lane(&mut self, from: usize, to: usize) {
        for v in [&mut self.n, &mut self.v, &mut self.xi] {
            v.copy_lane(from, to);
        }
        for s in [&mut self.delta, &mut self.r_star, &mut self.m_star] {
            s[to] = s[from];
        }
    }
}

/// What the law gives for each lane of a [`LawIn`].
#[derive(Clone, Copy)]
pub struct LawOut<T, const N: usize> {
    /// Normal force magnitude (damping included).
    pub f_n: [T; N],
    /// Tangential force.
    pub f_t: V3<T, N>,
    /// New tangential displacement.
    pub xi: V3<T, N>,
    /// The normal force that limits friction and rolling, max(F_n, 0).
    pub f_lim: [T; N],
}

/// The normal and tangential law of [`interact`](crate::dem::contact::interact)
/// (no JKR) for `N` contacts; in double precision operation for operation
/// the scalar law's: the particle pairs ([`pair_batch`]) and the
/// particle–geometry contacts share it.
#[inline(always)]
pub fn law<T: Real, const N: usize, const DAMP: bool>(p: &Coeffs<T>, c: &LawIn<T, N>) -> LawOut<T, N> {
    let (n, delta, r_star, m_star, v) = (&c.n, &c.delta, &c.r_star, &c.m_star, &c.v);
    let zero = T::default();
    let one = T::of(1.0);
    // --- normal (eqs. 1, 4, 7) ---
    let sd: [T; N] = map(|l| (r_star[l] * delta[l]).sqrt());
    let four_thirds = T::of(4.0 / 3.0);
    let f_el: [T; N] = map(|l| four_thirds * p.e_star * sd[l] * delta[l]);
    let vn = v.dot(n);
    let vt = v.sub(&n.scale(&vn));
    let eight = T::of(8.0);
    let s_t: [T; N] = map(|l| eight * p.g_star * sd[l]);
    let mut f_n = f_el;
    let mut eta_t = [zero; N];
    if DAMP {
        let (c_n, c_t) = (p.c_n, p.c_t);
        let sm: [T; N] = map(|l| (sd[l] * m_star[l]).sqrt());
        f_n = map(|l| f_n[l] - c_n * sm[l] * vn[l]);
        eta_t = map(|l| c_t * sm[l]);
    }
    let f_lim: [T; N] = map(|l| f_n[l].max(zero));
    // --- tangential (eqs. 8-10): rotate into the tangent plane, keep length ---
    let mut xi = c.xi;
    let xn = xi.dot(n);
    let len2 = xi.dot(&xi);
    xi = xi.sub(&n.scale(&xn));
    let l2 = xi.dot(&xi);
    // len2/l2 is exactly 1 when xn = 0, and an empty history stays empty.
    // Every lane computes both sides and then selects: a branch per lane
    // kept the compiler from packing these lanes (scalar divisions and
    // square roots, one lane at a time). The selected value is the same.
    let k1: [T; N] = map(|l| (len2[l] / l2[l].max(T::MIN_POS)).sqrt());
    let keep: [T; N] = map(|l| if l2[l] > zero { k1[l] } else { one });
    xi = xi.scale(&keep);
    let dtl = [p.dt; N];
    xi = xi.add(&vt.scale(&dtl));
    let mut f_t = xi.scale(&s_t).neg();
    if DAMP {
        f_t = f_t.sub(&vt.scale(&eta_t));
    }
    let ft2 = f_t.dot(&f_t);
    let fmax: [T; N] = map(|l| p.mu_s * f_lim[l]);
    let slide: [T; N] = map(|l| T::flag(ft2[l] > fmax[l] * fmax[l]));
    let scale: [T; N] = map(|l| (fmax[l] / ft2[l].sqrt().max(T::MIN_POS)).min(one));
    let r_st: [T; N] = map(|l| one / s_t[l].max(T::MIN_POS));
    let inv_st: [T; N] = map(|l| if s_t[l] > zero { r_st[l] } else { zero });
    f_t = f_t.scale(&scale);
    let xi_slide = f_t.neg().scale(&inv_st);
    xi = xi.blend(&xi_slide, &slide);
    LawOut { f_n, f_t, xi, f_lim }
}

/// A history from lane `l` of a batch result.
#[inline(always)]
pub fn history<T: Real, const N: usize>(o: &BatchOut<T, N>, l: usize) -> History {
    let mut h = History { touching: o.touching[l], ..Default::default() };
    h.set_xi(&o.xi.get(l));
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::contact::{interact, pair_wrench, ContactData};
    use crate::dem::material::Material;
    use crate::test_rng::Lcg;

    /// Force on i, torques on i and j, rolling couples on i and j.
    type Scalar = (Vector3<f64>, Vector3<f64>, Vector3<f64>, f64, f64);

    /// The scalar law with the same kinematics as the pair stage builds them.
    fn scalar<T: Real, const N: usize, const D: bool, const R: bool>(
        pc: &PairCoeffs,
        b: &Batch<T, N>,
        l: usize,
        h: &mut History,
        dt: f64,
    ) -> Option<Scalar> {
        let d = b.d.get(l);
        let (ri, rj) = (b.ri[l], b.rj[l]);
        let dist = d.norm();
        let nrm = d * (1.0 / dist);
        let delta = ri + rj - dist;
        let (ai, aj) = (ri - 0.5 * delta, rj - 0.5 * delta);
        let vi = b.vi.get(l) - b.wi.get(l).cross(&nrm) * ai;
        let vj = b.vj.get(l) + b.wj.get(l).cross(&nrm) * aj;
        let di = (b.arm_i.get(l) - nrm * ai).norm();
        let dj = (b.arm_j.get(l) + nrm * aj).norm();
        let c =
            ContactData { n: nrm, delta, r_star: ri * rj / (ri + rj), m_star: 1.0 / b.inv_m[l].wide(), v_rel: vi - vj };
        interact::<D, R, false>(pc, &c, h, dt).map(|cf| {
            let (f, ti, tj) = pair_wrench(&nrm, &cf, (ai, aj));
            (f, ti, tj, cf.roll * di, cf.roll * dj)
        })
    }

    /// The batch in precision `T` against the scalar law, lane by lane;
    /// returns the largest difference of force, torques and history, each
    /// relative to its own size (torques to the force times the radius).
    fn check<T: Real, const N: usize, const D: bool, const R: bool>(pc: &PairCoeffs) -> f64 {
        let mut g = Lcg(7);
        let dt = 1e-5;
        let mut worst = 0.0f64;
        let (mut slid, mut stuck, mut apart) = (0, 0, 0);
        for _ in 0..4000 {
            let mut b = Batch::<T, N>::default();
            let mut hs = [History::default(); N];
            for l in 0..N {
                let (ri, rj) = (0.004 + 0.004 * (g.centered() + 0.5), 0.004 + 0.004 * (g.centered() + 0.5));
                // Mostly overlapping (up to 2 % of r), some just apart.
                let gap = (ri + rj) * (1.0 - 0.02 * (g.centered() + 0.45));
                b.d.set(l, &(g.centered_vec(1.0).normalize() * gap));
                b.ri[l] = ri;
                b.rj[l] = rj;
                b.inv_m[l] = T::of(
                    1.0 / (1e-3 * (g.centered() + 0.6))
                        + if g.centered() > 0.0 { 0.0 } else { 1.0 / (1e-3 * (g.centered() + 0.6)) },
                );
                b.vi.set(l, &g.centered_vec(0.2));
                b.vj.set(l, &g.centered_vec(0.2));
                b.wi.set(l, &g.centered_vec(30.0));
                b.wj.set(l, &g.centered_vec(30.0));
                // Stored displacements from none to well past the sliding limit.
                let len = 2e-5 * (g.centered() + 0.5);
                let xi = if g.centered() > 0.3 { Vector3::zeros() } else { g.centered_vec(len) };
                // As the list stores it: rounded to f32, widened for the law.
                hs[l] = History { touching: xi != Vector3::zeros(), ..Default::default() };
                hs[l].set_xi(&xi);
                b.xi.set(l, &hs[l].xi());
                b.arm_i.set(l, &g.centered_vec(0.004));
                b.arm_j.set(l, &g.centered_vec(0.004));
            }
            let o = pair_batch::<T, N, D, R>(&Coeffs::of(pc, &Damping::of(pc), dt), &b);
            for l in 0..N {
                let mut h = hs[l];
                match scalar::<T, N, D, R>(pc, &b, l, &mut h, dt) {
                    None => {
                        apart += 1;
                        assert!(!o.touching[l]);
                        assert_eq!(o.f.get(l), Vector3::zeros());
                    }
                    Some((f, ti, tj, ri_roll, rj_roll)) => {
                        assert!(o.touching[l]);
                        assert_eq!(history(&o, l).touching, h.touching);
                        // Each difference against the size of the terms it
                        // is made of (rounding the inputs to f32 errs by
                        // 6e-8 of each): the elastic force, and the damping
                        // and spring forces the input velocities and the
                        // old history can make (the net force of a contact
                        // can be far smaller than each); a torque by that
                        // force times the radius, a history by the force
                        // its spring makes.
                        let (ri, rj_) = (b.ri[l], b.rj[l]);
                        let delta = ri + rj_ - b.d.get(l).norm();
                        let sd = (ri * rj_ / (ri + rj_) * delta).sqrt();
                        let m_star = 1.0 / b.inv_m[l].wide();
                        let speed = b.vi.get(l).norm()
                            + b.vj.get(l).norm()
                            + b.wi.get(l).norm() * ri
                            + b.wj.get(l).norm() * rj_;
                        let s_t = 8.0 * pc.g_star * sd;
                        let dmp = Damping::of(pc);
                        let damp = if D { (dmp.c_n + dmp.c_t) * (sd * m_star).sqrt() * speed } else { 0.0 };
                        let fs = 4.0 / 3.0 * pc.e_star * sd * delta + damp + s_t * (b.xi.get(l).norm() + speed * dt);
                        let r = ri.max(rj_);
                        let rel = |a: Vector3<f64>, b: Vector3<f64>, size: f64| (a - b).norm() / size;
                        worst = worst.max(rel(o.f.get(l), f, fs));
                        worst = worst.max(rel(o.ti.get(l), ti, fs * r)).max(rel(o.tj.get(l), tj, fs * r));
                        let roll = |a: f64, b: f64| (a - b).abs() / (fs * r * pc.mu_r);
                        worst = worst.max(roll(o.roll_i[l].wide(), ri_roll)).max(roll(o.roll_j[l].wide(), rj_roll));
                        worst = worst.max(rel(history(&o, l).xi(), h.xi(), fs / s_t));
                        let ft = f - b.d.get(l).normalize() * f.dot(&b.d.get(l).normalize());
                        if (ft.norm() - pc.mu_s * f.dot(&b.d.get(l).normalize()).max(0.0)).abs() < 1e-9 * f.norm() {
                            slid += 1;
                        } else {
                            stuck += 1;
                        }
                    }
                }
            }
        }
        assert!(slid > 500 && stuck > 500 && apart > 100, "coverage: {slid} sliding, {stuck} sticking, {apart} apart");
        worst
    }

    #[test]
    fn batch_matches_the_scalar_law_in_every_lane() {
        // Double precision: the same operations in the same order, so
        // bitwise equal, not just close.
        let mat = Material::resolve("1311").unwrap();
        let (pp, pg) = (mat.pair_pp(), mat.pair_pg());
        assert_eq!(check::<f64, W, true, false>(&pp), 0.0);
        assert_eq!(check::<f64, W, true, true>(&pg), 0.0);
        assert_eq!(check::<f64, W, false, false>(&pp), 0.0);
        assert_eq!(check::<f64, W, false, true>(&pg), 0.0);
    }

    #[test]
    fn single_precision_batch_stays_within_rounding_of_the_scalar_law() {
        // issue 10: the law after the overlap in f32. Its some fifty
        // operations in a chain each round by at most 2^-24 ≈ 6e-8, so
        // force, torques and history lie within about 3e-6 of the double
        // law's; 1e-5 is that bound with room. The overlap itself comes
        // from double precision: an overlap from f32 positions would be off
        // by about 1e-9 m, 1e-4 of the smallest overlaps drawn here.
        let mat = Material::resolve("1311").unwrap();
        let (pp, pg) = (mat.pair_pp(), mat.pair_pg());
        for (w, what) in [
            (check::<f32, W32, true, false>(&pp), "damped"),
            (check::<f32, W32, true, true>(&pg), "damped, rolling"),
            (check::<f32, W32, false, false>(&pp), "undamped"),
            (check::<f32, W32, false, true>(&pg), "undamped, rolling"),
        ] {
            assert!(w < 1e-5, "{what}: single precision differs from the scalar law by {w:e}");
            assert!(w > 0.0, "{what}: bitwise equal in single precision?");
        }
    }
}
