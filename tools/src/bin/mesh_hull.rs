//! The convex hull of a mesh, as binary STL in the input's own units: how a CAD link mesh too
//! large to keep in `data/` (more than 1 MB) is stored for `basepos robot import`, which fits
//! each link's capsule to its vertices and needs only the hull's.
//!
//! Run: `cargo run --release -p basepos-tools --bin mesh-hull IN.stl OUT.stl`

use basepos_collision::{MeshFormat, MeshUnits, read_mesh};
use parry3d_f64::math::Vector;

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = args.as_slice() else {
        panic!("usage: mesh-hull IN.stl OUT.stl");
    };
    let bytes = std::fs::read(input)?;
    let mesh = read_mesh(&bytes, MeshFormat::Stl, MeshUnits::Millimetres)
        .unwrap_or_else(|e| panic!("{input}: {e}"));
    let points: Vec<Vector> = mesh
        .vertices
        .iter()
        .map(|v| Vector::new(v[0], v[1], v[2]))
        .collect();
    let (vertices, faces) = parry3d_f64::transformation::convex_hull(&points);
    let mut out = vec![0u8; 80];
    out.extend_from_slice(&(faces.len() as u32).to_le_bytes());
    for f in &faces {
        let [a, b, c] = f.map(|i| vertices[i as usize]);
        let n = (b - a).cross(c - a).normalize_or_zero();
        for v in [n, a, b, c] {
            for x in [v.x, v.y, v.z] {
                out.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    std::fs::write(output, &out)?;
    println!(
        "{input}: {} vertices -> hull of {} vertices, {} triangles",
        mesh.vertices.len(),
        vertices.len(),
        faces.len()
    );
    Ok(())
}
