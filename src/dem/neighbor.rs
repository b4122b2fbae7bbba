//! Neighbour search: a cell grid filled by counting sort, and a Verlet list of
//! sphere pairs within `r_i + r_j + skin`, rebuilt when any active sphere has
//! moved more than skin/2 since the last build. Contact history is carried
//! across rebuilds and reorders by matching pairs through the previous list
//! (via the reorder permutation), and across freezing by a side store keyed
//! by sphere tags.

use crate::dem::balance;
use crate::dem::contact::History;
use crate::dem::particles::Particles;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Spheres per parallel work item; fixed so the partition (and so every
/// result) is independent of the thread count.
pub const CHUNK: usize = 512;

/// The simulation domain. Periodic axes wrap at `lo`/`hi`; on the others the
/// bounds only size the grid (walls are geometry bodies).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    /// Lower corner [m].
    pub lo: Vector3<f64>,
    /// Upper corner [m].
    pub hi: Vector3<f64>,
    /// Periodicity along x and y.
    pub periodic: [bool; 2],
}

impl Domain {
    /// Minimum-image correction of a separation vector.
    #[inline(always)]
    pub fn min_image(&self, d: &mut Vector3<f64>) {
        for k in 0..2 {
            if self.periodic[k] {
                let l = self.hi[k] - self.lo[k];
                if d[k] > 0.5 * l {
                    d[k] -= l;
                } else if d[k] < -0.5 * l {
                    d[k] += l;
                }
            }
        }
    }
    /// Wrap a position into the periodic box.
    #[inline(always)]
    pub fn wrap(&self, p: &mut Vector3<f64>) {
        for k in 0..2 {
            if self.periodic[k] {
                let l = self.hi[k] - self.lo[k];
                if p[k] >= self.hi[k] {
                    p[k] -= l * ((p[k] - self.lo[k]) / l).floor();
                } else if p[k] < self.lo[k] {
                    p[k] += l * ((self.hi[k] - p[k]) / l).floor();
                }
                if p[k] >= self.hi[k] {
                    p[k] = self.lo[k];
                }
            }
        }
    }
}

/// A uniform grid over the spheres, items sorted by cell.
///
/// Cells are numbered with the axis of fewest cells varying fastest and the
/// axis of most cells slowest, so that a cell's neighbours lie within
/// ±(n_fast·n_mid + n_fast + 1) of it whatever the bed's length: reordering
/// particles by cell then keeps every neighbour within a window that does not
/// grow with the number of particles (a long bed numbered along its length
/// fastest would put the layer above ~n_x·n_y cells away).
#[derive(Debug, Clone, Default)]
pub struct Grid {
    lo: Vector3<f64>,
    inv_h: Vector3<f64>,
    n: [usize; 3],
    /// Linear-index stride of each axis.
    stride: [usize; 3],
    periodic: [bool; 3],
    /// Items of cell c are `items[start[c]..start[c+1]]`.
    pub start: Vec<u32>,
    /// Item indices in cell order (stable within a cell).
    pub items: Vec<u32>,
}

