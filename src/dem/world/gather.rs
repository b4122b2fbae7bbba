//! The gather stage: each body sums its spheres' pair and geometry
//! contributions in a fixed order (and takes its closing half kick); the
//! per-geometry loads are summed serially.

use super::chunks::{for_ranges, Disjoint};
use super::geometry::GeometryLoad;
use super::World;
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
        let geo = &st.geo;
        let gs = &st.geo_start;
        let (bf, bt) = (Disjoint::new(&mut p.body_force), Disjoint::new(&mut p.body_torque));
        let (act, ss, arm, tpl) = (&p.body_active, &p.sphere_start, &p.s_arm, &p.body_template);
        let body = Disjoint::new(&mut p.body);
        for_ranges(p.body.len(), |a, b| {
            for k in a..b {
                if !act[k] {
                    continue;
                }
                let mut f = Vector3::zeros();
                let mut t = Vector3::zeros();
                for s in ss[k] as usize..ss[k + 1] as usize {
                    let mut fs = sf[s];
                    let mut ts = stq[s];
                    for o in &out_j[l.rev_start[s] as usize..l.rev_start[s + 1] as usize] {
                        fs += o.f;
                        ts += o.t;
                    }
                    for c in &geo[gs[s] as usize..gs[s + 1] as usize] {
                        fs += c.f_normal + c.f_tangential;
                        ts += c.torque;
                    }
                    f += fs;
                    t += ts + arm[s].cross(&fs);
                }
                unsafe {
                    *bf.at(k) = f;
                    *bt.at(k) = t;
                    if kick {
                        integrate::second_half(body.at(k), &templates[tpl[k] as usize], &f, &t, &grav, dt);
                    }
                }
            }
        });
        for l in &mut st.loads {
            *l = GeometryLoad::default();
        }
        for c in geo.iter() {
            let m = self.geometry[c.geometry as usize].motion();
            st.loads[c.geometry as usize].add_contact(c, &m.reference);
        }
    }
}
