//! The geometry stage: each sphere queries the geometry bodies and applies
//! the particle–geometry law; its records and the loads they sum to.

use super::chunks::{map_chunks, prefetch, wide_available, Disjoint, GRAIN};
use super::geo_lanes::{scalar_contact, GeoLanes, Pending};
use super::near_bodies::Bounds;
use super::World;
use crate::dem::balance;
use crate::dem::contact::{ContactData, History};
use crate::dem::geometry::{BodyMotion, GeometryBody, PlaneWall};
use crate::dem::lanes;
use crate::dem::material::PairCoeffs;
use crate::dem::particles::Particles;
use crate::geom::SurfaceContact;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One particle–geometry contact of the last step (forces on the sphere).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GeoContact {
    /// Sphere index (valid until the next reorder).
    pub sphere: u32,
    /// Geometry body index.
    pub geometry: u32,
    /// Feature of the geometry (face, edge, vertex id).
    pub feature: u64,
    /// Contact point on the surface.
    pub point: Vector3<f64>,
    /// Unit normal, surface → sphere.
    pub normal: Vector3<f64>,
    /// Overlap [m].
    pub overlap: f64,
    /// Normal force on the sphere.
    pub f_normal: Vector3<f64>,
    /// Tangential force on the sphere.
    pub f_tangential: Vector3<f64>,
    /// Torque on the sphere about its centre from the contact forces.
    pub torque: Vector3<f64>,
    /// Eq. 11's couple magnitude on the sphere's body, μ_r F_n d (its
    /// direction, against the body's spin, and the guard are applied per body
    /// in the gather).
    pub roll: f64,
    /// Tangential history.
    pub hist: History,
}

/// Total load of the particles on one geometry body, from the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GeometryLoad {
    /// Force on the body [N].
    pub force: Vector3<f64>,
    /// Moment about the body's reference point [N m] (rolling-friction couples
    /// on the spheres are not reflected onto the geometry).
    pub moment: Vector3<f64>,
}

impl GeometryLoad {
    /// Add one contact's share: the reaction to the force on the sphere, at
    /// the contact point, with its moment about `reference` (the body's
    /// [`BodyMotion::reference`](crate::dem::BodyMotion::reference)). The one
    /// rule by which the world sums its loads.
    pub fn add_contact(&mut self, c: &GeoContact, reference: &Vector3<f64>) {
        let s = LoadShare::of(c, reference);
        self.add(&s);
    }

    pub(super) fn add(&mut self, s: &LoadShare) {
        self.force += s.force;
        self.moment += s.moment;
    }
}

/// One record's share of its body's load, as [`GeometryLoad::add_contact`]
/// adds it. Made beside the records, in parallel, so the one serial part of
/// the loads, the sum in record order (which keeps their bits), reads 56
/// bytes per record instead of the record (issue 10 item 2: on 200 k spheres
/// that sum was the largest serial part of a step).
#[derive(Debug, Clone, Copy)]
pub(super) struct LoadShare {
    pub(super) body: u32,
    force: Vector3<f64>,
    moment: Vector3<f64>,
}

impl LoadShare {
    fn of(c: &GeoContact, reference: &Vector3<f64>) -> LoadShare {
        let force = -(c.f_normal + c.f_tangential);
        LoadShare { body: c.geometry, force, moment: (c.point - reference).cross(&force) }
    }
}