impl Grid {
    /// Bin `points` into cells of edge ≥ `h`.
    pub fn build(points: &[Vector3<f64>], h: f64, dom: &Domain) -> Grid {
        let mut lo = Vector3::repeat(f64::MAX);
        let mut hi = Vector3::repeat(f64::MIN);
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if points.is_empty() {
            lo = Vector3::zeros();
            hi = Vector3::zeros();
        }
        let mut h = h.max(1e-12);
        let cap = 8 * points.len() + 1024;
        let mut g;
        loop {
            g = Grid { periodic: [dom.periodic[0], dom.periodic[1], false], ..Default::default() };
            for k in 0..3 {
                if k < 2 && dom.periodic[k] {
                    let l = dom.hi[k] - dom.lo[k];
                    let n = ((l / h).floor() as usize).max(1);
                    g.n[k] = n;
                    g.lo[k] = dom.lo[k];
                    g.inv_h[k] = n as f64 / l;
                } else {
                    let n = (((hi[k] - lo[k]) / h).floor() as usize) + 1;
                    g.n[k] = n;
                    g.lo[k] = lo[k];
                    g.inv_h[k] = 1.0 / h;
                }
            }
            if g.n[0].saturating_mul(g.n[1]).saturating_mul(g.n[2]) <= cap {
                break;
            }
            h *= 1.5;
        }
        let ncell = g.n[0] * g.n[1] * g.n[2];
        let mut axes = [0usize, 1, 2];
        // Stable: ties keep x before y before z.
        axes.sort_by_key(|&k| g.n[k]);
        let mut st = 1;
        for &k in &axes {
            g.stride[k] = st;
            st *= g.n[k];
        }
        // In parallel: on the paper's bed (184 k spheres) the serial binning
        // was a sixth of a list build on two threads.
        let cells: Vec<u32> = points.par_iter().with_min_len(4096).map(|p| g.cell_of(p) as u32).collect();
        let mut count = vec![0u32; ncell + 1];
        for &c in &cells {
            count[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; points.len()];
        for (i, &c) in cells.iter().enumerate() {
            items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        g.start = count;
        g.items = items;
        g
    }

    #[inline]
    fn coord(&self, p: &Vector3<f64>) -> [usize; 3] {
        let mut c = [0usize; 3];
        for k in 0..3 {
            let x = ((p[k] - self.lo[k]) * self.inv_h[k]).floor();
            let n = self.n[k] as isize;
            let mut i = x as isize;
            if self.periodic[k] {
                i = i.rem_euclid(n);
            } else {
                i = i.clamp(0, n - 1);
            }
            c[k] = i as usize;
        }
        c
    }

    /// Linear cell index of a point.
    #[inline]
    pub fn cell_of(&self, p: &Vector3<f64>) -> usize {
        let c = self.coord(p);
        c[0] * self.stride[0] + c[1] * self.stride[1] + c[2] * self.stride[2]
    }

    /// Each axis's distinct cell indices of the 3×3×3 block around `p`:
    /// `r[k][..len[k]]` (fewer than three where the grid ends, or where a
    /// periodic axis has fewer than three cells).
    #[inline]
    fn block_axes(&self, p: &Vector3<f64>) -> ([[usize; 3]; 3], [usize; 3]) {
        let c = self.coord(p);
        let mut r: [[usize; 3]; 3] = [[0; 3]; 3];
        let mut len = [0usize; 3];
        for k in 0..3 {
            let n = self.n[k] as isize;
            let ci = c[k] as isize;
            for d in -1isize..=1 {
                let mut i = ci + d;
                if self.periodic[k] {
                    i = i.rem_euclid(n);
                } else if i < 0 || i >= n {
                    continue;
                }
                let i = i as usize;
                if !r[k][..len[k]].contains(&i) {
                    r[k][len[k]] = i;
                    len[k] += 1;
                }
            }
        }
        (r, len)
    }

    /// Call `f` with each distinct cell of the 3×3×3 block around `p`.
    #[inline]
    pub fn for_each_neighbor_cell(&self, p: &Vector3<f64>, mut f: impl FnMut(usize)) {
        let (r, len) = self.block_axes(p);
        let s = self.stride;
        for &z in &r[2][..len[2]] {
            for &y in &r[1][..len[1]] {
                let base = z * s[2] + y * s[1];
                for &x in &r[0][..len[0]] {
                    f(base + x * s[0]);
                }
            }
        }
    }

    /// The cells of the 3×3×3 block around `p` (those of
    /// [`Grid::for_each_neighbor_cell`]) as runs of consecutive cell indices:
    /// `f(first, last)` for each run. Along the axis of stride 1 a block's
    /// cells are neighbours in `start`, so the items of a run are one slice of
    /// `items` (three cells at once where the block does not wrap).
    #[inline]
    pub fn for_each_neighbor_run(&self, p: &Vector3<f64>, mut f: impl FnMut(usize, usize)) {
        let (r, len) = self.block_axes(p);
        let s = self.stride;
        // The axis of stride 1 innermost (the others in any order: a run's
        // cells, and so the set of cells, are the same).
        let k0 = (0..3).find(|&k| s[k] == 1).unwrap_or(0);
        let (k1, k2) = ((k0 + 1) % 3, (k0 + 2) % 3);
        for &b in &r[k2][..len[k2]] {
            for &a in &r[k1][..len[k1]] {
                let base = b * s[k2] + a * s[k1];
                // The block's cells along the axis, in index order (where it
                // wrapped they are not): runs of consecutive indices.
                let mut xs = r[k0];
                let xs = &mut xs[..len[k0]];
                xs.sort_unstable();
                let mut k = 0;
                while k < xs.len() {
                    let first = xs[k];
                    let mut last = first;
                    while k + 1 < xs.len() && xs[k + 1] == last + 1 {
                        k += 1;
                        last += 1;
                    }
                    f(base + first, base + last);
                    k += 1;
                }
            }
        }
    }
}

/// A half Verlet list (each pair once, i < j) in rows by i, with the reverse
/// index for gathering, and the contact history of every listed pair.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct NeighborList {
    /// Verlet skin [m].
    pub skin: f64,
    /// First sphere of each pair.
    pub pair_i: Vec<u32>,
    /// Second sphere of each pair.
    pub pair_j: Vec<u32>,
    /// History of each pair, oriented as i relative to j.
    pub hist: Vec<History>,
    /// Pairs with first sphere s: `row_start[s]..row_start[s+1]`.
    pub row_start: Vec<u32>,
    /// Pairs with second sphere s: `rev_pair[rev_start[s]..rev_start[s+1]]`.
    pub rev_start: Vec<u32>,
    /// See `rev_start`.
    pub rev_pair: Vec<u32>,
    /// Position of each pair in `rev_pair` (the inverse permutation), so the
    /// force stage can write the partner's share where the gather reads it in order.
    pub rev_pos: Vec<u32>,
    /// Sphere positions at the last build.
    pub ref_pos: Vec<Vector3<f64>>,
    /// Histories of touching pairs whose spheres are both frozen (not listed),
    /// as (lower tag, higher tag, history oriented lower relative to higher), sorted.
    pub frozen_hist: Vec<(u32, u32, History)>,
    /// False when the list must be rebuilt before the next force evaluation.
    pub valid: bool,
    /// Number of builds so far.
    pub builds: u64,
}

impl NeighborList {
    /// Whether any active sphere moved more than skin/2 since the last build.
    pub fn needs_rebuild(&self, p: &Particles, dom: &Domain) -> bool {
        if !self.valid || self.ref_pos.len() != p.n_spheres() {
            return true;
        }
        let lim2 = 0.25 * self.skin * self.skin;
        let moved = |range: std::ops::Range<usize>| {
            range.into_iter().any(|s| {
                if !p.s_active[s] {
                    return false;
                }
                let mut d = p.s_pos[s] - self.ref_pos[s];
                dom.min_image(&mut d);
                d.norm_squared() > lim2
            })
        };
        let n = p.n_spheres();
        if n <= 4 * CHUNK {
            moved(0..n)
        } else {
            let span = balance::open("neighbors/moved", n.div_ceil(CHUNK));
            let any = (0..n.div_ceil(CHUNK))
                .into_par_iter()
                .any(|c| balance::chunk(&span, c, || moved(c * CHUNK..((c + 1) * CHUNK).min(n))));
            balance::close(span);
            any
        }
    }

