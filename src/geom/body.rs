//! A mesh as a rigid body: geometry, placement and a prescribed velocity.
//!
//! Pure kinematics: the contact laws live in the DEM engine, which sums the
//! forces on the body into its own
//! [`GeometryLoad`](crate::dem::GeometryLoad) (the body is a
//! [`GeometryBody`](crate::dem::GeometryBody) through `crate::scene`).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::pose::Pose;
use super::trimesh::TriMesh;
use super::SurfaceContact;

/// A rigid triangle mesh: geometry in its body frame, placement, and the
/// velocity state of its reference point.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MeshBody {
    /// The geometry, in body coordinates.
    pub mesh: TriMesh,
    /// Body → world placement.
    pub pose: Pose,
    /// World velocity of the reference point.
    pub linear_velocity: Vector3<f64>,
    /// World angular velocity.
    pub angular_velocity: Vector3<f64>,
    /// Reference point in body coordinates (the wheel centre for the wheel):
    /// `linear_velocity` is its velocity and moments are taken about it.
    pub reference_point: Vector3<f64>,
}

impl MeshBody {
    /// A body at rest at `pose`, reference point at the body origin.
    pub fn new(mesh: TriMesh, pose: Pose) -> MeshBody {
        MeshBody {
            mesh,
            pose,
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            reference_point: Vector3::zeros(),
        }
    }

    /// World position of the reference point.
    pub fn reference_point_world(&self) -> Vector3<f64> {
        self.pose.transform_point(&self.reference_point)
    }

    /// World velocity of the body's material point at world position `p`.
    pub fn velocity_at(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.linear_velocity + self.angular_velocity.cross(&(p - self.reference_point_world()))
    }

    /// Contacts of a world-frame sphere with the body, in world coordinates,
    /// appended to `out`.
    pub fn sphere_contacts(&self, center: Vector3<f64>, radius: f64, out: &mut Vec<SurfaceContact>) -> usize {
        self.mesh.sphere_contacts_posed(&self.pose, center, radius, out)
    }

    /// Advance the pose over `dt` at the current (prescribed) velocities.
    pub fn integrate_prescribed(&mut self, dt: f64) {
        self.pose = self.pose.integrate(&self.reference_point, &self.linear_velocity, &self.angular_velocity, dt);
    }

    /// World axis-aligned box `[min, max]` containing the body (the body-frame
    /// box's corners transformed; conservative when rotated).
    pub fn world_aabb(&self) -> [Vector3<f64>; 2] {
        let [lo, hi] = self.mesh.aabb();
        let mut a = Vector3::repeat(f64::INFINITY);
        let mut b = Vector3::repeat(f64::NEG_INFINITY);
        for i in 0..8 {
            let c = Vector3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let w = self.pose.transform_point(&c);
            a = a.inf(&w);
            b = b.sup(&w);
        }
        [a, b]
    }
}
