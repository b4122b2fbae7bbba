//! The integration stage's first half (kick, drift, rotation, sphere
//! placement) and the sphere update from body poses; the closing half kick
//! runs inside the gather (see [`super::gather`]).

use super::chunks::{for_grains, wide_available, Disjoint, GRAIN};
use super::live::map_live;
use super::World;
use crate::dem::clump::ClumpTemplate;
use crate::dem::integrate;
use crate::dem::neighbor::Domain;
use crate::dem::particles::BodyKin;
use nalgebra::{UnitQuaternion, Vector3};

impl World {
    /// Half kick, drift and rotation of each active body, then its spheres'
    /// positions and velocities, in chunks ([`FirstHalf::rows`]). Returns
    /// whether any sphere moved more than skin/2 since the last list build.
    pub(super) fn first_half(&mut self) -> bool {
        let live = self.live.bodies.as_deref();
        let st = &mut self.st;
        let p = &mut st.particles;
        // 1/I per template, not per body and step (three divisions saved per
        // clump; the same divisions, so bitwise the same).
        let inv_i: Vec<[f64; 3]> =
            st.templates.iter().map(|t| [1.0 / t.inertia.x, 1.0 / t.inertia.y, 1.0 / t.inertia.z]).collect();
        let check = st.list.valid && st.list.ref_pos.len() == p.s_pos.len();
        let cx = FirstHalf {
            dt: st.dt,
            g: st.gravity,
            dom: st.domain,
            templates: &st.templates,
            inv_i: &inv_i,
            body: Disjoint::new(&mut p.body),
            tpl: &p.body_template,
            act: &p.body_active,
            f: &p.body_force,
            tq: &p.body_torque,
            ss: &p.sphere_start,
            pos: Disjoint::new(&mut p.s_pos),
            vel: Disjoint::new(&mut p.s_vel),
            om: Disjoint::new(&mut p.s_omega),
            arm: Disjoint::new(&mut p.s_arm),
            loc: &p.s_local,
            ref_pos: &st.list.ref_pos,
            check,
            lim2: 0.25 * st.list.skin * st.list.skin,
        };
        let wide = self.wide && wide_available();
        let moved = map_live("integrate/bodies", live, p.body.len(), |a, b| {
            // SAFETY: the chunks are disjoint, and `rows_wide` runs only
            // where the CPU has its features (checked above).
            unsafe {
                if wide {
                    cx.rows_wide(a, b)
                } else {
                    cx.rows(a, b)
                }
            }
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
        for_grains("integrate/spheres", n, GRAIN, |a, b| {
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

/// What the first half reads and the slots it writes, for a chunk of bodies
/// at a time.
struct FirstHalf<'a> {
    dt: f64,
    g: Vector3<f64>,
    dom: Domain,
    templates: &'a [ClumpTemplate],
    inv_i: &'a [[f64; 3]],
    body: Disjoint<BodyKin>,
    tpl: &'a [u32],
    act: &'a [bool],
    f: &'a [Vector3<f64>],
    tq: &'a [Vector3<f64>],
    ss: &'a [u32],
    pos: Disjoint<Vector3<f64>>,
    vel: Disjoint<Vector3<f64>>,
    om: Disjoint<Vector3<f64>>,
    arm: Disjoint<Vector3<f64>>,
    loc: &'a [Vector3<f64>],
    ref_pos: &'a [Vector3<f64>],
    check: bool,
    lim2: f64,
}

impl FirstHalf<'_> {
    /// [`FirstHalf::rows`] compiled for AVX2. Why: the clumps' quaternion
    /// arithmetic packs into 256-bit registers. Fused multiply-add is not
    /// enabled and Rust never reassociates, so each operation is the same
    /// IEEE operation as in the portable build and the results are bitwise
    /// the same (test `wide_and_portable_builds_agree_bitwise`).
    ///
    /// # Safety
    /// As [`FirstHalf::rows`], and the CPU has AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn rows_wide(&self, a: usize, b: usize) -> bool {
        unsafe { self.rows(a, b) }
    }

    /// The portable build (no AVX2 on other architectures).
    #[cfg(not(target_arch = "x86_64"))]
    unsafe fn rows_wide(&self, a: usize, b: usize) -> bool {
        unsafe { self.rows(a, b) }
    }

    /// Whether sphere s, now at x, moved more than skin/2 since the last build.
    #[inline(always)]
    fn far(&self, x: &Vector3<f64>, s: usize) -> bool {
        let mut d = x - self.ref_pos[s];
        self.dom.min_image(&mut d);
        d.norm_squared() > self.lim2
    }

    /// The spheres of body k from its new orientation and angular velocity,
    /// passed in registers: read back from the body just after they were
    /// stored, they waited on the stores (a load spanning two of them is not
    /// forwarded). Methods, not closures, so that they inline into
    /// [`FirstHalf::rows_wide`] with its features.
    ///
    /// # Safety
    /// As [`FirstHalf::rows`], for body k.
    #[inline(always)]
    unsafe fn place(&self, k: usize, orient: &UnitQuaternion<f64>, omega: &Vector3<f64>, moved: &mut bool) {
        let kin = unsafe { self.body.at(k) };
        let (pos, vel) = (kin.pos, kin.vel);
        for s in self.ss[k] as usize..self.ss[k + 1] as usize {
            let r = orient.transform_vector(&self.loc[s]);
            let x = pos + r;
            unsafe {
                *self.pos.at(s) = x;
                *self.vel.at(s) = vel + omega.cross(&r);
                *self.arm.at(s) = r;
                *self.om.at(s) = *omega;
            }
            *moved |= self.check && self.far(&x, s);
        }
    }

    /// The free rotations of the first `np` clumps of `pend`, evaluated
    /// together (independent chains of divisions), then their spheres.
    ///
    /// # Safety
    /// As [`FirstHalf::rows`], for those bodies.
    #[inline(always)]
    unsafe fn rotate(&self, pend: &[usize; integrate::ROT_W], np: usize, moved: &mut bool) {
        let mut rb = integrate::RotBatch::default();
        for lane in 0..integrate::ROT_W {
            // Unused lanes repeat the first body; their results are dropped.
            let k = pend[if lane < np { lane } else { 0 }];
            let kin = unsafe { self.body.at(k) };
            let q = kin.orient.quaternion();
            let l = [kin.angmom.x, kin.angmom.y, kin.angmom.z];
            rb.set(lane, [q.w, q.i, q.j, q.k], self.inv_i[self.tpl[k] as usize], l);
        }
        integrate::rotate_free_batch::<{ integrate::ROT_W }>(&mut rb, self.dt);
        for lane in 0..np {
            let kin = unsafe { self.body.at(pend[lane]) };
            let [qw, qx, qy, qz] = rb.quat(lane);
            let orient = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(qw, qx, qy, qz));
            let w = rb.omega(lane);
            let omega = Vector3::new(w[0], w[1], w[2]);
            kin.orient = orient;
            kin.omega = omega;
            unsafe { self.place(pend[lane], &orient, &omega, moved) };
        }
    }

    /// Half kick, drift and rotation of the active bodies `a..b`, then their
    /// spheres' positions and velocities (a body's spheres are contiguous);
    /// whether any sphere moved more than skin/2 since the last list build,
    /// checked while the new position is in a register.
    ///
    /// # Safety
    /// No other worker touches bodies `a..b` or their spheres meanwhile.
    #[inline(always)]
    unsafe fn rows(&self, a: usize, b: usize) -> bool {
        let (dt, g) = (self.dt, &self.g);
        let mut moved = false;
        // Clumps wait for a full batch of rotations; their spheres follow.
        let mut pend = [0usize; integrate::ROT_W];
        let mut np = 0;
        for k in a..b {
            if !self.act[k] {
                continue;
            }
            // SAFETY: body k and its spheres are written only by this chunk.
            unsafe {
                let kin = self.body.at(k);
                let t = &self.templates[self.tpl[k] as usize];
                integrate::kick_drift(kin, t, &self.f[k], &self.tq[k], g, dt);
                self.dom.wrap(&mut kin.pos);
                let s0 = self.ss[k] as usize;
                if t.is_single() {
                    kin.omega = kin.angmom / t.inertia.x;
                    *self.pos.at(s0) = kin.pos;
                    *self.vel.at(s0) = kin.vel;
                    *self.om.at(s0) = kin.omega;
                    moved |= self.check && self.far(&kin.pos, s0);
                } else {
                    pend[np] = k;
                    np += 1;
                    if np == integrate::ROT_W {
                        self.rotate(&pend, np, &mut moved);
                        np = 0;
                    }
                }
            }
        }
        if np > 0 {
            unsafe { self.rotate(&pend, np, &mut moved) };
        }
        moved
    }
}

#[cfg(test)]
mod tests {
    use super::super::chunks::wide_available;
    use crate::dem::geometry::PlaneWall;
    use crate::dem::material::Material;
    use crate::dem::neighbor::Domain;
    use crate::dem::world::{World, WorldConfig};
    use crate::dem::ClumpTemplate;
    use crate::test_rng::Lcg;
    use nalgebra::{UnitQuaternion, Vector3};

    /// A periodic bed of spheres, unequal pairs and three-sphere clumps
    /// (three distinct principal moments) falling on a floor; with `rolling`,
    /// particle–particle rolling friction as well (1311 has it only against
    /// geometry).
    fn bed(wide: bool, rolling: bool) -> World {
        let mut mat = Material::resolve("1311").unwrap();
        if rolling {
            mat.rolling_friction_pp = 0.2;
        }
        let r = 0.005;
        let v = Vector3::new;
        let templates = vec![
            ClumpTemplate::sphere(r, mat.density).unwrap(),
            ClumpTemplate::new(&[(v(-0.6 * r, 0.0, 0.0), r), (v(0.8 * r, 0.0, 0.0), 0.74 * r)], mat.density).unwrap(),
            ClumpTemplate::new(
                &[(v(0.0, 0.0, 0.0), r), (v(1.2 * r, 0.0, 0.0), 0.8 * r), (v(0.0, 0.9 * r, 0.0), 0.6 * r)],
                mat.density,
            )
            .unwrap(),
        ];
        let mut cfg = WorldConfig::new(mat, templates);
        let (lx, ly) = (0.12, 0.1);
        cfg.domain = Domain { lo: Vector3::zeros(), hi: v(lx, ly, 0.5), periodic: [true, true] };
        let mut w = World::new(cfg).unwrap();
        w.set_wide_kernels(wide);
        w.add_geometry(Box::new(PlaneWall::new(Vector3::zeros(), Vector3::z())));
        let mut rng = Lcg(777);
        let h = 2.6 * r;
        for k in 0..8 {
            for j in 0..(ly / h) as usize {
                for i in 0..(lx / h) as usize {
                    let p = v((i as f64 + 0.5) * h, (j as f64 + 0.5) * h, 1.5 * r + k as f64 * h) + rng.vec(0.1 * r);
                    let q = UnitQuaternion::from_euler_angles(
                        rng.range(0.0, 3.0),
                        rng.range(0.0, 3.0),
                        rng.range(0.0, 3.0),
                    );
                    w.add_body((i + j + k) % 3, p, rng.vec(1.0), q, rng.vec(20.0)).unwrap();
                }
            }
        }
        w
    }

    fn fingerprint(w: &World) -> Vec<u64> {
        let p = w.particles();
        let k = p
            .body
            .iter()
            .flat_map(|k| k.pos.iter().chain(&k.vel).chain(&k.angmom).chain(&k.omega).chain(k.orient.coords.iter()));
        k.chain(p.s_pos.iter().flat_map(|x| x.iter())).map(|x| x.to_bits()).collect()
    }

    #[test]
    fn wide_and_portable_builds_agree_bitwise() {
        // issue 10: the AVX2 builds of the integration stage and of the pair
        // stage's batched law (with and without rolling) must change no bit.
        for rolling in [false, true] {
            let (mut a, mut b) = (bed(true, rolling), bed(false, rolling));
            assert_eq!(a.pair_coeffs().0.parts.rolling, rolling);
            for _ in 0..4 {
                a.step_n(250);
                b.step_n(250);
                assert!(
                    fingerprint(&a) == fingerprint(&b),
                    "the AVX2 build diverged at step {} (rolling {rolling})",
                    a.steps()
                );
            }
            let s = a.stability();
            assert!(s.pair_contacts > 50 && !s.non_finite, "{s:?}");
            // Spinning clumps: the rotation is exercised, not only the drift.
            assert!(a.particles().body.iter().any(|k| k.omega.norm() > 1.0));
        }
        if !wide_available() {
            eprintln!("this CPU has no AVX2: both runs took the portable build");
        }
    }
}
