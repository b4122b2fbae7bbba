//! Triangle meshes and the sphere–mesh contact query.
//!
//! # Orientation
//! A triangle `[a, b, c]` has the normal `(b − a) × (c − a)` (counter-clockwise
//! seen from the front). The front is the side particles live on: outward for
//! the wheel, into the interior for the soil box. Faces are one-sided: a sphere
//! whose centre is behind every face near it is not in contact.
//!
//! # One contact per touch: the rule
//! For a sphere (centre `c`, radius `r`) every nearby triangle is tested, and
//! each face, edge and vertex is accepted only in its own region, decided from
//! numbers shared by all the triangles that meet there:
//!
//! * **face** `f`: the projection of `c` is strictly inside `f` and the signed
//!   distance `d` to its plane is in `(−r, r)`; normal = face normal,
//!   overlap = `r − d` (a centre slightly behind the face is still pushed out
//!   along the face normal rather than through it).
//! * **edge** `e`: the projection of `c` onto the edge line is strictly
//!   between its ends, and `c` lies on the *outer* side of `e` for *every*
//!   face using `e`; in front of at least one of them; distance `< r`.
//!   Normal = `(c − p)/|c − p|`, which equals the face normal on the boundary
//!   between the two regions, so rolling over a convex edge has no jump.
//! * **vertex** `v`: `c` is beyond `v` along every edge at `v`; in front of
//!   at least one face at `v`; distance `< r`.
//!
//! In exact arithmetic these regions never overlap for shared features, and
//! the feature holding the mesh's nearest point always qualifies, so a sphere
//! over a shared edge or vertex gets one contact. A sphere whose centre is in
//! two faces' regions at once can only happen in a valley (concave edge or
//! vertex, or coplanar faces at rounding level). Then:
//!
//! * **smooth valley** — the two faces share a vertex and their normals differ
//!   by less than the mesh's merge angle ([`DEFAULT_MERGE_ANGLE`] = 30°,
//!   [`TriMesh::set_merge_angle`]): the faces are treated as a faceted
//!   approximation of one smooth surface and give **one** contact, the
//!   smallest translation that clears the sphere from all of their planes
//!   (see `merge.rs`; continuous in the sphere position; equal to the plane
//!   contact for coplanar faces). Its feature is the edge (or vertex) the
//!   faces holding it share, else the face carrying most of it.
//! * **sharp valley** (box floor–wall corner, 90°): the sphere truly rests on
//!   two surfaces and gets one contact per face, as a sphere in a corner
//!   should. Setting the merge angle above 90° merges those too.
//!
//! Feature ids: see [`Feature`].

use std::cell::RefCell;
use std::collections::HashMap;
use std::fmt;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::closest::{classify, clamped_boundary, TriRegion};
use super::grid::TriGrid;
use super::merge::{min_clearing, MAX_MEMBERS};
use super::pose::Pose;
use super::SurfaceContact;

/// Default merge angle (30°) between the normals of two faces across a valley
/// below which their contacts with one sphere are merged into one.
pub const DEFAULT_MERGE_ANGLE: f64 = std::f64::consts::PI / 6.0;

const TAG_SHIFT: u32 = 62;
const INDEX_MASK: u64 = 0xffff_ffff;

/// A mesh feature, encoded in a [`SurfaceContact::feature`] id.
///
/// Layout of the `u64`: bits 62–63 the kind (0 face, 1 edge, 2 vertex), bits
/// 0–31 the index. Bits 32–61 are zero here and free for the engine, e.g. to
/// tag the mesh a contact belongs to (`id | (mesh << 32)`); [`Feature::from_id`]
/// ignores them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Feature {
    /// Triangle index.
    Face(u32),
    /// Edge index (see [`TriMesh::edges`]).
    Edge(u32),
    /// Vertex index.
    Vertex(u32),
}

impl Feature {
    /// The `u64` id of this feature.
    pub const fn id(self) -> u64 {
        match self {
            Feature::Face(i) => i as u64,
            Feature::Edge(i) => (1u64 << TAG_SHIFT) | i as u64,
            Feature::Vertex(i) => (2u64 << TAG_SHIFT) | i as u64,
        }
    }