/// Concatenate the chunks' records into `geo` in chunk order, and their load
/// shares into `shares` (each body's reference point in `refs`), every chunk
/// copying its own records in parallel: on a large bed the records are
/// megabytes, and a serial copy was the geometry stage's serial part.
///
/// Each chunk also fills its part of the per-sphere record index `index`
/// (as [`rebuild_geo_start`] would, bitwise): chunk c owns the spheres from
/// its first visited sphere up to the next chunk's (`visit`, or every sphere
/// in chunks of [`grain`]; the first chunk from sphere 0, the last up to
/// `n`, the number of spheres), since its records are exactly those of the
/// spheres in that range. No bisection and no second pass over the records:
/// on a bed of mostly frozen soil that pass read every record again for an
/// index over every sphere.
fn concat_records(
    chunks: &[Vec<GeoContact>],
    refs: &[Vector3<f64>],
    (geo, shares): (&mut Vec<GeoContact>, &mut Vec<LoadShare>),
    (index, visit, n): (&mut Vec<u32>, Option<&[u32]>, usize),
) {
    let mut start = Vec::with_capacity(chunks.len() + 1);
    start.push(0usize);
    for c in chunks {
        start.push(start[start.len() - 1] + c.len());
    }
    let total = start[chunks.len()];
    geo.clear();
    geo.reserve(total);
    shares.clear();
    shares.reserve(total);
    let dg = Disjoint::new(&mut geo.spare_capacity_mut()[..total]);
    let ds = Disjoint::new(&mut shares.spare_capacity_mut()[..total]);
    index.resize(n + 1, 0);
    index[n] = total as u32;
    let di = Disjoint::new(&mut index[..n]);
    // First sphere of chunk c's range.
    let g = grain(visit);
    let lo = |c: usize| match c {
        0 => 0,
        c if c >= chunks.len() => n,
        c => visit.map_or(c * g, |v| v[c * g] as usize),
    };
    map_chunks("geometry/records", chunks.len(), |c| {
        let recs = &chunks[c];
        let (a, b) = (lo(c), lo(c + 1));
        let first = start[c];
        // SAFETY: slots start[c]..start[c + 1] of the records and a..b of
        // the index belong to chunk c alone.
        let (out, sh, idx) = unsafe { (dg.range(first, start[c + 1]), ds.range(first, start[c + 1]), di.range(a, b)) };
        let mut next = 0;
        for (k, r) in recs.iter().enumerate() {
            out[k].write(*r);
            sh[k].write(LoadShare::of(r, &refs[r.geometry as usize]));
            let s = r.sphere as usize - a;
            debug_assert!(s < b - a, "record of sphere {} outside chunk {c}'s spheres {a}..{b}", s + a);
            if s >= next {
                idx[next..=s].fill((first + k) as u32);
                next = s + 1;
            }
        }
        idx[next..].fill((first + recs.len()) as u32);
    });
    // SAFETY: every slot below `total` was written above (the chunks' slots
    // tile 0..total).
    unsafe {
        geo.set_len(total);
        shares.set_len(total);
    }
}

/// Where each sphere's records start in `geo` (sorted by sphere): those of
/// sphere s are `geo[start[s]..start[s + 1]]`, so the gather and the history
/// lookup read them without a search.
///
/// For records that were not made by the stage's chunks (after a reorder or
/// a removal; the stage fills the index beside its records in
/// [`concat_records`]). Each chunk of spheres finds its first record by
/// bisection and fills its own entries, in parallel: a pass over every
/// sphere of the bed, frozen soil included.
pub(super) fn rebuild_geo_start(geo: &[GeoContact], start: &mut Vec<u32>, n: usize) {
    debug_assert!(geo.windows(2).all(|w| w[0].sphere <= w[1].sphere));
    start.resize(n + 1, 0);
    start[n] = geo.len() as u32;
    let fill = |c: usize, out: &mut [u32]| {
        let a = c * GRAIN;
        let mut k = geo.partition_point(|g| (g.sphere as usize) < a);
        for (o, s) in out.iter_mut().zip(a..) {
            while k < geo.len() && (geo[k].sphere as usize) < s {
                k += 1;
            }
            *o = k as u32;
        }
    };
    let span = balance::open("geometry/index", n.div_ceil(GRAIN));
    start[..n].par_chunks_mut(GRAIN).enumerate().for_each(|(c, out)| balance::chunk(&span, c, || fill(c, out)));
    balance::close(span);
}

/// A geometry body as the force stage sees it: plane walls are recognised once
/// per step so their (trivial) query is inlined instead of a virtual call.
pub(super) enum GeomRef<'a> {
    Plane(&'a PlaneWall),
    Other(&'a dyn GeometryBody),
}

impl GeomRef<'_> {
    pub(super) fn of(g: &dyn GeometryBody) -> GeomRef<'_> {
        let a: &dyn std::any::Any = g;
        match a.downcast_ref::<PlaneWall>() {
            Some(p) => GeomRef::Plane(p),
            None => GeomRef::Other(g),
        }
    }
    fn body(&self) -> &dyn GeometryBody {
        match self {
            GeomRef::Plane(p) => *p,
            GeomRef::Other(g) => *g,
        }
    }
}

