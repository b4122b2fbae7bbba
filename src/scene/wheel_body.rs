//! The wheel as a geometry body of the DEM world: a faceted mesh that keeps
//! its heading and camber (both may turn at a given rate), with the spin in
//! its velocity field (docs/modelling.md, "The mesh does not spin").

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
    /// Camber: tilt of the spin axis about the heading [rad]
    /// ([`crate::scene::kinematics::wheel_frame`]).
    pub camber: f64,
    /// Rate at which the heading turns [rad/s].
    pub heading_rate: f64,
    /// Rate at which the camber turns [rad/s].
    pub camber_rate: f64,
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
        super::kinematics::wheel_frame(self.heading, self.camber)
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
    /// The mesh's extent in the ground plane: (x min, x max, y min, y max).
    pub fn footprint(&self) -> [f64; 4] {
        let pose = self.pose();
        let mut b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
        for v in self.mesh.vertices() {
            let p = pose.transform_point(v);
            b = [b[0].min(p.x), b[1].max(p.x), b[2].min(p.y), b[3].max(p.y)];
        }
        b
    }
    /// The angular velocity of the wheel: the spin about its axis, plus the
    /// turning of its heading and camber where they turn.
    pub fn angular_velocity(&self) -> Vector3<f64> {
        let mut w = self.spin * self.axis();
        // Only where they turn, so that the slip interface's motion stays bitwise as it was.
        if self.heading_rate != 0.0 {
            w += self.heading_rate * Vector3::z();
        }
        if self.camber_rate != 0.0 {
            w += self.camber_rate * (UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.heading) * Vector3::x());
        }
        w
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
        BodyMotion { reference: self.centre, velocity: self.velocity, angular_velocity: self.angular_velocity() }
    }
    fn features_adjacent(&self, old: u64, new: u64) -> bool {
        self.mesh.feature_ids_adjacent(old, new)
    }
    fn bounds(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        // The box of the posed vertices (the mesh is their hull), not a cube
        // of the extent: the cube spans the whole width of a narrow bin and
        // sent twice as many spheres to the mesh query (issue 10 item 4).
        let pose = self.pose();
        let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
        for v in self.mesh.vertices() {
            let p = pose.transform_point(v);
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
        Some((lo, hi))
    }
    fn advance(&mut self, dt: f64) {
        self.centre += self.velocity * dt;
        if self.heading_rate != 0.0 {
            self.heading += self.heading_rate * dt;
        }
        if self.camber_rate != 0.0 {
            self.camber += self.camber_rate * dt;
        }
    }
    fn state(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(11);
        v.extend_from_slice(self.centre.as_slice());
        v.push(self.heading);
        v.extend_from_slice(self.velocity.as_slice());
        v.push(self.spin);
        v.extend_from_slice(&[self.camber, self.heading_rate, self.camber_rate]);
        v
    }
    fn set_state(&mut self, s: &[f64]) -> Result<(), String> {
        if s.len() != 11 {
            return Err(format!("wheel state has {} numbers, expected 11", s.len()));
        }
        self.centre = Vector3::new(s[0], s[1], s[2]);
        self.heading = s[3];
        self.velocity = Vector3::new(s[4], s[5], s[6]);
        self.spin = s[7];
        self.camber = s[8];
        self.heading_rate = s[9];
        self.camber_rate = s[10];
        Ok(())
    }
}

pub(crate) fn wheel_of(world: &World, id: usize) -> &WheelBody {
    let any: &dyn std::any::Any = world.geometry(id);
    any.downcast_ref::<WheelBody>().expect("geometry body is the wheel")
}
