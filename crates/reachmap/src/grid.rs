//! Cells of the map. A flange pose (position p, flange z axis a) in F1 is put in canonical form
//! about axis 1: `r = |p_xy|`, `z = p_z`, `psi = atan2(p_y, p_x)` and `a_rel = Rz(-psi) a`.
//! Turning the robot about axis 1 changes only `psi`, so reachability is a set in (r, z, a_rel)
//! plus, for the q1 limits, the azimuth offset `psi0 = psi - q1` of the configurations there.
//! The roll about the flange z axis is left out: q6 turns a full revolution.
//!
//! Position cells are squares of `cell_mm` in (r, z). Direction cells are the cubes of an
//! `n_d`^3 grid over [-1, 1]^3; only those meeting the unit sphere can hold a direction, and a
//! stored block keeps only those ([`SphereLayout`]: about a seventh of the cube at `n_d` = 32).

use nalgebra::Vector3;

/// Canonical coordinates of a flange pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Canonical {
    /// Distance from axis 1, mm.
    pub r_mm: f64,
    /// Height in F1, mm.
    pub z_mm: f64,
    /// `(sin, cos)` of the azimuth `psi` of the position (`(0, 1)` on axis 1).
    pub psi_sc: (f64, f64),
    /// Flange z axis turned by `-psi` about axis 1.
    pub a_rel: Vector3<f64>,
}

impl Canonical {
    /// The azimuth `psi`, rad.
    pub fn psi(&self) -> f64 {
        self.psi_sc.0.atan2(self.psi_sc.1)
    }
}

/// Canonical coordinates of position `p` (mm) and flange z axis `a`: the one definition that
/// both the build and the queries use.
#[inline(always)]
pub fn canonical(p: &Vector3<f64>, a: &Vector3<f64>) -> Canonical {
    let r = (p.x * p.x + p.y * p.y).sqrt();
    let (c, s) = if r > 1e-12 {
        (p.x / r, p.y / r)
    } else {
        (1.0, 0.0)
    };
    Canonical {
        r_mm: r,
        z_mm: p.z,
        psi_sc: (s, c),
        a_rel: Vector3::new(a.x * c + a.y * s, -a.x * s + a.y * c, a.z),
    }
}

/// The cell layout of a map. A block (one side, one position cell) holds the direction set as
/// `n_d * n_d` rows of 32 bits: row `ix * n_d + iy`, bit `iz`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Side of a position cell, mm.
    pub cell_mm: f64,
    /// Position cells along r (from r = 0).
    pub n_r: usize,
    /// Position cells along z.
    pub n_z: usize,
    /// Lowest z covered, mm.
    pub z_min_mm: f64,
    /// Direction grid cells per axis (at most 32).
    pub n_d: usize,
}

/// Largest direction grid per axis (a row is a `u32`).
pub const MAX_DIRECTION_CELLS: usize = 32;

impl Grid {
    /// Side of a direction cell in each coordinate.
    pub fn direction_cell_size(&self) -> f64 {
        2.0 / self.n_d as f64
    }

    #[inline]
    fn dense_axis(&self, v: f64) -> usize {
        // Truncation is floor for the non-negative values here (and avoids a libm call).
        (((v + 1.0) * 0.5 * self.n_d as f64).max(0.0) as usize).min(self.n_d - 1)
    }

    /// Row and bit of the direction cell of a unit vector.
    #[inline]
    pub fn direction_cell(&self, a: &Vector3<f64>) -> (usize, u32) {
        let (ix, iy, iz) = (
            self.dense_axis(a.x),
            self.dense_axis(a.y),
            self.dense_axis(a.z),
        );
        (ix * self.n_d + iy, 1u32 << iz)
    }

    /// Rows per block.
    pub fn rows(&self) -> usize {
        self.n_d * self.n_d
    }

    /// Position cell of (r, z), if inside the grid.
    #[inline]
    pub fn position_cell(&self, r_mm: f64, z_mm: f64) -> Option<(usize, usize)> {
        let ir = r_mm / self.cell_mm;
        let iz = (z_mm - self.z_min_mm) / self.cell_mm;
        // Written so that NaN fails too; truncation is floor for non-negative values.
        if !(ir >= 0.0 && iz >= 0.0 && ir < self.n_r as f64 && iz < self.n_z as f64) {
            return None;
        }
        Some((ir as usize, iz as usize))
    }

