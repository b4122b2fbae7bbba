//! Geometry bodies the particles touch: infinite-mass partners with a rigid
//! velocity field. Plane walls live here; triangle meshes (in `crate::geom`)
//! implement the same [`GeometryBody`] trait, so the engine's particle–geometry
//! law, history and load accounting serve both.

use crate::geom::SurfaceContact;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Rigid velocity field of a geometry body: v(p) = v + ω × (p − reference).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BodyMotion {
    /// Reference point (the wheel centre for a wheel); moments are about it.
    pub reference: Vector3<f64>,
    /// Linear velocity of the reference point.
    pub velocity: Vector3<f64>,
    /// Angular velocity.
    pub angular_velocity: Vector3<f64>,
}

impl BodyMotion {
    /// Velocity of the body's material point at `p`.
    #[inline]
    pub fn velocity_at(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.angular_velocity.cross(&(p - self.reference))
    }
}

/// A geometry body: reports its contacts with a sphere and its velocity field.
///
/// `Any` so the owner of a world can get its concrete body back
/// ([`World::geometry_as`](crate::dem::world::World::geometry_as)); `Send + Sync` because spheres query it from rayon workers; queries must be
/// pure (no interior mutation) so results do not depend on the thread count.
pub trait GeometryBody: std::any::Any + Send + Sync {
    /// Push every contact of the sphere (`centre`, `radius`) with this body:
    /// overlap > 0, or ≥ −`margin` so cohesive (JKR) contacts can persist.
    fn contacts(&self, centre: &Vector3<f64>, radius: f64, margin: f64, out: &mut Vec<SurfaceContact>);
    /// The body's current rigid velocity field.
    fn motion(&self) -> BodyMotion;
    /// Whether a contact on feature `new` may be the continuation of last
    /// step's contact on feature `old` (the engine then carries its tangential
    /// history over). Exact equality by default; meshes accept neighbouring
    /// features, so a sphere sliding from one facet across an edge onto the
    /// next keeps its spring.
    fn features_adjacent(&self, old: u64, new: u64) -> bool {
        old == new
    }
    /// Axis-aligned box outside which no sphere can touch it (None = unbounded);
    /// spheres outside skip the query.
    fn bounds(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        None
    }
    /// Move the body by its velocity field over `dt`; called once per step by
    /// the world after the particles' drift. Bodies whose pose the caller sets
    /// directly may leave this empty.
    fn advance(&mut self, _dt: f64) {}
    /// The body's mutable state (pose, velocity) as numbers, for world save/restore.
    fn state(&self) -> Vec<f64> {
        Vec::new()
    }
    /// Restore what [`GeometryBody::state`] returned.
    fn set_state(&mut self, s: &[f64]) -> Result<(), String> {
        if s.is_empty() {
            Ok(())
        } else {
            Err("geometry body has no state to restore".into())
        }
    }
}

/// An infinite plane wall; particles live on the side the normal points to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaneWall {
    /// A point on the plane.
    pub point: Vector3<f64>,
    /// Unit normal pointing into the particle side.
    pub normal: Vector3<f64>,
    /// Rigid motion of the plane (the reference point moves with it).
    pub motion: BodyMotion,
}

impl PlaneWall {
    /// A fixed plane through `point` with (normalised) `normal`.
    pub fn new(point: Vector3<f64>, normal: Vector3<f64>) -> Self {
        PlaneWall { point, normal: normal.normalize(), motion: BodyMotion { reference: point, ..Default::default() } }
    }
}

impl GeometryBody for PlaneWall {
    #[inline]
    fn contacts(&self, c: &Vector3<f64>, r: f64, margin: f64, out: &mut Vec<SurfaceContact>) {
        let dist = (c - self.point).dot(&self.normal);
        let overlap = r - dist;
        if overlap > -margin && dist > -r {
            out.push(SurfaceContact { point: c - self.normal * dist, normal: self.normal, overlap, feature: 0 });
        }
    }
    fn motion(&self) -> BodyMotion {
        self.motion
    }
    fn advance(&mut self, dt: f64) {
        // A plane is invariant under in-plane motion and spin about its normal;
        // only the reference point and the plane's position move.
        let d = self.motion.velocity * dt;
        self.point += d;
        self.motion.reference += d;
    }
    fn state(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(15);
        for x in
            [&self.point, &self.normal, &self.motion.reference, &self.motion.velocity, &self.motion.angular_velocity]
        {
            v.extend_from_slice(x.as_slice());
        }
        v
    }
    fn set_state(&mut self, s: &[f64]) -> Result<(), String> {
        if s.len() != 15 {
            return Err(format!("plane wall state has {} numbers, expected 15", s.len()));
        }
        let g = |k: usize| Vector3::new(s[3 * k], s[3 * k + 1], s[3 * k + 2]);
        self.point = g(0);
        self.normal = g(1);
        self.motion = BodyMotion { reference: g(2), velocity: g(3), angular_velocity: g(4) };
        Ok(())
    }
}
