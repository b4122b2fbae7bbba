//! Meshes of the paper's scene: the faceted wheel and the open soil box
//! (Table 1), and the faceting error of the wheel.

use std::f64::consts::PI;

use nalgebra::Vector3;

use super::trimesh::{MeshError, TriMesh};

/// Dimensions of the paper's Table 1, in metres.
pub mod paper {
    /// Wheel diameter D (53.49 cm).
    pub const WHEEL_DIAMETER: f64 = 0.5349;
    /// Wheel width W (16.99 cm).
    pub const WHEEL_WIDTH: f64 = 0.1699;
    /// Box length L (301.5 cm).
    pub const BOX_LENGTH: f64 = 3.015;
    /// Box width B (48.0 cm).
    pub const BOX_WIDTH: f64 = 0.48;
    /// Box depth H (60.5 cm).
    pub const BOX_DEPTH: f64 = 0.605;
    /// Soil depth h (60 cm).
    pub const SOIL_DEPTH: f64 = 0.60;
    /// Facet count used by default for the wheel (sag 0.25 mm, docs/modelling.md).
    pub const WHEEL_FACETS: usize = 72;
}

/// How far a wheel of `facets` flat rim facets with vertices on the circle is
/// from the true cylinder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FacetingError {
    /// Radius of the circle the vertices lie on.
    pub radius: f64,
    /// Number of rim facets.
    pub facets: usize,
    /// Chord sag r(1 − cos(π/N)): the largest radial gap between the facet
    /// and the circle, at mid-facet.
    pub chord_sag: f64,
    /// Distance of a facet's mid-line from the axis, r·cos(π/N); the smallest
    /// rolling radius of the faceted wheel.
    pub mid_facet_radius: f64,
    /// Facet width along the circumference, 2r·sin(π/N).
    pub chord_length: f64,
    /// Cross-section area of the polygon over that of the circle,
    /// N·sin(2π/N)/(2π).
    pub area_ratio: f64,
}

/// Faceting error of an N-facet wheel of radius `radius`.
pub fn faceting_error(radius: f64, facets: usize) -> FacetingError {
    let n = facets as f64;
    FacetingError {
        radius,
        facets,
        chord_sag: radius * (1.0 - (PI / n).cos()),
        mid_facet_radius: radius * (PI / n).cos(),
        chord_length: 2.0 * radius * (PI / n).sin(),
        area_ratio: n * (2.0 * PI / n).sin() / (2.0 * PI),
    }
}

fn positive(name: &str, v: f64) -> Result<(), MeshError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(MeshError::InvalidParameter(format!("{name} must be positive and finite, got {v}")))
    }
}

/// Turn each triangle so that its normal agrees with a reference direction;
/// the generators state where the front is rather than trusting a hand-made
/// winding.
fn orient(v: &[Vector3<f64>], t: [u32; 3], front: Vector3<f64>) -> [u32; 3] {
    let [a, b, c] = t.map(|i| v[i as usize]);
    if (b - a).cross(&(c - a)).dot(&front) >= 0.0 {
        t
    } else {
        [t[0], t[2], t[1]]
    }
}

