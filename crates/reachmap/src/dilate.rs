//! The map's dilation (method section 8): every sampled cell grows by the bounds of the
//! sampling, first its direction set and azimuth intervals (by the ring's direction bound),
//! then over positions (by eps_p), so that a reachable pose always finds its cell set.

use std::f64::consts::{PI, TAU};

use rayon::prelude::*;

use crate::acc::Acc;
use crate::grid::{
    AZIMUTH_CELLS, Grid, SphereLayout, box_dilated, direction_bound, encode_offsets,
};
/// Packed direction bits, block azimuth intervals and azimuth-cell intervals.
type Dilated = (Vec<u64>, Vec<[f32; 2]>, Vec<[u8; 2]>);

/// Dilates direction sets (by the ring's direction bound) and widens azimuth intervals (by the
/// ring's angle bound), then dilates both over positions (by eps_p), and packs the result
/// ([`SphereLayout`], [`encode_offsets`]).
pub(crate) fn dilate(
    grid: &Grid,
    layout: &SphereLayout,
    acc: &Acc,
    eps_p: f64,
    eps_a0: f64,
) -> Dilated {
    let dirs = dilate_directions(grid, layout, acc, eps_p, eps_a0);
    dilate_positions(grid, layout, &dirs, eps_p)
}

/// Each filled block's direction set dilated by its ring's direction bound, and its azimuth
/// intervals widened by the ring's angle bound: (directions, filled, azimuth intervals).
fn dilate_directions(
    grid: &Grid,
    layout: &SphereLayout,
    acc: &Acc,
    eps_p: f64,
    eps_a0: f64,
) -> (Vec<u64>, Vec<bool>, Vec<[f64; 2]>) {
    let (rows, n_d) = (grid.rows(), grid.n_d);
    let cd = grid.direction_cell_size();
    let words = layout.words();
    let mut dir = vec![0u64; acc.bits.len()];
    let mut filled = vec![false; grid.blocks()];
    let mut az = vec![[f64::INFINITY, f64::NEG_INFINITY]; grid.blocks() * AZIMUTH_CELLS];
    // Directions, block by block in parallel (each block's result depends on it alone).
    dir.par_chunks_mut(words)
        .zip(filled.par_iter_mut())
        .zip(az.par_chunks_mut(AZIMUTH_CELLS))
        .enumerate()
        .for_each_init(
            || vec![0u32; rows],
            |dense, (b, ((out, filled), az))| {
                let ir = (b % (grid.n_r * grid.n_z)) / grid.n_z;
                let src = &acc.bits[b * words..(b + 1) * words];
                if src.iter().all(|&w| w == 0) {
                    return;
                }
                *filled = true;
                let r_lo = ir as f64 * grid.cell_mm;
                let (k, margin) = match direction_bound(r_lo, eps_p, eps_a0) {
                    Some(ea) => ((ea / cd).ceil() as usize, 3.0 * eps_p / (r_lo - eps_p)),
                    None => (usize::MAX, PI),
                };
                if k >= n_d {
                    dense.copy_from_slice(layout.masks());
                } else {
                    layout.unpack(src, dense);
                    *dense = box_dilated(dense, n_d, k);
                }
                layout.pack(dense, out);
                for (cell, iv) in az.iter_mut().enumerate() {
                    let i = b * AZIMUTH_CELLS + cell;
                    if acc.umin[i] > acc.umax[i] {
                        continue;
                    }
                    // 1e-7 covers the rounding of sin psi0 to f32 (half an ulp at 1 is 6e-8).
                    let (lo, hi) = (
                        (f64::from(acc.umin[i]) - 1e-7).clamp(-1.0, 1.0).asin() - margin,
                        (f64::from(acc.umax[i]) + 1e-7).clamp(-1.0, 1.0).asin() + margin,
                    );
                    *iv = if hi - lo >= TAU { [-PI, PI] } else { [lo, hi] };
                }
            },
        );
    (dir, filled, az)
}

/// The direction sets and azimuth intervals of `dirs` dilated over positions (by eps_p),
/// packed.
fn dilate_positions(
    grid: &Grid,
    layout: &SphereLayout,
    dirs: &(Vec<u64>, Vec<bool>, Vec<[f64; 2]>),
    eps_p: f64,
) -> Dilated {
    let (dir, filled, az) = dirs;
    let words = layout.words();
    let kp = (eps_p / grid.cell_mm).ceil() as i64;
    let mut bits = vec![0u64; grid.blocks() * words];
    let mut azimuth = vec![[f32::INFINITY, f32::NEG_INFINITY]; grid.blocks()];
    let mut azimuth_cells = vec![[255u8, 0]; grid.blocks() * AZIMUTH_CELLS];
    bits.par_chunks_mut(words)
        .zip(azimuth.par_iter_mut())
        .zip(azimuth_cells.par_chunks_mut(AZIMUTH_CELLS))
        .enumerate()
        .for_each(|(b, ((packed, interval), cells))| {
            let (side, rest) = (b / (grid.n_r * grid.n_z), b % (grid.n_r * grid.n_z));
            let (ir, iz) = ((rest / grid.n_z) as i64, (rest % grid.n_z) as i64);
            let mut cell_iv = [[f64::INFINITY, f64::NEG_INFINITY]; AZIMUTH_CELLS];
            let mut any = false;
            for jr in (ir - kp).max(0)..=(ir + kp).min(grid.n_r as i64 - 1) {
                for jz in (iz - kp).max(0)..=(iz + kp).min(grid.n_z as i64 - 1) {
                    let nb = grid.block(side, jr as usize, jz as usize);
                    if !filled[nb] {
                        continue;
                    }
                    any = true;
                    for (d, s) in packed.iter_mut().zip(&dir[nb * words..(nb + 1) * words]) {
                        *d |= s;
                    }
                    let from = &az[nb * AZIMUTH_CELLS..(nb + 1) * AZIMUTH_CELLS];
                    for (iv, [lo, hi]) in cell_iv.iter_mut().zip(from) {
                        iv[0] = iv[0].min(*lo);
                        iv[1] = iv[1].max(*hi);
                    }
                }
            }
            if !any {
                return;
            }
            let (lo, hi) = cell_iv
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), iv| {
                    (l.min(iv[0]), h.max(iv[1]))
                });
            if lo <= hi {
                // Round outwards to f32; the cells' intervals lie within it.
                *interval = [(lo as f32).next_down(), (hi as f32).next_up()];
                for (q, iv) in cells.iter_mut().zip(&cell_iv) {
                    *q = encode_offsets(*interval, iv[0], iv[1]);
                }
            }
        });
    (bits, azimuth, azimuth_cells)
}
