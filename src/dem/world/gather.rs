//! The gather stage: each body sums its spheres' pair and geometry
//! contributions in a fixed order (and takes its closing half kick); the
//! per-geometry loads are summed serially.

use super::chunks::{for_grains, Disjoint, GRAIN};
use super::geometry::GeometryLoad;
use super::World;
use crate::dem::contact::rolling_couple;
use crate::dem::integrate;
use nalgebra::Vector3;

impl World {
    /// Sum each body's contributions in a fixed order, then (if `kick`) apply
    /// the closing half kick right away, while the body is in cache.
    pub(super) fn gather(&mut self, kick: bool) {
        let st = &mut self.st;
        let (dt, grav) = (st.dt, st.gravity);
        let templates = &st.templates;
        let p = &mut st.particles;
        let l = &st.list;
        let (sf, stq) = (&self.s_force, &self.s_torque);
        let out_j = &self.out_j;
        let (s_roll, out_roll) = (&self.s_roll, &self.out_roll);
        let roll_pp = st.pp.parts.rolling;
        let roll_pg = st.pg.parts.rolling;
        let geo = &st.geo;
        let gs = &st.geo_start;
        let (bf, bt) = (Disjoint::new(&mut p.body_force), Disjoint::new(&mut p.body_torque));
        let (act, ss, arm, tpl) = (&p.body_active, &p.sphere_start, &p.s_arm, &p.body_template);
        let body = Disjoint::new(&mut p.body);
        for_grains(p.body.len(), GRAIN, |a, b| {
            for k in a..b {
                if !act[k] {
                    continue;
                }
                let mut f = Vector3::zeros();
                let mut t = Vector3::zeros();
                // Σ μ_r F_n d of eq. 11 over the body's contacts.
                let mut roll = 0.0;
                for s in ss[k] as usize..ss[k + 1] as usize {
                    let (r0, r1) = (l.rev_start[s] as usize, l.rev_start[s + 1] as usize);
                    if roll_pp {
                        roll += s_roll[s];
                        for r in &out_roll[r0..r1] {
                            roll += r;
                        }
                    }
                    let mut fs = sf[s];
                    let mut ts = stq[s];
                    for o in &out_j[r0..r1] {
                        fs += o.f;
                        ts += o.t;
                    }
                    for c in &geo[gs[s] as usize..gs[s + 1] as usize] {
                        fs += c.f_normal + c.f_tangential;
                        ts += c.torque;
                        if roll_pg {
                            roll += c.roll;
                        }
                    }
                    f += fs;
                    t += ts + arm[s].cross(&fs);
                }
                let tpl_k = &templates[tpl[k] as usize];
                if roll > 0.0 {
                    // SAFETY: body k belongs to this chunk only.
                    let w = unsafe { body.at(k) }.omega;
                    t += rolling_couple(&w, roll, dt * roll / tpl_k.min_inertia());
                }
                unsafe {
                    *bf.at(k) = f;
                    *bt.at(k) = t;
                    if kick {
                        integrate::second_half(body.at(k), tpl_k, &f, &t, &grav, dt);
                    }
                }
            }
        });
        for l in &mut st.loads {
            *l = GeometryLoad::default();
        }
        // Each body's reference point once, not a (virtual) motion per contact.
        let refs: Vec<Vector3<f64>> = self.geometry.iter().map(|g| g.motion().reference).collect();
        for c in geo.iter() {
            st.loads[c.geometry as usize].add_contact(c, &refs[c.geometry as usize]);
        }
    }
}
