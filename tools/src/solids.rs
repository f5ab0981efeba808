//! Solids for the benchmarks, as fine as a CAD export's.

use basepos_collision::Mesh;

/// The box `[lo, hi]` with each face cut into an `n` x `n` grid of quads (two triangles each),
/// outward and closed: a mesh as fine as a CAD export's, of a shape whose distances are known.
pub fn fine_cuboid(lo: [f64; 3], hi: [f64; 3], n: usize) -> Mesh {
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let mut id = |p: [f64; 3]| -> u32 {
        let key = p.map(f64::to_bits);
        *index.entry(key).or_insert_with(|| {
            vertices.push(p);
            (vertices.len() - 1) as u32
        })
    };
    let mut triangles = Vec::new();
    // Each face: the axis it is normal to, its side, and two in-plane axes (u x v outward).
    for (k, side) in [(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)] {
        let (mut u, mut v) = ((k + 1) % 3, (k + 2) % 3);
        if side == 0 {
            std::mem::swap(&mut u, &mut v);
        }
        let at = |i: usize, j: usize| {
            let mut p = [0.0; 3];
            p[k] = if side == 1 { hi[k] } else { lo[k] };
            p[u] = lo[u] + (hi[u] - lo[u]) * i as f64 / n as f64;
            p[v] = lo[v] + (hi[v] - lo[v]) * j as f64 / n as f64;
            p
        };
        for j in 0..n {
            for i in 0..n {
                let [a, b, c, d] =
                    [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)].map(&mut id);
                triangles.extend([[a, b, c], [a, c, d]]);
            }
        }
    }
    Mesh {
        vertices,
        triangles,
        slivers: Vec::new(),
    }
}
