//! A mesh as a rigid body, and the records the engine fills from its contacts.
//!
//! Pure bookkeeping: the contact laws live in the DEM engine, which computes
//! the forces and hands them back here to be summed into a force and moment.

use std::iter::Sum;
use std::ops::{Add, AddAssign};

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

    /// Force and moment about the reference point of a set of contact records.
    pub fn wrench(&self, records: &[MeshContactRecord]) -> Wrench {
        wrench_about(records, &self.reference_point_world())
    }
}

/// One particle–mesh contact as the engine resolved it, for stress profiles
/// and for summing the mesh load. World frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeshContactRecord {
    /// Contact point (on the mesh surface).
    pub point: Vector3<f64>,
    /// Normal force exerted by the particle on the mesh.
    pub normal_force: Vector3<f64>,
    /// Tangential force exerted by the particle on the mesh.
    pub tangential_force: Vector3<f64>,
    /// Velocity of the particle's surface at the contact minus the mesh's
    /// velocity there.
    pub relative_velocity: Vector3<f64>,
    /// Touched feature, as in [`SurfaceContact::feature`].
    pub feature: u64,
}

impl MeshContactRecord {
    /// Normal plus tangential force.
    pub fn total_force(&self) -> Vector3<f64> {
        self.normal_force + self.tangential_force
    }
}

/// Force and moment about a reference point. Summable, so per-thread partial
/// sums can be reduced.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Wrench {
    /// Resultant force.
    pub force: Vector3<f64>,
    /// Resultant moment about the reference point.
    pub moment: Vector3<f64>,
}

impl Wrench {
    /// No force, no moment.
    pub fn zero() -> Wrench {
        Wrench::default()
    }

    /// Add a force applied at `point`, with its moment about `reference`.
    pub fn add_force_at(&mut self, force: &Vector3<f64>, point: &Vector3<f64>, reference: &Vector3<f64>) {
        self.force += force;
        self.moment += (point - reference).cross(force);
    }

    /// Add a pure moment.
    pub fn add_moment(&mut self, moment: &Vector3<f64>) {
        self.moment += moment;
    }
}

impl Add for Wrench {
    type Output = Wrench;
    fn add(self, o: Wrench) -> Wrench {
        Wrench { force: self.force + o.force, moment: self.moment + o.moment }
    }
}

impl AddAssign for Wrench {
    fn add_assign(&mut self, o: Wrench) {
        self.force += o.force;
        self.moment += o.moment;
    }
}

impl Sum for Wrench {
    fn sum<I: Iterator<Item = Wrench>>(iter: I) -> Wrench {
        iter.fold(Wrench::zero(), |a, b| a + b)
    }
}

/// Force and moment about `reference` of the records' total forces.
pub fn wrench_about(records: &[MeshContactRecord], reference: &Vector3<f64>) -> Wrench {
    let mut w = Wrench::zero();
    for r in records {
        w.add_force_at(&r.total_force(), &r.point, reference);
    }
    w
}
