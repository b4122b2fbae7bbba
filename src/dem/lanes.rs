//! The particle–particle law of [`interact`](crate::dem::contact::interact)
//! (Hertz + damping + Mindlin with history + Coulomb + type-A rolling; not
//! JKR) evaluated for [`W`] contacts at once.
//!
//! Why: one contact is a chain of dependent square roots and divisions, and
//! the core can keep only about one such chain in flight, so the scalar law is
//! bound by latency, not arithmetic. Written as straight-line operations over
//! fixed-size lane arrays without data-dependent branches, the compiler emits
//! packed instructions (two f64 per SSE2 register on any x86-64), and the
//! chains of `W` contacts overlap.
//!
//! Every lane performs the same IEEE operations in the same order whatever
//! the other lanes hold, so a contact's result does not depend on which batch
//! it falls in; `tests` checks the kernel against the scalar law.

use crate::dem::contact::History;
use crate::dem::material::PairCoeffs;
use nalgebra::Vector3;

/// Contacts per batch. Why 8, two AVX2 registers per quantity: a batch is
/// one chain of dependent square roots and divisions, and with four
/// contacts the stage waited on that chain; eight spread it over twice the
/// contacts (the default scene's pair stage 6 % faster on one thread, issue
/// 10), sixteen spilled more than they overlapped (7 % slower than eight).
pub const W: usize = 8;

type L = [f64; W];

/// A lane vector: three lane arrays.
#[derive(Clone, Copy, Default)]
pub struct V3 {
    /// x of each lane.
    pub x: L,
    /// y of each lane.
    pub y: L,
    /// z of each lane.
    pub z: L,
}

#[inline(always)]
fn map(f: impl Fn(usize) -> f64) -> L {
    let mut o = [0.0; W];
    for (l, v) in o.iter_mut().enumerate() {
        *v = f(l);
    }
    o
}

impl V3 {
    /// Lane `l` set to `v`.
    #[inline(always)]
    pub fn set(&mut self, l: usize, v: &Vector3<f64>) {
        self.x[l] = v.x;
        self.y[l] = v.y;
        self.z[l] = v.z;
    }
    /// Lane `from` copied to lane `to`.
    #[inline(always)]
    fn copy_lane(&mut self, from: usize, to: usize) {
        self.x[to] = self.x[from];
        self.y[to] = self.y[from];
        self.z[to] = self.z[from];
    }
    /// Lane `l` as a vector.
    #[inline(always)]
    pub fn get(&self, l: usize) -> Vector3<f64> {
        Vector3::new(self.x[l], self.y[l], self.z[l])
    }
    #[inline(always)]
    fn zip(&self, o: &V3, f: impl Fn(f64, f64) -> f64) -> V3 {
        V3 { x: map(|l| f(self.x[l], o.x[l])), y: map(|l| f(self.y[l], o.y[l])), z: map(|l| f(self.z[l], o.z[l])) }
    }
    #[inline(always)]
    fn add(&self, o: &V3) -> V3 {
        self.zip(o, |a, b| a + b)
    }
    #[inline(always)]
    fn sub(&self, o: &V3) -> V3 {
        self.zip(o, |a, b| a - b)
    }
    #[inline(always)]
    fn scale(&self, s: &L) -> V3 {
        V3 { x: map(|l| self.x[l] * s[l]), y: map(|l| self.y[l] * s[l]), z: map(|l| self.z[l] * s[l]) }
    }
    #[inline(always)]
    fn neg(&self) -> V3 {
        V3 { x: map(|l| -self.x[l]), y: map(|l| -self.y[l]), z: map(|l| -self.z[l]) }
    }
    // The same association as nalgebra's: (x·x' + y·y') + z·z'.
    #[inline(always)]
    fn dot(&self, o: &V3) -> L {
        map(|l| self.x[l] * o.x[l] + self.y[l] * o.y[l] + self.z[l] * o.z[l])
    }
    #[inline(always)]
    fn cross(&self, o: &V3) -> V3 {
        V3 {
            x: map(|l| self.y[l] * o.z[l] - self.z[l] * o.y[l]),
            y: map(|l| self.z[l] * o.x[l] - self.x[l] * o.z[l]),
            z: map(|l| self.x[l] * o.y[l] - self.y[l] * o.x[l]),
        }
    }
    /// `m ? b : self` per lane, with m ∈ {0, 1} (exact for finite values).
    #[inline(always)]
    fn blend(&self, b: &V3, m: &L) -> V3 {
        V3 {
            x: map(|l| self.x[l] * (1.0 - m[l]) + b.x[l] * m[l]),
            y: map(|l| self.y[l] * (1.0 - m[l]) + b.y[l] * m[l]),
            z: map(|l| self.z[l] * (1.0 - m[l]) + b.z[l] * m[l]),
        }
    }
}

