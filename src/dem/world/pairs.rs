//! The pair stage: one evaluation per listed pair; contacts without
//! cohesion go through the batched law of [`crate::dem::lanes`], JKR contacts
//! through the scalar law.

use super::chunks::{map_grains, Disjoint, GRAIN};
use crate::dem::contact::{interact, pair_wrench, ContactData, History};
use crate::dem::lanes;
use crate::dem::material::PairCoeffs;
use crate::dem::neighbor::{Domain, NeighborList};
use crate::dem::particles::Particles;
use nalgebra::Vector3;

/// Summary of the last pair stage, for [`World::stability`].
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct PairStats {
    pub(super) contacts: usize,
    pub(super) max_overlap_ratio: f64,
}

/// The partner's share (force and torque on the second sphere), stored in
/// reverse-list order so each sphere's gather reads it contiguously.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct PairOutJ {
    pub(super) f: Vector3<f64>,
    pub(super) t: Vector3<f64>,
}

#[allow(clippy::too_many_arguments)]
pub(super) fn pair_stage<const D: bool, const R: bool, const J: bool>(
    pc: &PairCoeffs,
    p: &Particles,
    dom: &Domain,
    list: &mut NeighborList,
    s_force: &mut [Vector3<f64>],
    s_torque: &mut [Vector3<f64>],
    (s_roll, out_roll): (&mut [f64], &mut [f64]),
    out_j: &mut [PairOutJ],
    dt: f64,
) -> PairStats {
    let n = p.n_spheres();
    let (rs, pi, pj, rp) = (&list.row_start, &list.pair_i, &list.pair_j, &list.rev_pos);
    let hist = Disjoint::new(&mut list.hist);
    let (fo, to) = (Disjoint::new(s_force), Disjoint::new(s_torque));
    let outj = Disjoint::new(out_j);
    // Eq. 11's couple magnitudes (only with rolling; empty otherwise): each
    // sphere's own in its slot, the partner's at the pair's reverse slot.
    let (ro, rj_out) = (Disjoint::new(s_roll), Disjoint::new(out_roll));
    // Chunks of rows (spheres): a row's pairs and its sphere's slot belong to
    // the chunk, and so does each pair's reverse slot (rev_pos is a permutation).
    let parts = map_grains(n, GRAIN, |a, b| {
        let mut st = PairStats::default();
        let (q0, q1) = (rs[a] as usize, rs[b] as usize);
        // Pass 1 selects the pairs in contact without a data-dependent branch;
        // pass 2 evaluates them, in pair order, several at a time.
        let mut sel = vec![0u32; q1 - q0];
        let mut m = 0;
        for q in q0..q1 {
            let (i, j) = (pi[q] as usize, pj[q] as usize);
            let mut d = p.s_pos[i] - p.s_pos[j];
            dom.min_image(&mut d);
            let sum = p.s_radius[i] + p.s_radius[j];
            // SAFETY: pair q belongs to this chunk only.
            let h = unsafe { hist.at(q) };
            let touch = d.norm_squared() < sum * sum || (J && h.touching);
            sel[m] = q as u32;
            m += touch as usize;
            if !touch && h.touching {
                // Just separated: clear the history and the partner's slot.
                *h = History::default();
                unsafe { *outj.at(rp[q] as usize) = PairOutJ::default() };
                if R {
                    unsafe { *rj_out.at(rp[q] as usize) = 0.0 };
                }
            }
        }
        for i in a..b {
            // SAFETY: sphere i belongs to this chunk only.
            unsafe {
                *fo.at(i) = Vector3::zeros();
                *to.at(i) = Vector3::zeros();
                if R {
                    *ro.at(i) = 0.0;
                }
            }
        }
        // Both frozen (until the next build drops the pair): nothing moves.
        let movable = |q: usize| p.s_inv_mass[pi[q] as usize] + p.s_inv_mass[pj[q] as usize] != 0.0;
        // The result of one contact, applied in pair order (so each sphere's
        // sum has the same order whatever the batching).
        let mut apply = |q: usize,
                         i: usize,
                         (f, ti, tj): (Vector3<f64>, Vector3<f64>, Vector3<f64>),
                         (ri, rj): (f64, f64),
                         ovl: f64| unsafe {
            *fo.at(i) += f;
            *to.at(i) += ti;
            *outj.at(rp[q] as usize) = PairOutJ { f: -f, t: tj };
            if R {
                *ro.at(i) += ri;
                *rj_out.at(rp[q] as usize) = rj;
            }
            st.contacts += 1;
            st.max_overlap_ratio = st.max_overlap_ratio.max(ovl);
        };
        if !J {
            let mut k = 0;
            while k < m {
                let mut bt = lanes::Batch::default();
                let mut qs = [0usize; lanes::W];
                let mut cnt = 0;
                while cnt < lanes::W && k < m {
                    let q = sel[k] as usize;
                    k += 1;
                    if !movable(q) {
                        continue;
                    }
                    let (i, j) = (pi[q] as usize, pj[q] as usize);
                    let mut d = p.s_pos[i] - p.s_pos[j];
                    dom.min_image(&mut d);
                    bt.d.set(cnt, &d);
                    bt.ri[cnt] = p.s_radius[i];
                    bt.rj[cnt] = p.s_radius[j];
                    bt.inv_m[cnt] = p.s_inv_mass[i] + p.s_inv_mass[j];
                    bt.vi.set(cnt, &p.s_vel[i]);
                    bt.vj.set(cnt, &p.s_vel[j]);
                    bt.wi.set(cnt, &p.s_omega[i]);
                    bt.wj.set(cnt, &p.s_omega[j]);
                    // SAFETY: as above.
                    bt.xi.set(cnt, &Vector3::from(unsafe { hist.at(q) }.xi));
                    if R {
                        bt.arm_i.set(cnt, &p.s_arm[i]);
                        bt.arm_j.set(cnt, &p.s_arm[j]);
                    }
                    qs[cnt] = q;
                    cnt += 1;
                }
                if cnt == 0 {
                    break;
                }
                // Unused lanes repeat lane 0 (finite inputs); their results are dropped.
                for l in cnt..lanes::W {
                    bt.copy_lane(0, l);
                }
                let o = lanes::pair_batch::<D, R>(pc, &bt, dt);
                for (l, &q) in qs.iter().enumerate().take(cnt) {
                    // SAFETY: as above.
                    let h = unsafe { hist.at(q) };
                    *h = lanes::history(&o, l);
                    let i = pi[q] as usize;
                    if o.touching[l] {
                        let ovl = o.delta[l] / bt.ri[l].min(bt.rj[l]);
                        apply(q, i, (o.f.get(l), o.ti.get(l), o.tj.get(l)), (o.roll_i[l], o.roll_j[l]), ovl);
                    } else {
                        unsafe { *outj.at(rp[q] as usize) = PairOutJ::default() };
                        if R {
                            unsafe { *rj_out.at(rp[q] as usize) = 0.0 };
                        }
                    }
                }
            }
        } else {
            for &q in &sel[..m] {
                let q = q as usize;
                if !movable(q) {
                    continue;
                }
                // SAFETY: as above.
                let h = unsafe { hist.at(q) };
                let (i, j) = (pi[q] as usize, pj[q] as usize);
                let mut d = p.s_pos[i] - p.s_pos[j];
                dom.min_image(&mut d);
                let (ri, rj) = (p.s_radius[i], p.s_radius[j]);
                let sum = ri + rj;
                let dist = d.norm_squared().sqrt();
                let nrm = d * (1.0 / dist);
                let delta = sum - dist;
                let (ai, aj) = (ri - 0.5 * delta, rj - 0.5 * delta);
                let vi = p.s_vel[i] - p.s_omega[i].cross(&nrm) * ai;
                let vj = p.s_vel[j] + p.s_omega[j].cross(&nrm) * aj;
                let (mut di, mut dj) = (0.0, 0.0);
                if R {
                    di = (p.s_arm[i] - nrm * ai).norm();
                    dj = (p.s_arm[j] + nrm * aj).norm();
                }
                let c = ContactData {
                    n: nrm,
                    delta,
                    r_star: ri * rj / sum,
                    m_star: 1.0 / (p.s_inv_mass[i] + p.s_inv_mass[j]),
                    v_rel: vi - vj,
                };
                match interact::<D, R, J>(pc, &c, h, dt) {
                    None => unsafe {
                        *outj.at(rp[q] as usize) = PairOutJ::default();
                        if R {
                            *rj_out.at(rp[q] as usize) = 0.0;
                        }
                    },
                    Some(cf) => {
                        let w = pair_wrench(&nrm, &cf, (ai, aj));
                        apply(q, i, w, (cf.roll * di, cf.roll * dj), delta / ri.min(rj));
                    }
                }
            }
        }
        st
    });
    parts.into_iter().fold(PairStats::default(), |a, b| PairStats {
        contacts: a.contacts + b.contacts,
        max_overlap_ratio: a.max_overlap_ratio.max(b.max_overlap_ratio),
    })
}
