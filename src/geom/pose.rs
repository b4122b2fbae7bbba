//! Rigid placement of a body: rotation quaternion and translation.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Rigid transform body → world: `x_world = rotation · x_body + translation`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Orientation of the body axes in the world.
    pub rotation: UnitQuaternion<f64>,
    /// World position of the body-frame origin.
    pub translation: Vector3<f64>,
}

impl Default for Pose {
    fn default() -> Self {
        Pose::identity()
    }
}

impl Pose {
    /// Body frame = world frame.
    pub fn identity() -> Pose {
        Pose { rotation: UnitQuaternion::identity(), translation: Vector3::zeros() }
    }

    /// From rotation and translation.
    pub fn new(rotation: UnitQuaternion<f64>, translation: Vector3<f64>) -> Pose {
        Pose { rotation, translation }
    }

    /// Pure translation.
    pub fn from_translation(translation: Vector3<f64>) -> Pose {
        Pose { rotation: UnitQuaternion::identity(), translation }
    }

    /// Body point → world point.
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// World point → body point.
    pub fn inverse_transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.inverse_transform_vector(&(p - self.translation))
    }

    /// Body vector → world vector (rotation only).
    pub fn transform_vector(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * v
    }

    /// World vector → body vector.
    pub fn inverse_transform_vector(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.inverse_transform_vector(v)
    }

    /// The inverse transform (world → body).
    pub fn inverse(&self) -> Pose {
        let r = self.rotation.inverse();
        Pose { rotation: r, translation: -(r * self.translation) }
    }

    /// `self ∘ other`: apply `other` first, then `self`.
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose { rotation: self.rotation * other.rotation, translation: self.transform_point(&other.translation) }
    }

    /// Advance by a time step at constant velocities: the body point
    /// `reference_body` moves with `velocity` (world) and the body turns with
    /// `angular_velocity` (world) about that point. Exact for constant
    /// velocities, so a prescribed motion does not drift.
    pub fn integrate(
        &self,
        reference_body: &Vector3<f64>,
        velocity: &Vector3<f64>,
        angular_velocity: &Vector3<f64>,
        dt: f64,
    ) -> Pose {
        let ref_world = self.transform_point(reference_body) + velocity * dt;
        let rotation = UnitQuaternion::from_scaled_axis(angular_velocity * dt) * self.rotation;
        // Renormalise so that rounding does not accumulate over many steps.
        let rotation = UnitQuaternion::new_normalize(rotation.into_inner());
        Pose { rotation, translation: ref_world - rotation * reference_body }
    }

    /// As a nalgebra isometry.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.translation), self.rotation)
    }

    /// From a nalgebra isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Pose {
        Pose { rotation: iso.rotation, translation: iso.translation.vector }
    }
}
