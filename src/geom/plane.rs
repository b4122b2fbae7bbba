//! An infinite plane wall, the reference a triangle contact is checked against.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::SurfaceContact;

/// Half-space wall: solid behind the plane, particles in front (the side
/// `normal` points to).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plane {
    /// A point on the plane.
    pub point: Vector3<f64>,
    /// Unit normal towards the particles.
    pub normal: Vector3<f64>,
}

impl Plane {
    /// Plane through `point` with normal along `normal` (normalised here).
    /// Panics on a zero normal.
    pub fn new(point: Vector3<f64>, normal: Vector3<f64>) -> Plane {
        Plane { point, normal: normal.try_normalize(0.0).expect("plane normal must be non-zero") }
    }

    /// Signed distance of `p` from the plane (positive in front).
    pub fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        (p - self.point).dot(&self.normal)
    }

    /// Contact of a sphere with the half-space (feature id 0), appended to
    /// `out`; returns 1 or 0. Any centre closer than `radius` to the front,
    /// also one behind the plane, is in contact and pushed out along `normal`.
    pub fn sphere_contacts(&self, center: Vector3<f64>, radius: f64, out: &mut Vec<SurfaceContact>) -> usize {
        let d = self.signed_distance(&center);
        if d < radius {
            out.push(SurfaceContact { point: center - self.normal * d, normal: self.normal, overlap: radius - d, feature: 0 });
            1
        } else {
            0
        }
    }
}
