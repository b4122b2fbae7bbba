//! VTK output of beds and settling worlds for ParaView: spheres as points
//! (radius, velocity, force, clump id) and the bin as a triangle mesh.

use super::{Bed, BedSpec};
use crate::dem::World;
use crate::io::vtk::{self, Field};
use nalgebra::Vector3;
use std::path::Path;

/// The spheres of a world: radius, velocity, the force on their body (contact
/// forces, without gravity) and the clump id (the body's stable tag).
pub fn world_points(w: &World, title: &str) -> Result<Vec<u8>, String> {
    let p = w.particles();
    let n = p.n_spheres();
    let mut clump = Vec::with_capacity(n);
    let mut force = Vec::with_capacity(n);
    for s in 0..n {
        let b = p.s_body[s] as usize;
        clump.push(p.body_tag[b] as i32);
        force.push(p.body_force[b]);
    }
    vtk::points(
        &p.s_pos,
        &[
            Field::Scalar("radius", &p.s_radius),
            Field::Vector("velocity", &p.s_vel),
            Field::Vector("force", &force),
            Field::Int("clump_id", &clump),
        ],
        title,
    )
}

/// The spheres of a bed at rest: radius, zero velocity and force (so the file
/// has the same fields as the settling frames) and the clump id (body index).
pub fn bed_points(bed: &Bed, title: &str) -> Result<Vec<u8>, String> {
    let mut pos = Vec::new();
    let mut rad = Vec::new();
    let mut clump = Vec::new();
    for (k, b) in bed.bodies.iter().enumerate() {
        for (c, r) in b.spheres(&bed.templates) {
            pos.push(c);
            rad.push(r);
            clump.push(k as i32);
        }
    }
    let zero = vec![Vector3::zeros(); pos.len()];
    vtk::points(
        &pos,
        &[
            Field::Scalar("radius", &rad),
            Field::Vector("velocity", &zero),
            Field::Vector("force", &zero),
            Field::Int("clump_id", &clump),
        ],
        title,
    )
}

/// The bin (floor and four walls up to 5 mm above the surface, as the paper's
/// 0.605 m box over 0.60 m of soil) as VTK polygons.
pub fn box_mesh(spec: &BedSpec) -> Result<Vec<u8>, String> {
    let m = crate::geom::box_mesh(spec.length, spec.width, -spec.depth, spec.depth + 0.005)
        .map_err(|e| format!("box mesh: {e:?}"))?;
    vtk::triangles(m.vertices(), m.triangles(), "bin")
}

/// Write `bed.vtk` and `box.vtk` into `dir`.
pub fn write_bed(bed: &Bed, dir: &Path) -> Result<(), String> {
    vtk::write(&dir.join("bed.vtk"), &bed_points(bed, "wheelsoil bed")?)?;
    vtk::write(&dir.join("box.vtk"), &box_mesh(&bed.spec)?)
}
