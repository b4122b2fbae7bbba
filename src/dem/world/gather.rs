//! The gather stage: each body sums its spheres' pair and geometry
//! contributions in a fixed order (and takes its closing half kick); the
//! per-geometry loads are summed serially.

use super::chunks::Disjoint;
use super::geometry::{GeoContact, GeometryLoad};
use super::live::map_live;
use super::pairs::PairSlots;
use super::state::State;
use super::World;
use crate::dem::clump::ClumpTemplate;
use crate::dem::contact::rolling_couple;
use crate::dem::integrate;
use crate::dem::particles::{BodyKin, Particles};
use nalgebra::Vector3;

/// The body slots the gather writes.
#[derive(Clone, Copy)]
pub(super) struct BodySlots {
    bf: Disjoint<Vector3<f64>>,
    bt: Disjoint<Vector3<f64>>,
    body: Disjoint<BodyKin>,
}

impl BodySlots {
    pub(super) fn of(p: &mut Particles) -> Self {
        BodySlots {
            bf: Disjoint::new(&mut p.body_force),
            bt: Disjoint::new(&mut p.body_torque),
            body: Disjoint::new(&mut p.body),
        }
    }
}

/// What the gather of a body reads and writes, for gathering bodies in any
/// order: the staged pass ([`World::gather`]) or tile by tile in the fused
/// pass (`fused.rs`).
pub(super) struct GatherCtx<'a> {
    dt: f64,
    grav: Vector3<f64>,
    kick: bool,
    templates: &'a [ClumpTemplate],
    rev_start: &'a [u32],
    pair: PairSlots,
    roll_pp: bool,
    roll_pg: bool,
    geo: &'a [GeoContact],
    gs: &'a [u32],
    act: &'a [bool],
    ss: &'a [u32],
    arm: &'a [Vector3<f64>],
    tpl: &'a [u32],
    bodies: BodySlots,
}

impl<'a> GatherCtx<'a> {
    /// `bodies` writes `st.particles`' body slots, which nothing else touches
    /// meanwhile.
    pub(super) fn new(st: &'a State, pair: PairSlots, bodies: BodySlots, kick: bool) -> Self {
        let p = &st.particles;
        GatherCtx {
            dt: st.dt,
            grav: st.gravity,
            kick,
            templates: &st.templates,
            rev_start: &st.list.rev_start,
            pair,
            roll_pp: st.pp.parts.rolling,
            roll_pg: st.pg.parts.rolling,
            geo: &st.geo,
            gs: &st.geo_start,
            act: &p.body_active,
            ss: &p.sphere_start,
            arm: &p.s_arm,
            tpl: &p.body_template,
            bodies,
        }
    }
}

impl World {
    /// Sum each body's contributions in a fixed order, then (if `kick`) apply
    /// the closing half kick right away, while the body is in cache.
    pub(super) fn gather(&mut self, kick: bool) {
        let n = self.st.particles.body.len();
        let pair = self.pair_slots();
        let bodies = BodySlots::of(&mut self.st.particles);
        let g = GatherCtx::new(&self.st, pair, bodies, kick);
        // SAFETY: the chunks of bodies are disjoint, and the pair stage is done.
        map_live("gather/bodies", self.live.bodies.as_deref(), n, |a, b| unsafe { gather_bodies(&g, a, b) });
        self.sum_loads();
    }

    /// Each geometry body's load from the contact records, in record order.
    pub(super) fn sum_loads(&mut self) {
        let st = &mut self.st;
        for l in &mut st.loads {
            *l = GeometryLoad::default();
        }
        // The shares were made with the records, this step, with the same
        // reference points (the bodies do not move between the stages).
        debug_assert_eq!(self.geo_shares.len(), st.geo.len());
        for s in &self.geo_shares {
            st.loads[s.body as usize].add(s);
        }
    }
}

/// Gather (and kick) bodies `a..b`.
///
/// # Safety
/// No other worker gathers any of bodies `a..b` at the same time, and every
/// pair and geometry contribution to their spheres is complete.
pub(super) unsafe fn gather_bodies(g: &GatherCtx<'_>, a: usize, b: usize) {
    for k in a..b {
        if !g.act[k] {
            continue;
        }
        let mut f = Vector3::zeros();
        let mut t = Vector3::zeros();
        // Σ μ_r F_n d of eq. 11 over the body's contacts.
        let mut roll = 0.0;
        for s in g.ss[k] as usize..g.ss[k + 1] as usize {
            let (r0, r1) = (g.rev_start[s] as usize, g.rev_start[s + 1] as usize);
            let ps = &g.pair;
            if g.roll_pp {
                roll += ps.ro.get(s);
                for r in ps.rj_out.slice(r0, r1) {
                    roll += r;
                }
            }
            let mut fs = *ps.fo.get(s);
            let mut ts = *ps.to.get(s);
            for o in ps.outj.slice(r0, r1) {
                fs += o.force();
                ts += o.torque();
            }
            for c in &g.geo[g.gs[s] as usize..g.gs[s + 1] as usize] {
                fs += c.f_normal + c.f_tangential;
                ts += c.torque;
                if g.roll_pg {
                    roll += c.roll;
                }
            }
            f += fs;
            t += ts + g.arm[s].cross(&fs);
        }
        let tpl_k = &g.templates[g.tpl[k] as usize];
        if roll > 0.0 {
            let w = g.bodies.body.at(k).omega;
            t += rolling_couple(&w, roll, g.dt * roll / tpl_k.min_inertia());
        }
        *g.bodies.bf.at(k) = f;
        *g.bodies.bt.at(k) = t;
        if g.kick {
            integrate::second_half(g.bodies.body.at(k), tpl_k, &f, &t, &g.grav, g.dt);
        }
    }
}
