//! Geometry: triangle meshes, the wheel and box meshes, STL input and output.
//!
//! [`SurfaceContact`] is the interface between geometry and the DEM engine: a
//! geometry reports, for one sphere, the surface points it touches; the engine
//! applies the particle–geometry contact law to each and keys the contact
//! history by `feature`.

use nalgebra::Vector3;

/// One contact between a sphere and a geometry surface, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceContact {
    /// Closest point on the surface to the sphere centre.
    pub point: Vector3<f64>,
    /// Unit normal pointing from the surface towards the sphere centre.
    pub normal: Vector3<f64>,
    /// Overlap depth: radius minus distance from the centre to `point` (> 0 in contact).
    pub overlap: f64,
    /// Identifier of the touched feature (face, edge or vertex), unique within the
    /// geometry and stable over time, so tangential history can be keyed by it.
    pub feature: u64,
}
