//! Cells of the map. A flange pose (position p, flange z axis a) in F1 is put in canonical form
//! about axis 1: `r = |p_xy|`, `z = p_z`, `psi = atan2(p_y, p_x)` and `a_rel = Rz(-psi) a`.
//! Turning the robot about axis 1 changes only `psi`, so reachability is a set in (r, z, a_rel)
//! plus, for the q1 limits, the azimuth offset `psi0 = psi - q1` of the configurations there.
//! The roll about the flange z axis is left out: q6 turns a full revolution.
//!
//! Position cells are squares of `cell_mm` in (r, z). Direction cells are the cubes of an
//! `n_d`^3 grid over [-1, 1]^3 (only those meeting the unit sphere are ever set).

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
    fn canonical_form_is_invariant_under_axis1_turns() {
        let p = Vector3::new(1200.0, 300.0, 500.0);
        let a = Vector3::new(0.3, -0.5, 0.81).normalize();
        let c0 = canonical(&p, &a);
        let rot = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7);
        let c1 = canonical(&(rot * p), &(rot * a));
        assert!((c0.r_mm - c1.r_mm).abs() < 1e-9 && (c0.a_rel - c1.a_rel).norm() < 1e-12);
        assert!((c1.psi() - c0.psi() - 0.7).abs() < 1e-12);
    }
}
