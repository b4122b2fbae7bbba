//! The sphere–mesh contact query: the grid (or every triangle) gives the
//! candidates, and the rule of the module docs of [`super`] turns them into
//! one contact per touch.

use std::cell::RefCell;

use nalgebra::Vector3;

use super::{Feature, TriMesh};
use crate::geom::closest::{clamped_boundary, classify, TriRegion};
use crate::geom::merge::{min_clearing, MAX_MEMBERS};
use crate::geom::pose::Pose;
use crate::geom::SurfaceContact;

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

impl TriMesh {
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

    fn emit_face_groups(
        &self,
        c: Vector3<f64>,
        radius: f64,
        scratch: &mut QueryScratch,
        out: &mut Vec<SurfaceContact>,
    ) {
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
            let mut members: Vec<(u32, f64)> = (0..nf).filter(|&i| root(parent, i) == g).map(|i| faces[i]).collect();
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
            let active: Vec<u32> =
                members.iter().enumerate().filter(|(i, _)| cl.lambda[*i] > 1e-9 * lmax).map(|(_, m)| m.0).collect();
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
