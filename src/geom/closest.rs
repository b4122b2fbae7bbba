//! Closest point on a triangle, with the Voronoi region it falls in.
//!
//! The region decision is written as a function of two sets of numbers per
//! edge: `s`, the signed in-plane distance of the query point from the edge
//! line (positive on the triangle's side), and `t`, the parameter of its
//! projection along the edge. The mesh query evaluates `t` once per edge, in
//! the edge's canonical direction, so the two triangles sharing an edge cannot
//! disagree about where along it a point lies; that is what keeps a sphere on
//! a shared edge from being reported by both, or by neither.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Where on a triangle the closest point to a query point lies.
///
/// Local numbering: corner `i` is the triangle's `i`-th vertex; local edge `k`
/// runs from corner `k` to corner `(k + 1) % 3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum TriRegion {
    /// Strictly inside the face: the point is the projection onto the plane.
    Face,
    /// On the open local edge `k`.
    Edge(u8),
    /// At corner `i`.
    Vertex(u8),
}

/// Result of [`closest_point_on_triangle`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoint {
    /// The closest point of the (closed) triangle.
    pub point: Vector3<f64>,
    /// Which feature of the triangle it lies on.
    pub region: TriRegion,
    /// Distance from the query point to `point`.
    pub distance: f64,
}

/// True when the query is beyond the start corner of a local edge, given the
/// canonical parameter `t` and whether the local direction is reversed.
#[inline]
pub(crate) fn past_start(t: f64, reversed: bool) -> bool {
    if reversed {
        t >= 1.0
    } else {
        t <= 0.0
    }
}

/// True when the query is beyond the end corner of a local edge.
#[inline]
pub(crate) fn past_end(t: f64, reversed: bool) -> bool {
    if reversed {
        t <= 0.0
    } else {
        t >= 1.0
    }
}

/// Region decision from per-edge `s` (inside distance) and canonical `t`.
///
/// In exact arithmetic the three cases partition space; `None` is returned
/// only for the rounding gaps between them, which the caller closes with a
/// clamped search.
pub(crate) fn classify(s: [f64; 3], t: [f64; 3], rev: [bool; 3]) -> Option<TriRegion> {
    if s[0] > 0.0 && s[1] > 0.0 && s[2] > 0.0 {
        return Some(TriRegion::Face);
    }
    let mut best: Option<(u8, f64)> = None;
    for k in 0..3 {
        if s[k] <= 0.0 && t[k] > 0.0 && t[k] < 1.0 && best.is_none_or(|(_, sb)| s[k] < sb) {
            best = Some((k as u8, s[k]));
        }
    }
    if let Some((k, _)) = best {
        return Some(TriRegion::Edge(k));
    }
    for i in 0..3 {
        let out_edge = i;
        let in_edge = (i + 2) % 3;
        if past_start(t[out_edge], rev[out_edge]) && past_end(t[in_edge], rev[in_edge]) {
            return Some(TriRegion::Vertex(i as u8));
        }
    }
    None
}

/// Nearest point over the three clamped edge segments; closes rounding gaps of
/// [`classify`] and handles degenerate triangles.
pub(crate) fn clamped_boundary(p: &Vector3<f64>, v: [&Vector3<f64>; 3]) -> (Vector3<f64>, TriRegion) {
    let mut best = (*v[0], TriRegion::Vertex(0), f64::INFINITY);
    for k in 0..3 {
        let a = v[k];
        let b = v[(k + 1) % 3];
        let e = b - a;
        let len2 = e.norm_squared();
        let t = if len2 > 0.0 { ((p - a).dot(&e) / len2).clamp(0.0, 1.0) } else { 0.0 };
        let q = a + e * t;
        let d2 = (p - q).norm_squared();
        if d2 < best.2 {
            let region = if t <= 0.0 {
                TriRegion::Vertex(k as u8)
            } else if t >= 1.0 {
                TriRegion::Vertex(((k + 1) % 3) as u8)
            } else {
                TriRegion::Edge(k as u8)
            };
            best = (q, region, d2);
        }
    }
    (best.0, best.1)
}

/// Closest point of the closed triangle `(a, b, c)` to `p`, and its region.
///
/// A degenerate (zero-area) triangle is treated as its boundary segments.
pub fn closest_point_on_triangle(
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
) -> ClosestPoint {
    let v = [a, b, c];
    let n = (b - a).cross(&(c - a));
    let nn = n.norm();
    let (point, region) = if nn > 0.0 {
        let n = n / nn;
        let mut s = [0.0; 3];
        let mut t = [0.0; 3];
        for k in 0..3 {
            let e = v[(k + 1) % 3] - v[k];
            let m = n.cross(&e);
            let r = p - v[k];
            s[k] = r.dot(&m) / m.norm();
            t[k] = r.dot(&e) / e.norm_squared();
        }
        match classify(s, t, [false; 3]) {
            Some(TriRegion::Face) => (p - n * (p - a).dot(&n), TriRegion::Face),
            Some(TriRegion::Edge(k)) => {
                let k = k as usize;
                (v[k] + (v[(k + 1) % 3] - v[k]) * t[k], TriRegion::Edge(k as u8))
            }
            Some(TriRegion::Vertex(i)) => (*v[i as usize], TriRegion::Vertex(i)),
            None => clamped_boundary(p, v),
        }
    } else {
        clamped_boundary(p, v)
    };
    ClosestPoint { point, region, distance: (p - point).norm() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_of_unit_triangle() {
        let a = Vector3::new(0.0, 0.0, 0.0);
        let b = Vector3::new(1.0, 0.0, 0.0);
        let c = Vector3::new(0.0, 1.0, 0.0);
        let q = closest_point_on_triangle(&Vector3::new(0.2, 0.2, 1.0), &a, &b, &c);
        assert_eq!(q.region, TriRegion::Face);
        assert!((q.point - Vector3::new(0.2, 0.2, 0.0)).norm() < 1e-15);
        let q = closest_point_on_triangle(&Vector3::new(0.5, -1.0, 0.3), &a, &b, &c);
        assert_eq!(q.region, TriRegion::Edge(0));
        let q = closest_point_on_triangle(&Vector3::new(1.0, 1.0, 0.0), &a, &b, &c);
        assert_eq!(q.region, TriRegion::Edge(1));
        let q = closest_point_on_triangle(&Vector3::new(-0.5, 0.5, 0.0), &a, &b, &c);
        assert_eq!(q.region, TriRegion::Edge(2));
        let q = closest_point_on_triangle(&Vector3::new(-1.0, -1.0, 2.0), &a, &b, &c);
        assert_eq!(q.region, TriRegion::Vertex(0));
        let q = closest_point_on_triangle(&Vector3::new(3.0, -0.1, 0.0), &a, &b, &c);
        assert_eq!(q.region, TriRegion::Vertex(1));
        let q = closest_point_on_triangle(&Vector3::new(-0.1, 3.0, 0.0), &a, &b, &c);
        assert_eq!(q.region, TriRegion::Vertex(2));
    }
}