/// Smallest cosine between last step's normal and this one's for a contact on
/// a neighbouring feature to count as the same contact: the trimesh merge
/// angle (30°), below which two facets are one smooth surface. It keeps a
/// sphere arriving in a sharp valley (box floor–wall) from handing the floor's
/// spring to the wall.
const CARRY_COS: f64 = 0.866_025_403_784_438_6;

/// The tangential history of contact `sc` of one sphere with body `g`, from
/// the sphere's records of the last step (`prev`): the record on the same
/// feature; else one on a feature the body calls adjacent
/// ([`GeometryBody::features_adjacent`]) whose normal is within 30° (the most
/// aligned, the first on a tie), so a contact sliding across a facet edge keeps
/// its spring; else a fresh one.
fn carried_history(prev: &[GeoContact], g: u32, body: &dyn GeometryBody, sc: &SurfaceContact) -> History {
    if let Some(o) = prev.iter().find(|o| o.geometry == g && o.feature == sc.feature) {
        return o.hist;
    }
    let mut best: Option<(f64, History)> = None;
    for o in prev.iter().filter(|o| o.geometry == g) {
        let c = o.normal.dot(&sc.normal);
        if c > CARRY_COS && best.is_none_or(|b| c > b.0) && body.features_adjacent(o.feature, sc.feature) {
            best = Some((c, o.hist));
        }
    }
    best.map(|b| b.1).unwrap_or_default()
}

/// Spheres per chunk of the geometry stage: [`GRAIN`] when it scans every
/// sphere, a quarter of that when it visits only the listed spheres near the
/// bodies. Those are few (some 1,000 in the FMU's default scene, 2,500 on the
/// peer bed) and their work is uneven (a sphere on the wheel's mesh costs
/// several on a plane), so chunks of 128 left two threads, and the work
/// balance model's sixteen, waiting on the last chunks. Which chunk holds a
/// sphere changes no result: the records come out in sphere order either way.
pub(super) fn grain(visit: Option<&[u32]>) -> usize {
    if visit.is_some() {
        GRAIN / 4
    } else {
        GRAIN
    }
}

/// How many listed spheres ahead the geometry stage asks for a sphere's state.
const GEO_AHEAD: usize = 8;

/// The listed spheres near a body (the floor layer, the wheel's footprint)
/// lie scattered over a bed sorted by cell: on a bed larger than the cache
/// each array a sphere's query reads is a miss, so they are asked for a few
/// spheres ahead, and last step's records of the sphere half as far ahead
/// (their index is then in cache). Bitwise neutral: a prefetch is a hint.
#[inline(always)]
fn ask_ahead<const R: bool>(p: &Particles, v: &[u32], k: usize, (old, old_start): (&[GeoContact], &[u32])) {
    if let Some(&sa) = v.get(k + GEO_AHEAD) {
        let sa = sa as usize;
        prefetch(p.s_pos.as_ptr().wrapping_add(sa));
        prefetch(p.s_vel.as_ptr().wrapping_add(sa));
        prefetch(p.s_omega.as_ptr().wrapping_add(sa));
        prefetch(p.s_radius.as_ptr().wrapping_add(sa));
        prefetch(p.s_inv_mass.as_ptr().wrapping_add(sa));
        prefetch(p.s_active.as_ptr().wrapping_add(sa));
        prefetch(old_start.as_ptr().wrapping_add(sa));
        if R {
            prefetch(p.s_arm.as_ptr().wrapping_add(sa));
        }
    }
    if let Some(&sb) = v.get(k + GEO_AHEAD / 2) {
        if let Some(&o) = old_start.get(sb as usize) {
            let rec = old.as_ptr().wrapping_add(o as usize) as *const u8;
            prefetch(rec);
            prefetch(rec.wrapping_add(64));
            prefetch(rec.wrapping_add(128));
        }
    }
}

