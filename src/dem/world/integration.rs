//! The integration stage's first half (kick, drift, rotation, sphere
//! placement) and the sphere update from body poses; the closing half kick
//! runs inside the gather (see [`super::gather`]).

use super::chunks::{for_grains, map_grains, Disjoint, GRAIN};
use super::World;
use crate::dem::integrate;
use nalgebra::{UnitQuaternion, Vector3};

impl World {
    /// Half kick, drift and rotation of each active body, then its spheres'
    /// positions and velocities (a body's spheres are contiguous, so one pass).
    /// Returns whether any sphere moved more than skin/2 since the last list
    /// build: checked here, while the new position is in a register, instead
    /// of in a separate pass over all spheres.
    pub(super) fn first_half(&mut self) -> bool {
        let st = &mut self.st;
        let (dt, g) = (st.dt, st.gravity);
        let p = &mut st.particles;
        let templates = &st.templates;
        let dom = st.domain;
        let body = Disjoint::new(&mut p.body);
        let (tpl, act, f, tq, ss) = (&p.body_template, &p.body_active, &p.body_force, &p.body_torque, &p.sphere_start);
        let (pos, vel, om, arm) = (
            Disjoint::new(&mut p.s_pos),
            Disjoint::new(&mut p.s_vel),
            Disjoint::new(&mut p.s_omega),
            Disjoint::new(&mut p.s_arm),
        );
        let loc = &p.s_local;
        // 1/I per template, not per body and step (three divisions saved per
        // clump; the same divisions, so bitwise the same).
        let inv_i: Vec<[f64; 3]> =
            templates.iter().map(|t| [1.0 / t.inertia.x, 1.0 / t.inertia.y, 1.0 / t.inertia.z]).collect();
        let inv_i = &inv_i;
        let ref_pos = &st.list.ref_pos;
        let check = st.list.valid && ref_pos.len() == p.s_pos.len();
        let lim2 = 0.25 * st.list.skin * st.list.skin;
        let far = |x: &Vector3<f64>, s: usize| {
            let mut d = x - ref_pos[s];
            dom.min_image(&mut d);
            d.norm_squared() > lim2
        };
        let moved = map_grains(p.body.len(), GRAIN, |a, b| {
            let mut moved = false;
            // Spheres of a body from its (new) pose.
            let place = |k: usize, moved: &mut bool| unsafe {
                let kin = body.at(k);
                for s in ss[k] as usize..ss[k + 1] as usize {
                    let r = kin.orient.transform_vector(&loc[s]);
                    let x = kin.pos + r;
                    *pos.at(s) = x;
                    *vel.at(s) = kin.vel + kin.omega.cross(&r);
                    *arm.at(s) = r;
                    *om.at(s) = kin.omega;
                    *moved |= check && far(&x, s);
                }
            };
            // Clumps wait for a full batch of free rotations (independent
            // chains of divisions, evaluated together); their spheres follow.
            let mut pend = [0usize; integrate::ROT_W];
            let mut np = 0;
            let rotate = |pend: &[usize; integrate::ROT_W], np: usize, moved: &mut bool| unsafe {
                let mut rb = integrate::RotBatch::default();
                let mut l = [[0.0; 3]; integrate::ROT_W];
                for lane in 0..integrate::ROT_W {
                    // Unused lanes repeat the first body; their results are dropped.
                    let k = pend[if lane < np { lane } else { 0 }];
                    let kin = body.at(k);
                    let q = kin.orient.quaternion();
                    rb.q[lane] = [q.w, q.i, q.j, q.k];
                    rb.inv_i[lane] = inv_i[tpl[k] as usize];
                    l[lane] = [kin.angmom.x, kin.angmom.y, kin.angmom.z];
                }
                let w = integrate::rotate_free_batch::<{ integrate::ROT_W }>(&mut rb, &l, dt);
                for lane in 0..np {
                    let kin = body.at(pend[lane]);
                    let [qw, qx, qy, qz] = rb.q[lane];
                    kin.orient = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(qw, qx, qy, qz));
                    kin.omega = Vector3::new(w[lane][0], w[lane][1], w[lane][2]);
                    place(pend[lane], moved);
                }
            };
            for k in a..b {
                if !act[k] {
                    continue;
                }
                // SAFETY: body k and its spheres are written only by this chunk.
                unsafe {
                    let kin = body.at(k);
                    let t = &templates[tpl[k] as usize];
                    integrate::kick_drift(kin, t, &f[k], &tq[k], &g, dt);
                    dom.wrap(&mut kin.pos);
                    let s0 = ss[k] as usize;
                    if t.is_single() {
                        kin.omega = kin.angmom / t.inertia.x;
                        *pos.at(s0) = kin.pos;
                        *vel.at(s0) = kin.vel;
                        *om.at(s0) = kin.omega;
                        moved |= check && far(&kin.pos, s0);
                    } else {
                        pend[np] = k;
                        np += 1;
                        if np == integrate::ROT_W {
                            rotate(&pend, np, &mut moved);
                            np = 0;
                        }
                    }
                }
            }
            if np > 0 {
                rotate(&pend, np, &mut moved);
            }
            moved
        });
        !check || moved.into_iter().any(|m| m)
    }

    pub(super) fn update_spheres(&mut self) {
        let p = &mut self.st.particles;
        let n = p.n_spheres();
        let (pos, vel, om, arm) = (
            Disjoint::new(&mut p.s_pos),
            Disjoint::new(&mut p.s_vel),
            Disjoint::new(&mut p.s_omega),
            Disjoint::new(&mut p.s_arm),
        );
        let (sb, loc, act, body) = (&p.s_body, &p.s_local, &p.s_active, &p.body);
        for_grains(n, GRAIN, |a, b| {
            for s in a..b {
                if !act[s] {
                    continue;
                }
                let k = &body[sb[s] as usize];
                let l = loc[s];
                // SAFETY: sphere s is written only by the chunk holding s.
                unsafe {
                    if l == Vector3::zeros() {
                        *pos.at(s) = k.pos;
                        *vel.at(s) = k.vel;
                        *arm.at(s) = l;
                    } else {
                        let r = k.orient.transform_vector(&l);
                        *pos.at(s) = k.pos + r;
                        *vel.at(s) = k.vel + k.omega.cross(&r);
                        *arm.at(s) = r;
                    }
                    *om.at(s) = k.omega;
                }
            }
        });
    }
}
