//! Which geometry bodies each sphere can reach before their candidates are
//! next listed, so most spheres of a bed skip the geometry stage altogether:
//! fixed plane walls are listed at each Verlet build, bounded bodies (the
//! wheel's mesh) whenever their box leaves the box they were listed in.

use crate::dem::balance;
use crate::dem::geometry::{GeometryBody, PlaneWall};
use crate::dem::material::PairCoeffs;
use crate::dem::neighbor::{Domain, NeighborList, CHUNK};
use crate::dem::particles::Particles;
use nalgebra::Vector3;
use rayon::prelude::*;

/// A body's axis-aligned bounds, as [`GeometryBody::bounds`] gives them.
pub(super) type Bounds = Option<(Vector3<f64>, Vector3<f64>)>;

/// Which geometry bodies each sphere can reach before their next listing.
///
/// Fixed planes: a sphere moves at most skin/2 between list builds, so a plane
/// farther than r + skin/2 (+ the JKR margin) at a build cannot be touched
/// until the next one.
///
/// Bounded bodies that are not fixed planes (a mesh that moves, a moving
/// plane with bounds): listed in their box widened by an allowance, and
/// listed again when their box leaves that widened box. Between two listings
/// a sphere moves at most a skin (skin/2 to the list's reference position and
/// skin/2 back), so a sphere that was farther than r + skin (+ JKR margin)
/// from the widened box cannot reach the body's current box, and the stage's
/// own box test would have skipped it.
///
/// Bit g of `mask[s]` is set when sphere s is near body g; bodies beyond the
/// 32nd, unbounded bodies that are not fixed planes, and planes that moved
/// since they were listed are always queried.
#[derive(Debug, Clone, Default)]
pub(super) struct NearBodies {
    /// List build the masks belong to (`u64::MAX`: none yet).
    build: u64,
    /// Per sphere, the bits of the filtered bodies it is near.
    pub(super) mask: Vec<u32>,
    /// The spheres near any filtered body (`mask` ≠ 0), in index order: when
    /// every geometry body is filtered, the stage visits only these instead
    /// of scanning every sphere each step.
    pub(super) listed: Vec<u32>,
    /// (body, point, normal) of each filtered plane when the masks were made.
    planes: Vec<(usize, Vector3<f64>, Vector3<f64>)>,
    /// (body, lo, hi) of each listed bounded body: its box when listed,
    /// widened by the allowance.
    boxes: Vec<(usize, Vector3<f64>, Vector3<f64>)>,
    /// Times a bounded body was listed again between builds (a diagnostic).
    pub(super) relists: u64,
}

/// Point and normal of a plane wall with no velocity (`None` for anything else).
fn fixed_plane(g: &dyn GeometryBody) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let a: &dyn std::any::Any = g;
    let w = a.downcast_ref::<PlaneWall>()?;
    let m = w.motion;
    (m.velocity == Vector3::zeros() && m.angular_velocity == Vector3::zeros()).then_some((w.point, w.normal))
}

/// Whether box (lo, hi) lies inside (blo, bhi) on every axis that is not
/// periodic (positions wrap across a periodic axis, so it is never filtered).
fn inside(lo: &Vector3<f64>, hi: &Vector3<f64>, blo: &Vector3<f64>, bhi: &Vector3<f64>, dom: &Domain) -> bool {
    (0..3).all(|k| (k < 2 && dom.periodic[k]) || (lo[k] >= blo[k] && hi[k] <= bhi[k]))
}

impl NearBodies {
    /// No masks yet: the first step makes them.
    pub(super) fn new() -> Self {
        NearBodies { build: u64::MAX, ..Default::default() }
    }

    /// Forget the masks (they belong to the list they were made with).
    pub(super) fn invalidate(&mut self) {
        self.build = u64::MAX;
    }