/// Contacts of every active sphere with the geometry bodies, one record
/// buffer per chunk of spheres (`chunks`, concatenated by the caller in chunk
/// order); tangential history comes from last step's record of the same
/// contact ([`carried_history`]).
pub(super) fn geometry_stage<const D: bool, const R: bool, const J: bool>(
    pc: &PairCoeffs,
    p: &Particles,
    (bodies, bounds): (&[GeomRef<'_>], &[Bounds]),
    (near, filtered, visit): (&[u32], u32, Option<&[u32]>),
    (old, old_start): (&[GeoContact], &[u32]),
    chunks: &mut Vec<Vec<GeoContact>>,
    (dt, batched): (f64, bool),
) {
    let motions: Vec<_> = bodies.iter().map(|b| b.body().motion()).collect();
    let dmp = lanes::Damping::of(pc);
    // Every sphere, or only those near a body when every body is filtered
    // (in index order either way, so the records come out the same).
    let n = visit.map_or(p.n_spheres(), |v| v.len());
    // One record buffer per chunk, kept from step to step: a fresh vector per
    // step is large enough to be mapped and unmapped by the allocator each
    // time, and the page faults cost more than the contacts.
    let grain = grain(visit);
    chunks.resize_with(n.div_ceil(grain).max(1), Vec::new);
    #[cfg(target_arch = "x86_64")]
    let wide = batched && wide_available();
    let cx =
        GeoCtx { pc, p, bodies, bounds, near, filtered, visit, old, old_start, motions: &motions, dmp, dt, batched };
    let bufs = Disjoint::new(&mut chunks[..]);
    map_chunks("geometry/contacts", chunks.len(), |c| {
        // SAFETY: chunk c's buffer is its own.
        let recs = unsafe { bufs.at(c) };
        let (a, b) = (c * grain, ((c + 1) * grain).min(n));
        recs.clear();
        #[cfg(target_arch = "x86_64")]
        if wide {
            // SAFETY: `wide` holds only where the CPU has AVX2.
            return unsafe { cx.rows_wide::<D, R, J>(a, b, recs) };
        }
        cx.rows::<D, R, J>(a, b, recs)
    });
}

/// What the geometry stage's chunks read.
struct GeoCtx<'a> {
    pc: &'a PairCoeffs,
    p: &'a Particles,
    bodies: &'a [GeomRef<'a>],
    bounds: &'a [Bounds],
    near: &'a [u32],
    filtered: u32,
    visit: Option<&'a [u32]>,
    old: &'a [GeoContact],
    old_start: &'a [u32],
    motions: &'a [BodyMotion],
    dmp: lanes::Damping,
    dt: f64,
    batched: bool,
}

