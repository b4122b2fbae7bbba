//! STL input and output, ASCII and binary.
//!
//! Reading auto-detects the format: a file whose size is exactly
//! 84 + 50·n for the triangle count n in its header is binary (a binary header
//! may itself begin with "solid", so the text prefix alone does not decide);
//! anything else is parsed as ASCII. STL stores a triangle soup, so equal
//! corners are merged into shared vertices (within a tolerance) before the
//! mesh is built, which is what gives the mesh its edge adjacency. The facet
//! normals in the file are ignored; orientation comes from the vertex order
//! (counter-clockwise seen from the front), as the format specifies.

use std::collections::HashMap;
use std::fmt;
use std::io::{Read, Write};
use std::path::Path;

use nalgebra::Vector3;

use super::trimesh::{MeshError, TriMesh};

/// Why an STL file could not be read or written.
#[derive(Debug)]
pub enum StlError {
    /// Reading or writing failed.
    Io(std::io::Error),
    /// The text is not valid ASCII STL (line number, 1-based, and reason).
    Parse {
        /// Line of the problem.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// A binary file is shorter than its triangle count says.
    Truncated {
        /// Bytes the header's count needs.
        expected: usize,
        /// Bytes present.
        found: usize,
    },
    /// The triangles do not make a valid mesh.
    Mesh(MeshError),
}

impl fmt::Display for StlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StlError::Io(e) => write!(f, "STL I/O error: {e}"),
            StlError::Parse { line, message } => write!(f, "ASCII STL, line {line}: {message}"),
            StlError::Truncated { expected, found } => {
                write!(f, "binary STL truncated: header needs {expected} bytes, file has {found}")
            }
            StlError::Mesh(e) => write!(f, "STL mesh invalid: {e}"),
        }
    }
}

impl std::error::Error for StlError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            StlError::Io(e) => Some(e),
            StlError::Mesh(e) => Some(e),
            _ => None,
        }
    }
}

impl From<std::io::Error> for StlError {
    fn from(e: std::io::Error) -> Self {
        StlError::Io(e)
    }
}

impl From<MeshError> for StlError {
    fn from(e: MeshError) -> Self {
        StlError::Mesh(e)
    }
}

/// STL flavour for writing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StlFormat {
    /// Little-endian binary, coordinates as f32.
    Binary,
    /// Text, coordinates printed to full f64 precision (exact round trip).
    Ascii,
}

/// Options of [`read_stl_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StlReadOptions {
    /// Factor applied to every coordinate (0.001 for a file in millimetres).
    pub scale: f64,
    /// Corners closer than this (after scaling) become one vertex; `None`
    /// means 1e-9 of the bounding-box diagonal. `Some(0.0)` merges only
    /// bit-identical corners.
    pub merge_tolerance: Option<f64>,
    /// Drop triangles that are degenerate (zero area or collapsed by merging)
    /// instead of failing; CAD exports often contain a few.
    pub skip_degenerate: bool,
}

impl Default for StlReadOptions {
    fn default() -> Self {
        StlReadOptions { scale: 1.0, merge_tolerance: None, skip_degenerate: false }
    }
}

/// A triangle as three corner positions.
pub type SoupTriangle = [Vector3<f64>; 3];

/// Parse STL bytes (either format) into a triangle soup.
pub fn parse_stl_soup(bytes: &[u8]) -> Result<Vec<SoupTriangle>, StlError> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if n.checked_mul(50).and_then(|x| x.checked_add(84)) == Some(bytes.len()) {
            return Ok(parse_binary(bytes, n));
        }
    }
    let looks_ascii = bytes.iter().skip_while(|b| b.is_ascii_whitespace()).take(5).eq(b"solid".iter());
    if looks_ascii {
        if let Ok(text) = std::str::from_utf8(bytes) {
            return parse_ascii(text);
        }
    }
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        let expected = 84 + 50 * n;
        if bytes.len() < expected {
            return Err(StlError::Truncated { expected, found: bytes.len() });
        }
        // Some writers pad binary files; accept trailing bytes.
        return Ok(parse_binary(bytes, n));
    }
    Err(StlError::Parse { line: 1, message: "neither ASCII STL (no leading 'solid') nor binary STL".into() })
}