    /// Make the masks current for this step: planes and boxes anew after a
    /// list build; otherwise only the bounded bodies whose box left the one
    /// they were listed in.
    pub(super) fn update(
        &mut self,
        geometry: &[Box<dyn GeometryBody>],
        bounds: &[Bounds],
        p: &Particles,
        (list, dom): (&NeighborList, &Domain),
        pg: &PairCoeffs,
    ) {
        let fresh = !(self.build == list.builds && self.mask.len() == p.n_spheres());
        if fresh {
            self.build = list.builds;
            self.list_planes(geometry, p, list, pg);
            self.boxes.clear();
        }
        let planes: u32 = self.planes.iter().map(|&(g, ..)| 1 << g).sum();
        // Bounded bodies listed afresh: every one after a build, else those
        // that left their box.
        let mut again: Vec<(usize, Vector3<f64>, Vector3<f64>)> = Vec::new();
        for (g, b) in bounds.iter().enumerate().take(32) {
            if planes & (1 << g) != 0 {
                continue;
            }
            let Some((lo, hi)) = b else { continue };
            let listed = self.boxes.iter().position(|e| e.0 == g);
            if let Some(i) = listed {
                let (_, blo, bhi) = self.boxes[i];
                if inside(lo, hi, &blo, &bhi, dom) {
                    continue;
                }
                self.boxes.swap_remove(i);
                self.relists += 1;
            }
            // Widen by a skin: listing again every skin of travel costs one
            // scan, against a scan every step before.
            let w = Vector3::repeat(list.skin);
            again.push((g, lo - w, hi + w));
        }
        if !fresh && again.is_empty() {
            return;
        }
        if !again.is_empty() {
            let bits: u32 = again.iter().map(|&(g, ..)| 1 << g).sum();
            let jkr = pg.parts.jkr;
            let skin = list.skin;
            let boxes = &again;
            let span = balance::open("geometry/near_boxes", self.mask.len().div_ceil(CHUNK));
            self.mask.par_chunks_mut(CHUNK).enumerate().for_each(|(c, ms)| {
                balance::chunk(&span, c, || {
                    for (k, m) in ms.iter_mut().enumerate() {
                        let s = c * CHUNK + k;
                        *m &= !bits;
                        // See `list_planes`: frozen spheres query no body.
                        if !p.s_active[s] {
                            continue;
                        }
                        let r = p.s_radius[s];
                        let margin = if jkr { -pg.jkr_break_overlap(r) } else { 0.0 };
                        let reach = (r + margin + skin) * 1.01;
                        let x = p.s_pos[s];
                        for &(g, blo, bhi) in boxes {
                            let near = (0..3).all(|a| {
                                (a < 2 && dom.periodic[a]) || (x[a] + reach >= blo[a] && x[a] - reach <= bhi[a])
                            });
                            if near {
                                *m |= 1 << g;
                            }
                        }
                    }
                })
            });
            balance::close(span);
            self.boxes.extend(again);
        }
        self.listed.clear();
        self.listed.extend(self.mask.iter().enumerate().filter(|(_, m)| **m != 0).map(|(s, _)| s as u32));
    }

    /// The plane bits of every sphere (all other bits cleared).
    fn list_planes(&mut self, geometry: &[Box<dyn GeometryBody>], p: &Particles, list: &NeighborList, pg: &PairCoeffs) {
        self.planes.clear();
        for (g, body) in geometry.iter().enumerate().take(32) {
            if let Some((x0, nrm)) = fixed_plane(&**body) {
                self.planes.push((g, x0, nrm));
            }
        }
        let half_skin = 0.5 * list.skin;
        let jkr = pg.parts.jkr;
        let planes = &self.planes;
        self.mask.resize(p.n_spheres(), 0);
        let span = balance::open("geometry/near_planes", self.mask.len().div_ceil(CHUNK));
        self.mask.par_chunks_mut(CHUNK).enumerate().for_each(|(c, ms)| {
            balance::chunk(&span, c, || {
                for (k, m) in ms.iter_mut().enumerate() {
                    let s = c * CHUNK + k;
                    *m = 0;
                    // A frozen sphere queries no body (the geometry stage skips
                    // it), and waking one invalidates the list, whose next build
                    // makes every mask afresh: frozen soil is neither tested nor
                    // visited.
                    if !p.s_active[s] {
                        continue;
                    }
                    let r = p.s_radius[s];
                    let margin = if jkr { -pg.jkr_break_overlap(r) } else { 0.0 };
                    // 1 % slack over the bound keeps rounding on the safe side.
                    let reach = (r + margin + half_skin) * 1.01;
                    for &(g, x0, nrm) in planes {
                        if (p.s_pos[s] - x0).dot(&nrm) < reach {
                            *m |= 1 << g;
                        }
                    }
                }
            })
        });
        balance::close(span);
    }

    /// The spheres the stage must visit when every body is filtered
    /// (`filtered` as [`NearBodies::filtered`] returns it); `None`: all.
    pub(super) fn visit(&self, filtered: u32, bodies: usize) -> Option<&[u32]> {
        (bodies <= 32 && (0..bodies).all(|g| filtered & (1 << g) != 0)).then_some(&self.listed[..])
    }

    /// Bits of the bodies whose queries the masks may skip this step: the
    /// planes still where they were listed, the bounded bodies still inside
    /// their listing box.
    pub(super) fn filtered(&self, geometry: &[Box<dyn GeometryBody>], bounds: &[Bounds], dom: &Domain) -> u32 {
        let mut bits = 0u32;
        for &(g, x0, nrm) in &self.planes {
            if fixed_plane(&*geometry[g]) == Some((x0, nrm)) {
                bits |= 1 << g;
            }
        }
        for &(g, blo, bhi) in &self.boxes {
            if let Some(Some((lo, hi))) = bounds.get(g) {
                if inside(lo, hi, &blo, &bhi, dom) {
                    bits |= 1 << g;
                }
            }
        }
        bits
    }
}
