//! Uniform grid over a mesh's triangles, so that a sphere query only looks at
//! the triangles in the cells its bounding box touches.
//!
//! A uniform grid rather than a BVH: the meshes here (wheel, box walls) are
//! small and evenly tessellated, the grid is built once in the mesh's own
//! frame (a moving mesh is queried in body coordinates), and a cell lookup is
//! a few integer operations, cheaper per query than a tree descent.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Most cells a grid may have; a finer requested cell size is coarsened.
const MAX_CELLS: usize = 1 << 21;

/// Triangle lists per cell, in compressed-row form.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TriGrid {
    origin: Vector3<f64>,
    cell: f64,
    dims: [usize; 3],
    cell_start: Vec<u32>,
    items: Vec<u32>,
}

fn tri_aabb(v: &[Vector3<f64>], t: &[u32; 3]) -> (Vector3<f64>, Vector3<f64>) {
    let a = v[t[0] as usize];
    let b = v[t[1] as usize];
    let c = v[t[2] as usize];
    (a.inf(&b).inf(&c), a.sup(&b).sup(&c))
}

impl TriGrid {
    /// Build over the given triangles. `cell` overrides the cell size; the
    /// default is the median over triangles of the middle extent of their
    /// bounding boxes, a length of the order of a triangle's size that long
    /// thin triangles (rim strips) do not inflate.
    pub fn build(vertices: &[Vector3<f64>], triangles: &[[u32; 3]], cell: Option<f64>) -> TriGrid {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        let mut mids = Vec::with_capacity(triangles.len());
        for t in triangles {
            let (a, b) = tri_aabb(vertices, t);
            lo = lo.inf(&a);
            hi = hi.sup(&b);
            let mut e = [b.x - a.x, b.y - a.y, b.z - a.z];
            e.sort_by(|x, y| x.total_cmp(y));
            mids.push(e[1]);
        }
        if triangles.is_empty() {
            lo = Vector3::zeros();
            hi = Vector3::zeros();
        }
        let ext = hi - lo;
        let diag = ext.norm().max(1e-300);
        // Pad so that points on the boundary fall inside.
        let pad = 1e-9 * diag;
        lo -= Vector3::repeat(pad);
        let ext = ext + Vector3::repeat(2.0 * pad);
        let mut cell = match cell {
            Some(c) if c.is_finite() && c > 0.0 => c,
            _ => {
                mids.sort_by(|x, y| x.total_cmp(y));
                let m = mids.get(mids.len() / 2).copied().unwrap_or(diag);
                if m > 1e-6 * diag {
                    m
                } else {
                    diag / 16.0
                }
            }
        };
        let dims_for = |cell: f64| -> [usize; 3] {
            [
                ((ext.x / cell).ceil() as usize).max(1),
                ((ext.y / cell).ceil() as usize).max(1),
                ((ext.z / cell).ceil() as usize).max(1),
            ]
        };
        let mut dims = dims_for(cell);
        while dims[0].saturating_mul(dims[1]).saturating_mul(dims[2]) > MAX_CELLS {
            cell *= 1.25;
            dims = dims_for(cell);
        }
        let mut grid = TriGrid { origin: lo, cell, dims, cell_start: Vec::new(), items: Vec::new() };
        let ncell = dims[0] * dims[1] * dims[2];
        let mut count = vec![0u32; ncell + 1];
        for t in triangles {
            grid.for_tri_cells(vertices, t, |c| count[c] += 1);
        }
        let mut start = vec![0u32; ncell + 1];
        for c in 0..ncell {
            start[c + 1] = start[c] + count[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[ncell] as usize];
        for (ti, t) in triangles.iter().enumerate() {
            grid.for_tri_cells(vertices, t, |c| {
                items[fill[c] as usize] = ti as u32;
                fill[c] += 1;
            });
        }
        grid.cell_start = start;
        grid.items = items;
        grid
    }

    /// Cell edge length.
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Number of cells along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    fn cell_range(&self, lo: &Vector3<f64>, hi: &Vector3<f64>) -> Option<([usize; 3], [usize; 3])> {
        let mut i0 = [0usize; 3];
        let mut i1 = [0usize; 3];
        for d in 0..3 {
            let a = (lo[d] - self.origin[d]) / self.cell;
            let b = (hi[d] - self.origin[d]) / self.cell;
            let n = self.dims[d] as f64;
            if !(b >= 0.0 && a < n) {
                return None;
            }
            i0[d] = a.max(0.0) as usize;
            i1[d] = (b as usize).min(self.dims[d] - 1);
        }
        Some((i0, i1))
    }

    /// Does the triangle's plane pass through cell `(x, y, z)`? Large
    /// triangles (side discs, box walls) have bounding boxes covering many
    /// cells their plane never reaches; listing them there would make every
    /// query nearby test them.
    fn plane_hits_cell(&self, n: &Vector3<f64>, p0: &Vector3<f64>, x: usize, y: usize, z: usize) -> bool {
        let h = 0.5 * self.cell;
        let centre = self.origin + Vector3::new(x as f64 + 0.5, y as f64 + 0.5, z as f64 + 0.5) * self.cell;
        let reach = h * (n.x.abs() + n.y.abs() + n.z.abs());
        // Slack so rounding never drops a triangle touching the cell's face.
        (centre - p0).dot(n).abs() <= reach * (1.0 + 1e-9) + 1e-12 * self.cell
    }

    fn for_tri_cells(&self, v: &[Vector3<f64>], t: &[u32; 3], mut f: impl FnMut(usize)) {
        let (a, b) = tri_aabb(v, t);
        let Some((i0, i1)) = self.cell_range(&a, &b) else { return };
        let p0 = v[t[0] as usize];
        let n = (v[t[1] as usize] - p0).cross(&(v[t[2] as usize] - p0));
        let n = n.try_normalize(0.0);
        for z in i0[2]..=i1[2] {
            for y in i0[1]..=i1[1] {
                let row = (z * self.dims[1] + y) * self.dims[0];
                for x in i0[0]..=i1[0] {
                    if n.as_ref().is_none_or(|n| self.plane_hits_cell(n, &p0, x, y, z)) {
                        f(row + x);
                    }
                }
            }
        }
    }

    fn for_cells(&self, i0: [usize; 3], i1: [usize; 3], mut f: impl FnMut(usize)) {
        for z in i0[2]..=i1[2] {
            for y in i0[1]..=i1[1] {
                let row = (z * self.dims[1] + y) * self.dims[0];
                for x in i0[0]..=i1[0] {
                    f(row + x);
                }
            }
        }
    }

    /// Append to `out` the triangles of the cells overlapping the box
    /// `[lo, hi]`, sorted and without repeats (a triangle spanning several
    /// cells is listed once).
    pub fn query_aabb(&self, lo: &Vector3<f64>, hi: &Vector3<f64>, out: &mut Vec<u32>) {
        let start = out.len();
        if let Some((i0, i1)) = self.cell_range(lo, hi) {
            self.for_cells(i0, i1, |c| {
                let a = self.cell_start[c] as usize;
                let b = self.cell_start[c + 1] as usize;
                out.extend_from_slice(&self.items[a..b]);
            });
        }
        out[start..].sort_unstable();
        let mut w = start;
        for r in start..out.len() {
            if w == start || out[r] != out[w - 1] {
                out[w] = out[r];
                w += 1;
            }
        }
        out.truncate(w);
    }
}
