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
        let inv = 1.0 / r;
        (p.x * inv, p.y * inv)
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

/// Azimuth cells per axis: each block keeps one azimuth-offset interval per cube of a coarse
/// `4^3` grid over [-1, 1]^3 of flange directions, because the flange's offset from the arm
/// plane (hence `psi0`) depends on where the flange points.
pub const AZIMUTH_AXIS_CELLS: usize = 4;
/// Azimuth cells per block.
pub const AZIMUTH_CELLS: usize = AZIMUTH_AXIS_CELLS * AZIMUTH_AXIS_CELLS * AZIMUTH_AXIS_CELLS;

/// Largest direction grid per axis (a row is a `u32`).
pub const MAX_DIRECTION_CELLS: usize = 32;

impl Grid {
    /// Side of a direction cell in each coordinate.
    pub fn direction_cell_size(&self) -> f64 {
        2.0 / self.n_d as f64
    }

    #[inline]
    fn dense_axis(&self, v: f64) -> usize {
        // Clamped first: truncation is then floor (no libm call) and needs no saturation.
        ((v + 1.0) * 0.5 * self.n_d as f64).clamp(0.0, (self.n_d - 1) as f64) as i32 as usize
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

    /// The azimuth cell of a unit vector.
    #[inline]
    pub fn azimuth_cell(a: &Vector3<f64>) -> usize {
        let axis = |v: f64| azimuth_axis(v);
        (axis(a.x) * AZIMUTH_AXIS_CELLS + axis(a.y)) * AZIMUTH_AXIS_CELLS + axis(a.z)
    }

    /// Calls `f` for every azimuth cell that meets the cube of half side `eps` around `a`.
    #[inline]
    pub fn azimuth_cells_near(a: &Vector3<f64>, eps: f64, mut f: impl FnMut(usize)) {
        let range = |v: f64| (azimuth_axis(v - eps), azimuth_axis(v + eps));
        let ((x0, x1), (y0, y1), (z0, z1)) = (range(a.x), range(a.y), range(a.z));
        for x in x0..=x1 {
            for y in y0..=y1 {
                for z in z0..=z1 {
                    f((x * AZIMUTH_AXIS_CELLS + y) * AZIMUTH_AXIS_CELLS + z);
                }
            }
        }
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
        // In range (grids are far smaller than i32), so the casts need no saturation.
        Some((ir as i32 as usize, iz as i32 as usize))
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

/// The bound on how far (rad, and in each coordinate of a unit vector) the canonical flange
/// direction of a reachable pose at distance `r_lo_mm` or more from axis 1 lies from that of its
/// nearest sample: `eps_a0 + eps_p / (r - eps_p)` (see `build`); `None` near axis 1, where
/// every direction counts as reached.
pub fn direction_bound(r_lo_mm: f64, eps_p_mm: f64, eps_a0: f64) -> Option<f64> {
    (r_lo_mm > 2.0 * eps_p_mm).then(|| eps_a0 + eps_p_mm / (r_lo_mm - eps_p_mm))
}

/// An azimuth cell's interval `[lo, hi]` (rad) stored as two bytes within its block's interval
/// `block` (f32): rounded outwards, `[255, 0]` when empty.
pub fn encode_offsets(block: [f32; 2], lo: f64, hi: f64) -> [u8; 2] {
    if lo > hi {
        return [255, 0];
    }
    let (b0, w) = (
        f64::from(block[0]),
        f64::from(block[1]) - f64::from(block[0]),
    );
    // A single value (or a NaN width): the whole block interval.
    if w <= 0.0 || w.is_nan() {
        return [0, 255];
    }
    let q = |v: f64| (v - b0) / w * 255.0;
    [
        q(lo).floor().clamp(0.0, 255.0) as u8,
        q(hi).ceil().clamp(0.0, 255.0) as u8,
    ]
}

/// The interval (rad) that [`encode_offsets`] stored, widened by 1e-9 rad for rounding; `None`
/// when empty.
#[inline]
pub fn decode_offsets(block: [f32; 2], q: [u8; 2]) -> Option<(f64, f64)> {
    if q[0] > q[1] {
        return None;
    }
    let (b0, w) = (
        f64::from(block[0]),
        f64::from(block[1]) - f64::from(block[0]),
    );
    let v = |k: u8| b0 + w * (f64::from(k) * (1.0 / 255.0));
    Some((v(q[0]) - 1e-9, v(q[1]) + 1e-9))
}

/// Azimuth-cell coordinate of `v` in [-1, 1] (clamped).
#[inline(always)]
fn azimuth_axis(v: f64) -> usize {
    // Truncation is floor for the non-negative values here.
    ((v + 1.0) * 0.5 * AZIMUTH_AXIS_CELLS as f64).clamp(0.0, (AZIMUTH_AXIS_CELLS - 1) as f64) as i32
        as usize
}

/// Where each direction cell that meets the unit sphere sits in a packed block: the sphere
/// cells of row 0, then those of row 1, ..., one bit each in `u64` words.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereLayout {
    masks: Vec<u32>,
    /// Packed index of every dense cell (row-major, `n_d` per row); `u16::MAX` off the sphere.
    indices: Vec<u16>,
    n_d: usize,
    cells: usize,
}

impl SphereLayout {
    /// The layout of `grid`'s direction cells.
    pub fn new(grid: &Grid) -> SphereLayout {
        let masks: Vec<u32> = (0..grid.rows()).map(|r| grid.sphere_row_mask(r)).collect();
        let mut indices = vec![u16::MAX; masks.len() * grid.n_d];
        let mut cells = 0usize;
        for (row, m) in masks.iter().enumerate() {
            for bit in 0..grid.n_d {
                if m >> bit & 1 != 0 {
                    indices[row * grid.n_d + bit] = cells as u16;
                    cells += 1;
                }
            }
        }
        SphereLayout {
            masks,
            indices,
            n_d: grid.n_d,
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

    /// The dense rows of a packed block.
    pub fn unpack(&self, packed: &[u64], rows: &mut [u32]) {
        let mut index = 0usize;
        for (row, &mask) in rows.iter_mut().zip(&self.masks) {
            *row = 0;
            let mut m = mask;
            while m != 0 {
                let bit = m & m.wrapping_neg();
                if packed[index / 64] >> (index % 64) & 1 != 0 {
                    *row |= bit;
                }
                index += 1;
                m ^= bit;
            }
        }
    }

    /// Mask of the sphere cells of each dense row.
    pub fn masks(&self) -> &[u32] {
        &self.masks
    }

    /// Packed index of the dense cell (`row`, `bit`), if it meets the sphere.
    #[inline]
    pub fn index(&self, row: usize, bit: u32) -> Option<usize> {
        self.dense_index(row * self.n_d + bit.trailing_zeros() as usize)
    }

    /// Packed index of dense cell `dense` (`row * n_d + bit position`), if it meets the sphere.
    #[inline]
    pub fn dense_index(&self, dense: usize) -> Option<usize> {
        let i = self.indices[dense];
        (i != u16::MAX).then_some(usize::from(i))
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
        let mut back = vec![0u32; g.rows()];
        layout.unpack(&packed, &mut back);
        assert_eq!(back, rows);
        let get = |i: usize| packed[i / 64] >> (i % 64) & 1 == 1;
        for (row, bit) in marked {
            assert!(get(layout.index(row, bit).expect("a sphere cell")));
        }
        let set: u32 = packed.iter().map(|w| w.count_ones()).sum();
        let dense: u32 = rows.iter().map(|r| r.count_ones()).sum();
        assert_eq!(set, dense);
    }

    #[test]
    fn stored_offsets_contain_the_interval() {
        // Intervals lie within their block's (which is rounded outwards to f32).
        let block = [-0.3f32, 0.46];
        let step = 0.76 / 255.0;
        for (lo, hi) in [(-0.29, 0.45), (-0.1234, 0.2), (0.44, 0.45), (0.0, 0.0)] {
            let (dlo, dhi) = decode_offsets(block, encode_offsets(block, lo, hi)).unwrap();
            assert!(
                dlo <= lo && dhi >= hi && dhi - dlo <= hi - lo + 2.0 * step,
                "{lo} {hi}"
            );
        }
        assert_eq!(decode_offsets(block, encode_offsets(block, 1.0, 0.0)), None);
        let point = [0.2f32, 0.2];
        let (dlo, dhi) = decode_offsets(point, encode_offsets(point, 0.2, 0.2)).unwrap();
        assert!(dlo <= 0.2f32 as f64 && dhi >= 0.2f32 as f64);
    }

    #[test]
    fn azimuth_cells_near_cover_the_cube_around_a_direction() {
        let a = Vector3::new(0.49, -0.01, 0.87);
        let mut cells = Vec::new();
        Grid::azimuth_cells_near(&a, 0.05, |c| cells.push(c));
        assert!(cells.contains(&Grid::azimuth_cell(&a)));
        assert!(cells.contains(&Grid::azimuth_cell(&Vector3::new(0.53, 0.03, 0.87))));
        assert_eq!(cells.len(), 4);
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
        assert_eq!(out[n + 4], 0);
    }
}
