//! The pair stage: one evaluation per listed pair; contacts without
//! cohesion go through the batched law of [`crate::dem::lanes`], JKR contacts
//! through the scalar law.

use super::chunks::{prefetch, wide_available, Disjoint};
use super::live::map_live;
use super::probe::PairProbe;
use super::World;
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
///
/// Single precision (issue 10 item 1): one slot per listed pair, written by
/// the pair stage and streamed by the gather, 24 bytes instead of 48. The
/// first sphere takes the same rounded force with the opposite sign, so
/// action and reaction remain exact opposites (rounding one side only would
/// leave each pair a net force of relative size 6e-8).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct PairOutJ {
    f: [f32; 3],
    t: [f32; 3],
}

impl PairOutJ {
    /// Force on the partner, widened.
    #[inline(always)]
    pub(super) fn force(&self) -> Vector3<f64> {
        widen(&self.f)
    }
    /// Torque on the partner, widened.
    #[inline(always)]
    pub(super) fn torque(&self) -> Vector3<f64> {
        widen(&self.t)
    }
}

/// How many selected contacts ahead pass 2 asks for the partner's state.
const PREFETCH_AHEAD: usize = 8;

#[inline(always)]
fn widen(v: &[f32; 3]) -> Vector3<f64> {
    Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}

#[inline(always)]
fn narrow(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// The per-step slots the pair stage writes and the gather reads (see
/// [`World`](super::World)'s fields of the same names), as writers.
#[derive(Clone, Copy)]
pub(super) struct PairSlots {
    pub(super) fo: Disjoint<Vector3<f64>>,
    pub(super) to: Disjoint<Vector3<f64>>,
    pub(super) outj: Disjoint<PairOutJ>,
    // Eq. 11's couple magnitudes (only with rolling; empty otherwise): each
    // sphere's own in its slot, the partner's at the pair's reverse slot.
    pub(super) ro: Disjoint<f64>,
    pub(super) rj_out: Disjoint<f64>,
}

/// Everything the pair law reads and the slots it writes, for evaluating
/// rows of the list in any order: by the staged pass ([`pair_stage`]) or tile
/// by tile in the fused pass (`fused.rs`).
pub(super) struct PairCtx<'a> {
    pc: &'a PairCoeffs,
    p: &'a Particles,
    dom: &'a Domain,
    rs: &'a [u32],
    pi: &'a [u32],
    pj: &'a [u32],
    rp: &'a [u32],
    hist: Disjoint<History>,
    slots: PairSlots,
    dt: f64,
    // The batched law's AVX2 build (see `pair_rows`).
    wide: bool,
    // The batched law in single precision (`World::set_single_precision_law`).
    single: bool,
}

