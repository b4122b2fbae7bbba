//! Legacy VTK (binary, big-endian as the format requires) for ParaView:
//! particles as points with per-point fields, meshes as polygons.

use nalgebra::Vector3;
use std::io::Write;
use std::path::Path;

/// A per-point field.
pub enum Field<'a> {
    /// One number per point.
    Scalar(&'a str, &'a [f64]),
    /// One integer per point (e.g. clump id).
    Int(&'a str, &'a [i32]),
    /// One vector per point.
    Vector(&'a str, &'a [Vector3<f64>]),
}

fn be_f32(out: &mut Vec<u8>, x: f64) {
    out.extend_from_slice(&(x as f32).to_be_bytes());
}

/// Points (sphere centres) with fields, as VTK POLYDATA with one vertex cell each.
pub fn points(points: &[Vector3<f64>], fields: &[Field], title: &str) -> Result<Vec<u8>, String> {
    let n = points.len();
    let mut out = Vec::with_capacity(n * 64 + 256);
    write!(
        out,
        "# vtk DataFile Version 3.0\n{}\nBINARY\nDATASET POLYDATA\nPOINTS {n} float\n",
        title.replace('\n', " ")
    )
    .unwrap();
    for p in points {
        for k in 0..3 {
            be_f32(&mut out, p[k]);
        }
    }
    write!(out, "\nVERTICES {n} {}\n", 2 * n).unwrap();
    for i in 0..n {
        out.extend_from_slice(&1i32.to_be_bytes());
        out.extend_from_slice(&(i as i32).to_be_bytes());
    }
    write!(out, "\nPOINT_DATA {n}\n").unwrap();
    for f in fields {
        match f {
            Field::Scalar(name, v) => {
                check(name, v.len(), n)?;
                write!(out, "SCALARS {name} float 1\nLOOKUP_TABLE default\n").unwrap();
                v.iter().for_each(|x| be_f32(&mut out, *x));
            }
            Field::Int(name, v) => {
                check(name, v.len(), n)?;
                write!(out, "SCALARS {name} int 1\nLOOKUP_TABLE default\n").unwrap();
                v.iter().for_each(|x| out.extend_from_slice(&x.to_be_bytes()));
            }
            Field::Vector(name, v) => {
                check(name, v.len(), n)?;
                writeln!(out, "VECTORS {name} float").unwrap();
                for p in v.iter() {
                    for k in 0..3 {
                        be_f32(&mut out, p[k]);
                    }
                }
            }
        }
        out.push(b'\n');
    }
    Ok(out)
}

fn check(name: &str, got: usize, n: usize) -> Result<(), String> {
    if got == n {
        Ok(())
    } else {
        Err(format!("VTK field {name} has {got} values for {n} points"))
    }
}

/// A triangle mesh as VTK POLYDATA.
pub fn triangles(vertices: &[Vector3<f64>], tris: &[[u32; 3]], title: &str) -> Result<Vec<u8>, String> {
    let nv = vertices.len();
    if let Some(t) = tris.iter().find(|t| t.iter().any(|&i| i as usize >= nv)) {
        return Err(format!("triangle {t:?} indexes past {nv} vertices"));
    }
    let mut out = Vec::new();
    write!(
        out,
        "# vtk DataFile Version 3.0\n{}\nBINARY\nDATASET POLYDATA\nPOINTS {nv} float\n",
        title.replace('\n', " ")
    )
    .unwrap();
    for p in vertices {
        for k in 0..3 {
            be_f32(&mut out, p[k]);
        }
    }
    write!(out, "\nPOLYGONS {} {}\n", tris.len(), 4 * tris.len()).unwrap();
    for t in tris {
        out.extend_from_slice(&3i32.to_be_bytes());
        for &i in t {
            out.extend_from_slice(&(i as i32).to_be_bytes());
        }
    }
    out.push(b'\n');
    Ok(out)
}

/// Write bytes to `path`, creating its folder.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_file_has_the_sizes_the_header_declares() {
        let p = vec![Vector3::new(1.0, 2.0, 3.0), Vector3::new(-1.0, 0.5, 0.25)];
        let r = [0.01, 0.02];
        let id = [7, 9];
        let b =
            points(&p, &[Field::Scalar("radius", &r), Field::Int("clump", &id), Field::Vector("velocity", &p)], "t")
                .unwrap();
        let text = String::from_utf8_lossy(&b);
        assert!(text.starts_with("# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 2 float\n"));
        let at = text.find("POINTS 2 float\n").unwrap() + "POINTS 2 float\n".len();
        // The first coordinate, big-endian f32.
        assert_eq!(&b[at..at + 4], &1.0f32.to_be_bytes());
        assert_eq!(&b[at + 8..at + 12], &3.0f32.to_be_bytes());
        assert!(points(&p, &[Field::Scalar("radius", &r[..1])], "t").is_err());
    }

    #[test]
    fn mesh_indices_are_checked() {
        let v = vec![Vector3::zeros(), Vector3::x(), Vector3::y()];
        assert!(triangles(&v, &[[0, 1, 2]], "m").is_ok());
        assert!(triangles(&v, &[[0, 1, 3]], "m").is_err());
    }
}
