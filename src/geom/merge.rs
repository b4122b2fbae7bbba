//! Merging several face contacts of one sphere into one contact.
//!
//! The merged contact is the smallest translation `tau` that clears the sphere
//! from every member face's plane: minimise |tau| subject to
//! `n_i · tau >= delta_i` (delta_i the overlap with face i). This is a tiny
//! convex QP whose optimum moves continuously with the sphere, so a contact
//! that grows out of one face into a merged one, or back, has no jump. With a
//! single member it is that member's contact exactly; for coplanar members it
//! is the plane contact.

use nalgebra::{Matrix3, Vector3};

/// Most members considered; a merge group larger than this keeps its deepest.
pub(crate) const MAX_MEMBERS: usize = 8;

/// Solution of the clearing problem.
pub(crate) struct Clearing {
    /// The clearing translation (overlap = |tau|, normal = tau/|tau|).
    pub tau: Vector3<f64>,
    /// Multiplier of each member; > 0 for the members that set `tau`.
    pub lambda: [f64; MAX_MEMBERS],
}

/// Solve min |tau| s.t. `n[i]·tau >= delta[i]` for the given members (at most
/// [`MAX_MEMBERS`], unit normals, positive depths). `None` when no subset
/// gives a feasible point (normals spread over more than a half space).
pub(crate) fn min_clearing(n: &[Vector3<f64>], delta: &[f64]) -> Option<Clearing> {
    let m = n.len().min(MAX_MEMBERS);
    let scale = delta[..m].iter().fold(0.0f64, |a, &b| a.max(b.abs())).max(f64::MIN_POSITIVE);
    let tol = 1e-12 * scale;
    let feasible = |tau: &Vector3<f64>| (0..m).all(|j| n[j].dot(tau) >= delta[j] - tol);
    let mut best: Option<(f64, Clearing)> = None;
    let mut consider = |tau: Vector3<f64>, idx: &[usize], lam: &[f64]| {
        if lam.iter().any(|&l| l < -tol) || !feasible(&tau) {
            return;
        }
        let len2 = tau.norm_squared();
        if best.as_ref().is_none_or(|(b, _)| len2 < *b) {
            let mut lambda = [0.0; MAX_MEMBERS];
            for (&i, &l) in idx.iter().zip(lam) {
                lambda[i] = l.max(0.0);
            }
            best = Some((len2, Clearing { tau, lambda }));
        }
    };
    for i in 0..m {
        consider(n[i] * delta[i], &[i], &[delta[i]]);
    }
    for i in 0..m {
        for j in i + 1..m {
            let c = n[i].dot(&n[j]);
            let det = 1.0 - c * c;
            if det < 1e-12 {
                continue;
            }
            let li = (delta[i] - c * delta[j]) / det;
            let lj = (delta[j] - c * delta[i]) / det;
            consider(n[i] * li + n[j] * lj, &[i, j], &[li, lj]);
        }
    }
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                let g = Matrix3::new(
                    1.0,
                    n[i].dot(&n[j]),
                    n[i].dot(&n[k]),
                    n[j].dot(&n[i]),
                    1.0,
                    n[j].dot(&n[k]),
                    n[k].dot(&n[i]),
                    n[k].dot(&n[j]),
                    1.0,
                );
                if g.determinant().abs() < 1e-12 {
                    continue;
                }
                if let Some(l) = g.lu().solve(&Vector3::new(delta[i], delta[j], delta[k])) {
                    consider(n[i] * l[0] + n[j] * l[1] + n[k] * l[2], &[i, j, k], &[l[0], l[1], l[2]]);
                }
            }
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_and_coplanar_members_give_plane_contact() {
        let z = Vector3::z();
        let c = min_clearing(&[z], &[0.01]).unwrap();
        assert!((c.tau - z * 0.01).norm() < 1e-15);
        let c = min_clearing(&[z, z], &[0.01, 0.004]).unwrap();
        assert!((c.tau - z * 0.01).norm() < 1e-15);
    }

    #[test]
    fn orthogonal_corner_clears_both() {
        let c = min_clearing(&[Vector3::z(), Vector3::x()], &[0.003, 0.004]).unwrap();
        assert!((c.tau - Vector3::new(0.004, 0.0, 0.003)).norm() < 1e-15);
        assert!(c.lambda[0] > 0.0 && c.lambda[1] > 0.0);
    }

    #[test]
    fn shallow_member_is_inactive() {
        // A second face tilted by 10 degrees that the first face's clearing
        // already clears does not change the result.
        let a = Vector3::z();
        let t = 10f64.to_radians();
        let b = Vector3::new(t.sin(), 0.0, t.cos());
        let c = min_clearing(&[a, b], &[0.01, 0.001]).unwrap();
        assert!((c.tau - a * 0.01).norm() < 1e-15);
        assert_eq!(c.lambda[1], 0.0);
    }
}
