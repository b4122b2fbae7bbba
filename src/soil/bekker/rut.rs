//! The ground's rut memory for several wheels on one Bekker/Janosi soil
//! (docs/modelling.md, "Ruts and multi-pass").
//!
//! A square grid in world x/y keeps, per cell, the largest sinkage `z_max`
//! any wheel has pressed the soil to there. Soil that has been pressed to
//! `z_max` under the pressure `p_max = k·z_max^n` (`k = kc/b + kphi`)
//! unloads, and reloads, along a stiff elastic line (Wong's multi-pass
//! model):
//!
//! `p(z) = max(0, p_max − k_u·(z_max − z))` for `z < z_max`, with
//! `k_u = k0 + A_u·z_max`,
//!
//! and follows the virgin law `k·z^n` again once `z ≥ z_max`. The line is
//! never taken above the virgin curve (`p ≤ k·z^n`: pre-compacted soil is
//! never modelled stiffer than virgin soil at the same depth, which a
//! `k_u` below the virgin slope would otherwise give).
//!
//! A wheel reads the cells whose centres lie in its contact patch: ahead of
//! its bottom point along its direction of motion, over the contact length
//! `sqrt(2rz − z²)` (the model's `r·sin θ1`) and the width `b`. The mean of
//! `p(z)/(k·z^n)` over them scales the pressure of the whole patch
//! ([`super::evaluate_sinkage_in`]); with every cell virgin it is exactly 1,
//! so the wheel's forces are those of the model without memory, bit for bit.
//! After a step each wheel marks the cells its bottom point swept since the
//! last step (behind it: the model's exit angle is 0, the rim leaves the soil
//! at the bottom), so a wheel moving forward never reads its own marks; a
//! following wheel, or one reversing, does.
//!
//! A cell is forgotten once the wheel that marked it last has travelled
//! `keep` metres further (0: never), so the memory stays bounded however far
//! the wheels go: a wheel following within `keep` meets the rut.

use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, VecDeque};

/// A cell (ix, iy) of the grid.
type Cell = (i64, i64);

/// A wheel's mark: its odometer then [m], the mark's number, the cell.
type Mark = (f64, u64, Cell);

/// The rut memory of the ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ground {
    /// Cell edge [m].
    cell: f64,
    /// Constant part of the reloading modulus k0 [Pa/m].
    k0: f64,
    /// Growth of the reloading modulus with z_max, A_u [Pa/m²].
    au: f64,
    /// How far a wheel travels before its marks are forgotten [m] (0: never).
    keep: f64,
    /// Largest sinkage so far [m] of each marked cell (ix, iy), and the
    /// number of its last mark; deterministic order.
    cells: BTreeMap<Cell, (f64, u64)>,
    /// Marks made so far.
    seq: u64,
    /// Distance each wheel's bottom point swept so far [m].
    odometer: Vec<f64>,
    /// Each wheel's marks, oldest first: (its odometer then, the mark's number, the cell).
    queue: Vec<VecDeque<Mark>>,
}

/// A wheel's footprint on the ground: the bottom point, the unit direction
/// of motion in the ground plane, and the wheel.
#[derive(Debug, Clone, Copy)]
pub struct Footprint {
    /// Bottom point (world x, y) [m].
    pub at: [f64; 2],
    /// Unit direction of motion (world x, y).
    pub dir: [f64; 2],
    /// Wheel radius [m].
    pub radius: f64,
    /// Wheel width [m].
    pub width: f64,
}

