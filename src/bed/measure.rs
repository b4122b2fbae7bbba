//! Measurements of a bed from its bodies alone (no world needed): overlaps,
//! surface height, bulk density and solid fraction.

use super::{BedBody, BedSpec, BedStats};
use crate::dem::ClumpTemplate;
use nalgebra::Vector3;
use std::collections::HashMap;

/// Plane walls of a bin region, for the overlap check.
#[derive(Debug, Clone, Copy)]
pub struct Walls {
    /// Floor height (normal +z).
    pub floor: f64,
    /// Side walls at y = ±this (None: periodic or open in y).
    pub side: Option<f64>,
    /// End walls at x = 0 and x = this (None: periodic or open in x).
    pub ends: Option<f64>,
}

/// Largest overlap over the smaller radius, among sphere pairs of different
/// bodies and between spheres and the walls. `periodic[k]`: period along x/y.
pub fn max_overlap(bodies: &[BedBody], templates: &[ClumpTemplate], periodic: [Option<f64>; 2], walls: &Walls) -> f64 {
    let mut s: Vec<(Vector3<f64>, f64, u32)> = Vec::new();
    for (k, b) in bodies.iter().enumerate() {
        for (c, r) in b.spheres(templates) {
            s.push((c, r, k as u32));
        }
    }
    let rmax = s.iter().map(|x| x.1).fold(0.0, f64::max);
    let h = 2.0 * rmax;
    let mut worst = 0.0f64;
    for (c, r, _) in &s {
        worst = worst.max((walls.floor - (c.z - r)) / r);
        if let Some(y) = walls.side {
            worst = worst.max((c.y + r - y) / r).max((-y - (c.y - r)) / r);
        }
        if let Some(x) = walls.ends {
            worst = worst.max((c.x + r - x) / r).max((-(c.x - r)) / r);
        }
    }
    // Cells of edge >= h; along a periodic axis the edge divides the period and
    // indices wrap, so neighbours across the boundary are found.
    let mut edge = [h; 3];
    let mut n = [0i64; 3];
    for a in 0..2 {
        if let Some(l) = periodic[a] {
            n[a] = ((l / h).floor() as i64).max(1);
            edge[a] = l / n[a] as f64;
        }
    }
    let cell = |p: &Vector3<f64>| {
        let mut c = [0i64; 3];
        for a in 0..3 {
            let x = match if a < 2 { periodic[a] } else { None } {
                Some(l) => p[a].rem_euclid(l),
                None => p[a],
            };
            c[a] = (x / edge[a]).floor() as i64;
            if n[a] > 0 {
                c[a] = c[a].rem_euclid(n[a]);
            }
        }
        c
    };
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (i, (c, _, _)) in s.iter().enumerate() {
        grid.entry(cell(c)).or_default().push(i as u32);
    }
    for (i, (ci, ri, bi)) in s.iter().enumerate() {
        let c0 = cell(ci);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let mut key = [c0[0] + dx, c0[1] + dy, c0[2] + dz];
                    for a in 0..2 {
                        if n[a] > 0 {
                            key[a] = key[a].rem_euclid(n[a]);
                        }
                    }
                    let Some(list) = grid.get(&key) else { continue };
                    for &j in list {
                        let j = j as usize;
                        if j <= i {
                            continue;
                        }
                        let (cj, rj, bj) = &s[j];
                        if bi == bj {
                            continue;
                        }
                        let mut d = ci - cj;
                        for a in 0..2 {
                            if let Some(l) = periodic[a] {
                                d[a] -= l * (d[a] / l).round();
                            }
                        }
                        let ov = ri + rj - d.norm();
                        if ov > 0.0 {
                            worst = worst.max(ov / ri.min(*rj));
                        }
                    }
                }
            }
        }
    }
    worst
}

/// Surface heights: the highest sphere top in each column of a square grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Mean over the columns [m].
    pub mean: f64,
    /// Standard deviation over the columns [m].
    pub std: f64,
    /// Lowest column [m].
    pub min: f64,
    /// Highest column [m].
    pub max: f64,
    /// Columns with at least one sphere.
    pub columns: usize,
}

