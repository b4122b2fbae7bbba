//! The wheel as a geometry body of the DEM world: a faceted mesh that keeps
//! its heading, with the spin in its velocity field (docs/modelling.md, "The
//! mesh does not spin").

use crate::dem::geometry::BodyMotion;
use crate::dem::{GeometryBody, World};
use crate::geom::{Pose, SurfaceContact, TriMesh};
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// A faceted wheel whose mesh keeps its heading; the spin is in its velocity field.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WheelBody {
    /// Mesh in the wheel frame: axis along y, centred at the origin.
    pub mesh: TriMesh,
    /// Wheel centre, world frame.
    pub centre: Vector3<f64>,
    /// Heading yaw from ground x [rad] (the side-slip angle).
    pub heading: f64,
    /// Velocity of the centre.
    pub velocity: Vector3<f64>,
    /// Spin rate about the wheel's y axis [rad/s].
    pub spin: f64,
    /// Largest distance of a mesh vertex from the centre.
    pub extent: f64,
}

impl WheelBody {
    /// The wheel frame's rotation.
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.heading)
    }
    /// Placement of the mesh.
    pub fn pose(&self) -> Pose {
        Pose::new(self.rotation(), self.centre)
    }
    /// Spin axis in the world.
    pub fn axis(&self) -> Vector3<f64> {
        self.rotation() * Vector3::y()
    }
    /// Heading in the world.
    pub fn forward(&self) -> Vector3<f64> {
        self.rotation() * Vector3::x()
    }
    /// Height of the mesh's lowest point.
    pub fn lowest_z(&self) -> f64 {
        let pose = self.pose();
        self.mesh.vertices().iter().map(|v| pose.transform_point(v).z).fold(f64::INFINITY, f64::min)
    }
}

impl GeometryBody for WheelBody {
    fn contacts(&self, centre: &Vector3<f64>, radius: f64, margin: f64, out: &mut Vec<SurfaceContact>) {
        let from = out.len();
        self.mesh.sphere_contacts_posed(&self.pose(), *centre, radius + margin.max(0.0), out);
        if margin > 0.0 {
            for c in &mut out[from..] {
                c.overlap -= margin;
            }
        }
    }
    fn motion(&self) -> BodyMotion {
        BodyMotion { reference: self.centre, velocity: self.velocity, angular_velocity: self.spin * self.axis() }
    }
    fn features_adjacent(&self, old: u64, new: u64) -> bool {
        self.mesh.feature_ids_adjacent(old, new)
    }
    fn bounds(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let e = Vector3::repeat(self.extent);
        Some((self.centre - e, self.centre + e))
    }
    fn advance(&mut self, dt: f64) {
        self.centre += self.velocity * dt;
    }
    fn state(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(8);
        v.extend_from_slice(self.centre.as_slice());
        v.push(self.heading);
        v.extend_from_slice(self.velocity.as_slice());
        v.push(self.spin);
        v
    }
    fn set_state(&mut self, s: &[f64]) -> Result<(), String> {
        if s.len() != 8 {
            return Err(format!("wheel state has {} numbers, expected 8", s.len()));
        }
        self.centre = Vector3::new(s[0], s[1], s[2]);
        self.heading = s[3];
        self.velocity = Vector3::new(s[4], s[5], s[6]);
        self.spin = s[7];
        Ok(())
    }
}

pub(crate) fn wheel_of(world: &World, id: usize) -> &WheelBody {
    let any: &dyn std::any::Any = world.geometry(id);
    any.downcast_ref::<WheelBody>().expect("geometry body is the wheel")
}