impl Ground {
    /// An untouched ground for `wheels` wheels with cells of edge `cell`,
    /// reloading modulus `k0 + au·z_max`, and marks kept for `keep` metres of
    /// the marking wheel's travel (0: for ever).
    pub fn new(cell: f64, k0: f64, au: f64, keep: f64, wheels: usize) -> Result<Ground, String> {
        if !(cell.is_finite() && cell > 0.0) {
            return Err(format!("bekker.rut_cell = {cell} m must be finite and > 0"));
        }
        for (name, v) in [("bekker.rut_k0", k0), ("bekker.rut_au", au), ("bekker.rut_keep", keep)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} = {v} must be finite and >= 0"));
            }
        }
        Ok(Ground {
            cell,
            k0,
            au,
            keep,
            cells: BTreeMap::new(),
            seq: 0,
            odometer: vec![0.0; wheels],
            queue: vec![VecDeque::new(); wheels],
        })
    }

    /// Whether a restored ground is one [`Ground::new`] and [`Ground::mark`] could have made.
    pub fn check(&self) -> Result<(), String> {
        Ground::new(self.cell, self.k0, self.au, self.keep, 0).map_err(|e| format!("model state is corrupt: {e}"))?;
        let fine = self.cells.values().all(|(z, n)| z.is_finite() && *z > 0.0 && *n <= self.seq)
            && self.odometer.len() == self.queue.len()
            && self.odometer.iter().all(|d| d.is_finite() && *d >= 0.0)
            && self.queue.iter().flatten().all(|(d, n, _)| d.is_finite() && *n <= self.seq);
        if fine {
            Ok(())
        } else {
            Err("model state is corrupt: its rut memory holds a non-finite or non-positive depth or distance".into())
        }
    }

    /// Number of marked cells.
    pub fn marked(&self) -> usize {
        self.cells.len()
    }

    /// The largest sinkage so far at world (x, y) (0 where no wheel passed).
    pub fn depth_at(&self, x: f64, y: f64) -> f64 {
        self.cells.get(&self.index(x, y)).map_or(0.0, |c| c.0)
    }

    fn index(&self, x: f64, y: f64) -> (i64, i64) {
        ((x / self.cell).floor() as i64, (y / self.cell).floor() as i64)
    }

    /// Cells whose centre lies in the rectangle `s ∈ [s0, s1]` along `dir`,
    /// `|l| ≤ width/2` across it, from `at`; with `open` the end `s0` is
    /// excluded. Called with (cell, centre s).
    fn each_cell(&self, f: &Footprint, s0: f64, s1: f64, open: bool, mut visit: impl FnMut((i64, i64), f64)) {
        let [dx, dy] = f.dir;
        let (lx, ly) = (-dy, dx);
        let hw = 0.5 * f.width;
        let corners = [(s0, -hw), (s0, hw), (s1, -hw), (s1, hw)];
        let xs = corners.map(|(s, l)| f.at[0] + s * dx + l * lx);
        let ys = corners.map(|(s, l)| f.at[1] + s * dy + l * ly);
        let lo = |v: [f64; 4]| (v.iter().copied().fold(f64::INFINITY, f64::min) / self.cell).floor() as i64;
        let hi = |v: [f64; 4]| (v.iter().copied().fold(f64::NEG_INFINITY, f64::max) / self.cell).floor() as i64;
        for ix in lo(xs)..=hi(xs) {
            for iy in lo(ys)..=hi(ys) {
                let cx = (ix as f64 + 0.5) * self.cell - f.at[0];
                let cy = (iy as f64 + 0.5) * self.cell - f.at[1];
                let s = cx * dx + cy * dy;
                let l = cx * lx + cy * ly;
                let inside_s = if open { s > s0 && s <= s1 } else { s >= s0 && s <= s1 };
                if inside_s && l.abs() <= hw {
                    visit((ix, iy), s);
                }
            }
        }
    }

    /// Pressure over the virgin pressure at sinkage `z` of soil pressed to
    /// `zmax` before, for the virgin law `k·z^n`.
    fn cell_ratio(&self, z: f64, zmax: f64, k: f64, n: f64) -> f64 {
        if z >= zmax {
            return 1.0;
        }
        let virgin = k * z.powf(n);
        let line = k * zmax.powf(n) - (self.k0 + self.au * zmax) * (zmax - z);
        if !(virgin > 0.0) {
            return 1.0;
        }
        (line.max(0.0) / virgin).min(1.0)
    }

    /// The pressure ratio ∈ [0, 1] the wheel at sinkage `z` meets over its
    /// contact patch (virgin law `k·z^n`): the mean over the cells whose centres
    /// lie in it; 1 (exactly) where all are virgin or none lies in it.
    pub fn ratio(&self, f: &Footprint, z: f64, k: f64, n: f64) -> f64 {
        if !(z > 0.0) || self.cells.is_empty() {
            return 1.0;
        }
        let r = f.radius;
        let length = (z * (2.0 * r - z)).max(0.0).sqrt();
        let (mut sum, mut count, mut all_virgin) = (0.0, 0usize, true);
        self.each_cell(f, 0.0, length, true, |c, _| {
            let zmax = self.cells.get(&c).map_or(0.0, |c| c.0);
            let q = self.cell_ratio(z, zmax, k, n);
            all_virgin &= q == 1.0;
            sum += q;
            count += 1;
        });
        if all_virgin || count == 0 {
            1.0
        } else {
            sum / count as f64
        }
    }

    /// Record that wheel `wheel`'s bottom point swept `back` metres behind it
    /// (`s ∈ [−back, 0]`) at sinkage `z`: each cell there keeps the larger of
    /// its depth and `z`. Then forget what this wheel marked more than `keep`
    /// metres of its travel ago (unless marked again since).
    pub fn mark(&mut self, wheel: usize, f: &Footprint, back: f64, z: f64) {
        if !(back.is_finite() && back >= 0.0) || wheel >= self.odometer.len() {
            return;
        }
        self.odometer[wheel] += back;
        let odo = self.odometer[wheel];
        if z > 0.0 {
            let mut hit = Vec::new();
            self.each_cell(f, -back, 0.0, false, |c, _| hit.push(c));
            for c in hit {
                self.seq += 1;
                let e = self.cells.entry(c).or_insert((z, 0));
                *e = (e.0.max(z), self.seq);
                if self.keep > 0.0 {
                    self.queue[wheel].push_back((odo, self.seq, c));
                }
            }
        }
        let q = &mut self.queue[wheel];
        while q.front().is_some_and(|(d, _, _)| odo - d > self.keep) {
            let (_, n, c) = q.pop_front().expect("front checked");
            if self.cells.get(&c).is_some_and(|e| e.1 == n) {
                self.cells.remove(&c);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const K: f64 = 9.92e6;
    const N: f64 = 1.48;

    fn fp(x: f64, y: f64) -> Footprint {
        Footprint { at: [x, y], dir: [1.0, 0.0], radius: 0.26745, width: 0.1699 }
    }

    #[test]
    fn untouched_or_deeper_is_virgin_exactly_and_a_rut_reloads_along_the_stiff_line() {
        let mut g = Ground::new(0.017, 0.0, 5e8, 0.0, 1).unwrap();
        let z = 0.03;
        assert_eq!(g.ratio(&fp(1.0, 0.0), z, K, N), 1.0);
        // a wheel from x = 0 to 2 m at 3 cm
        g.mark(0, &fp(2.0, 0.0), 2.0, z);
        // beside the rut: virgin
        assert_eq!(g.ratio(&fp(1.0, 0.5), 0.02, K, N), 1.0);
        // in the rut at its own depth or deeper: virgin law again
        assert_eq!(g.ratio(&fp(1.0, 0.0), z, K, N), 1.0);
        assert_eq!(g.ratio(&fp(1.0, 0.0), 0.04, K, N), 1.0);
        // higher in the rut: the line p_max − k_u (z_max − z), k_u = A_u z_max
        let zr = 0.029;
        let want = (K * z.powf(N) - 5e8 * z * (z - zr)) / (K * zr.powf(N));
        let got = g.ratio(&fp(1.0, 0.0), zr, K, N);
        assert!((got - want).abs() < 1e-12 && got < 1.0 && got > 0.0, "{got} {want}");
        // above the rebounded surface z_max − p_max/k_u: no pressure
        let rebound = K * z.powf(N) / (5e8 * z);
        assert_eq!(g.ratio(&fp(1.0, 0.0), z - rebound - 1e-4, K, N), 0.0);
    }

    #[test]
    fn a_wheel_does_not_read_what_it_marked_behind_itself() {
        let mut g = Ground::new(0.017, 0.0, 5e8, 0.0, 1).unwrap();
        let mut x = 0.5;
        for _ in 0..100 {
            // rising from 3 cm: soil it pressed deeper lies only behind it
            let z = 0.03 - (x - 0.5) * 0.01;
            assert_eq!(g.ratio(&fp(x, 0.0), z, K, N), 1.0, "x = {x}");
            g.mark(0, &fp(x + 0.01, 0.0), 0.01, z);
            x += 0.01;
        }
        assert!(g.marked() > 100);
        // reversing into it: it does
        let back = Footprint { dir: [-1.0, 0.0], ..fp(x - 0.2, 0.0) };
        assert!(g.ratio(&back, 0.02, K, N) < 1.0);
    }

    #[test]
    fn a_line_softer_than_the_virgin_slope_is_capped_at_virgin() {
        let mut g = Ground::new(0.017, 1.0, 0.0, 0.0, 1).unwrap();
        g.mark(0, &fp(2.0, 0.0), 2.0, 0.03);
        assert_eq!(g.ratio(&fp(1.0, 0.0), 0.0299, K, N), 1.0);
        assert!(Ground::new(0.0, 0.0, 1.0, 0.0, 1).is_err() && Ground::new(0.01, -1.0, 1.0, 0.0, 1).is_err());
        assert!(Ground::new(0.01, 0.0, 1.0, f64::NAN, 1).is_err());
    }

    #[test]
    fn a_mark_is_forgotten_once_its_wheel_travelled_keep_further_unless_marked_again() {
        let mut g = Ground::new(0.017, 0.0, 5e8, 1.0, 2).unwrap();
        // wheel 0 from x = 0 to 3 m in 1 cm steps; wheel 1 re-marks [0.5, 0.6] m at once
        g.mark(1, &fp(0.6, 0.0), 0.1, 0.02);
        let mut x = 0.0;
        while x < 3.0 - 1e-9 {
            g.mark(0, &fp(x + 0.01, 0.0), 0.01, 0.03);
            x += 0.01;
        }
        // kept within 1 m of travel behind wheel 0, forgotten beyond
        assert_eq!(g.depth_at(2.5, 0.0), 0.03);
        assert_eq!(g.depth_at(2.05, 0.0), 0.03);
        assert_eq!(g.depth_at(1.9, 0.0), 0.0);
        assert_eq!(g.depth_at(0.2, 0.0), 0.0);
        // wheel 1 marked [0.5, 0.6] before wheel 0 passed: wheel 0's marks there (the deeper,
        // and the last) are gone with wheel 0's horizon, wheel 1 has not moved since
        assert_eq!(g.depth_at(0.55, 0.0), 0.0);
        let bounded = g.marked();
        assert!(bounded < 1000, "{bounded}");
        // wheel 1 marks again while wheel 0 goes on: what wheel 1 marked last stays
        g.mark(1, &fp(2.7, 0.0), 0.1, 0.02);
        for _ in 0..150 {
            g.mark(0, &fp(x + 0.01, 0.0), 0.01, 0.03);
            x += 0.01;
        }
        assert_eq!(g.depth_at(2.65, 0.0), 0.03);
        assert_eq!(g.depth_at(2.2, 0.0), 0.0);
        assert!(g.check().is_ok());
    }
}