/// Column grid of edge `cell` over x ∈ [0, length], y ∈ [−width/2, width/2];
/// a sphere counts in the column holding its centre; empty columns are skipped.
pub fn surface(bodies: &[BedBody], templates: &[ClumpTemplate], length: f64, width: f64, cell: f64) -> Surface {
    let nx = ((length / cell).round() as usize).max(1);
    let ny = ((width / cell).round() as usize).max(1);
    let mut top = vec![f64::NEG_INFINITY; nx * ny];
    for b in bodies {
        for (c, r) in b.spheres(templates) {
            let i = ((c.x / length * nx as f64).floor().max(0.0) as usize).min(nx - 1);
            let j = (((c.y + 0.5 * width) / width * ny as f64).floor().max(0.0) as usize).min(ny - 1);
            let t = &mut top[i * ny + j];
            *t = t.max(c.z + r);
        }
    }
    let v: Vec<f64> = top.into_iter().filter(|t| t.is_finite()).collect();
    if v.is_empty() {
        return Surface { mean: f64::NAN, std: f64::NAN, min: f64::NAN, max: f64::NAN, columns: 0 };
    }
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / v.len() as f64;
    Surface {
        mean,
        std: var.sqrt(),
        min: v.iter().copied().fold(f64::INFINITY, f64::min),
        max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        columns: v.len(),
    }
}

/// Edge of the surface columns: one particle length (twice the largest
/// bounding radius), so a column holds about one surface particle.
pub fn column(templates: &[ClumpTemplate]) -> f64 {
    2.0 * templates.iter().map(|t| t.bounding_radius).fold(0.0, f64::max)
}

/// The central sub-volume of the density measurement: one particle length
/// in from the walls and the floor, and one particle length below the mean
/// surface (for beds less than four particle lengths deep the margin shrinks
/// to a quarter of the soil column so the box stays non-empty).
pub fn density_box(spec: &BedSpec, templates: &[ClumpTemplate], surf: &Surface) -> (Vector3<f64>, Vector3<f64>) {
    let surface = if surf.mean.is_finite() { surf.mean.min(0.0) } else { 0.0 };
    let m = column(templates).min(0.25 * (surface + spec.depth));
    let (my, hw) = (if spec.side_walls { m } else { 0.0 }, 0.5 * spec.width);
    (Vector3::new(m, -hw + my, -spec.depth + m), Vector3::new(spec.length - m, hw - my, surface - m))
}

/// Solid fraction in a box by centre counting: the union volume of each
/// template (overlaps inside a clump counted once) for every body whose centre
/// of mass lies in the box, over the box volume. Unbiased for a box much
/// larger than a particle; bodies straddling the faces are counted whole or
/// not at all, which averages out over the faces.
pub fn solid_fraction(bodies: &[BedBody], templates: &[ClumpTemplate], lo: &Vector3<f64>, hi: &Vector3<f64>) -> f64 {
    let vol = (hi - lo).product();
    if !(vol > 0.0) || (hi - lo).min() <= 0.0 {
        return f64::NAN;
    }
    let solid: f64 = bodies
        .iter()
        .filter(|b| (0..3).all(|a| b.pos[a] >= lo[a] && b.pos[a] < hi[a]))
        .map(|b| templates[b.template as usize].volume)
        .sum();
    solid / vol
}

/// All figures of a bed.
pub fn stats(spec: &BedSpec, templates: &[ClumpTemplate], bodies: &[BedBody]) -> BedStats {
    let surf = surface(bodies, templates, spec.length, spec.width, column(templates));
    let (lo, hi) = density_box(spec, templates, &surf);
    let phi = solid_fraction(bodies, templates, &lo, &hi);
    let density = spec.material().map(|m| m.density).unwrap_or(f64::NAN);
    let walls =
        Walls { floor: -spec.depth, side: spec.side_walls.then_some(0.5 * spec.width), ends: Some(spec.length) };
    let per = [None, (!spec.side_walls).then_some(spec.width)];
    BedStats {
        particles: bodies.len(),
        spheres: bodies.iter().map(|b| templates[b.template as usize].radii.len()).sum(),
        bulk_density: phi * density,
        solid_fraction: phi,
        surface_mean: surf.mean,
        surface_std: surf.std,
        max_overlap_ratio: max_overlap(bodies, templates, per, &walls),
        make_seconds: 0.0,
    }
}
