//! Reading the angle off a heap's surface.
//!
//! Both protocols sample the surface as column tops (the highest sphere top
//! in a column), take the median over several columns at the same distance
//! from the slope's foot (robust against a particle perched on the flank),
//! and fit a line through the medians with the Theil–Sen estimator (the
//! median of the slopes of every pair of points), which a single low or high
//! reading cannot drag: a least-squares line can.
//!
//! The lifted-cylinder heap is sampled in rings about the axis, eight
//! sectors each. The innermost ring, inside one particle length of the axis,
//! is left out: its eight sectors cover about four sphere tops, so some are
//! empty, and their zeros pulled its median to half the heap height or less,
//! inside the 20–80 % band of the fit, where the old least-squares line
//! followed it to a lower angle (`tests` below rebuild that case).

use super::super::BedBody;
use crate::dem::ClumpTemplate;

/// Sectors per ring (cylinder) or strips across the box (draw-down).
pub const SECTORS: usize = 8;

/// The heap's profile and the line fitted through it.
#[derive(Debug, Clone, PartialEq)]
pub struct SlopeFit {
    /// Angle of repose [degrees] (NaN when fewer than two points qualify).
    pub angle_deg: f64,
    /// Profile: (distance, median column top above the base) [m].
    pub profile: Vec<(f64, f64)>,
    /// Points used by the fit.
    pub points: usize,
    /// Height of the heap above the base (highest profile point used) [m].
    pub height: f64,
    /// Extent of the heap: outermost profile point with particles [m].
    pub extent: f64,
}

/// Theil–Sen slope: the median of the pairwise slopes (NaN for < 2 points).
pub fn theil_sen(pts: &[(f64, f64)]) -> f64 {
    let mut s = Vec::with_capacity(pts.len() * pts.len() / 2);
    for (k, a) in pts.iter().enumerate() {
        for b in &pts[k + 1..] {
            if b.0 != a.0 {
                s.push((b.1 - a.1) / (b.0 - a.0));
            }
        }
    }
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let m = s.len();
    if m % 2 == 1 {
        s[m / 2]
    } else {
        0.5 * (s[m / 2 - 1] + s[m / 2])
    }
}

fn median(v: &mut [f64; SECTORS]) -> f64 {
    v.sort_by(f64::total_cmp);
    0.5 * (v[SECTORS / 2 - 1] + v[SECTORS / 2])
}

/// Column tops binned by `bin(centre) -> Option<(index, sector)>`, as a
/// profile of (bin centre, median top above `base`) with bins `width` wide.
fn profile(
    bodies: &[BedBody],
    templates: &[ClumpTemplate],
    base: f64,
    width: f64,
    bin: impl Fn(&nalgebra::Vector3<f64>) -> Option<(usize, usize)>,
) -> Vec<(f64, f64)> {
    let mut tops: Vec<[f64; SECTORS]> = Vec::new();
    for b in bodies {
        for (c, r) in b.spheres(templates) {
            let Some((i, s)) = bin(&c) else { continue };
            if tops.len() <= i {
                tops.resize(i + 1, [0.0; SECTORS]);
            }
            tops[i][s] = tops[i][s].max(c.z + r - base);
        }
    }
    tops.iter_mut().enumerate().map(|(i, t)| ((i as f64 + 0.5) * width, median(t))).collect()
}

/// The lifted-cylinder heap about the z axis on a base at height `base`:
/// rings `ring` wide, the rings inside `skip` of the axis left out (one
/// particle length; see the module docs), a Theil–Sen line through the rings
/// between 20 % and 80 % of the heap's height (leaving out the rounded top
/// and the toe). The angle is atan of minus its slope.
pub fn heap_angle(bodies: &[BedBody], templates: &[ClumpTemplate], ring: f64, base: f64, skip: f64) -> SlopeFit {
    let prof = profile(bodies, templates, base, ring, |c| {
        let rho = (c.x * c.x + c.y * c.y).sqrt();
        let phi = c.y.atan2(c.x) + std::f64::consts::PI;
        let s = ((phi / std::f64::consts::TAU * SECTORS as f64) as usize).min(SECTORS - 1);
        Some(((rho / ring) as usize, s))
    });
    let kept: Vec<(f64, f64)> = prof.iter().filter(|p| p.0 + 0.5 * ring > skip + 1e-12).copied().collect();
    let height = kept.iter().map(|p| p.1).fold(0.0, f64::max);
    let extent = prof.iter().filter(|p| p.1 > 0.0).map(|p| p.0 + 0.5 * ring).fold(0.0, f64::max);
    let pts: Vec<_> = kept.iter().filter(|p| p.1 >= 0.2 * height && p.1 <= 0.8 * height).copied().collect();
    let slope = theil_sen(&pts);
    SlopeFit { angle_deg: (-slope).atan().to_degrees(), profile: prof, points: pts.len(), height, extent }
}

