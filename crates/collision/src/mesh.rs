//! Triangle meshes of the part and the cell, read from STL (binary or ASCII) and OBJ files and
//! checked before use.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::io::Cursor;

/// A fast hasher for vertex keys (the bits of three coordinates): multiply-rotate, as rustc's
/// own `FxHasher`. Not for untrusted keys that could collide on purpose; a mesh file at worst
/// makes its own load slower.
#[derive(Default)]
struct VertexHasher(u64);

impl Hasher for VertexHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// A checked triangle mesh in the cell frame F0, mm.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Vertex positions, mm, all finite.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices, none degenerate.
    pub triangles: Vec<[u32; 3]>,
    /// The file's zero-area triangles (its 0-based index, and its vertices): left out of the
    /// geometry (they add no surface: CAD exports often hold a few), kept for the closedness
    /// test (their edges pair with their neighbours').
    pub slivers: Vec<(usize, [u32; 3])>,
}

/// Length unit of a mesh file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MeshUnits {
    /// Millimetres (the default: CAD exports in a painting cell).
    #[default]
    Millimetres,
    /// Metres.
    Metres,
}

impl MeshUnits {
    fn scale(self) -> f64 {
        match self {
            MeshUnits::Millimetres => 1.0,
            MeshUnits::Metres => 1000.0,
        }
    }
}

/// The file formats read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, binary or ASCII (told apart by the file's size, not its first word).
    Stl,
    /// Wavefront OBJ (faces triangulated; materials ignored).
    Obj,
}

impl MeshFormat {
    /// The format of a file named with extension `ext` (case-insensitive), if known.
    pub fn from_extension(ext: &str) -> Option<MeshFormat> {
        match ext.to_ascii_lowercase().as_str() {
            "stl" => Some(MeshFormat::Stl),
            "obj" => Some(MeshFormat::Obj),
            _ => None,
        }
    }
}

/// Most triangles a mesh may have (about 2 GB of BVH and vertices).
pub const MAX_TRIANGLES: usize = 5_000_000;

/// Largest mesh file read, bytes (a binary STL of the most triangles is 250 MB).
pub const MAX_MESH_FILE_BYTES: u64 = 1 << 30;
/// Largest extent of a mesh, mm: a painting cell is at most a few tens of metres.
pub const MAX_EXTENT_MM: f64 = 100_000.0;
/// Smallest extent of a mesh, mm: anything smaller is a unit mistake.
pub const MIN_EXTENT_MM: f64 = 1.0;

/// What is wrong with a mesh file.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MeshError {
    /// The bytes are not a mesh of the format.
    #[error("not a readable {format} file: {reason}")]
    Unreadable {
        /// "STL" or "OBJ".
        format: &'static str,
        /// The reader's message.
        reason: String,
    },
    /// A line of a text mesh (OBJ) is wrong.
    #[error("line {line}: {problem}")]
    Line {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        problem: String,
    },
    /// No triangles.
    #[error("the mesh has no triangles")]
    Empty,
    /// Too many triangles.
    #[error("{0} triangles is more than the {MAX_TRIANGLES} supported")]
    TooManyTriangles(usize),
    /// A coordinate is NaN or infinite.
    #[error(
        "vertex {vertex} has a coordinate that is not a finite number of a plausible size ({value:e}; at most 1e9)"
    )]
    NotFinite {
        /// 0-based vertex index.
        vertex: usize,
        /// The value.
        value: f64,
    },
    /// A face refers to a vertex that does not exist.
    #[error("triangle {triangle} refers to vertex {vertex}, but there are {vertices}")]
    BadIndex {
        /// 0-based triangle index.
        triangle: usize,
        /// The index.
        vertex: usize,
        /// How many vertices there are.
        vertices: usize,
    },
    /// Every triangle has zero area: there is no surface.
    #[error(
        "all {count} of {total} triangles are degenerate (zero area; first: triangle {first}): \
         the mesh has no surface; export it again"
    )]
    Degenerate {
        /// How many.
        count: usize,
        /// Of how many.
        total: usize,
        /// The first, 0-based.
        first: usize,
    },
    /// The mesh is implausibly large or small for its unit.
    #[error("its size ({extent_mm:.6} mm across) is absurd for a part or a cell: {hint}")]
    AbsurdSize {
        /// Largest side of its bounding box, mm.
        extent_mm: f64,
        /// What to try.
        hint: &'static str,
    },
}

