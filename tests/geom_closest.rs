//! Closest point on a triangle against brute-force sampling.

use nalgebra::Vector3;
use wheelsoil::geom::{closest_point_on_triangle, TriRegion};

mod common;
use common::Lcg;

/// Nearest of a dense barycentric sample of the triangle (including its edges).
fn brute(p: &Vector3<f64>, v: &[Vector3<f64>; 3], n: usize) -> (f64, Vector3<f64>) {
    let mut best = (f64::INFINITY, v[0]);
    for i in 0..=n {
        for j in 0..=(n - i) {
            let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
            let q = v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * b;
            let d = (p - q).norm();
            if d < best.0 {
                best = (d, q);
            }
        }
    }
    best
}

#[test]
fn closest_point_regions_match_brute_force_sampling() {
    let mut rng = Lcg(0x5eed);
    let n = 400;
    let mut seen = [0usize; 3];
    for it in 0..400 {
        let v = [rng.vec(1.0), rng.vec(1.0), rng.vec(1.0)];
        let area = (v[1] - v[0]).cross(&(v[2] - v[0])).norm();
        if area < 0.05 {
            continue;
        }
        // Every third query sits over the face, so the interior region is hit
        // as often as the others.
        let p = if it % 3 == 0 {
            let (a, b) = (rng.next(), rng.next());
            let (a, b) = if a + b > 1.0 { (1.0 - a, 1.0 - b) } else { (a, b) };
            let nrm = (v[1] - v[0]).cross(&(v[2] - v[0])).normalize();
            v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * b + nrm * rng.range(-1.0, 1.0)
        } else {
            rng.vec(2.0)
        };
        let q = closest_point_on_triangle(&p, &v[0], &v[1], &v[2]);
        let longest = (0..3).map(|k| (v[(k + 1) % 3] - v[k]).norm()).fold(0.0, f64::max);
        let h = 2.0 * longest / n as f64; // sample spacing bound
        let (bd, bq) = brute(&p, &v, n);
        assert!(q.distance <= bd + 1e-12, "closest point farther than a sample: {} > {}", q.distance, bd);
        assert!(q.distance >= bd - h, "closest point implausibly near: {} < {} - {}", q.distance, bd, h);
        assert!((q.distance - (p - q.point).norm()).abs() < 1e-12);
        // The closest point of a convex set is unique, so the best sample lies
        // near it (distance function is strictly convex in the point).
        assert!((bq - q.point).norm() < (4.0 * h * (bd + h)).sqrt() + h, "sample far from closest point");
        // Region consistent with the point.
        let n_hat = (v[1] - v[0]).cross(&(v[2] - v[0])).normalize();
        match q.region {
            TriRegion::Face => {
                seen[0] += 1;
                // Projection: p - point is along the normal, point strictly inside.
                let d = p - q.point;
                assert!((d - n_hat * d.dot(&n_hat)).norm() < 1e-12);
                for k in 0..3 {
                    let e = v[(k + 1) % 3] - v[k];
                    assert!((q.point - v[k]).dot(&n_hat.cross(&e)) > 0.0);
                }
            }
            TriRegion::Edge(k) => {
                seen[1] += 1;
                let (a, b) = (v[k as usize], v[(k as usize + 1) % 3]);
                let t = (q.point - a).dot(&(b - a)) / (b - a).norm_squared();
                assert!(t > 0.0 && t < 1.0);
                assert!((a + (b - a) * t - q.point).norm() < 1e-12);
                assert!((p - q.point).dot(&(b - a)).abs() < 1e-12, "edge foot not perpendicular");
            }
            TriRegion::Vertex(i) => {
                seen[2] += 1;
                assert_eq!(q.point, v[i as usize]);
            }
        }
    }
    assert!(seen.iter().all(|&s| s > 10), "all regions exercised: {seen:?}");
}
