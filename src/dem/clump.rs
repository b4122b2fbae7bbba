//! Multi-sphere particle templates: rigid unions of 1–4 spheres.
//!
//! Mass, centre of mass and inertia are those of the *union* of the spheres
//! (overlaps counted once). A single sphere and two spheres use closed forms
//! (sphere caps); three or four spheres use a deterministic quadrature: on a
//! fine (y, z) grid the union of the spheres' x-chords is merged exactly and its
//! 0th–2nd x-moments integrated in closed form, so only the smooth 2-D integral
//! is discretised (error well below 0.1 %, checked against the closed forms).

use nalgebra::{Matrix3, SymmetricEigen, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A rigid clump template, stored in its principal body frame (origin at the
/// centre of mass, axes along the principal axes of inertia).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClumpTemplate {
    /// Sphere centres in the principal body frame [m].
    pub offsets: Vec<Vector3<f64>>,
    /// Sphere radii [m].
    pub radii: Vec<f64>,
    /// Mass of the union [kg].
    pub mass: f64,
    /// Volume of the union [m³].
    pub volume: f64,
    /// Principal moments of inertia about the centre of mass [kg m²].
    pub inertia: Vector3<f64>,
    /// Rotation from the principal frame to the frame the spheres were given in.
    pub frame: UnitQuaternion<f64>,
    /// Centre of mass in the frame the spheres were given in.
    pub com_input: Vector3<f64>,
    /// Bounding radius about the centre of mass.
    pub bounding_radius: f64,
}

impl ClumpTemplate {
    /// A single sphere.
    pub fn sphere(radius: f64, density: f64) -> Result<Self, String> {
        Self::new(&[(Vector3::zeros(), radius)], density)
    }

    /// A union of spheres `(centre, radius)` given in any frame; 1–4 spheres.
    pub fn new(spheres: &[(Vector3<f64>, f64)], density: f64) -> Result<Self, String> {
        if spheres.is_empty() {
            return Err("clump template: spheres = [] (a template needs 1 to 4 spheres)".into());
        }
        if spheres.len() > 4 {
            return Err(format!("clump template: {} spheres (at most 4 are supported)", spheres.len()));
        }
        if !(density > 0.0) {
            return Err(format!("clump template: density = {density} must be positive"));
        }
        for (k, (c, r)) in spheres.iter().enumerate() {
            if !(*r > 0.0) || !r.is_finite() {
                return Err(format!("clump template: radius of sphere {k} = {r} must be positive"));
            }
            if !c.iter().all(|v| v.is_finite()) {
                return Err(format!("clump template: centre of sphere {k} is not finite"));
            }
        }
        let (vol, first, second) = union_moments(spheres);
        let com = first / vol;
        // Inertia tensor about the COM from the second moments S = ∫ x xᵀ dV.
        let s = second - com * com.transpose() * vol;
        let tensor = (Matrix3::identity() * s.trace() - s) * density;
        let eig = SymmetricEigen::new(tensor);
        let mut axes = eig.eigenvectors;
        if axes.determinant() < 0.0 {
            let c = -axes.column(2);
            axes.set_column(2, &c);
        }
        let rot = nalgebra::Rotation3::from_matrix_unchecked(axes);
        let frame = UnitQuaternion::from_rotation_matrix(&rot);
        let offsets: Vec<_> = spheres.iter().map(|(c, _)| frame.inverse() * (c - com)).collect();
        let radii: Vec<f64> = spheres.iter().map(|s| s.1).collect();
        let bounding_radius = offsets.iter().zip(&radii).map(|(o, r)| o.norm() + r).fold(0.0, f64::max);
        Ok(ClumpTemplate {
            offsets,
            radii,
            mass: vol * density,
            volume: vol,
            inertia: eig.eigenvalues,
            frame,
            com_input: com,
            bounding_radius,
        })
    }

    /// Whether this is one sphere at the centre of mass (the fast path).
    pub fn is_single(&self) -> bool {
        self.radii.len() == 1
    }

    /// Smallest principal moment of inertia; the rolling-friction limiter uses
    /// it as the conservative (largest-response) scalar inertia.
    pub fn min_inertia(&self) -> f64 {
        self.inertia.min()
    }
}

/// Volume, first moment and second-moment matrix ∫ x xᵀ dV of a union of spheres.
fn union_moments(spheres: &[(Vector3<f64>, f64)]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    match spheres.len() {
        1 => {
            let (c, r) = spheres[0];
            let v = 4.0 / 3.0 * PI * r.powi(3);
            let s = Matrix3::identity() * (v * r * r / 5.0) + c * c.transpose() * v;
            (v, c * v, s)
        }
        2 => two_sphere_moments(spheres[0], spheres[1]),
        _ => quadrature_moments(spheres, 1200),
    }
}

/// Closed form for two spheres: the union is two spheres minus the shared lens,
/// the lens being two spherical caps cut by the radical plane.
fn two_sphere_moments(a: (Vector3<f64>, f64), b: (Vector3<f64>, f64)) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let (ca, ra) = a;
    let (cb, rb) = b;
    let d = (cb - ca).norm();
    let sph = |c: Vector3<f64>, r: f64| {
        let v = 4.0 / 3.0 * PI * r.powi(3);
        (v, c * v, Matrix3::identity() * (v * r * r / 5.0) + c * c.transpose() * v)
    };
    let (va, fa, sa) = sph(ca, ra);
    let (vb, fb, sb) = sph(cb, rb);
    if d >= ra + rb {
        return (va + vb, fa + fb, sa + sb);
    }
    if d + ra.min(rb) <= ra.max(rb) {
        return if ra >= rb { (va, fa, sa) } else { (vb, fb, sb) };
    }
    let u = (cb - ca) / d;
    // Radical plane at distance xp from ca along u.
    let xp = (d * d + ra * ra - rb * rb) / (2.0 * d);
    // Cap of sphere A beyond the plane (height ha), cap of B before it (height hb).
    let ha = ra - xp;
    let hb = rb - (d - xp);
    let (va_c, za_c, ia_ax, ia_tr) = cap(ra, ha); // moments about ca along +u
    let (vb_c, zb_c, ib_ax, ib_tr) = cap(rb, hb); // about cb along -u
    let mut v = va_c + vb_c;
    // First moment of the lens.
    let f = (ca + u * za_c) * va_c + (cb - u * zb_c) * vb_c;
    // Second moments: about the sphere centre in the cap's local frame, ∫z² = ax, ∫x² = ∫y² = tr.
    let local = |ax: f64, tr: f64| Matrix3::identity() * tr + u * u.transpose() * (ax - tr);
    let shift = |c: Vector3<f64>, zc: f64, vc: f64, sgn: f64| {
        // ∫ (c + p)(c + p)ᵀ = c cᵀ V + c ∫pᵀ + ∫p cᵀ + ∫ p pᵀ, with ∫p = sgn u zc V.
        let p = u * (sgn * zc * vc);
        c * c.transpose() * vc + c * p.transpose() + p * c.transpose()
    };
    let s = local(ia_ax, ia_tr) + shift(ca, za_c, va_c, 1.0) + local(ib_ax, ib_tr) + shift(cb, zb_c, vb_c, -1.0);
    v = va + vb - v;
    (v, fa + fb - f, sa + sb - s)
}