/// The slope left in a draw-down box: the floor ledge at `x = lip`, the back
/// wall at `x = 0`, periodic in y over `[y0, y0 + depth)`. Columns `width`
/// wide along x, eight strips across y; a Theil–Sen line through the columns
/// more than `skip` (a particle length) from the back wall and the lip, whose
/// height lies between 10 % and 90 % of the highest. Distance is measured from
/// the lip, so the slope rises with it and the angle is atan of its slope.
#[allow(clippy::too_many_arguments)]
pub fn box_slope_angle(
    bodies: &[BedBody],
    templates: &[ClumpTemplate],
    lip: f64,
    (y0, depth): (f64, f64),
    width: f64,
    base: f64,
    skip: f64,
) -> SlopeFit {
    let prof = profile(bodies, templates, base, width, |c| {
        let u = lip - c.x;
        if !(u >= 0.0 && u < lip) {
            return None;
        }
        let s = (((c.y - y0) / depth).rem_euclid(1.0) * SECTORS as f64) as usize;
        Some(((u / width) as usize, s.min(SECTORS - 1)))
    });
    let kept: Vec<(f64, f64)> =
        prof.iter().filter(|p| p.0 - 0.5 * width >= skip && p.0 + 0.5 * width <= lip - skip).copied().collect();
    let height = kept.iter().map(|p| p.1).fold(0.0, f64::max);
    let pts: Vec<_> = kept.iter().filter(|p| p.1 >= 0.1 * height && p.1 <= 0.9 * height).copied().collect();
    let slope = theil_sen(&pts);
    SlopeFit { angle_deg: slope.atan().to_degrees(), profile: prof, points: pts.len(), height, extent: lip }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bed::factory::bed_body;
    use nalgebra::{UnitQuaternion, Vector3};

    /// A heap surface of spheres of radius `r` with their tops on the cone
    /// z = h − tan(θ) ρ: rings of spheres at the centres of the fit's rings,
    /// `ring` apart, close enough that every sector of every ring holds one,
    /// except the innermost, which holds four sphere tops (its area is about
    /// four sphere sections) in four of its eight sectors, as at a real heap's
    /// summit.
    fn cone(theta_deg: f64, h: f64, r: f64, ring: f64) -> (Vec<BedBody>, Vec<ClumpTemplate>) {
        let tpl = vec![ClumpTemplate::sphere(r, 2600.0).unwrap()];
        let t = theta_deg.to_radians().tan();
        let mut bodies = Vec::new();
        let mut put = |rho: f64, phi: f64| {
            let top = h - t * rho;
            if top > 0.0 {
                let c = Vector3::new(rho * phi.cos(), rho * phi.sin(), top - r);
                bodies.push(bed_body(0, c, &UnitQuaternion::identity()));
            }
        };
        for deg in [10.0f64, 100.0, 190.0, 280.0] {
            put(0.5 * ring, deg.to_radians());
        }
        for k in 1..(h / t / ring) as usize + 1 {
            let rho = (k as f64 + 0.5) * ring;
            let n = (std::f64::consts::TAU * rho / (1.5 * r)).ceil() as usize;
            for m in 0..n {
                put(rho, (m as f64 + 0.3) * std::f64::consts::TAU / n as f64);
            }
        }
        (bodies, tpl)
    }

    /// The fit before this module: every ring, least squares in the 20–80 % band.
    fn least_squares_all_rings(b: &[BedBody], t: &[ClumpTemplate], ring: f64) -> f64 {
        let prof = heap_angle(b, t, ring, 0.0, 0.0).profile;
        let h = prof.iter().map(|p| p.1).fold(0.0, f64::max);
        let pts: Vec<_> = prof.iter().filter(|p| p.1 >= 0.2 * h && p.1 <= 0.8 * h).collect();
        let n = pts.len() as f64;
        let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
        let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        (-sxy / sxx).atan().to_degrees()
    }

    #[test]
    fn heap_fit_recovers_a_known_cone_where_the_sparse_inner_ring_biased_it() {
        let r = 0.0095;
        for theta in [25.0, 30.0, 35.0] {
            let (b, t) = cone(theta, 0.14, r, 2.0 * r);
            let old = least_squares_all_rings(&b, &t, 2.0 * r);
            let new = heap_angle(&b, &t, 2.0 * r, 0.0, 2.0 * r);
            // The inner ring reads low, enters the band and drags the line.
            let inner = new.profile[0].1;
            assert!(inner < 0.8 * new.height, "{theta}: inner ring {inner} of {}", new.height);
            assert!(theta - old > 1.5, "{theta}: the old fit should be biased low here, got {old}");
            assert!((new.angle_deg - theta).abs() < 0.5, "{theta}: fit {} ({} rings)", new.angle_deg, new.points);
        }
    }

    #[test]
    fn theil_sen_ignores_one_outlier() {
        let mut pts: Vec<(f64, f64)> = (0..9).map(|i| (i as f64, 2.0 - 0.5 * i as f64)).collect();
        pts[0].1 = -3.0;
        assert_eq!(theil_sen(&pts), -0.5);
    }

    #[test]
    fn box_slope_recovers_a_plane() {
        let r = 0.0095;
        let tpl = vec![ClumpTemplate::sphere(r, 2600.0).unwrap()];
        let (lip, depth, theta) = (0.25, 0.1, 28f64);
        let mut bodies = Vec::new();
        let pitch = 1.5 * r;
        for i in 0..(lip / pitch) as usize {
            for j in 0..(depth / pitch) as usize {
                let (x, y) = ((i as f64 + 0.5) * pitch, (j as f64 + 0.5) * pitch - 0.05);
                let top = 0.01 + (lip - x) * theta.to_radians().tan();
                bodies.push(bed_body(0, Vector3::new(x, y, top - r), &UnitQuaternion::identity()));
            }
        }
        let f = box_slope_angle(&bodies, &tpl, lip, (-0.05, depth), 2.0 * r, 0.0, 2.0 * r);
        assert!((f.angle_deg - theta).abs() < 0.5 && f.points >= 5, "{} from {} columns", f.angle_deg, f.points);
    }
}