    /// Index of the block (one side, one position cell).
    #[inline]
    pub fn block(&self, side: usize, ir: usize, iz: usize) -> usize {
        (side * self.n_r + ir) * self.n_z + iz
    }

    /// Number of blocks: two sides times the position cells.
    pub fn blocks(&self) -> usize {
        2 * self.n_r * self.n_z
    }

    /// Mask of the direction cells of one row that meet the unit sphere.
    pub fn sphere_row_mask(&self, row: usize) -> u32 {
        let c = self.direction_cell_size();
        let (ix, iy) = (row / self.n_d, row % self.n_d);
        let axis = |i: usize| {
            let (lo, hi) = (-1.0 + i as f64 * c, -1.0 + (i + 1) as f64 * c);
            let near: f64 = if lo > 0.0 {
                lo
            } else if hi < 0.0 {
                -hi
            } else {
                0.0
            };
            (near * near, lo.abs().max(hi.abs()).powi(2))
        };
        let (nx, fx) = axis(ix);
        let (ny, fy) = axis(iy);
        (0..self.n_d).fold(0u32, |m, iz| {
            let (nz, fz) = axis(iz);
            if nx + ny + nz <= 1.0 + 1e-9 && fx + fy + fz >= 1.0 - 1e-9 {
                m | (1 << iz)
            } else {
                m
            }
        })
    }
}

/// Where each direction cell that meets the unit sphere sits in a packed block: the sphere
/// cells of row 0, then those of row 1, ..., one bit each in `u64` words.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereLayout {
    masks: Vec<u32>,
    offsets: Vec<u32>,
    cells: usize,
}

impl SphereLayout {
    /// The layout of `grid`'s direction cells.
    pub fn new(grid: &Grid) -> SphereLayout {
        let masks: Vec<u32> = (0..grid.rows()).map(|r| grid.sphere_row_mask(r)).collect();
        let mut offsets = Vec::with_capacity(masks.len());
        let mut cells = 0usize;
        for m in &masks {
            offsets.push(cells as u32);
            cells += m.count_ones() as usize;
        }
        SphereLayout {
            masks,
            offsets,
            cells,
        }
    }

    /// Sphere cells per block.
    pub fn cells(&self) -> usize {
        self.cells
    }

    /// `u64` words per packed block.
    pub fn words(&self) -> usize {
        self.cells.div_ceil(64)
    }

    /// Mask of the sphere cells of each dense row.
    pub fn masks(&self) -> &[u32] {
        &self.masks
    }

    /// Packed index of the dense cell (`row`, `bit`), if it meets the sphere.
    #[inline]
    pub fn index(&self, row: usize, bit: u32) -> Option<usize> {
        let m = self.masks[row];
        (m & bit != 0).then(|| self.offsets[row] as usize + (m & (bit - 1)).count_ones() as usize)
    }

    /// Packs one block's dense rows into `out` (`words()` long); bits off the sphere are dropped.
    pub fn pack(&self, rows: &[u32], out: &mut [u64]) {
        out.fill(0);
        let mut index = 0usize;
        for (&row, &mask) in rows.iter().zip(&self.masks) {
            let mut m = mask;
            while m != 0 {
                let bit = m & m.wrapping_neg();
                if row & bit != 0 {
                    out[index / 64] |= 1 << (index % 64);
                }
                index += 1;
                m ^= bit;
            }
        }
    }
}

