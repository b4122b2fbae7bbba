//! Geometry: triangle meshes, the wheel and box meshes, STL input and output.
//!
//! [`SurfaceContact`] is the interface between geometry and the DEM engine: a
//! geometry reports, for one sphere, the surface points it touches; the engine
//! applies the particle–geometry contact law to each and keys the contact
//! history by `feature`.
//!
//! Meshes ([`TriMesh`]) live in their own body frame; [`MeshBody`] places one
//! with a [`Pose`] and velocities (the engine sums the contact forces on it
//! into a [`GeometryLoad`](crate::dem::GeometryLoad)).
//! The rule that gives a sphere one contact per touch (shared edges and
//! vertices, convex edges, smooth and sharp valleys) is documented in
//! [`trimesh`]. Generators for the paper's wheel and box are in
//! [`generators`], STL input and output in [`stl`].

// `!(a < b)` is used on purpose: it is true for NaN, which must reject.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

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

pub mod body;
pub mod closest;
pub mod generators;
pub mod grid;
mod merge;
pub mod pose;
pub mod stl;
pub mod trimesh;

pub use body::MeshBody;
pub use closest::{closest_point_on_triangle, ClosestPoint, TriRegion};
pub use generators::{box_mesh, faceting_error, paper, paper_box, paper_wheel, wheel_mesh, FacetingError};
pub use pose::Pose;
pub use stl::{
    read_stl, read_stl_file, read_stl_with, write_stl_ascii, write_stl_binary, write_stl_file, StlError, StlFormat,
    StlReadOptions,
};
pub use trimesh::{Feature, MeshError, QueryScratch, TriMesh, DEFAULT_MERGE_ANGLE};