impl GeoCtx<'_> {
    /// [`GeoCtx::rows`] compiled for AVX2: the batched law's lanes pack four
    /// to a register. Fused multiply-add stays off, so every operation is the
    /// same IEEE operation as in the portable build (bitwise the same).
    ///
    /// # Safety
    /// The CPU has AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn rows_wide<const D: bool, const R: bool, const J: bool>(
        &self,
        a: usize,
        b: usize,
        recs: &mut Vec<GeoContact>,
    ) {
        self.rows::<D, R, J>(a, b, recs)
    }

    /// The contacts of the visited spheres `a..b` (indices into the visit
    /// list, or spheres), appended to `recs` in sphere order.
    #[inline(always)]
    fn rows<const D: bool, const R: bool, const J: bool>(&self, a: usize, b: usize, recs: &mut Vec<GeoContact>) {
        let (pc, p, dt, dmp) = (self.pc, self.p, self.dt, &self.dmp);
        let (old, old_start, visit) = (self.old, self.old_start, self.visit);
        let mut buf = Vec::new();
        let mut lanes_buf = GeoLanes::default();
        for k in a..b {
            if let Some(v) = visit {
                ask_ahead::<R>(p, v, k, (old, old_start));
            }
            let s = visit.map_or(k, |v| v[k] as usize);
            if !p.s_active[s] {
                continue;
            }
            let (x, r) = (p.s_pos[s], p.s_radius[s]);
            let margin = if J { -pc.jkr_break_overlap(r) } else { 0.0 };
            let prev =
                if s + 1 < old_start.len() { &old[old_start[s] as usize..old_start[s + 1] as usize] } else { &[][..] };
            // Bodies to query: those not filtered, and the filtered ones near s.
            let query = if self.filtered == 0 { !0 } else { !self.filtered | self.near[s] };
            if query == 0 && self.bodies.len() <= 32 {
                continue;
            }
            for (g, body) in self.bodies.iter().enumerate() {
                if g < 32 && query & (1 << g) == 0 {
                    continue;
                }
                if let Some((lo, hi)) = self.bounds[g] {
                    let e = Vector3::repeat(r + margin);
                    if (x + e).zip_map(&lo, |a, b| (a < b) as u8).sum() > 0
                        || (x - e).zip_map(&hi, |a, b| (a > b) as u8).sum() > 0
                    {
                        continue;
                    }
                }
                buf.clear();
                match body {
                    GeomRef::Plane(w) => w.contacts(&x, r, margin, &mut buf),
                    GeomRef::Other(g) => g.contacts(&x, r, margin, &mut buf),
                }
                for sc in &buf {
                    let h = carried_history(prev, g as u32, body.body(), sc);
                    let lever = sc.point - x;
                    let v_rel = p.s_vel[s] + p.s_omega[s].cross(&lever) - self.motions[g].velocity_at(&sc.point);
                    let mut di = 0.0;
                    if R {
                        di = (p.s_arm[s] + lever).norm();
                    }
                    let c = ContactData {
                        n: sc.normal,
                        delta: sc.overlap,
                        r_star: r,
                        m_star: 1.0 / p.s_inv_mass[s],
                        v_rel,
                    };
                    let rec = Pending { s: s as u32, g: g as u32, sc: *sc, lever, di };
                    if J || !self.batched {
                        scalar_contact::<D, R, J>(pc, &c, h, &rec, dt, recs);
                    } else {
                        lanes_buf.push::<D, R>((pc, dmp, dt), &c, &h, rec, recs);
                    }
                }
            }
        }
        lanes_buf.flush::<D, R>((pc, dmp, dt), recs);
    }
}

impl World {
    /// Skip the geometry queries of spheres far from each body (the default),
    /// or scan every sphere against every body each step. The state is
    /// bitwise the same either way; tests and benchmarks compare the two.
    #[doc(hidden)]
    pub fn set_near_lists(&mut self, on: bool) {
        self.near_lists = on;
    }

    /// Evaluate the particle–geometry contacts a batch at a time with the
    /// batched law (the default), or one at a time with the scalar law. The
    /// state is bitwise the same either way (JKR always takes the scalar law).
    #[doc(hidden)]
    pub fn set_geometry_batches(&mut self, on: bool) {
        self.geo_lanes = on;
    }

    /// Times a bounded geometry body's spheres were listed again between two
    /// Verlet builds, because its box left the one it was listed in.
    #[doc(hidden)]
    pub fn near_relists(&self) -> u64 {
        self.near.relists
    }