/// Reads a mesh file's bytes in `format` and `units`, and checks it.
pub fn read_mesh(bytes: &[u8], format: MeshFormat, units: MeshUnits) -> Result<Mesh, MeshError> {
    if bytes.is_empty() {
        return Err(MeshError::Empty);
    }
    let (vertices, triangles) = match format {
        MeshFormat::Stl => read_stl(bytes)?,
        MeshFormat::Obj => read_obj(bytes)?,
    };
    checked(vertices, triangles, units)
}

/// Vertices and triangles as a reader gives them, before the checks.
type Raw = (Vec<[f64; 3]>, Vec<[usize; 3]>);

/// Binary STL: an 80-byte header, a triangle count, 50 bytes per triangle. Some exporters start
/// the header with "solid", the ASCII keyword; the size tells the two apart.
fn is_binary_stl(bytes: &[u8]) -> bool {
    bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        bytes.len() as u64 == 84 + 50 * n
    }
}

/// An ASCII STL as the STL reader wants it: exporters also write `SOLID` and `FACET` in capitals,
/// a bare `solid` without a name, and a byte-order mark or blank lines first. Keywords are
/// lower-cased (numbers do not mind), the first line is given a name, what comes before it is
/// dropped.
fn ascii_stl(bytes: &[u8]) -> Result<Vec<u8>, MeshError> {
    let text = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let start = text
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(text.len());
    let mut text = text[start..].to_ascii_lowercase();
    if !text.starts_with(b"solid") {
        return Err(MeshError::Unreadable {
            format: "STL",
            reason: format!(
                "{} bytes is neither a binary STL (84 + 50 bytes per triangle, as its header \
                 counts them) nor an ASCII one (which starts with \"solid\")",
                bytes.len()
            ),
        });
    }
    match text.get(5) {
        Some(b' ') => {}
        Some(b'\t') => text[5] = b' ',
        _ => drop(text.splice(5..5, *b" unnamed")),
    }
    Ok(text)
}

fn read_stl(bytes: &[u8]) -> Result<Raw, MeshError> {
    let unreadable = |e: std::io::Error| MeshError::Unreadable {
        format: "STL",
        reason: e.to_string(),
    };
    let binary = is_binary_stl(bytes);
    if binary {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if n > MAX_TRIANGLES {
            return Err(MeshError::TooManyTriangles(n));
        }
    }
    let mesh = if binary {
        // The STL reader takes a header that starts with "solid" for ASCII: blank it.
        let mut copy = bytes.to_vec();
        copy[..5].fill(b' ');
        stl_io::read_stl(&mut Cursor::new(copy))
    } else {
        stl_io::read_stl(&mut Cursor::new(ascii_stl(bytes)?))
    }
    .map_err(unreadable)?;
    let vertices = mesh.vertices.iter().map(|v| v.0.map(f64::from)).collect();
    let triangles = mesh.faces.iter().map(|f| f.vertices).collect();
    Ok((vertices, triangles))
}

/// Largest coordinate magnitude a mesh file may hold (1e9: a million km in mm): beyond it the
/// geometry's arithmetic overflows long before a check could say why.
const ABSURD_COORDINATE: f64 = 1e9;