/// One batch of pair contacts as seen from sphere i (partner j).
#[derive(Clone, Copy, Default)]
pub struct Batch {
    /// x_i − x_j (minimum image).
    pub d: V3,
    /// Radii.
    pub ri: L,
    /// Partner radii.
    pub rj: L,
    /// 1/m_i + 1/m_j (> 0).
    pub inv_m: L,
    /// Centre velocities.
    pub vi: V3,
    /// Partner centre velocities.
    pub vj: V3,
    /// Angular velocities.
    pub wi: V3,
    /// Partner angular velocities.
    pub wj: V3,
    /// Stored tangential displacement.
    pub xi: V3,
    /// Sphere centre minus body centre of mass (rolling only).
    pub arm_i: V3,
    /// The partner's.
    pub arm_j: V3,
}

impl Batch {
    /// Copy every input of lane `from` to lane `to`.
    #[inline(always)]
    pub fn copy_lane(&mut self, from: usize, to: usize) {
        for v in [
            &mut self.d,
            &mut self.vi,
            &mut self.vj,
            &mut self.wi,
            &mut self.wj,
            &mut self.xi,
            &mut self.arm_i,
            &mut self.arm_j,
        ] {
            v.copy_lane(from, to);
        }
        for s in [&mut self.ri, &mut self.rj, &mut self.inv_m] {
            s[to] = s[from];
        }
    }
}