    /// Move the history of touching pairs whose spheres are both frozen into
    /// the side store: such pairs leave the list (they cost nothing) but keep
    /// their history for when a partner wakes up. Call before any reorder.
    pub fn park_frozen(&mut self, p: &Particles) {
        let n = p.n_spheres();
        let mut parked = false;
        for k in 0..self.pair_i.len() {
            let h = self.hist[k];
            let (i, j) = (self.pair_i[k] as usize, self.pair_j[k] as usize);
            if !h.touching || i >= n || j >= n || p.s_active[i] || p.s_active[j] {
                continue;
            }
            let (ti, tj) = (p.s_tag[i], p.s_tag[j]);
            let h = if ti < tj { h } else { negate(h) };
            self.frozen_hist.push((ti.min(tj), ti.max(tj), h));
            parked = true;
        }
        if parked {
            self.frozen_hist.sort_by_key(|e| (e.0, e.1));
            self.frozen_hist.dedup_by_key(|e| (e.0, e.1));
        }
    }

    /// Rebuild the list from the current positions. `prev` maps each current
    /// sphere index to its index in the old list (identity without a reorder).
    pub fn rebuild(&mut self, p: &Particles, dom: &Domain, prev: Option<&[u32]>) {
        let n = p.n_spheres();
        let rmax = p.s_radius.iter().copied().fold(0.0, f64::max);
        let skin = self.skin;
        let grid = Grid::build(&p.s_pos, 2.0 * rmax + skin, dom);
        // Cells holding an active sphere: a frozen sphere pairs only with
        // active ones, so it skips every other cell, and soil frozen far from
        // any active sphere costs 27 flag reads per build, not a search.
        let cell_active: Vec<bool> = (0..grid.start.len() - 1)
            .into_par_iter()
            .map(|c| {
                grid.items[grid.start[c] as usize..grid.start[c + 1] as usize].iter().any(|&j| p.s_active[j as usize])
            })
            .collect();
        // Cells with an active cell among their 27: a frozen sphere anywhere
        // else has no partner at all and skips its search with one read (on
        // the paper's bed, most of the bed). Marked from one active sphere of
        // each active cell, whose block is the cell's own; read only for
        // frozen spheres, so not made when there are none.
        let mut near_active = Vec::new();
        if p.s_active.iter().any(|&a| !a) {
            near_active.resize(cell_active.len(), false);
            for c in (0..cell_active.len()).filter(|&c| cell_active[c]) {
                let (s, e) = (grid.start[c] as usize, grid.start[c + 1] as usize);
                if let Some(&j) = grid.items[s..e].iter().find(|&&j| p.s_active[j as usize]) {
                    grid.for_each_neighbor_cell(&p.s_pos[j as usize], |cell| near_active[cell] = true);
                }
            }
        }
        let nch = n.div_ceil(CHUNK);
        // Read once: inside the search the compiled loop loaded the flags
        // from memory for every candidate (11 % of its samples in a profile).
        let periodic = dom.periodic[0] || dom.periodic[1];
        let span = balance::open("neighbors/rows", nch);
        // Leaves of at most two chunks: the active spheres' rows, nearly all
        // of the work, lie in a few stretches of the bed, and rayon splits a
        // run only when another thread steals from it.
        let rows: Vec<(Vec<u32>, Vec<u32>)> = (0..nch)
            .into_par_iter()
            .with_max_len(2)
            .map(|c| {
                balance::chunk(&span, c, || {
                    let (a, b) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
                    let mut counts = Vec::with_capacity(b - a);
                    let mut js = Vec::with_capacity((b - a) * 8);
                    for i in a..b {
                        let before = js.len();
                        let xi = p.s_pos[i];
                        let ri = p.s_radius[i];
                        let bi = p.s_body[i];
                        let ai = p.s_active[i];
                        if !ai && !near_active[grid.cell_of(&xi)] {
                            counts.push(0);
                            continue;
                        }
                        // The candidates of cells first..=last, kept when
                        // within reach, of another body and (for a frozen
                        // sphere) active; the distance first, as most fail it.
                        let mut scan = |first: usize, last: usize| {
                            let (s, e) = (grid.start[first] as usize, grid.start[last + 1] as usize);
                            for &j in &grid.items[s..e] {
                                let ju = j as usize;
                                if ju <= i {
                                    continue;
                                }
                                let mut d = xi - p.s_pos[ju];
                                if periodic {
                                    dom.min_image(&mut d);
                                }
                                let cut = ri + p.s_radius[ju] + skin;
                                if d.norm_squared() < cut * cut && p.s_body[ju] != bi && (ai || p.s_active[ju]) {
                                    js.push(j);
                                }
                            }
                        };
                        if ai {
                            grid.for_each_neighbor_run(&xi, &mut scan);
                        } else {
                            grid.for_each_neighbor_cell(&xi, |cell| {
                                if cell_active[cell] {
                                    scan(cell, cell)
                                }
                            });
                        }
                        // Sorting a row makes it independent of cell layout, and
                        // keeps j accesses monotone.
                        js[before..].sort_unstable();
                        counts.push((js.len() - before) as u32);
                    }
                    (counts, js)
                })
            })
            .collect();
        balance::close(span);
        let (row_start, pair_i, pair_j) = concat_rows(&rows, n);
        let np = pair_j.len();
        // Carry history over from the old list.
        let old = (&self.row_start, &self.pair_j, &self.hist);
        let mut hist = vec![History::default(); np];
        let lookup = |i: usize, j: usize| -> Option<History> {
            let (oi, oj) = match prev {
                Some(m) => (m[i] as usize, m[j] as usize),
                None => (i, j),
            };
            let (lo, hi, flip) = if oi < oj { (oi, oj, false) } else { (oj, oi, true) };
            if lo + 1 >= old.0.len() {
                return None;
            }
            let (a, b) = (old.0[lo] as usize, old.0[lo + 1] as usize);
            old.1[a..b].iter().position(|&x| x as usize == hi).map(|k| {
                let h = old.2[a + k];
                if flip {
                    negate(h)
                } else {
                    h
                }
            })
        };
        let span = balance::open("neighbors/history", np.div_ceil(CHUNK));
        hist.par_chunks_mut(CHUNK).enumerate().for_each(|(c, hs)| {
            balance::chunk(&span, c, || {
                for (k, h) in hs.iter_mut().enumerate() {
                    let q = c * CHUNK + k;
                    if let Some(o) = lookup(pair_i[q] as usize, pair_j[q] as usize) {
                        *h = o;
                    }
                }
            })
        });
        balance::close(span);
        if !self.frozen_hist.is_empty() {
            let mut used = vec![false; self.frozen_hist.len()];
            for q in 0..np {
                if hist[q].touching {
                    continue;
                }
                let (ti, tj) = (p.s_tag[pair_i[q] as usize], p.s_tag[pair_j[q] as usize]);
                let key = (ti.min(tj), ti.max(tj));
                if let Ok(k) = self.frozen_hist.binary_search_by_key(&key, |e| (e.0, e.1)) {
                    let h = self.frozen_hist[k].2;
                    hist[q] = if ti < tj { h } else { negate(h) };
                    used[k] = true;
                }
            }
            let mut k = 0;
            self.frozen_hist.retain(|_| {
                k += 1;
                !used[k - 1]
            });
        }
        // Reverse index by counting sort on j.
        let mut rev_start = vec![0u32; n + 1];
        for &j in &pair_j {
            rev_start[j as usize + 1] += 1;
        }
        for s in 0..n {
            rev_start[s + 1] += rev_start[s];
        }
        let mut fill = rev_start.clone();
        let mut rev_pair = vec![0u32; np];
        let mut rev_pos = vec![0u32; np];
        for (q, &j) in pair_j.iter().enumerate() {
            rev_pair[fill[j as usize] as usize] = q as u32;
            rev_pos[q] = fill[j as usize];
            fill[j as usize] += 1;
        }
        self.pair_i = pair_i;
        self.pair_j = pair_j;
        self.hist = hist;
        self.row_start = row_start;
        self.rev_start = rev_start;
        self.rev_pair = rev_pair;
        self.rev_pos = rev_pos;
        self.ref_pos.resize(n, Vector3::zeros());
        self.ref_pos.par_chunks_mut(CHUNK).zip(p.s_pos.par_chunks(CHUNK)).for_each(|(r, x)| r.copy_from_slice(x));
        self.valid = true;
        self.builds += 1;
    }
}

/// `v` cut into consecutive pieces of lengths `lens` (summing to its length).
fn pieces<T>(mut v: &mut [T], lens: impl Iterator<Item = usize>) -> Vec<&mut [T]> {
    let mut out = Vec::new();
    for l in lens {
        let (a, b) = std::mem::take(&mut v).split_at_mut(l);
        out.push(a);
        v = b;
    }
    out
}

/// The list's rows from the chunks' (counts, partners) of `n` spheres: row
/// starts, and each pair's sphere and partner. Every chunk fills its own
/// rows in parallel: on a large bed these arrays are tens of megabytes, and
/// their serial fill was the largest serial part of a build (issue 10 item 2).
fn concat_rows(rows: &[(Vec<u32>, Vec<u32>)], n: usize) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let mut first = Vec::with_capacity(rows.len() + 1);
    first.push(0usize);
    for (_, js) in rows {
        first.push(first[first.len() - 1] + js.len());
    }
    let np = first[rows.len()];
    let (mut row_start, mut pair_i, mut pair_j) = (vec![0u32; n + 1], vec![0u32; np], vec![0u32; np]);
    let lens = || rows.iter().map(|r| r.1.len());
    let (pis, pjs) = (pieces(&mut pair_i, lens()), pieces(&mut pair_j, lens()));
    let span = balance::open("neighbors/concat", rows.len());
    row_start[1..].par_chunks_mut(CHUNK).zip(pis.into_par_iter().zip(pjs.into_par_iter())).enumerate().for_each(
        |(c, (starts, (pi, pj)))| {
            balance::chunk(&span, c, || {
                let (counts, js) = &rows[c];
                pj.copy_from_slice(js);
                let (mut end, mut q) = (first[c], 0);
                for (k, (&m, st)) in counts.iter().zip(starts.iter_mut()).enumerate() {
                    pi[q..q + m as usize].fill((c * CHUNK + k) as u32);
                    q += m as usize;
                    end += m as usize;
                    *st = end as u32;
                }
            })
        },
    );
    balance::close(span);
    (row_start, pair_i, pair_j)
}