/// Box dilation by `k` cells along all three axes of a dense direction block (`n_d * n_d`
/// rows of `n_d` bits).
pub fn box_dilated(src: &[u32], n_d: usize, k: usize) -> Vec<u32> {
    let full = if n_d == 32 {
        u32::MAX
    } else {
        (1u32 << n_d) - 1
    };
    // Along z (bits within a row).
    let mut a: Vec<u32> = src
        .iter()
        .map(|&r| {
            let mut v = r;
            for s in 1..=k {
                v |= (r << s) | (r >> s);
            }
            v & full
        })
        .collect();
    // Along y, then x (neighbouring rows).
    for stride in [1usize, n_d] {
        let b = a.clone();
        for ix in 0..n_d {
            for iy in 0..n_d {
                let (i, j) = if stride == 1 { (ix, iy) } else { (iy, ix) };
                // (i, j): i the fixed coordinate, j the one dilated.
                let idx = |jj: usize| {
                    if stride == 1 {
                        i * n_d + jj
                    } else {
                        jj * n_d + i
                    }
                };
                let mut v = 0;
                for jj in j.saturating_sub(k)..=(j + k).min(n_d - 1) {
                    v |= b[idx(jj)];
                }
                a[idx(j)] = v;
            }
        }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_unit_vector_lands_in_a_sphere_cell() {
        let g = Grid {
            cell_mm: 50.0,
            n_r: 10,
            n_z: 10,
            z_min_mm: 0.0,
            n_d: 20,
        };
        let masks: Vec<u32> = (0..g.rows()).map(|r| g.sphere_row_mask(r)).collect();
        for i in 0..20_000 {
            let z = -1.0 + 2.0 * (i as f64 + 0.5) / 20_000.0;
            let t = i as f64 * 2.399_963;
            let s = (1.0 - z * z).sqrt();
            let a = Vector3::new(s * t.cos(), s * t.sin(), z);
            let (row, bit) = g.direction_cell(&a);
            assert!(masks[row] & bit != 0, "{a}");
        }
    }

    #[test]
    fn packing_keeps_every_sphere_cell_and_its_index() {
        let g = Grid {
            cell_mm: 50.0,
            n_r: 1,
            n_z: 1,
            z_min_mm: 0.0,
            n_d: 32,
        };
        let layout = SphereLayout::new(&g);
        assert!(
            layout.cells() * 6 < 32 * 32 * 32,
            "{} cells",
            layout.cells()
        );
        let mut rows = vec![0u32; g.rows()];
        let mut marked = Vec::new();
        for i in 0..3000 {
            let z = -1.0 + 2.0 * (i as f64 + 0.5) / 3000.0;
            let t = i as f64 * 2.399_963;
            let s = (1.0 - z * z).sqrt();
            let (row, bit) = g.direction_cell(&Vector3::new(s * t.cos(), s * t.sin(), z));
            if i % 3 == 0 {
                rows[row] |= bit;
                marked.push((row, bit));
            }
        }
        let mut packed = vec![0u64; layout.words()];
        layout.pack(&rows, &mut packed);
        let get = |i: usize| packed[i / 64] >> (i % 64) & 1 == 1;
        for (row, bit) in marked {
            assert!(get(layout.index(row, bit).expect("a sphere cell")));
        }
        let set: u32 = packed.iter().map(|w| w.count_ones()).sum();
        let dense: u32 = rows.iter().map(|r| r.count_ones()).sum();
        assert_eq!(set, dense);
    }

    #[test]
    fn canonical_form_is_invariant_under_axis1_turns() {
        let p = Vector3::new(1200.0, 300.0, 500.0);
        let a = Vector3::new(0.3, -0.5, 0.81).normalize();
        let c0 = canonical(&p, &a);
        let rot = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7);
        let c1 = canonical(&(rot * p), &(rot * a));
        assert!((c0.r_mm - c1.r_mm).abs() < 1e-9 && (c0.a_rel - c1.a_rel).norm() < 1e-12);
        assert!((c1.psi() - c0.psi() - 0.7).abs() < 1e-12);
    }

    #[test]
    fn box_dilation_reaches_k_cells() {
        let n = 8;
        let mut src = vec![0u32; n * n];
        src[3 * n + 4] = 1 << 5;
        let out = box_dilated(&src, n, 1);
        let count: u32 = out.iter().map(|r| r.count_ones()).sum();
        assert_eq!(count, 27);
        assert_eq!(out[2 * n + 3] & (1 << 4), 1 << 4);
        assert_eq!(out[1 * n + 4], 0);
    }
}
