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

mod error;
mod query;

pub use error::MeshError;
pub use query::QueryScratch;

use std::collections::HashMap;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::grid::TriGrid;
use super::pose::Pose;

/// Default merge angle (30°) between the normals of two faces across a valley
/// below which their contacts with one sphere are merged into one.
pub const DEFAULT_MERGE_ANGLE: f64 = std::f64::consts::PI / 6.0;

const TAG_SHIFT: u32 = 62;
const INDEX_MASK: u64 = 0xffff_ffff;

/// A mesh feature, encoded in a
/// [`SurfaceContact::feature`](crate::geom::SurfaceContact::feature) id.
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
                    return Err(MeshError::InconsistentOrientation { edge: [key.0, key.1], triangles: [fu.0, ti] });
                }
                te[k] = id;
                edge_face_pairs.push((id, ti as u32));
            }
            tri_edges.push(te);
        }
        let (edge_face_start, edge_faces) = csr(edges.len(), &edge_face_pairs);
        let vf: Vec<(u32, u32)> = triangles.iter().enumerate().flat_map(|(ti, t)| t.map(|v| (v, ti as u32))).collect();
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

    /// [`TriMesh::features_adjacent`] on [`Feature::id`]s (false when either
    /// id is not a feature).
    pub fn feature_ids_adjacent(&self, a: u64, b: u64) -> bool {
        match (Feature::from_id(a), Feature::from_id(b)) {
            (Some(a), Some(b)) => self.features_adjacent(a, b),
            _ => false,
        }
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
            (Edge(e), Edge(g)) => {
                self.edges.get(e as usize).is_some_and(|ev| ev.iter().any(|&v| edge_has_vertex(g, v)))
            }
            (Vertex(_), Vertex(_)) => false,
        }
    }
}