#[inline]
fn negate(mut h: History) -> History {
    for x in &mut h.xi {
        *x = -*x;
    }
    h
}

/// Order of bodies by the grid cell of their centre of mass (new → old), for
/// memory locality.
pub fn cell_order(p: &Particles, h: f64, dom: &Domain) -> Vec<u32> {
    let pts: Vec<Vector3<f64>> = p.body.iter().map(|k| k.pos).collect();
    Grid::build(&pts, h, dom).items
}

#[cfg(test)]
mod tests {
    use super::{concat_rows, Domain, Grid, CHUNK};
    use crate::test_rng::Lcg;
    use nalgebra::Vector3;

    #[test]
    fn neighbour_runs_cover_the_block_cells_each_once() {
        // issue 10: the search reads a block's cells as runs of consecutive
        // indices; against the cells one by one, in grids of one to five
        // cells per axis, periodic or not, for points anywhere (outside the
        // points' box too).
        let mut rng = Lcg(11);
        for nx in 1..=5usize {
            for ny in [1usize, 2, 4] {
                for periodic in [[false, false], [true, false], [false, true], [true, true]] {
                    let h = 1.0;
                    let dom = Domain {
                        lo: Vector3::zeros(),
                        hi: Vector3::new(nx as f64 * h, ny as f64 * h, 3.0 * h),
                        periodic,
                    };
                    let pts: Vec<Vector3<f64>> = (0..40)
                        .map(|_| Vector3::new(rng.next() * nx as f64, rng.next() * ny as f64, rng.next() * 3.0))
                        .collect();
                    let g = Grid::build(&pts, h, &dom);
                    for k in 0..60 {
                        let x = if k < 40 {
                            pts[k]
                        } else {
                            Vector3::new(rng.next() * 9.0 - 2.0, rng.next() * 7.0 - 2.0, 1.5)
                        };
                        let mut cells = Vec::new();
                        g.for_each_neighbor_cell(&x, |c| cells.push(c));
                        let mut runs = Vec::new();
                        g.for_each_neighbor_run(&x, |a, b| {
                            assert!(a <= b);
                            runs.extend(a..=b)
                        });
                        cells.sort_unstable();
                        let n = runs.len();
                        runs.sort_unstable();
                        runs.dedup();
                        assert_eq!(runs.len(), n, "a cell twice: nx {nx}, ny {ny}, {periodic:?}");
                        assert_eq!(runs, cells, "nx {nx}, ny {ny}, {periodic:?}, point {x:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn rows_filled_in_parallel_equal_a_serial_concatenation() {
        // issue 10 item 2: every chunk writes its own rows; against a plain
        // serial concatenation, with empty rows, empty chunks and a last
        // chunk that is not full.
        let mut rng = Lcg(5);
        for n in [0, 1, CHUNK, 3 * CHUNK + 17] {
            let rows: Vec<(Vec<u32>, Vec<u32>)> = (0..n.div_ceil(CHUNK))
                .map(|c| {
                    let m = CHUNK.min(n - c * CHUNK);
                    let empty = c == 1;
                    let counts: Vec<u32> = (0..m).map(|_| if empty { 0 } else { (rng.next() * 4.0) as u32 }).collect();
                    let js = (0..counts.iter().sum::<u32>()).map(|_| (rng.next() * 1e6) as u32).collect();
                    (counts, js)
                })
                .collect();
            let (mut rs, mut pi, mut pj) = (vec![0u32], Vec::new(), Vec::new());
            let mut s = 0u32;
            for (counts, js) in &rows {
                for &m in counts {
                    rs.push(rs[rs.len() - 1] + m);
                    pi.extend(std::iter::repeat_n(s, m as usize));
                    s += 1;
                }
                pj.extend_from_slice(js);
            }
            assert_eq!(concat_rows(&rows, n), (rs, pi, pj), "n {n}");
        }
    }
}