/// A spherical cap of height h of a sphere of radius r, the cap at z in [r−h, r]:
/// returns (volume, centroid z, ∫z² dV, ∫x² dV) about the sphere centre.
fn cap(r: f64, h: f64) -> (f64, f64, f64, f64) {
    let z0 = r - h;
    // Slices of area π(r² − z²).
    let p = |z: f64| r * r * z - z.powi(3) / 3.0;
    let q = |z: f64| r * r * z * z / 2.0 - z.powi(4) / 4.0;
    let w = |z: f64| r * r * z.powi(3) / 3.0 - z.powi(5) / 5.0;
    // ∫x² over a disc of radius ρ is π ρ⁴/4; ρ² = r² − z².
    let t = |z: f64| r.powi(4) * z - 2.0 * r * r * z.powi(3) / 3.0 + z.powi(5) / 5.0;
    let v = PI * (p(r) - p(z0));
    let zc = PI * (q(r) - q(z0)) / v;
    let izz = PI * (w(r) - w(z0));
    let ixx = PI / 4.0 * (t(r) - t(z0));
    (v, zc, izz, ixx)
}

/// Quadrature over a (y, z) grid of `n`² midpoints; chord unions in x exact.
fn quadrature_moments(spheres: &[(Vector3<f64>, f64)], n: usize) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let lo = spheres.iter().fold(Vector3::repeat(f64::MAX), |m, (c, r)| m.inf(&(c - Vector3::repeat(*r))));
    let hi = spheres.iter().fold(Vector3::repeat(f64::MIN), |m, (c, r)| m.sup(&(c + Vector3::repeat(*r))));
    let hy = (hi.y - lo.y) / n as f64;
    let hz = (hi.z - lo.z) / n as f64;
    let mut m = [0.0f64; 10]; // V, x, y, z, xx, yy, zz, xy, xz, yz
    let mut iv: Vec<(f64, f64)> = Vec::with_capacity(4);
    for iy in 0..n {
        let y = lo.y + (iy as f64 + 0.5) * hy;
        for iz in 0..n {
            let z = lo.z + (iz as f64 + 0.5) * hz;
            iv.clear();
            for (c, r) in spheres {
                let q = r * r - (y - c.y).powi(2) - (z - c.z).powi(2);
                if q > 0.0 {
                    let w = q.sqrt();
                    iv.push((c.x - w, c.x + w));
                }
            }
            if iv.is_empty() {
                continue;
            }
            iv.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (mut l0, mut l1, mut l2) = (0.0, 0.0, 0.0);
            let mut cur = iv[0];
            let mut add = |a: f64, b: f64| {
                l0 += b - a;
                l1 += (b * b - a * a) / 2.0;
                l2 += (b.powi(3) - a.powi(3)) / 3.0;
            };
            for &(a, b) in &iv[1..] {
                if a <= cur.1 {
                    cur.1 = cur.1.max(b);
                } else {
                    add(cur.0, cur.1);
                    cur = (a, b);
                }
            }
            add(cur.0, cur.1);
            let da = hy * hz;
            m[0] += l0 * da;
            m[1] += l1 * da;
            m[2] += y * l0 * da;
            m[3] += z * l0 * da;
            m[4] += l2 * da;
            m[5] += y * y * l0 * da;
            m[6] += z * z * l0 * da;
            m[7] += y * l1 * da;
            m[8] += z * l1 * da;
            m[9] += y * z * l0 * da;
        }
    }
    let s = Matrix3::new(m[4], m[7], m[8], m[7], m[5], m[9], m[8], m[9], m[6]);
    (m[0], Vector3::new(m[1], m[2], m[3]), s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_template_is_refused() {
        let e = ClumpTemplate::new(&[], 1000.0).unwrap_err();
        assert!(e.contains("spheres = []"), "{e}");
        assert!(ClumpTemplate::sphere(-1.0, 1000.0).unwrap_err().contains("radius"));
    }

    #[test]
    fn two_sphere_closed_form_matches_quadrature() {
        let r = 0.0095;
        let sph = [(Vector3::new(-0.35 * r, 0.0, 0.0), r), (Vector3::new(0.35 * r, 0.0, 0.0), r)];
        let (v, f, s) = two_sphere_moments(sph[0], sph[1]);
        let (vq, fq, sq) = quadrature_moments(&sph, 1200);
        assert!(((v - vq) / v).abs() < 2e-4, "{v} {vq}");
        assert!(f.norm() < 1e-12 && fq.norm() < 1e-12);
        for k in 0..9 {
            assert!(((s[k] - sq[k]) / s.norm()).abs() < 5e-4, "{k}: {} {}", s[k], sq[k]);
        }
        // Lens check: union volume = 2 V − lens, lens = π (4r + d)(2r − d)² / 12.
        let d = 0.7 * r;
        let lens = PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
        let want = 2.0 * 4.0 / 3.0 * PI * r.powi(3) - lens;
        assert!(((v - want) / want).abs() < 1e-12);
    }

    #[test]
    fn unequal_pair_and_principal_frame() {
        let a = (Vector3::new(0.1, 0.2, -0.1), 1.0);
        let b = (Vector3::new(0.9, 1.0, 0.4), 0.6);
        let t = ClumpTemplate::new(&[a, b], 1.0).unwrap();
        let (vq, fq, _) = quadrature_moments(&[a, b], 1200);
        assert!(((t.volume - vq) / vq).abs() < 1e-3);
        assert!(((t.com_input - fq / vq).norm()) < 1e-4);
        // Body-frame offsets reproduce the input spheres.
        for (k, s) in [a, b].iter().enumerate() {
            let back = t.frame * t.offsets[k] + t.com_input;
            assert!((back - s.0).norm() < 1e-12);
        }
    }
}