impl<'a> PairCtx<'a> {
    /// `hist` writes `list.hist`, which nothing else touches meanwhile;
    /// `wide` asks for the AVX2 build where the CPU has it, `single` for the
    /// batched law in single precision.
    pub(super) fn new(
        pc: &'a PairCoeffs,
        p: &'a Particles,
        dom: &'a Domain,
        (list, hist): (&'a NeighborList, Disjoint<History>),
        slots: PairSlots,
        (dt, wide, single): (f64, bool, bool),
    ) -> Self {
        let (rs, pi, pj, rp) = (&list.row_start[..], &list.pair_i[..], &list.pair_j[..], &list.rev_pos[..]);
        let wide = wide && wide_available();
        PairCtx { pc, p, dom, rs, pi, pj, rp, hist, slots, dt, wide, single }
    }
}

impl World {
    /// Stage 3, staged: every row of the list.
    pub(super) fn pair_forces(&mut self) {
        let pp = self.st.pp;
        let slots = self.pair_slots();
        let hist = Disjoint::new(&mut self.st.list.hist);
        let st = &self.st;
        let ctx =
            PairCtx::new(&pp, &st.particles, &st.domain, (&st.list, hist), slots, (st.dt, self.wide, self.single_law));
        let live = self.live.rows.as_deref();
        // The probes are compiled apart, so that the stage a step runs is the
        // same code with or without them.
        self.stats = match self.probe {
            PairProbe::Full => crate::dispatch_parts!(pp.parts, pair_stage(&ctx, live)),
            PairProbe::LawStandIn => crate::dispatch_parts!(pp.parts, stand_in_stage(&ctx, live)),
            PairProbe::SelectionOnly => crate::dispatch_parts!(pp.parts, selection_stage(&ctx, live)),
        };
    }
}

/// The staged pass ([`staged`]) as a step runs it.
pub(super) fn pair_stage<const D: bool, const R: bool, const J: bool>(
    ctx: &PairCtx<'_>,
    live: Option<&[u32]>,
) -> PairStats {
    staged::<D, R, J, FULL>(ctx, live)
}

/// [`staged`] with the law's stand-in ([`PairProbe::LawStandIn`]).
fn stand_in_stage<const D: bool, const R: bool, const J: bool>(ctx: &PairCtx<'_>, live: Option<&[u32]>) -> PairStats {
    staged::<D, R, J, STAND_IN>(ctx, live)
}

/// [`staged`]'s selection alone ([`PairProbe::SelectionOnly`]).
fn selection_stage<const D: bool, const R: bool, const J: bool>(ctx: &PairCtx<'_>, live: Option<&[u32]>) -> PairStats {
    staged::<D, R, J, SELECTION>(ctx, live)
}

// What `P` of the row functions runs: the stage, or a part of it for
// `World::time_pair_stage` (`PairProbe`).
const FULL: u8 = 0;
const STAND_IN: u8 = 1;
const SELECTION: u8 = 2;

/// The staged pass: every row, in fixed chunks of rows (spheres), in
/// parallel; only the chunks in `live` (see `live.rs`), all for `None`.
fn staged<const D: bool, const R: bool, const J: bool, const P: u8>(
    ctx: &PairCtx<'_>,
    live: Option<&[u32]>,
) -> PairStats {
    let n = ctx.p.n_spheres();
    thread_local! {
        // Each worker's selection scratch, kept from step to step (a fresh
        // vector per chunk and step was an allocation each time).
        static SEL: std::cell::RefCell<Vec<u32>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    let parts = map_live("pair_forces/rows", live, n, |a, b| {
        SEL.with_borrow_mut(|sel| {
            // SAFETY: the chunks of rows are disjoint.
            unsafe { rows_for::<D, R, J, P>(ctx, a, b, sel) }
        })
    });
    parts.into_iter().fold(PairStats::default(), PairStats::merge)
}

impl PairStats {
    /// Both summaries together (an integer sum and a maximum: the same in
    /// any order, so any partition of the rows gives the same figures).
    pub(super) fn merge(a: PairStats, b: PairStats) -> PairStats {
        PairStats { contacts: a.contacts + b.contacts, max_overlap_ratio: a.max_overlap_ratio.max(b.max_overlap_ratio) }
    }
}

/// [`rows`] for rows `a..b`: the batched law (no cohesion) compiled a second
/// time for AVX2 where the CPU has it and the world asks for it.
///
/// Why: the law is a few hundred floating-point operations per contact, and
/// the portable (SSE2) build spends many of them copying registers (two-operand
/// instructions) and two lanes at a time; with AVX2 the same operations run
/// four lanes at a time. Fused multiply-add stays off and Rust never
/// reassociates, so every operation is the same IEEE operation and the
/// results are bitwise the same (test
/// `wide_and_portable_builds_agree_bitwise` in `src/dem/world/integration.rs`).
///
/// # Safety
/// As [`rows`].
pub(super) unsafe fn pair_rows<const D: bool, const R: bool, const J: bool>(
    c: &PairCtx<'_>,
    a: usize,
    b: usize,
    sel: &mut Vec<u32>,
) -> PairStats {
    unsafe { rows_for::<D, R, J, FULL>(c, a, b, sel) }
}

/// [`pair_rows`], or the part `P` of it.
///
/// # Safety
/// As [`rows`].
unsafe fn rows_for<const D: bool, const R: bool, const J: bool, const P: u8>(
    c: &PairCtx<'_>,
    a: usize,
    b: usize,
    sel: &mut Vec<u32>,
) -> PairStats {
    #[cfg(target_arch = "x86_64")]
    if c.wide && !J {
        // SAFETY: `c.wide` holds only where the CPU has AVX2 (`PairCtx::new`).
        return unsafe { rows_wide::<D, R, J, P>(c, a, b, sel) };
    }
    unsafe { rows::<D, R, J, P>(c, a, b, sel) }
}

/// [`rows`] compiled for AVX2.
///
/// # Safety
/// As [`rows`], and the CPU has AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rows_wide<const D: bool, const R: bool, const J: bool, const P: u8>(
    c: &PairCtx<'_>,
    a: usize,
    b: usize,
    sel: &mut Vec<u32>,
) -> PairStats {
    unsafe { rows::<D, R, J, P>(c, a, b, sel) }
}

/// Evaluate rows `a..b` of the list (the pairs whose first sphere is in
/// `a..b`): zero those spheres' own slots, then sum each row's first shares
/// into them and store the partners' shares in their reverse slots. Each
/// sphere's sum runs in pair order, so the result does not depend on which
/// rows are evaluated together. `sel` is scratch.
///
/// # Safety
/// No other worker evaluates any of rows `a..b` at the same time (a row's
/// pairs, its sphere's slots and its pairs' reverse slots belong to the row:
/// `rev_pos` is a permutation).
#[inline(always)]
unsafe fn rows<const D: bool, const R: bool, const J: bool, const P: u8>(
    c: &PairCtx<'_>,
    a: usize,
    b: usize,
    sel: &mut Vec<u32>,
) -> PairStats {
    let (p, dom, pc, dt) = (c.p, c.dom, c.pc, c.dt);
    let (pi, pj, rp) = (c.pi, c.pj, c.rp);
    let PairSlots { fo, to, outj, ro, rj_out } = &c.slots;
    let hist = &c.hist;
    let mut st = PairStats::default();
    let (q0, q1) = (c.rs[a] as usize, c.rs[b] as usize);
    // Pass 1 selects the pairs in contact without a data-dependent branch;
    // pass 2 evaluates them, in pair order, several at a time.
    sel.clear();
    sel.reserve(q1 - q0);
    // Every slot below the count is written before it is read: no zeroing.
    let out = &mut sel.spare_capacity_mut()[..q1 - q0];
    let mut m = 0;
    let periodic = dom.periodic[0] || dom.periodic[1];
    for i in a..b {
        // A row's pairs share their first sphere: read it once.
        let (xi, ri) = (p.s_pos[i], p.s_radius[i]);
        for q in c.rs[i] as usize..c.rs[i + 1] as usize {
            let j = pj[q] as usize;
            let mut d = xi - p.s_pos[j];
            if periodic {
                dom.min_image(&mut d);
            }
            let sum = ri + p.s_radius[j];
            // SAFETY: pair q belongs to this chunk only.
            let h = unsafe { hist.at(q) };
            let touch = d.norm_squared() < sum * sum || (J && h.touching);
            out[m].write(q as u32);
            m += touch as usize;
            // One rarely taken branch on the combination, not one on
            // `touch` or on `h.touching`, which flip unpredictably along a
            // row (the two are compared as integers so that the compiler
            // keeps them together).
            let was = std::hint::black_box(h.touching as u8);
            if was > touch as u8 {
                // Just separated: clear the history and the partner's slot.
                *h = History::default();
                unsafe { *outj.at(rp[q] as usize) = PairOutJ::default() };
                if R {
                    unsafe { *rj_out.at(rp[q] as usize) = 0.0 };
                }
            }
        }
    }
    // SAFETY: the first m slots were written above.
    unsafe { sel.set_len(m) };
    if P == SELECTION {
        sel.clear();
    }
    for i in a..b {
        // Only the gather reads these sums, and only for active bodies: a
        // frozen sphere's are left as they are (on the paper's bed, with
        // most spheres frozen, zeroing them all wrote some 7 MB per step).
        // A sphere that wakes is active from its next pair stage on, which
        // zeroes its sums before any contact adds to them.
        if !p.s_active[i] {
            continue;
        }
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
        // The partner's share is stored rounded; the first sphere takes
        // the same rounded force, so the pair's forces cancel exactly.
        let fr = narrow(&f);
        *fo.at(i) += widen(&fr);
        *to.at(i) += ti;
        *outj.at(rp[q] as usize) = PairOutJ { f: [-fr[0], -fr[1], -fr[2]], t: narrow(&tj) };
        if R {
            *ro.at(i) += ri;
            *rj_out.at(rp[q] as usize) = rj;
        }
        st.contacts += 1;
        st.max_overlap_ratio = st.max_overlap_ratio.max(ovl);
    };
    // Pass 1 read the partners' positions; their velocities, spins and
    // masses, and the reverse slots pass 2 writes, lie scattered over the
    // neighbouring cells. On a bed larger than the cache each one is a miss
    // that stalls the batch, so they are asked for a few contacts ahead
    // (bitwise neutral: a prefetch is only a hint).
    let ahead = |k: usize| {
        if let Some(&qa) = sel.get(k + PREFETCH_AHEAD) {
            let (qa, ja) = (qa as usize, pj[qa as usize] as usize);
            prefetch(p.s_vel.as_ptr().wrapping_add(ja));
            prefetch(p.s_omega.as_ptr().wrapping_add(ja));
            prefetch(p.s_inv_mass.as_ptr().wrapping_add(ja));
            prefetch(outj.ptr().wrapping_add(rp[qa] as usize));
            if R {
                prefetch(p.s_arm.as_ptr().wrapping_add(ja));
            }
        }
    };
    if !J {
        let clear = |q: usize| unsafe {
            *outj.at(rp[q] as usize) = PairOutJ::default();
            if R {
                *rj_out.at(rp[q] as usize) = 0.0;
            }
        };
        let parts = (&ahead, &movable, &clear);
        if c.single {
            batched::<f32, { lanes::W32 }, D, R, P>(c, sel, parts, &mut apply);
        } else {
            batched::<f64, { lanes::W }, D, R, P>(c, sel, parts, &mut apply);
        }
    } else {
        for (k, &q) in sel.iter().enumerate() {
            ahead(k);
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
}

/// A contact's wrench: the force on i, the torques on i and j.
type Wrench = (Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// Pass 2 of [`rows`] for contacts without cohesion: the selected pairs
/// `sel` through the batched law in precision `T`, `N` at a time, in pair
/// order. `ahead` asks for a contact's partner a few contacts ahead,
/// `movable` drops pairs of two frozen spheres, `clear` empties the slots of
/// a pair that turned out apart, `apply` stores a contact's result.
///
/// # Safety
/// As [`rows`]: the pairs in `sel` belong to the caller's chunk alone.
#[inline(always)]
unsafe fn batched<T: lanes::Real, const N: usize, const D: bool, const R: bool, const P: u8>(
    c: &PairCtx<'_>,
    sel: &[u32],
    (ahead, movable, clear): (&impl Fn(usize), &impl Fn(usize) -> bool, &impl Fn(usize)),
    apply: &mut impl FnMut(usize, usize, Wrench, (f64, f64), f64),
) {
    let (p, dom, pi, pj) = (c.p, c.dom, c.pi, c.pj);
    let hist = &c.hist;
    // One batch for the whole chunk, not a fresh (zeroed, some 1,600
    // bytes) one per batch of contacts: every input the law reads is
    // written for every lane before each evaluation.
    let mut bt = lanes::Batch::<T, N>::default();
    let coef = lanes::Coeffs::<T>::of(c.pc, &lanes::Damping::of(c.pc), c.dt);
    let m = sel.len();
    let mut k = 0;
    while k < m {
        let mut qs = [0usize; N];
        let mut cnt = 0;
        while cnt < N && k < m {
            let q = sel[k] as usize;
            ahead(k);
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
            bt.inv_m[cnt] = T::of(p.s_inv_mass[i] + p.s_inv_mass[j]);
            bt.vi.set(cnt, &p.s_vel[i]);
            bt.vj.set(cnt, &p.s_vel[j]);
            bt.wi.set(cnt, &p.s_omega[i]);
            bt.wj.set(cnt, &p.s_omega[j]);
            // SAFETY: pair q belongs to this chunk only.
            bt.xi.set(cnt, &unsafe { hist.at(q) }.xi());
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
        for l in cnt..N {
            bt.copy_lane(0, l);
        }
        let o = if P == STAND_IN { lanes::stand_in(&bt) } else { lanes::pair_batch::<T, N, D, R>(&coef, &bt) };
        for (l, &q) in qs.iter().enumerate().take(cnt) {
            // SAFETY: as above.
            let h = unsafe { hist.at(q) };
            *h = lanes::history(&o, l);
            if o.touching[l] {
                let w = (o.f.get(l), o.ti.get(l), o.tj.get(l));
                apply(q, pi[q] as usize, w, (o.roll_i[l].wide(), o.roll_j[l].wide()), o.ovl[l].wide());
            } else {
                clear(q);
            }
        }
    }
}