/// Faceted cylindrical wheel in its own frame (wheel frame of docs/conventions.md):
/// axis along y, centred at the origin, rim of `facets` flat quads (two
/// triangles each) with vertices on the circle of radius `diameter/2` at
/// angles 2πk/N in the x–z plane (vertex 0 at +x), closed by two side discs
/// fanned from a centre vertex. Normals point outward. Vertex 0 is the centre
/// of the +y side, 1 that of the −y side, then the +y rim ring, then the −y
/// ring. 4N triangles, watertight.
pub fn wheel_mesh(diameter: f64, width: f64, facets: usize) -> Result<TriMesh, MeshError> {
    positive("wheel diameter", diameter)?;
    positive("wheel width", width)?;
    if facets < 3 {
        return Err(MeshError::InvalidParameter(format!("wheel needs at least 3 facets, got {facets}")));
    }
    let r = 0.5 * diameter;
    let h = 0.5 * width;
    let n = facets;
    let mut v = Vec::with_capacity(2 * n + 2);
    v.push(Vector3::new(0.0, h, 0.0));
    v.push(Vector3::new(0.0, -h, 0.0));
    for side in [h, -h] {
        for k in 0..n {
            let a = 2.0 * PI * k as f64 / n as f64;
            v.push(Vector3::new(r * a.cos(), side, r * a.sin()));
        }
    }
    let left = |k: usize| (2 + k % n) as u32;
    let right = |k: usize| (2 + n + k % n) as u32;
    let mut t = Vec::with_capacity(4 * n);
    for k in 0..n {
        let mid = 2.0 * PI * (k as f64 + 0.5) / n as f64;
        let radial = Vector3::new(mid.cos(), 0.0, mid.sin());
        t.push(orient(&v, [right(k), right(k + 1), left(k + 1)], radial));
        t.push(orient(&v, [right(k), left(k + 1), left(k)], radial));
    }
    for k in 0..n {
        t.push(orient(&v, [0, left(k), left(k + 1)], Vector3::y()));
        t.push(orient(&v, [1, right(k), right(k + 1)], -Vector3::y()));
    }
    TriMesh::new(v, t)
}

/// Open-top box: floor and four side walls, normals into the interior where
/// the soil is. Frame (ground frame of docs/conventions.md): x ∈ [0, length] along
/// travel, y ∈ [−width/2, width/2], z ∈ [z_floor, z_floor + height]. For the
/// paper's bed with its surface at z = 0 use `z_floor = −soil depth`
/// ([`paper_box`]). Each face is one quad of two triangles (10 triangles);
/// the top rim edges are boundary edges.
pub fn box_mesh(length: f64, width: f64, z_floor: f64, height: f64) -> Result<TriMesh, MeshError> {
    positive("box length", length)?;
    positive("box width", width)?;
    positive("box height", height)?;
    if !z_floor.is_finite() {
        return Err(MeshError::InvalidParameter(format!("box floor height must be finite, got {z_floor}")));
    }
    let (y0, y1) = (-0.5 * width, 0.5 * width);
    let (z0, z1) = (z_floor, z_floor + height);
    let v = vec![
        Vector3::new(0.0, y0, z0),
        Vector3::new(length, y0, z0),
        Vector3::new(length, y1, z0),
        Vector3::new(0.0, y1, z0),
        Vector3::new(0.0, y0, z1),
        Vector3::new(length, y0, z1),
        Vector3::new(length, y1, z1),
        Vector3::new(0.0, y1, z1),
    ];
    let quad = |a: u32, b: u32, c: u32, d: u32, front: Vector3<f64>| {
        [orient(&v, [a, b, c], front), orient(&v, [a, c, d], front)]
    };
    let mut t = Vec::with_capacity(10);
    t.extend(quad(0, 1, 2, 3, Vector3::z()));
    t.extend(quad(0, 1, 5, 4, Vector3::y()));
    t.extend(quad(3, 2, 6, 7, -Vector3::y()));
    t.extend(quad(0, 3, 7, 4, Vector3::x()));
    t.extend(quad(1, 2, 6, 5, -Vector3::x()));
    TriMesh::new(v, t)
}

/// The paper's box (Table 1) with the soil surface at z = 0: floor at
/// z = −0.60 m, walls up to z = +0.005 m.
pub fn paper_box() -> TriMesh {
    box_mesh(paper::BOX_LENGTH, paper::BOX_WIDTH, -paper::SOIL_DEPTH, paper::BOX_DEPTH)
        .expect("Table 1 dimensions are valid")
}

/// The paper's wheel (Table 1) with `facets` rim facets.
pub fn paper_wheel(facets: usize) -> Result<TriMesh, MeshError> {
    wheel_mesh(paper::WHEEL_DIAMETER, paper::WHEEL_WIDTH, facets)
}