/// The OBJ lines the reader relies on, checked with their line numbers: each vertex three
/// finite numbers of a sane size, each face's vertex numbers defined before it (1-based, or
/// negative counting back).
fn scan_obj(text: &str) -> Result<(), MeshError> {
    let mut vertices = 0usize;
    for (i, raw) in text.lines().enumerate() {
        let bad = |problem: String| MeshError::Line {
            line: i + 1,
            problem,
        };
        let mut words = raw.split_whitespace();
        match words.next() {
            Some("v") => {
                let values: Vec<&str> = words.take(3).collect();
                if values.len() < 3 {
                    return Err(bad("a vertex needs three coordinates".into()));
                }
                for w in values {
                    let v: f64 = w
                        .parse()
                        .map_err(|_| bad(format!("`{w}` is not a number")))?;
                    if !v.is_finite() {
                        return Err(bad(format!("vertex coordinate {w} is not a finite number")));
                    }
                    if v.abs() > ABSURD_COORDINATE {
                        return Err(bad(format!(
                            "vertex coordinate {w} is beyond +-{ABSURD_COORDINATE:e}: not a plausible size"
                        )));
                    }
                }
                vertices += 1;
            }
            Some("f") => {
                for w in words {
                    let first = w.split('/').next().unwrap_or("");
                    let k: i64 = first
                        .parse()
                        .map_err(|_| bad(format!("face vertex `{w}` is not a vertex number")))?;
                    let index = if k < 0 { vertices as i64 + k + 1 } else { k };
                    if index < 1 || index > vertices as i64 {
                        return Err(bad(format!(
                            "face refers to vertex {k}, but {vertices} are defined before it"
                        )));
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

fn read_obj(bytes: &[u8]) -> Result<Raw, MeshError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let text = std::str::from_utf8(bytes).map_err(|_| MeshError::Unreadable {
        format: "OBJ",
        reason: "not UTF-8 text".into(),
    })?;
    scan_obj(text)?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) = tobj::load_obj_buf(&mut Cursor::new(bytes), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| MeshError::Unreadable {
        format: "OBJ",
        reason: e.to_string(),
    })?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for m in &models {
        let base = vertices.len();
        let p = &m.mesh.positions;
        vertices.extend(p.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        if triangles.len() + m.mesh.indices.len() / 3 > MAX_TRIANGLES {
            return Err(MeshError::TooManyTriangles(
                triangles.len() + m.mesh.indices.len() / 3,
            ));
        }
        triangles.extend(m.mesh.indices.chunks_exact(3).map(|t| {
            [
                base + t[0] as usize,
                base + t[1] as usize,
                base + t[2] as usize,
            ]
        }));
    }
    Ok((vertices, triangles))
}

/// Scales to mm and checks: triangles present and not too many, finite coordinates, valid
/// indices, no zero-area triangle, a plausible size. Exactly repeated vertices are merged (STL
/// repeats each vertex per triangle), so that shared edges are found.
fn checked(
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[usize; 3]>,
    units: MeshUnits,
) -> Result<Mesh, MeshError> {
    if triangles.is_empty() {
        return Err(MeshError::Empty);
    }
    if triangles.len() > MAX_TRIANGLES {
        return Err(MeshError::TooManyTriangles(triangles.len()));
    }
    let s = units.scale();
    let mut merged: Vec<[f64; 3]> = Vec::with_capacity(vertices.len());
    let mut index_of: HashMap<[u64; 3], u32, BuildHasherDefault<VertexHasher>> =
        HashMap::with_capacity_and_hasher(vertices.len(), Default::default());
    let mut remap = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        if let Some(&value) = v.iter().find(|x| x.is_nan() || x.abs() > ABSURD_COORDINATE) {
            return Err(MeshError::NotFinite { vertex: i, value });
        }
        let p = v.map(|x| x * s + 0.0);
        let key = p.map(f64::to_bits);
        let next = merged.len() as u32;
        let id = *index_of.entry(key).or_insert(next);
        if id == next {
            merged.push(p);
        }
        remap.push(id);
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &merged {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let mut out = Vec::with_capacity(triangles.len());
    let mut slivers = Vec::new();
    for (t, tri) in triangles.iter().enumerate() {
        if let Some(&v) = tri.iter().find(|&&v| v >= vertices.len()) {
            return Err(MeshError::BadIndex {
                triangle: t,
                vertex: v,
                vertices: vertices.len(),
            });
        }
        let ids = tri.map(|v| remap[v]);
        let [a, b, c] = ids.map(|i| nalgebra::Vector3::from(merged[i as usize]));
        // Zero area relative to the mesh's size (the cross product of exact repeats is 0).
        let area2 = (b - a).cross(&(c - a)).norm();
        if ids[0] == ids[1]
            || ids[1] == ids[2]
            || ids[0] == ids[2]
            || area2.partial_cmp(&(1e-12 * extent * extent)) != Some(std::cmp::Ordering::Greater)
        {
            slivers.push((t, ids));
            continue;
        }
        out.push(ids);
    }
    if out.is_empty() {
        return Err(MeshError::Degenerate {
            count: slivers.len(),
            total: triangles.len(),
            first: slivers.first().map_or(0, |s| s.0),
        });
    }
    if extent > MAX_EXTENT_MM {
        return Err(MeshError::AbsurdSize {
            extent_mm: extent,
            hint: "more than 100 m; is it in millimetres read as metres (drop --mesh-units m)?",
        });
    }
    if extent < MIN_EXTENT_MM {
        return Err(MeshError::AbsurdSize {
            extent_mm: extent,
            hint: "less than 1 mm; is it in metres (add --mesh-units m)?",
        });
    }
    Ok(Mesh {
        vertices: merged,
        triangles: out,
        slivers,
    })
}

impl Mesh {
    /// Whether the mesh is closed and consistently oriented: every edge is shared by exactly
    /// two triangles that run along it in opposite directions. Such a mesh bounds a solid.
    pub fn is_closed(&self) -> bool {
        let mut directed: Vec<u64> = self
            .triangles
            .iter()
            .chain(self.slivers.iter().map(|(_, t)| t))
            .flat_map(|t| (0..3).map(move |k| u64::from(t[k]) << 32 | u64::from(t[(k + 1) % 3])))
            .collect();
        directed.sort_unstable();
        let once = |e: u64| {
            let at = directed.partition_point(|&x| x < e);
            at < directed.len() && directed[at] == e && directed.get(at + 1) != Some(&e)
        };
        directed.windows(2).all(|w| w[0] != w[1])
            && directed.iter().all(|&e| once(e.rotate_left(32)))
    }

    /// Six times the signed volume (positive when the triangles face outwards).
    pub fn signed_volume6(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| nalgebra::Vector3::from(self.vertices[i as usize]));
                a.dot(&b.cross(&c))
            })
            .sum()
    }

    /// The same mesh with every triangle turned the other way.
    pub fn flipped(mut self) -> Mesh {
        let slivers = self.slivers.iter_mut().map(|(_, t)| t);
        for t in self.triangles.iter_mut().chain(slivers) {
            t.swap(1, 2);
        }
        self
    }

    /// An axis-aligned box as a closed mesh facing outwards, mm (for examples and tests).
    pub fn cuboid(min_mm: [f64; 3], max_mm: [f64; 3]) -> Mesh {
        let v = |i: usize| {
            [0, 1, 2].map(|k| {
                if i >> k & 1 == 1 {
                    max_mm[k]
                } else {
                    min_mm[k]
                }
            })
        };
        let vertices = (0..8).map(v).collect();
        // Faces as quads of corner indices (bit k set = max along axis k), outward.
        let quads = [
            [0, 2, 3, 1], // z min
            [4, 5, 7, 6], // z max
            [0, 1, 5, 4], // y min
            [2, 6, 7, 3], // y max
            [0, 4, 6, 2], // x min
            [1, 3, 7, 5], // x max
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Mesh {
            vertices,
            triangles,
            slivers: Vec::new(),
        }
    }

    /// The mesh as binary STL bytes (f32 coordinates; slivers included), for examples and
    /// tests.
    pub fn to_binary_stl(&self) -> Vec<u8> {
        let mut out = vec![0u8; 80];
        out[..18].copy_from_slice(b"basepos binary STL");
        let all: Vec<&[u32; 3]> = self
            .triangles
            .iter()
            .chain(self.slivers.iter().map(|(_, t)| t))
            .collect();
        out.extend((all.len() as u32).to_le_bytes());
        for t in all {
            let [a, b, c] = t.map(|i| nalgebra::Vector3::from(self.vertices[i as usize]));
            let n = (b - a).cross(&(c - a));
            let n = if n.norm() > 0.0 { n.normalize() } else { n };
            for v in [n, a, b, c] {
                for x in v.iter() {
                    out.extend((*x as f32).to_le_bytes());
                }
            }
            out.extend([0, 0]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> Mesh {
        Mesh::cuboid([0.0; 3], [100.0, 200.0, 300.0])
    }

    #[test]
    fn a_sliver_keeps_a_closed_mesh_closed() {
        // A box whose top face is split by a collinear point on one edge: the sliver (two
        // corners and the point between them) is left out of the geometry but its edges still
        // pair with its neighbours', so the box stays a solid.
        let mut m = cube();
        m.vertices.push([50.0, 0.0, 300.0]);
        let e = (m.vertices.len() - 1) as u32;
        // The top face is [4, 5, 7], [4, 7, 6]; its edge 4-5 runs along y = 0 at z = 300.
        let top = m.triangles.iter().position(|t| *t == [4, 5, 7]).unwrap();
        m.triangles[top] = [4, e, 7];
        m.triangles.push([e, 5, 7]);
        m.slivers.push((99, [4, 5, e]));
        let bytes = m.to_binary_stl();
        let back = read_mesh(&bytes, MeshFormat::Stl, MeshUnits::Millimetres).unwrap();
        assert_eq!(back.slivers.len(), 1);
        assert_eq!(back.triangles.len(), 13);
        assert!(back.is_closed());
    }

    #[test]
    fn cuboid_is_closed_and_faces_out() {
        let m = cube();
        assert!(m.is_closed());
        assert!((m.signed_volume6() - 6.0 * 100.0 * 200.0 * 300.0).abs() < 1e-6);
        assert!(m.clone().flipped().signed_volume6() < 0.0);
        let mut open = m.clone();
        open.triangles.pop();
        assert!(!open.is_closed());
    }

    #[test]
    fn binary_stl_round_trip_even_with_a_solid_header() {
        let m = cube();
        let mut bytes = m.to_binary_stl();
        let back = read_mesh(&bytes, MeshFormat::Stl, MeshUnits::Millimetres).unwrap();
        assert_eq!(back.triangles.len(), 12);
        assert_eq!(back.vertices.len(), 8);
        assert!(back.is_closed());
        bytes[..6].copy_from_slice(b"solid ");
        let back = read_mesh(&bytes, MeshFormat::Stl, MeshUnits::Millimetres).unwrap();
        assert_eq!(back.triangles.len(), 12);
    }

    #[test]
    fn ascii_stl_as_exporters_write_it() {
        let body = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 10 0 0\nvertex 0 10 0\n\
                    endloop\nendfacet\n";
        for text in [
            format!("solid\n{body}endsolid\n"),
            format!("SOLID PART\n{}ENDSOLID PART\n", body.to_uppercase()),
            format!(
                "\u{feff}\n  solid x\r\n{}endsolid x\r\n",
                body.replace('\n', "\r\n")
            ),
            format!("solid\t tab\n{body}endsolid\n"),
        ] {
            let m = read_mesh(text.as_bytes(), MeshFormat::Stl, MeshUnits::Millimetres);
            assert_eq!(m.map(|m| m.triangles.len()), Ok(1), "{text:?}");
        }
    }

    #[test]
    fn ascii_stl_and_obj_in_metres() {
        let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                   vertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let m = read_mesh(stl.as_bytes(), MeshFormat::Stl, MeshUnits::Metres).unwrap();
        assert_eq!(m.vertices[1], [1000.0, 0.0, 0.0]);
        assert!(!m.is_closed());
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
        let m = read_mesh(obj.as_bytes(), MeshFormat::Obj, MeshUnits::Metres).unwrap();
        assert_eq!(m.triangles.len(), 2);
    }

    #[test]
    fn bad_meshes_are_refused_with_the_reason() {
        let mm = MeshUnits::Millimetres;
        let err = |b: &[u8], f| read_mesh(b, f, mm).unwrap_err();
        assert_eq!(
            err(b"solid empty\nendsolid empty\n", MeshFormat::Stl),
            MeshError::Empty
        );
        assert!(matches!(
            err(b"hello", MeshFormat::Stl),
            MeshError::Unreadable { .. }
        ));
        assert!(matches!(
            err(b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", MeshFormat::Obj),
            MeshError::Line { line: 2, .. }
        ));
        // A zero-area triangle among others is left out (and kept for the topology); a mesh
        // of nothing else has no surface.
        let some = b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nv 0 5 0\nf 1 2 4\n";
        let m = read_mesh(some, MeshFormat::Obj, mm).unwrap();
        assert_eq!(
            (m.triangles.len(), m.slivers.len(), m.slivers[0].0),
            (1, 1, 0)
        );
        assert_eq!(
            err(b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", MeshFormat::Obj),
            MeshError::Degenerate {
                count: 1,
                total: 1,
                first: 0
            }
        );
        let tiny = Mesh::cuboid([0.0; 3], [0.5, 0.5, 0.5]).to_binary_stl();
        assert!(matches!(
            err(&tiny, MeshFormat::Stl),
            MeshError::AbsurdSize { .. }
        ));
        let huge = Mesh::cuboid([0.0; 3], [200.0, 1.0, 1.0]).to_binary_stl();
        assert!(matches!(
            read_mesh(&huge, MeshFormat::Stl, MeshUnits::Metres).unwrap_err(),
            MeshError::AbsurdSize { .. }
        ));
        // A binary header counting more triangles than the file holds.
        let mut cut = cube().to_binary_stl();
        cut.truncate(cut.len() - 10);
        assert!(matches!(
            err(&cut, MeshFormat::Stl),
            MeshError::Unreadable { .. }
        ));
        let mut nan = cube().to_binary_stl();
        nan[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(matches!(
            err(&nan, MeshFormat::Stl),
            MeshError::NotFinite { .. }
        ));
    }

    #[test]
    fn obj_errors_name_the_line_and_the_cause() {
        let read = |t: &str| read_mesh(t.as_bytes(), MeshFormat::Obj, MeshUnits::Millimetres);
        let square = "v 0 0 0\nv 100 0 0\nv 0 100 0\nf 1 2 3\n";
        assert!(read(square).is_ok());
        assert!(
            read(&format!("\u{feff}{square}")).is_ok(),
            "a byte-order mark is read"
        );
        let e = read("v 0 0 0\nv 100 0 0\nv 0 100 0\nf 1 2 4\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 4: face refers to vertex 4, but 3 are defined before it"
        );
        let e = read("v 0 0 0\nv 1e308 0 0\nv 0 100 0\nf 1 2 3\n").unwrap_err();
        assert!(
            e.to_string().starts_with("line 2: vertex coordinate 1e308"),
            "{e}"
        );
        let e = read("v 0 0 zero\n").unwrap_err();
        assert_eq!(e.to_string(), "line 1: `zero` is not a number");
    }
}