/// Results of a batch.
#[derive(Clone, Copy, Default)]
pub struct BatchOut {
    /// Whether the lane is in contact (overlap > 0).
    pub touching: [bool; W],
    /// Overlap over the smaller radius (a packed division here instead of
    /// a scalar one per contact in the caller).
    pub ovl: L,
    /// Force on i.
    pub f: V3,
    /// Torque on i about its centre.
    pub ti: V3,
    /// Torque on j about its centre.
    pub tj: V3,
    /// Eq. 11's couple magnitude on i, μ_r F_n d_i (direction and guard per body).
    pub roll_i: L,
    /// The same on j.
    pub roll_j: L,
    /// New tangential displacement.
    pub xi: V3,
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

/// Evaluate a batch (`DAMP`, `ROLL` as in [`interact`](crate::dem::contact::interact));
/// `dmp` is [`Damping::of`] `p`.
#[inline(always)]
pub fn pair_batch<const DAMP: bool, const ROLL: bool>(p: &PairCoeffs, dmp: &Damping, b: &Batch, dt: f64) -> BatchOut {
    let d2 = b.d.dot(&b.d);
    let dist = map(|l| d2[l].sqrt());
    let inv = map(|l| 1.0 / dist[l]);
    let n = b.d.scale(&inv);
    let sum = map(|l| b.ri[l] + b.rj[l]);
    let delta_raw = map(|l| sum[l] - dist[l]);
    // Rounding can leave a just-touching lane at δ ≤ 0: it is not in contact
    // (the scalar law returns no force there), and δ = 0 keeps its lane finite.
    let on = map(|l| (delta_raw[l] > 0.0) as u8 as f64);
    let delta = map(|l| delta_raw[l].max(0.0));
    let ai = map(|l| b.ri[l] - 0.5 * delta[l]);
    let aj = map(|l| b.rj[l] - 0.5 * delta[l]);
    let vi = b.vi.sub(&b.wi.cross(&n).scale(&ai));
    let vj = b.vj.add(&b.wj.cross(&n).scale(&aj));
    let v = vi.sub(&vj);
    let r_star = map(|l| b.ri[l] * b.rj[l] / sum[l]);
    let m_star = map(|l| 1.0 / b.inv_m[l]);
    let c = LawIn { n, delta, r_star, m_star, v, xi: b.xi };
    let LawOut { f_n, f_t, xi, f_lim } = law::<DAMP>(p, dmp, &c, dt);
    // --- torques (tangential lever, and type-A rolling, eq. 11) ---
    let f = n.scale(&f_n).add(&f_t);
    let nxf = n.cross(&f_t);
    let ti = nxf.neg().scale(&ai);
    let tj = nxf.neg().scale(&aj);
    let (mut roll_i, mut roll_j) = ([0.0; W], [0.0; W]);
    if ROLL {
        let di_v = b.arm_i.sub(&n.scale(&ai));
        let dj_v = b.arm_j.add(&n.scale(&aj));
        let mag = map(|l| p.mu_r * f_lim[l]);
        roll_i = map(|l| mag[l] * di_v.dot(&di_v)[l].sqrt() * on[l]);
        roll_j = map(|l| mag[l] * dj_v.dot(&dj_v)[l].sqrt() * on[l]);
    }
    let mut out = BatchOut {
        ovl: map(|l| delta[l] / b.ri[l].min(b.rj[l])),
        f: f.scale(&on),
        ti: ti.scale(&on),
        tj: tj.scale(&on),
        roll_i,
        roll_j,
        xi: xi.scale(&on),
        ..Default::default()
    };
    for l in 0..W {
        out.touching[l] = on[l] > 0.0;
    }
    out
}

/// The law's inputs for [`W`] contacts, as [`ContactData`](crate::dem::contact::ContactData)
/// holds them for one: unit normal (towards the sphere), overlap (≥ 0; a
/// lane at 0 gives finite values that the caller drops), effective radius
/// and mass, relative velocity at the contact, and the stored tangential
/// displacement.
#[derive(Clone, Copy, Default)]
pub struct LawIn {
    /// Unit normal.
    pub n: V3,
    /// Overlap.
    pub delta: L,
    /// Effective radius R*.
    pub r_star: L,
    /// Effective mass m*.
    pub m_star: L,
    /// Relative velocity at the contact point.
    pub v: V3,
    /// Stored tangential displacement.
    pub xi: V3,
}

impl LawIn {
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
#[derive(Clone, Copy, Default)]
pub struct LawOut {
    /// Normal force magnitude (damping included).
    pub f_n: L,
    /// Tangential force.
    pub f_t: V3,
    /// New tangential displacement.
    pub xi: V3,
    /// The normal force that limits friction and rolling, max(F_n, 0).
    pub f_lim: L,
}

/// The normal and tangential law of [`interact`](crate::dem::contact::interact)
/// (no JKR) for [`W`] contacts, operation for operation the scalar law's: the
/// particle pairs ([`pair_batch`]) and the particle–geometry contacts share it.
#[inline(always)]
pub fn law<const DAMP: bool>(p: &PairCoeffs, dmp: &Damping, c: &LawIn, dt: f64) -> LawOut {
    let (n, delta, r_star, m_star, v) = (&c.n, &c.delta, &c.r_star, &c.m_star, &c.v);
    // --- normal (eqs. 1, 4, 7) ---
    let sd = map(|l| (r_star[l] * delta[l]).sqrt());
    let f_el = map(|l| 4.0 / 3.0 * p.e_star * sd[l] * delta[l]);
    let vn = v.dot(n);
    let vt = v.sub(&n.scale(&vn));
    let s_t = map(|l| 8.0 * p.g_star * sd[l]);
    let mut f_n = f_el;
    let mut eta_t = [0.0; W];
    if DAMP {
        let (c_n, c_t) = (dmp.c_n, dmp.c_t);
        let sm = map(|l| (sd[l] * m_star[l]).sqrt());
        f_n = map(|l| f_n[l] - c_n * sm[l] * vn[l]);
        eta_t = map(|l| c_t * sm[l]);
    }
    let f_lim = map(|l| f_n[l].max(0.0));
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
    let k1 = map(|l| (len2[l] / l2[l].max(f64::MIN_POSITIVE)).sqrt());
    let keep = map(|l| if l2[l] > 0.0 { k1[l] } else { 1.0 });
    xi = xi.scale(&keep);
    let dtl = [dt; W];
    xi = xi.add(&vt.scale(&dtl));
    let mut f_t = xi.scale(&s_t).neg();
    if DAMP {
        f_t = f_t.sub(&vt.scale(&eta_t));
    }
    let ft2 = f_t.dot(&f_t);
    let fmax = map(|l| p.mu_s * f_lim[l]);
    let slide = map(|l| (ft2[l] > fmax[l] * fmax[l]) as u8 as f64);
    let scale = map(|l| (fmax[l] / ft2[l].sqrt().max(f64::MIN_POSITIVE)).min(1.0));
    let r_st = map(|l| 1.0 / s_t[l].max(f64::MIN_POSITIVE));
    let inv_st = map(|l| if s_t[l] > 0.0 { r_st[l] } else { 0.0 });
    f_t = f_t.scale(&scale);
    let xi_slide = f_t.neg().scale(&inv_st);
    xi = xi.blend(&xi_slide, &slide);
    LawOut { f_n, f_t, xi, f_lim }
}

/// A history from lane `l` of a batch result.
#[inline(always)]
pub fn history(o: &BatchOut, l: usize) -> History {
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
    fn scalar<const D: bool, const R: bool>(
        pc: &PairCoeffs,
        b: &Batch,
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
        let c = ContactData { n: nrm, delta, r_star: ri * rj / (ri + rj), m_star: 1.0 / b.inv_m[l], v_rel: vi - vj };
        interact::<D, R, false>(pc, &c, h, dt).map(|cf| {
            let (f, ti, tj) = pair_wrench(&nrm, &cf, (ai, aj));
            (f, ti, tj, cf.roll * di, cf.roll * dj)
        })
    }

    fn check<const D: bool, const R: bool>(pc: &PairCoeffs) {
        let mut g = Lcg(7);
        let dt = 1e-5;
        let mut worst = 0.0f64;
        let (mut slid, mut stuck, mut apart) = (0, 0, 0);
        for _ in 0..4000 {
            let mut b = Batch::default();
            let mut hs = [History::default(); W];
            for l in 0..W {
                let (ri, rj) = (0.004 + 0.004 * (g.centered() + 0.5), 0.004 + 0.004 * (g.centered() + 0.5));
                // Mostly overlapping (up to 2 % of r), some just apart.
                let gap = (ri + rj) * (1.0 - 0.02 * (g.centered() + 0.45));
                b.d.set(l, &(g.centered_vec(1.0).normalize() * gap));
                b.ri[l] = ri;
                b.rj[l] = rj;
                b.inv_m[l] = 1.0 / (1e-3 * (g.centered() + 0.6))
                    + if g.centered() > 0.0 { 0.0 } else { 1.0 / (1e-3 * (g.centered() + 0.6)) };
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
            let o = pair_batch::<D, R>(pc, &Damping::of(pc), &b, dt);
            for l in 0..W {
                let mut h = hs[l];
                match scalar::<D, R>(pc, &b, l, &mut h, dt) {
                    None => {
                        apart += 1;
                        assert!(!o.touching[l]);
                        assert_eq!(o.f.get(l), Vector3::zeros());
                    }
                    Some((f, ti, tj, ri, rj)) => {
                        assert!(o.touching[l]);
                        assert!(o.roll_i[l] == ri && o.roll_j[l] == rj, "rolling couples differ");
                        assert_eq!(history(&o, l), h, "stored histories differ");
                        let xi_s = h.xi();
                        let rel = |a: Vector3<f64>, b: Vector3<f64>| (a - b).norm() / b.norm().max(1e-300);
                        worst = worst.max(rel(o.f.get(l), f)).max(rel(o.ti.get(l), ti)).max(rel(o.tj.get(l), tj));
                        worst = worst.max(rel(history(&o, l).xi(), xi_s));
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
        // Same operations in the same order: bitwise equal, not just close.
        assert!(worst == 0.0, "batch differs from the scalar law by {worst:e}");
    }

    #[test]
    fn batch_matches_the_scalar_law_in_every_lane() {
        let mat = Material::resolve("1311").unwrap();
        let pc = mat.pair_pp();
        check::<true, false>(&pc);
        check::<true, true>(&mat.pair_pg());
        check::<false, false>(&pc);
        check::<false, true>(&mat.pair_pg());
    }
}