    /// Decode an id made by [`Feature::id`] (engine tag bits ignored).
    pub fn from_id(id: u64) -> Option<Feature> {
        let i = (id & INDEX_MASK) as u32;
        match id >> TAG_SHIFT {
            0 => Some(Feature::Face(i)),
            1 => Some(Feature::Edge(i)),
            2 => Some(Feature::Vertex(i)),
            _ => None,
        }
    }
}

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
            MeshError::IndexOutOfRange { triangle, index, n_vertices } => write!(
                f,
                "triangle {triangle} refers to vertex {index}, but the mesh has {n_vertices} vertices"
            ),
            MeshError::RepeatedIndex { triangle, indices } => {
                write!(f, "triangle {triangle} repeats a vertex: {indices:?}")
            }
            MeshError::DegenerateTriangle { triangle, indices } => {
                write!(f, "triangle {triangle} {indices:?} is degenerate (zero area)")
            }
            MeshError::DuplicateTriangle { triangles } => write!(
                f,
                "triangles {} and {} have the same vertices",
                triangles[0], triangles[1]
            ),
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

/// Reusable buffers of one query, so that a query allocates nothing once warm.
#[derive(Debug, Default, Clone)]
pub struct QueryScratch {
    candidates: Vec<u32>,
    faces: Vec<(u32, f64)>,
    seen_edges: Vec<u32>,
    seen_vertices: Vec<u32>,
    group: Vec<usize>,
}

thread_local! {
    static SCRATCH: RefCell<QueryScratch> = RefCell::new(QueryScratch::default());
}

/// A triangle mesh with adjacency, face normals and a uniform grid, in its own
/// (body) frame. Immutable once built; see the module docs for orientation and
/// the contact rule.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TriMesh {
    vertices: Vec<Vector3<f64>>,
    triangles: Vec<[u32; 3]>,
    normals: Vec<Vector3<f64>>,
    /// Per triangle and local edge: unit in-plane vector perpendicular to the
    /// edge, pointing into the triangle.
    inward: Vec<[Vector3<f64>; 3]>,
    tri_edges: Vec<[u32; 3]>,
    edges: Vec<[u32; 2]>,
    edge_dir: Vec<Vector3<f64>>,
    edge_inv_len2: Vec<f64>,
    edge_face_start: Vec<u32>,
    edge_faces: Vec<u32>,
    vertex_face_start: Vec<u32>,
    vertex_faces: Vec<u32>,
    vertex_edge_start: Vec<u32>,
    vertex_edges: Vec<u32>,
    merge_cos: f64,
    aabb: [Vector3<f64>; 2],
    grid: TriGrid,
}

fn csr(n: usize, pairs: &[(u32, u32)]) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for &(k, _) in pairs {
        start[k as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; pairs.len()];
    for &(k, v) in pairs {
        items[fill[k as usize] as usize] = v;
        fill[k as usize] += 1;
    }
    (start, items)
}