fn parse_binary(bytes: &[u8], n: usize) -> Vec<SoupTriangle> {
    let f = |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64;
    (0..n)
        .map(|i| {
            let base = 84 + 50 * i + 12;
            let p = |k: usize| {
                let o = base + 12 * k;
                Vector3::new(f(o), f(o + 4), f(o + 8))
            };
            [p(0), p(1), p(2)]
        })
        .collect()
}

fn parse_ascii(text: &str) -> Result<Vec<SoupTriangle>, StlError> {
    #[derive(PartialEq)]
    enum S {
        Start,
        InSolid,
        InFacet,
        InLoop,
        EndLoop,
        Done,
    }
    let err = |line: usize, m: String| StlError::Parse { line, message: m };
    let mut state = S::Start;
    let mut out = Vec::new();
    let mut corners: Vec<Vector3<f64>> = Vec::with_capacity(3);
    for (ln, raw) in text.lines().enumerate() {
        let line = ln + 1;
        let mut tok = raw.split_whitespace();
        let Some(head) = tok.next() else { continue };
        match (&state, head) {
            (S::Start | S::Done, "solid") => state = S::InSolid,
            (S::InSolid, "facet") => {
                if tok.next() != Some("normal") {
                    return Err(err(line, "expected 'facet normal'".into()));
                }
                state = S::InFacet;
            }
            (S::InSolid, "endsolid") => state = S::Done,
            (S::InFacet, "outer") => {
                if tok.next() != Some("loop") {
                    return Err(err(line, "expected 'outer loop'".into()));
                }
                corners.clear();
                state = S::InLoop;
            }
            (S::InLoop, "vertex") => {
                let mut p = [0.0; 3];
                for c in &mut p {
                    let s = tok.next().ok_or_else(|| err(line, "vertex needs three coordinates".into()))?;
                    *c = s.parse().map_err(|_| err(line, format!("bad number '{s}'")))?;
                }
                if corners.len() == 3 {
                    return Err(err(line, "facet with more than three vertices".into()));
                }
                corners.push(Vector3::new(p[0], p[1], p[2]));
            }
            (S::InLoop, "endloop") => {
                if corners.len() != 3 {
                    return Err(err(line, format!("facet with {} vertices, expected 3", corners.len())));
                }
                out.push([corners[0], corners[1], corners[2]]);
                state = S::EndLoop;
            }
            (S::EndLoop, "endfacet") => state = S::InSolid,
            (_, other) => return Err(err(line, format!("unexpected '{other}'"))),
        }
    }
    match state {
        S::Done => Ok(out),
        S::InSolid if !out.is_empty() => Ok(out), // tolerate a missing 'endsolid'
        _ => Err(err(text.lines().count(), "unexpected end of file".into())),
    }
}

/// Merge equal corners and build a mesh from a triangle soup.
pub fn mesh_from_soup(soup: &[SoupTriangle], opts: &StlReadOptions) -> Result<TriMesh, StlError> {
    if soup.is_empty() {
        return Err(StlError::Mesh(MeshError::NoTriangles));
    }
    let scale = opts.scale;
    if !(scale.is_finite() && scale > 0.0) {
        return Err(StlError::Mesh(MeshError::InvalidParameter(format!("STL scale must be positive, got {scale}"))));
    }
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for t in soup {
        for p in t {
            let p = p * scale;
            if !p.iter().all(|x| x.is_finite()) {
                return Err(StlError::Mesh(MeshError::InvalidParameter("STL has a non-finite coordinate".into())));
            }
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
    }
    let tol = opts.merge_tolerance.unwrap_or(1e-9 * (hi - lo).norm()).max(0.0);
    let mut vertices: Vec<Vector3<f64>> = Vec::new();
    let mut triangles = Vec::with_capacity(soup.len());
    let mut exact: HashMap<[u64; 3], u32> = HashMap::new();
    let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut index_of = |p: Vector3<f64>, vertices: &mut Vec<Vector3<f64>>| -> u32 {
        if tol == 0.0 {
            let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
            return *exact.entry(key).or_insert_with(|| {
                vertices.push(p);
                (vertices.len() - 1) as u32
            });
        }
        let cell = |x: f64| (x / tol).floor() as i64;
        let key = [cell(p.x), cell(p.y), cell(p.z)];
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = cells.get(&[key[0] + dx, key[1] + dy, key[2] + dz]) {
                        for &i in list {
                            if (vertices[i as usize] - p).norm() <= tol {
                                return i;
                            }
                        }
                    }
                }
            }
        }
        vertices.push(p);
        let i = (vertices.len() - 1) as u32;
        cells.entry(key).or_default().push(i);
        i
    };
    for t in soup {
        let idx = [0, 1, 2].map(|k| index_of(t[k] * scale, &mut vertices));
        triangles.push(idx);
    }
    if opts.skip_degenerate {
        triangles.retain(|t| {
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return false;
            }
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let longest = (b - a).norm_squared().max((c - b).norm_squared()).max((a - c).norm_squared());
            (b - a).cross(&(c - a)).norm() > 1e-12 * longest
        });
    }
    Ok(TriMesh::new(vertices, triangles)?)
}

