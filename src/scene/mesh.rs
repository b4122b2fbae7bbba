//! Triangle-mesh bodies as DEM geometry: the same particle–geometry contact
//! law, history and load accounting as plane walls.

use crate::dem::{BodyMotion, GeometryBody};
use crate::geom::{MeshBody, Pose, SurfaceContact};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

impl GeometryBody for MeshBody {
    fn contacts(&self, centre: &Vector3<f64>, radius: f64, margin: f64, out: &mut Vec<SurfaceContact>) {
        let from = out.len();
        // A cohesive contact may persist at a small gap: query the inflated
        // sphere and report overlaps against the true radius.
        self.sphere_contacts(*centre, radius + margin.max(0.0), out);
        if margin > 0.0 {
            for c in &mut out[from..] {
                c.overlap -= margin;
            }
        }
    }

    fn motion(&self) -> BodyMotion {
        BodyMotion {
            reference: self.reference_point_world(),
            velocity: self.linear_velocity,
            angular_velocity: self.angular_velocity,
        }
    }

    fn features_adjacent(&self, old: u64, new: u64) -> bool {
        self.mesh.feature_ids_adjacent(old, new)
    }

    fn bounds(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let [a, b] = self.world_aabb();
        Some((a, b))
    }

    fn advance(&mut self, dt: f64) {
        self.integrate_prescribed(dt);
    }

    fn state(&self) -> Vec<f64> {
        let q = self.pose.rotation.quaternion();
        let mut v = vec![q.w, q.i, q.j, q.k];
        for x in [&self.pose.translation, &self.linear_velocity, &self.angular_velocity, &self.reference_point] {
            v.extend_from_slice(x.as_slice());
        }
        v
    }

    fn set_state(&mut self, s: &[f64]) -> Result<(), String> {
        if s.len() != 16 {
            return Err(format!("mesh body state has {} numbers, expected 16", s.len()));
        }
        let g = |k: usize| Vector3::new(s[4 + 3 * k], s[5 + 3 * k], s[6 + 3 * k]);
        // The stored quaternion is already unit: build it without renormalising
        // so a restore is bitwise.
        let rot = UnitQuaternion::new_unchecked(Quaternion::new(s[0], s[1], s[2], s[3]));
        self.pose = Pose::new(rot, g(0));
        self.linear_velocity = g(1);
        self.angular_velocity = g(2);
        self.reference_point = g(3);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::wheel_mesh;

    #[test]
    fn mesh_body_state_round_trips_bitwise() {
        let mut b =
            MeshBody::new(wheel_mesh(0.5, 0.2, 36).unwrap(), Pose::from_translation(Vector3::new(0.1, 0.0, 0.3)));
        b.linear_velocity = Vector3::new(0.1, 0.0, -0.01);
        b.angular_velocity = Vector3::new(0.0, 0.37, 0.0);
        b.advance(0.013);
        let s = b.state();
        let mut c = MeshBody::new(wheel_mesh(0.5, 0.2, 36).unwrap(), Pose::identity());
        c.set_state(&s).unwrap();
        assert_eq!(
            c.state().iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            s.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert!(c.set_state(&s[..5]).is_err());
    }

    #[test]
    fn margin_reports_overlap_against_the_true_radius() {
        let b = MeshBody::new(wheel_mesh(0.5, 0.2, 72).unwrap(), Pose::identity());
        // A sphere 1 mm outside the rim below the wheel.
        let c = Vector3::new(0.0, 0.0, -0.25 - 0.011);
        let mut out = Vec::new();
        b.contacts(&c, 0.01, 0.0, &mut out);
        assert!(out.is_empty());
        b.contacts(&c, 0.01, 0.002, &mut out);
        assert_eq!(out.len(), 1);
        assert!((out[0].overlap + 0.001).abs() < 1e-9, "{}", out[0].overlap);
    }
}