impl TriMesh {
    /// Build from vertex positions and counter-clockwise index triples.
    ///
    /// Validates: at least one triangle, finite coordinates, indices in range,
    /// no repeated index, no zero-area triangle (area below 1e-12 of the
    /// longest edge squared), no duplicate triangle, and consistent
    /// orientation across every edge shared by exactly two triangles. Edges
    /// shared by more than two triangles (non-manifold) are accepted.
    /// Unreferenced vertices are kept but can never be touched.
    pub fn new(vertices: Vec<Vector3<f64>>, triangles: Vec<[u32; 3]>) -> Result<TriMesh, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::NoTriangles);
        }
        if vertices.len() >= u32::MAX as usize || triangles.len() >= u32::MAX as usize / 4 {
            return Err(MeshError::TooLarge);
        }
        for (i, v) in vertices.iter().enumerate() {
            if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
                return Err(MeshError::NonFiniteVertex { vertex: i });
            }
        }
        let nv = vertices.len();
        let mut normals = Vec::with_capacity(triangles.len());
        let mut seen_tris: HashMap<[u32; 3], usize> = HashMap::with_capacity(triangles.len());
        for (ti, t) in triangles.iter().enumerate() {
            for &i in t {
                if i as usize >= nv {
                    return Err(MeshError::IndexOutOfRange { triangle: ti, index: i, n_vertices: nv });
                }
            }
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return Err(MeshError::RepeatedIndex { triangle: ti, indices: *t });
            }
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let n = (b - a).cross(&(c - a));
            let longest = (b - a).norm_squared().max((c - b).norm_squared()).max((a - c).norm_squared());
            if !(n.norm() > 1e-12 * longest) {
                return Err(MeshError::DegenerateTriangle { triangle: ti, indices: *t });
            }
            normals.push(n.normalize());
            let mut key = *t;
            key.sort_unstable();
            if let Some(&other) = seen_tris.get(&key) {
                return Err(MeshError::DuplicateTriangle { triangles: [other, ti] });
            }
            seen_tris.insert(key, ti);
        }

        // Edges get ids in order of first appearance, so ids are a function of
        // the index arrays alone and stable across runs.
        let mut edge_ids: HashMap<(u32, u32), u32> = HashMap::with_capacity(triangles.len() * 2);
        let mut edges: Vec<[u32; 2]> = Vec::new();
        let mut tri_edges = Vec::with_capacity(triangles.len());
        let mut edge_face_pairs: Vec<(u32, u32)> = Vec::with_capacity(triangles.len() * 3);
        // Per edge, the first triangle using it and whether it ran lo -> hi.
        let mut first_use: Vec<(usize, bool, u32)> = Vec::new();
        for (ti, t) in triangles.iter().enumerate() {
            let mut te = [0u32; 3];
            for k in 0..3 {
                let a = t[k];
                let b = t[(k + 1) % 3];
                let key = (a.min(b), a.max(b));
                let forward = a < b;
                let id = *edge_ids.entry(key).or_insert_with(|| {
                    edges.push([key.0, key.1]);
                    first_use.push((ti, forward, 0));
                    (edges.len() - 1) as u32
                });
                let fu = &mut first_use[id as usize];
                fu.2 += 1;
                if fu.2 == 2 && fu.1 == forward {
                    return Err(MeshError::InconsistentOrientation {
                        edge: [key.0, key.1],
                        triangles: [fu.0, ti],
                    });
                }
                te[k] = id;
                edge_face_pairs.push((id, ti as u32));
            }
            tri_edges.push(te);
        }
        let (edge_face_start, edge_faces) = csr(edges.len(), &edge_face_pairs);
        let vf: Vec<(u32, u32)> =
            triangles.iter().enumerate().flat_map(|(ti, t)| t.map(|v| (v, ti as u32))).collect();
        let (vertex_face_start, vertex_faces) = csr(nv, &vf);
        let ve: Vec<(u32, u32)> =
            edges.iter().enumerate().flat_map(|(ei, e)| [(e[0], ei as u32), (e[1], ei as u32)]).collect();
        let (vertex_edge_start, vertex_edges) = csr(nv, &ve);

        let mut inward = Vec::with_capacity(triangles.len());
        for (t, n) in triangles.iter().zip(&normals) {
            let mut m = [Vector3::zeros(); 3];
            for k in 0..3 {
                let e = vertices[t[(k + 1) % 3] as usize] - vertices[t[k] as usize];
                m[k] = n.cross(&e).normalize();
            }
            inward.push(m);
        }
        let edge_dir: Vec<Vector3<f64>> =
            edges.iter().map(|e| vertices[e[1] as usize] - vertices[e[0] as usize]).collect();
        let edge_inv_len2 = edge_dir.iter().map(|d| 1.0 / d.norm_squared()).collect();

        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for t in &triangles {
            for &i in t {
                lo = lo.inf(&vertices[i as usize]);
                hi = hi.sup(&vertices[i as usize]);
            }
        }
        let grid = TriGrid::build(&vertices, &triangles, None);
        Ok(TriMesh {
            vertices,
            triangles,
            normals,
            inward,
            tri_edges,
            edges,
            edge_dir,
            edge_inv_len2,
            edge_face_start,
            edge_faces,
            vertex_face_start,
            vertex_faces,
            vertex_edge_start,
            vertex_edges,
            merge_cos: DEFAULT_MERGE_ANGLE.cos(),
            aabb: [lo, hi],
            grid,
        })
    }

    /// Build from flat arrays: `positions` = x0 y0 z0 x1 …, `indices` = a0 b0 c0 a1 ….
    pub fn from_flat(positions: &[f64], indices: &[u32]) -> Result<TriMesh, MeshError> {
        if !positions.len().is_multiple_of(3) {
            return Err(MeshError::BadArrayLength { what: "positions", len: positions.len() });
        }
        if !indices.len().is_multiple_of(3) {
            return Err(MeshError::BadArrayLength { what: "indices", len: indices.len() });
        }
        let v = positions.chunks_exact(3).map(|p| Vector3::new(p[0], p[1], p[2])).collect();
        let t = indices.chunks_exact(3).map(|i| [i[0], i[1], i[2]]).collect();
        TriMesh::new(v, t)
    }

    /// The same mesh with every vertex moved by `pose` (body → new frame).
    pub fn transformed(&self, pose: &Pose) -> TriMesh {
        let v = self.vertices.iter().map(|p| pose.transform_point(p)).collect();
        let mut m = TriMesh::new(v, self.triangles.clone()).expect("a rigid motion keeps a valid mesh valid");
        m.merge_cos = self.merge_cos;
        m
    }

    /// Rebuild the grid with the given cell edge length (default: about one
    /// triangle size). A cell of a few particle diameters suits meshes whose
    /// triangles are much larger than the particles.
    pub fn set_grid_cell(&mut self, cell: f64) {
        self.grid = TriGrid::build(&self.vertices, &self.triangles, Some(cell));
    }

    /// The grid used by [`TriMesh::sphere_contacts`].
    pub fn grid(&self) -> &TriGrid {
        &self.grid
    }

    /// Set the merge angle (radians) of the valley rule (module docs).
    pub fn set_merge_angle(&mut self, angle: f64) {
        self.merge_cos = angle.clamp(0.0, std::f64::consts::PI).cos();
    }

    /// The merge angle (radians).
    pub fn merge_angle(&self) -> f64 {
        self.merge_cos.clamp(-1.0, 1.0).acos()
    }

    /// Vertex positions.
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }

    /// Triangles as counter-clockwise vertex index triples.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Unit face normals (front side).
    pub fn face_normals(&self) -> &[Vector3<f64>] {
        &self.normals
    }

    /// Edges as `[lo, hi]` vertex pairs; the index is the edge id.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// Edge ids of triangle `t`, local edge `k` running from corner `k` to `k+1`.
    pub fn triangle_edges(&self, t: usize) -> [u32; 3] {
        self.tri_edges[t]
    }

    /// Triangles using edge `e` (two on a closed manifold, one on a boundary).
    pub fn edge_faces(&self, e: usize) -> &[u32] {
        &self.edge_faces[self.edge_face_start[e] as usize..self.edge_face_start[e + 1] as usize]
    }

    /// Triangles using vertex `v`.
    pub fn vertex_faces(&self, v: usize) -> &[u32] {
        &self.vertex_faces[self.vertex_face_start[v] as usize..self.vertex_face_start[v + 1] as usize]
    }

    /// Edges at vertex `v`.
    pub fn vertex_edges(&self, v: usize) -> &[u32] {
        &self.vertex_edges[self.vertex_edge_start[v] as usize..self.vertex_edge_start[v + 1] as usize]
    }

    /// Axis-aligned bounding box `[min, max]` of the referenced vertices.
    pub fn aabb(&self) -> [Vector3<f64>; 2] {
        self.aabb
    }

    /// True when every edge is shared by exactly two triangles.
    pub fn is_closed(&self) -> bool {
        (0..self.edges.len()).all(|e| self.edge_faces(e).len() == 2)
    }

    /// Edges used by one triangle only.
    pub fn boundary_edges(&self) -> Vec<u32> {
        (0..self.edges.len()).filter(|&e| self.edge_faces(e).len() == 1).map(|e| e as u32).collect()
    }

    /// Signed enclosed volume (divergence theorem); positive for a closed mesh
    /// with outward normals.
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                a.dot(&b.cross(&c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum()
    }

    /// True when two features touch (equal, a face and one of its edges or
    /// vertices, an edge and one of its vertices, two faces sharing an edge).
    /// The engine can use it to carry tangential history over when a rolling
    /// sphere's contact passes from one feature to the next.
    pub fn features_adjacent(&self, a: Feature, b: Feature) -> bool {
        use Feature::*;
        let face_has_edge = |f: u32, e: u32| self.tri_edges.get(f as usize).is_some_and(|te| te.contains(&e));
        let face_has_vertex = |f: u32, v: u32| self.triangles.get(f as usize).is_some_and(|t| t.contains(&v));
        let edge_has_vertex = |e: u32, v: u32| self.edges.get(e as usize).is_some_and(|ev| ev.contains(&v));
        match (a, b) {
            _ if a == b => true,
            (Face(f), Edge(e)) | (Edge(e), Face(f)) => face_has_edge(f, e),
            (Face(f), Vertex(v)) | (Vertex(v), Face(f)) => face_has_vertex(f, v),
            (Edge(e), Vertex(v)) | (Vertex(v), Edge(e)) => edge_has_vertex(e, v),
            (Face(f), Face(g)) => {
                self.tri_edges.get(f as usize).is_some_and(|te| te.iter().any(|&e| face_has_edge(g, e)))
            }
            (Edge(e), Edge(g)) => self
                .edges
                .get(e as usize)
                .is_some_and(|ev| ev.iter().any(|&v| edge_has_vertex(g, v))),
            (Vertex(_), Vertex(_)) => false,
        }
    }

    /// Contacts of the sphere (`center`, `radius`, mesh frame) with this mesh,
    /// appended to `out`; returns how many were appended. Uses the grid and a
    /// thread-local scratch buffer.
    pub fn sphere_contacts(&self, center: Vector3<f64>, radius: f64, out: &mut Vec<SurfaceContact>) -> usize {
        SCRATCH.with(|s| self.sphere_contacts_with(center, radius, &mut s.borrow_mut(), out))
    }

    /// As [`TriMesh::sphere_contacts`] with caller-owned scratch buffers.
    pub fn sphere_contacts_with(
        &self,
        center: Vector3<f64>,
        radius: f64,
        scratch: &mut QueryScratch,
        out: &mut Vec<SurfaceContact>,
    ) -> usize {
        if !(radius > 0.0) || !center.iter().all(|x| x.is_finite()) {
            return 0;
        }
        let mut cands = std::mem::take(&mut scratch.candidates);
        cands.clear();
        let r = Vector3::repeat(radius);
        self.grid.query_aabb(&(center - r), &(center + r), &mut cands);
        let n = self.contacts_from_candidates(center, radius, &cands, scratch, out);
        scratch.candidates = cands;
        n
    }

    /// Same contacts as [`TriMesh::sphere_contacts`] by testing every triangle;
    /// the reference the grid is checked against.
    pub fn sphere_contacts_brute_force(
        &self,
        center: Vector3<f64>,
        radius: f64,
        out: &mut Vec<SurfaceContact>,
    ) -> usize {
        if !(radius > 0.0) || !center.iter().all(|x| x.is_finite()) {
            return 0;
        }
        let all: Vec<u32> = (0..self.triangles.len() as u32).collect();
        self.contacts_from_candidates(center, radius, &all, &mut QueryScratch::default(), out)
    }

    /// Contacts of a sphere given in world coordinates with this mesh placed
    /// at `pose` (body → world); results in world coordinates.
    pub fn sphere_contacts_posed(
        &self,
        pose: &Pose,
        center: Vector3<f64>,
        radius: f64,
        out: &mut Vec<SurfaceContact>,
    ) -> usize {
        let start = out.len();
        let n = self.sphere_contacts(pose.inverse_transform_point(&center), radius, out);
        for c in &mut out[start..] {
            c.point = pose.transform_point(&c.point);
            c.normal = pose.transform_vector(&c.normal);
        }
        n
    }

    #[inline]
    fn vertex(&self, i: u32) -> &Vector3<f64> {
        &self.vertices[i as usize]
    }

    #[inline]
    fn edge_t(&self, e: u32, c: &Vector3<f64>) -> f64 {
        let e = e as usize;
        (c - self.vertex(self.edges[e][0])).dot(&self.edge_dir[e]) * self.edge_inv_len2[e]
    }

    /// In-plane signed distance of `c` from edge `e` for face `f` (> 0: on the
    /// face's side), anchored at the edge's canonical start so both faces use
    /// the same point.
    #[inline]
    fn edge_side(&self, f: u32, e: u32, c: &Vector3<f64>) -> f64 {
        let k = self.tri_edges[f as usize].iter().position(|&x| x == e).expect("edge of face");
        (c - self.vertex(self.edges[e as usize][0])).dot(&self.inward[f as usize][k])
    }

    fn unit_or_average(&self, diff: Vector3<f64>, dist: f64, radius: f64, faces: &[u32]) -> Vector3<f64> {
        if dist > 1e-12 * radius {
            diff / dist
        } else {
            let s: Vector3<f64> = faces.iter().map(|&f| self.normals[f as usize]).sum();
            s.try_normalize(0.0).unwrap_or_else(|| self.normals[faces[0] as usize])
        }
    }

    /// Contact with an edge or vertex at `p` used by `faces`. In front of at
    /// least one face: along `c − p`. Behind all of them (centre past the
    /// surface, a deep penetration) only where the faces are smooth there
    /// (normals within the merge angle): along their mean normal with the
    /// signed depth, which continues the face contacts on either side; behind
    /// a sharp edge the centre is inside the body and the faces decide.
    fn feature_contact(
        &self,
        p: Vector3<f64>,
        c: &Vector3<f64>,
        radius: f64,
        faces: &[u32],
        feature: Feature,
    ) -> Option<SurfaceContact> {
        let diff = c - p;
        let dist = diff.norm();
        if !(dist < radius) {
            return None;
        }
        if faces.iter().any(|&f| diff.dot(&self.normals[f as usize]) >= 0.0) {
            return Some(SurfaceContact {
                point: p,
                normal: self.unit_or_average(diff, dist, radius, faces),
                overlap: radius - dist,
                feature: feature.id(),
            });
        }
        let mean: Vector3<f64> = faces.iter().map(|&f| self.normals[f as usize]).sum();
        let mean = mean.try_normalize(0.0)?;
        let half_cos = (0.5 * self.merge_angle()).cos();
        if faces.iter().any(|&f| self.normals[f as usize].dot(&mean) < half_cos) {
            return None;
        }
        let d = diff.dot(&mean);
        (d > -radius).then(|| SurfaceContact { point: p, normal: mean, overlap: radius - d, feature: feature.id() })
    }

    fn edge_contact(&self, e: u32, c: &Vector3<f64>, radius: f64) -> Option<SurfaceContact> {
        let t = self.edge_t(e, c);
        if !(t > 0.0 && t < 1.0) {
            return None;
        }
        let faces = self.edge_faces(e as usize);
        if faces.iter().any(|&f| self.edge_side(f, e, c) > 0.0) {
            return None;
        }
        let p = self.vertex(self.edges[e as usize][0]) + self.edge_dir[e as usize] * t;
        self.feature_contact(p, c, radius, faces, Feature::Edge(e))
    }

    fn vertex_past(&self, v: u32, e: u32, c: &Vector3<f64>) -> bool {
        let t = self.edge_t(e, c);
        if self.edges[e as usize][0] == v {
            t <= 0.0
        } else {
            t >= 1.0
        }
    }

    fn vertex_contact(&self, v: u32, c: &Vector3<f64>, radius: f64) -> Option<SurfaceContact> {
        if !self.vertex_edges(v as usize).iter().all(|&e| self.vertex_past(v, e, c)) {
            return None;
        }
        self.feature_contact(*self.vertex(v), c, radius, self.vertex_faces(v as usize), Feature::Vertex(v))
    }

    /// Closest point of triangle `f` with the region decided from the shared
    /// per-edge numbers (used by the safety net).
    fn face_closest(&self, f: u32, c: &Vector3<f64>) -> (Vector3<f64>, Feature) {
        let t = &self.triangles[f as usize];
        let te = self.tri_edges[f as usize];
        let mut s = [0.0; 3];
        let mut tt = [0.0; 3];
        let mut rev = [false; 3];
        for k in 0..3 {
            s[k] = self.edge_side(f, te[k], c);
            tt[k] = self.edge_t(te[k], c);
            rev[k] = t[k] > t[(k + 1) % 3];
        }
        let region = classify(s, tt, rev).unwrap_or_else(|| {
            let v = t.map(|i| self.vertex(i));
            clamped_boundary(c, v).1
        });
        match region {
            TriRegion::Face => {
                let n = self.normals[f as usize];
                (c - n * (c - self.vertex(t[0])).dot(&n), Feature::Face(f))
            }
            TriRegion::Edge(k) => {
                let e = te[k as usize];
                let tk = self.edge_t(e, c).clamp(0.0, 1.0);
                (self.vertex(self.edges[e as usize][0]) + self.edge_dir[e as usize] * tk, Feature::Edge(e))
            }
            TriRegion::Vertex(i) => (*self.vertex(t[i as usize]), Feature::Vertex(t[i as usize])),
        }
    }

    fn contacts_from_candidates(
        &self,
        c: Vector3<f64>,
        radius: f64,
        cands: &[u32],
        scratch: &mut QueryScratch,
        out: &mut Vec<SurfaceContact>,
    ) -> usize {
        let start = out.len();
        scratch.faces.clear();
        scratch.seen_edges.clear();
        scratch.seen_vertices.clear();
        let mut any_near = false;
        for &f in cands {
            let fi = f as usize;
            let tri = self.triangles[fi];
            let n = self.normals[fi];
            let d = (c - self.vertex(tri[0])).dot(&n);
            if !(d < radius && d > -radius) {
                continue;
            }
            any_near = true;
            let te = self.tri_edges[fi];
            let mut s = [0.0; 3];
            for k in 0..3 {
                s[k] = (c - self.vertex(self.edges[te[k] as usize][0])).dot(&self.inward[fi][k]);
            }
            if s[0] > 0.0 && s[1] > 0.0 && s[2] > 0.0 {
                scratch.faces.push((f, d));
                continue;
            }
            for k in 0..3 {
                let e = te[k];
                if s[k] <= 0.0 && !scratch.seen_edges.contains(&e) {
                    scratch.seen_edges.push(e);
                    if let Some(ct) = self.edge_contact(e, &c, radius) {
                        out.push(ct);
                    }
                }
            }
            for i in 0..3 {
                let v = tri[i];
                if scratch.seen_vertices.contains(&v) {
                    continue;
                }
                // Cheap pre-test on this face's two edges at v: if c is not
                // beyond v along both, it is not in v's region at all.
                if self.vertex_past(v, te[i], &c) && self.vertex_past(v, te[(i + 2) % 3], &c) {
                    scratch.seen_vertices.push(v);
                    if let Some(ct) = self.vertex_contact(v, &c, radius) {
                        out.push(ct);
                    }
                }
            }
        }
        self.emit_face_groups(c, radius, scratch, out);
        if out.len() == start && any_near {
            self.safety_net(c, radius, cands, out);
        }
        out.len() - start
    }

    /// Rounding at a point where several regions meet can leave every feature
    /// rejected although the sphere touches the mesh; in exact arithmetic the
    /// feature holding the nearest point always qualifies, so report that one.
    fn safety_net(&self, c: Vector3<f64>, radius: f64, cands: &[u32], out: &mut Vec<SurfaceContact>) {
        let mut best: Option<(f64, Vector3<f64>, Feature)> = None;
        for &f in cands {
            let n = self.normals[f as usize];
            let d = (c - self.vertex(self.triangles[f as usize][0])).dot(&n);
            if !(d < radius && d > -radius) {
                continue;
            }
            let (p, feat) = self.face_closest(f, &c);
            let dist = (c - p).norm();
            if dist < radius && best.as_ref().is_none_or(|b| dist < b.0) {
                best = Some((dist, p, feat));
            }
        }
        let Some((_, p, feat)) = best else { return };
        let contact = match feat {
            Feature::Face(f) => {
                let n = self.normals[f as usize];
                let d = (c - p).dot(&n);
                Some(SurfaceContact { point: p, normal: n, overlap: radius - d, feature: feat.id() })
            }
            Feature::Edge(e) => self.feature_contact(p, &c, radius, self.edge_faces(e as usize), feat),
            Feature::Vertex(v) => self.feature_contact(p, &c, radius, self.vertex_faces(v as usize), feat),
        };
        out.extend(contact);
    }

    fn share_vertex(&self, f: u32, g: u32) -> bool {
        let a = &self.triangles[f as usize];
        let b = &self.triangles[g as usize];
        a.iter().any(|v| b.contains(v))
    }

    fn emit_face_groups(&self, c: Vector3<f64>, radius: f64, scratch: &mut QueryScratch, out: &mut Vec<SurfaceContact>) {
        let faces = &scratch.faces;
        let nf = faces.len();
        let face_contact = |f: u32, d: f64| {
            let n = self.normals[f as usize];
            SurfaceContact { point: c - n * d, normal: n, overlap: radius - d, feature: Feature::Face(f).id() }
        };
        if nf == 1 {
            out.push(face_contact(faces[0].0, faces[0].1));
            return;
        }
        // Union-find over the (few) faces in contact.
        let parent = &mut scratch.group;
        parent.clear();
        parent.extend(0..nf);
        fn root(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for i in 0..nf {
            for j in i + 1..nf {
                let (fi, fj) = (faces[i].0, faces[j].0);
                if self.normals[fi as usize].dot(&self.normals[fj as usize]) >= self.merge_cos
                    && self.share_vertex(fi, fj)
                {
                    let (ri, rj) = (root(parent, i), root(parent, j));
                    if ri != rj {
                        parent[ri.max(rj)] = ri.min(rj);
                    }
                }
            }
        }
        for g in 0..nf {
            if root(parent, g) != g {
                continue;
            }
            let mut members: Vec<(u32, f64)> =
                (0..nf).filter(|&i| root(parent, i) == g).map(|i| faces[i]).collect();
            if members.len() == 1 {
                out.push(face_contact(members[0].0, members[0].1));
                continue;
            }
            // Deepest first, so that a group too large for the solver keeps
            // the members that matter.
            members.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            members.truncate(MAX_MEMBERS);
            let normals: Vec<Vector3<f64>> = members.iter().map(|m| self.normals[m.0 as usize]).collect();
            let depths: Vec<f64> = members.iter().map(|m| radius - m.1).collect();
            let Some(cl) = min_clearing(&normals, &depths) else {
                out.push(face_contact(members[0].0, members[0].1));
                continue;
            };
            let overlap = cl.tau.norm();
            if !(overlap > 0.0) {
                out.push(face_contact(members[0].0, members[0].1));
                continue;
            }
            let normal = cl.tau / overlap;
            let lmax = cl.lambda.iter().fold(0.0f64, |a, &b| a.max(b));
            let active: Vec<u32> = members
                .iter()
                .enumerate()
                .filter(|(i, _)| cl.lambda[*i] > 1e-9 * lmax)
                .map(|(_, m)| m.0)
                .collect();
            let feature = self.group_feature(&active, &members, &cl.lambda);
            out.push(SurfaceContact { point: c - normal * (radius - overlap), normal, overlap, feature: feature.id() });
        }
    }

    /// Feature naming a merged contact: the edge (else vertex) shared by all
    /// faces that carry it, so that a sphere resting in a valley keeps one id
    /// even when rounding shifts weight between the two faces.
    fn group_feature(&self, active: &[u32], members: &[(u32, f64)], lambda: &[f64]) -> Feature {
        if active.len() == 1 {
            return Feature::Face(active[0]);
        }
        let first = active[0] as usize;
        for &e in &self.tri_edges[first] {
            if active[1..].iter().all(|&f| self.tri_edges[f as usize].contains(&e)) {
                return Feature::Edge(e);
            }
        }
        for &v in &self.triangles[first] {
            if active[1..].iter().all(|&f| self.triangles[f as usize].contains(&v)) {
                return Feature::Vertex(v);
            }
        }
        let best = (0..members.len()).max_by(|&a, &b| lambda[a].total_cmp(&lambda[b])).unwrap_or(0);
        Feature::Face(members[best].0)
    }
}