/// Read an STL stream (format auto-detected) with default options.
pub fn read_stl<R: Read>(reader: R) -> Result<TriMesh, StlError> {
    read_stl_with(reader, &StlReadOptions::default())
}

/// Read an STL stream (format auto-detected).
pub fn read_stl_with<R: Read>(mut reader: R, opts: &StlReadOptions) -> Result<TriMesh, StlError> {
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes)?;
    mesh_from_soup(&parse_stl_soup(&bytes)?, opts)
}

/// Read an STL file (format auto-detected).
pub fn read_stl_file<P: AsRef<Path>>(path: P, opts: &StlReadOptions) -> Result<TriMesh, StlError> {
    read_stl_with(std::fs::File::open(path)?, opts)
}

/// Write a mesh as binary STL.
pub fn write_stl_binary<W: Write>(mesh: &TriMesh, mut w: W) -> Result<(), StlError> {
    let mut header = [0u8; 80];
    let tag = b"binary STL written by wheelsoil";
    header[..tag.len()].copy_from_slice(tag);
    w.write_all(&header)?;
    w.write_all(&(mesh.triangles().len() as u32).to_le_bytes())?;
    let mut rec = [0u8; 50];
    for (t, n) in mesh.triangles().iter().zip(mesh.face_normals()) {
        let mut o = 0;
        let mut put = |x: f64, rec: &mut [u8; 50]| {
            rec[o..o + 4].copy_from_slice(&(x as f32).to_le_bytes());
            o += 4;
        };
        for x in n.iter() {
            put(*x, &mut rec);
        }
        for &i in t {
            for x in mesh.vertices()[i as usize].iter() {
                put(*x, &mut rec);
            }
        }
        rec[48] = 0;
        rec[49] = 0;
        w.write_all(&rec)?;
    }
    Ok(())
}

/// Write a mesh as ASCII STL; `{:e}` prints the shortest text that parses
/// back to the same f64, so the round trip is exact.
pub fn write_stl_ascii<W: Write>(mesh: &TriMesh, name: &str, mut w: W) -> Result<(), StlError> {
    let name: String = name.chars().filter(|c| !c.is_whitespace()).collect();
    writeln!(w, "solid {name}")?;
    for (t, n) in mesh.triangles().iter().zip(mesh.face_normals()) {
        writeln!(w, "  facet normal {:e} {:e} {:e}", n.x, n.y, n.z)?;
        writeln!(w, "    outer loop")?;
        for &i in t {
            let p = mesh.vertices()[i as usize];
            writeln!(w, "      vertex {:e} {:e} {:e}", p.x, p.y, p.z)?;
        }
        writeln!(w, "    endloop")?;
        writeln!(w, "  endfacet")?;
    }
    writeln!(w, "endsolid {name}")?;
    Ok(())
}

/// Write a mesh to a file in the given format.
pub fn write_stl_file<P: AsRef<Path>>(mesh: &TriMesh, path: P, format: StlFormat) -> Result<(), StlError> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    match format {
        StlFormat::Binary => write_stl_binary(mesh, &mut f)?,
        StlFormat::Ascii => write_stl_ascii(mesh, "wheelsoil", &mut f)?,
    }
    f.flush()?;
    Ok(())
}
