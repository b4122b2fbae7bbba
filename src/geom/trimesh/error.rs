//! Why a mesh could not be built.

use std::fmt;

/// Why a mesh could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshError {
    /// No triangles given.
    NoTriangles,
    /// More vertices or triangles than 32-bit indices allow.
    TooLarge,
    /// Flat coordinate array whose length is not a multiple of 3.
    BadArrayLength {
        /// Which array (`"positions"` or `"indices"`).
        what: &'static str,
        /// Its length.
        len: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    NonFiniteVertex {
        /// Vertex index.
        vertex: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// Triangle index.
        triangle: usize,
        /// The bad vertex index.
        index: u32,
        /// Number of vertices.
        n_vertices: usize,
    },
    /// A triangle uses the same vertex twice.
    RepeatedIndex {
        /// Triangle index.
        triangle: usize,
        /// Its vertex indices.
        indices: [u32; 3],
    },
    /// A triangle has (numerically) zero area.
    DegenerateTriangle {
        /// Triangle index.
        triangle: usize,
        /// Its vertex indices.
        indices: [u32; 3],
    },
    /// Two triangles have the same three vertices.
    DuplicateTriangle {
        /// The two triangle indices.
        triangles: [usize; 2],
    },
    /// Two triangles sharing an edge run it in the same direction, so their
    /// normals point to opposite sides.
    InconsistentOrientation {
        /// The shared edge's vertices.
        edge: [u32; 2],
        /// The two triangle indices.
        triangles: [usize; 2],
    },
    /// A generator or reader parameter is out of range.
    InvalidParameter(String),
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::NoTriangles => write!(f, "mesh has no triangles"),
            MeshError::TooLarge => write!(f, "mesh too large for 32-bit indices"),
            MeshError::BadArrayLength { what, len } => {
                write!(f, "{what} array length {len} is not a multiple of 3")
            }
            MeshError::NonFiniteVertex { vertex } => {
                write!(f, "vertex {vertex} has a non-finite coordinate")
            }
            MeshError::IndexOutOfRange { triangle, index, n_vertices } => {
                write!(f, "triangle {triangle} refers to vertex {index}, but the mesh has {n_vertices} vertices")
            }
            MeshError::RepeatedIndex { triangle, indices } => {
                write!(f, "triangle {triangle} repeats a vertex: {indices:?}")
            }
            MeshError::DegenerateTriangle { triangle, indices } => {
                write!(f, "triangle {triangle} {indices:?} is degenerate (zero area)")
            }
            MeshError::DuplicateTriangle { triangles } => {
                write!(f, "triangles {} and {} have the same vertices", triangles[0], triangles[1])
            }
            MeshError::InconsistentOrientation { edge, triangles } => write!(
                f,
                "triangles {} and {} run their shared edge {:?} in the same direction: \
                 inconsistent orientation (normals on opposite sides)",
                triangles[0], triangles[1], edge
            ),
            MeshError::InvalidParameter(s) => write!(f, "invalid parameter: {s}"),
        }
    }
}

impl std::error::Error for MeshError {}