    /// Stage 4: every sphere against the geometry bodies.
    pub(super) fn geometry_forces(&mut self) {
        let pg = self.st.pg;
        if self.geometry.is_empty() {
            self.st.geo.clear();
            self.geo_shares.clear();
            rebuild_geo_start(&self.st.geo, &mut self.st.geo_start, self.st.particles.n_spheres());
        } else {
            let bounds: Vec<_> = self.geometry.iter().map(|g| g.bounds()).collect();
            let st = &self.st;
            let near = if self.near_lists {
                self.near.update(&self.geometry, &bounds, &st.particles, (&st.list, &st.domain), &pg);
                let filtered = self.near.filtered(&self.geometry, &bounds, &st.domain);
                (&self.near.mask[..], filtered, self.near.visit(filtered, self.geometry.len()))
            } else {
                (&[][..], 0, None)
            };
            let refs: Vec<GeomRef<'_>> = self.geometry.iter().map(|g| GeomRef::of(&**g)).collect();
            crate::dispatch_parts!(
                pg.parts,
                geometry_stage(
                    &pg,
                    &st.particles,
                    (&refs, &bounds),
                    near,
                    (&st.geo, &st.geo_start),
                    &mut self.geo_chunks,
                    (st.dt, self.geo_lanes)
                )
            );
            let refs: Vec<_> = self.geometry.iter().map(|g| g.motion().reference).collect();
            let n = self.st.particles.n_spheres();
            concat_records(
                &self.geo_chunks,
                &refs,
                (&mut self.st.geo, &mut self.geo_shares),
                (&mut self.st.geo_start, near.2, n),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{concat_records, grain, rebuild_geo_start, GeoContact, GRAIN};
    use crate::test_rng::Lcg;
    use nalgebra::Vector3;

    fn record(sphere: u32) -> GeoContact {
        let z = Vector3::zeros();
        GeoContact {
            sphere,
            geometry: 0,
            feature: 0,
            point: z,
            normal: Vector3::z(),
            overlap: 0.0,
            f_normal: z,
            f_tangential: z,
            torque: z,
            roll: 0.0,
            hist: Default::default(),
        }
    }

    #[test]
    fn geometry_record_index_counts_the_records_before_each_sphere() {
        // issue 10: the index is filled chunk by chunk in parallel; against a
        // plain count, for one chunk and for many, with empty
        // chunks, several records per sphere and records at chunk edges.
        let mut rng = Lcg(99);
        for n in [1, 7, 4 * GRAIN, 4 * GRAIN + 1, 20 * GRAIN + 37] {
            for fill in [0.0, 0.01, 0.3] {
                let mut geo = Vec::new();
                for s in 0..n as u32 {
                    let edge = (s as usize).is_multiple_of(GRAIN) || s as usize % GRAIN == GRAIN - 1;
                    let k = if rng.next() < fill || (fill > 0.0 && edge) { 1 + (rng.next() * 3.0) as usize } else { 0 };
                    geo.extend((0..k).map(|_| record(s)));
                }
                // Stale and longer: the index must not keep old entries.
                let mut start = vec![7u32; n + 50];
                rebuild_geo_start(&geo, &mut start, n);
                assert_eq!(start.len(), n + 1);
                for s in 0..=n {
                    let before = geo.iter().filter(|g| (g.sphere as usize) < s).count();
                    assert_eq!(start[s] as usize, before, "n {n}, fill {fill}, sphere {s}");
                }
            }
        }
    }

    #[test]
    fn index_filled_beside_the_records_equals_the_rebuilt_one() {
        // issue 10: concat_records fills the per-sphere index chunk by chunk
        // over each chunk's own sphere range; against rebuild_geo_start on
        // the concatenated records, for chunks over every sphere and over a
        // sparse visit list (empty chunks, spheres past the last visited
        // one, several records per sphere, none at all).
        let mut rng = Lcg(7);
        for n in [0usize, 1, 5, 3 * GRAIN + 17, 12 * GRAIN] {
            for sparse in [false, true] {
                for fill in [0.0, 0.2, 0.9] {
                    let visit: Option<Vec<u32>> = sparse.then(|| (0..n as u32).filter(|_| rng.next() < 0.3).collect());
                    let m = visit.as_ref().map_or(n, |v| v.len());
                    let g = grain(visit.as_deref());
                    let mut chunks = vec![Vec::new(); m.div_ceil(g).max(1)];
                    for k in 0..m {
                        let s = visit.as_ref().map_or(k as u32, |v| v[k]);
                        let recs = if rng.next() < fill { 1 + (rng.next() * 3.0) as usize } else { 0 };
                        chunks[k / g].extend((0..recs).map(|_| record(s)));
                    }
                    let (mut geo, mut shares, mut index) = (Vec::new(), Vec::new(), vec![9u32; n + 40]);
                    let refs = [Vector3::zeros()];
                    concat_records(&chunks, &refs, (&mut geo, &mut shares), (&mut index, visit.as_deref(), n));
                    let mut want = Vec::new();
                    rebuild_geo_start(&geo, &mut want, n);
                    assert_eq!(index, want, "n {n}, sparse {sparse}, fill {fill}");
                    assert_eq!(geo, chunks.concat());
                    assert_eq!(shares.len(), geo.len());
                }
            }
        }
    }
}
