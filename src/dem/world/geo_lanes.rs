//! The geometry stage's law: its contacts a batch at a time through the
//! batched law of [`crate::dem::lanes`], or one at a time through the scalar
//! law (JKR, or with the batches switched off), with the same records.

use super::geometry::GeoContact;
use crate::dem::contact::{interact, ContactData, History};
use crate::dem::lanes;
use crate::dem::material::PairCoeffs;
use crate::geom::SurfaceContact;
use nalgebra::Vector3;

/// A contact found by a query, waiting for the law: what its record needs
/// besides the law's results.
#[derive(Clone, Copy)]
pub(super) struct Pending {
    pub(super) s: u32,
    pub(super) g: u32,
    pub(super) sc: SurfaceContact,
    pub(super) lever: Vector3<f64>,
    pub(super) di: f64,
}

impl Pending {
    /// The record of this contact from the law's normal and tangential
    /// force, its rolling couple magnitude and the new history.
    #[inline(always)]
    fn record(&self, (f_n, f_t, roll): (f64, Vector3<f64>, f64), hist: History) -> GeoContact {
        let fnv = self.sc.normal * f_n;
        let torque = self.lever.cross(&(fnv + f_t));
        GeoContact {
            sphere: self.s,
            geometry: self.g,
            feature: self.sc.feature,
            point: self.sc.point,
            normal: self.sc.normal,
            overlap: self.sc.overlap,
            f_normal: fnv,
            f_tangential: f_t,
            torque,
            roll,
            hist,
        }
    }
}

/// One contact through the scalar law (JKR, or with the batches off).
#[inline(always)]
pub(super) fn scalar_contact<const D: bool, const R: bool, const J: bool>(
    pc: &PairCoeffs,
    c: &ContactData,
    mut h: History,
    rec: &Pending,
    dt: f64,
    recs: &mut Vec<GeoContact>,
) {
    if let Some(cf) = interact::<D, R, J>(pc, c, &mut h, dt) {
        // Eq. 11: the particle's couple acts against its own spin, whatever
        // the surface's; the wheel's is not applied.
        let roll = if R { cf.roll * rec.di } else { 0.0 };
        recs.push(rec.record((cf.f_n, cf.f_t, roll), h));
    }
}

/// Up to [`lanes::W`] contacts waiting for the batched law
/// ([`lanes::law`], operation for operation the scalar law's, so the
/// records are bitwise those of [`scalar_contact`]). Why: the law is a
/// chain of dependent square roots and divisions per contact; a few
/// contacts at once overlap their chains. Records come out in the order the
/// contacts were found.
#[derive(Default)]
pub(super) struct GeoLanes {
    inp: lanes::LawIn<f64, { lanes::W }>,
    rec: [Option<Pending>; lanes::W],
    n: usize,
}

impl GeoLanes {
    /// Add contact `c` (its history `h`, its record's rest `rec`); evaluate
    /// the batch when full.
    #[inline(always)]
    pub(super) fn push<const D: bool, const R: bool>(
        &mut self,
        law: (&PairCoeffs, &lanes::Damping, f64),
        c: &ContactData,
        h: &History,
        rec: Pending,
        recs: &mut Vec<GeoContact>,
    ) {
        let l = self.n;
        self.inp.n.set(l, &c.n);
        // A lane with no overlap gives no record (as the scalar law gives
        // none); 0 keeps its arithmetic finite.
        self.inp.delta[l] = c.delta.max(0.0);
        self.inp.r_star[l] = c.r_star;
        self.inp.m_star[l] = c.m_star;
        self.inp.v.set(l, &c.v_rel);
        self.inp.xi.set(l, &h.xi());
        self.rec[l] = (c.delta > 0.0).then_some(rec);
        self.n += 1;
        if self.n == lanes::W {
            self.flush::<D, R>(law, recs);
        }
    }

    /// Evaluate the waiting contacts and push their records.
    #[inline(always)]
    pub(super) fn flush<const D: bool, const R: bool>(
        &mut self,
        (pc, dmp, dt): (&PairCoeffs, &lanes::Damping, f64),
        recs: &mut Vec<GeoContact>,
    ) {
        if self.n == 0 {
            return;
        }
        // Unused lanes repeat lane 0 (finite inputs); their results are dropped.
        for l in self.n..lanes::W {
            self.inp.copy_lane(0, l);
        }
        let o = lanes::law::<f64, { lanes::W }, D>(&lanes::Coeffs::of(pc, dmp, dt), &self.inp);
        for l in 0..self.n {
            if let Some(rec) = &self.rec[l] {
                let mut h = History { touching: true, ..Default::default() };
                h.set_xi(&o.xi.get(l));
                // As the scalar law's μ_r·max(F_n, 0), times the arm.
                let roll = if R { pc.mu_r * o.f_lim[l] * rec.di } else { 0.0 };
                recs.push(rec.record((o.f_n[l], o.f_t.get(l), roll), h));
            }
        }
        self.n = 0;
    }
}
