//! Which fixed plane walls each sphere can reach before the next list
//! build, so most spheres of a bed skip the wall queries.

use crate::dem::geometry::{GeometryBody, PlaneWall};
use crate::dem::material::PairCoeffs;
use crate::dem::neighbor::{NeighborList, CHUNK};
use crate::dem::particles::Particles;
use nalgebra::Vector3;
use rayon::prelude::*;

/// Which fixed plane walls each sphere can reach before the next list build.
///
/// A sphere moves at most skin/2 between builds, so a plane farther than
/// r + skin/2 (+ the JKR margin) at a build cannot be touched until the next
/// one: most spheres of a bed then skip the plane queries altogether. Bit g of
/// `mask[s]` is set when sphere s is near body g; bodies that are not planes,
/// planes beyond the 32nd, and planes that moved since the masks were made are
/// always queried.
#[derive(Debug, Clone, Default)]
pub(super) struct NearPlanes {
    /// List build the masks belong to (`u64::MAX`: none yet).
    build: u64,
    /// Per sphere, the bits of the filtered planes it is near.
    pub(super) mask: Vec<u32>,
    /// The spheres near any filtered plane (`mask` ≠ 0), in index order: when
    /// every geometry body is a filtered plane, the stage visits only these
    /// instead of scanning every sphere each step (a bed's few wall spheres).
    pub(super) listed: Vec<u32>,
    /// (body, point, normal) of each filtered plane when the masks were made.
    planes: Vec<(usize, Vector3<f64>, Vector3<f64>)>,
}

/// Point and normal of a plane wall with no velocity (`None` for anything else).
fn fixed_plane(g: &dyn GeometryBody) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let a: &dyn std::any::Any = g;
    let w = a.downcast_ref::<PlaneWall>()?;
    let m = w.motion;
    (m.velocity == Vector3::zeros() && m.angular_velocity == Vector3::zeros()).then_some((w.point, w.normal))
}

impl NearPlanes {
    /// No masks yet: the first step makes them.
    pub(super) fn new() -> Self {
        NearPlanes { build: u64::MAX, ..Default::default() }
    }

    /// Forget the masks (they belong to the list they were made with).
    pub(super) fn invalidate(&mut self) {
        self.build = u64::MAX;
    }

    pub(super) fn update(
        &mut self,
        geometry: &[Box<dyn GeometryBody>],
        p: &Particles,
        list: &NeighborList,
        pg: &PairCoeffs,
    ) {
        if self.build == list.builds && self.mask.len() == p.n_spheres() {
            return;
        }
        self.build = list.builds;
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
        self.mask.par_chunks_mut(CHUNK).enumerate().for_each(|(c, ms)| {
            for (k, m) in ms.iter_mut().enumerate() {
                let s = c * CHUNK + k;
                let r = p.s_radius[s];
                let margin = if jkr { -pg.jkr_break_overlap(r) } else { 0.0 };
                // 1 % slack over the bound keeps rounding on the safe side.
                let reach = (r + margin + half_skin) * 1.01;
                *m = 0;
                for &(g, x0, nrm) in planes {
                    if (p.s_pos[s] - x0).dot(&nrm) < reach {
                        *m |= 1 << g;
                    }
                }
            }
        });
        self.listed.clear();
        self.listed.extend(self.mask.iter().enumerate().filter(|(_, m)| **m != 0).map(|(s, _)| s as u32));
    }

    /// The spheres the stage must visit when every body is a filtered plane
    /// (`filtered` as [`NearPlanes::filtered`] returns it); `None`: all.
    pub(super) fn visit(&self, filtered: u32, bodies: usize) -> Option<&[u32]> {
        (bodies <= 32 && (0..bodies).all(|g| filtered & (1 << g) != 0)).then_some(&self.listed[..])
    }

    /// Bits of the bodies whose queries the masks may skip this step.
    pub(super) fn filtered(&self, geometry: &[Box<dyn GeometryBody>]) -> u32 {
        let mut bits = 0u32;
        for &(g, x0, nrm) in &self.planes {
            if fixed_plane(&*geometry[g]) == Some((x0, nrm)) {
                bits |= 1 << g;
            }
        }
        bits
    }
}
