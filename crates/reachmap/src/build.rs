//! Building the map with a guarantee of no false negatives.
//!
//! Joint 1 is left at zero (axis-1 turns are handled by the canonical form, see [`crate::grid`]).
//! Joints 2 and 3 are sampled as Phi = q2 + q3 and q2 (with Phi fixed only the upper arm turns,
//! so the flange moves by a fixed vector: `flange = K(Phi, q4, q5) + U(q2)`), q4 over a full turn
//! and q5 over its admissible intervals (limits and wrist margin); q6 does not move the flange
//! origin or its z axis. Steps are at most the asked ones, endpoints included.
//!
//! Every admissible configuration lies within half a step of a sample in each coordinate (each
//! Phi slice's q2 range is widened by half a Phi step for this), so its flange is within
//! `eps_p = sum_j L_j step_j / 2` of the sample's, with `L_j` the distance bound from axis j to
//! the flange; its flange z axis within `eps_a0 + eps_p / (r - eps_p)` (the second term from the
//! azimuth in the canonical form). Each sampled cell is therefore dilated by
//! `ceil(eps / cell)` cells in every coordinate, and its azimuth-offset interval widened by the
//! matching angle: a reachable pose always finds its cell set.

use std::f64::consts::{PI, TAU};
use std::time::Instant;

#[cfg(target_arch = "x86_64")]
use basepos_kinematics::Avx2;
use basepos_kinematics::pose::rot_z;
use basepos_kinematics::{CHAIN_ROWS, Joints, Model, Pose};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::acc::Acc;
use crate::grid::{AZIMUTH_CELLS, Grid, MAX_DIRECTION_CELLS, SphereLayout};

/// Resolution of a map build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuildSettings {
    /// Position cell side, mm.
    pub cell_mm: f64,
    /// Direction cells per axis of the [-1, 1]^3 grid (at most 32).
    pub direction_cells: usize,
    /// Largest step of Phi = q2 + q3 and of q2, degrees.
    pub arm_step_deg: f64,
    /// Largest step of q4 and q5, degrees.
    pub wrist_step_deg: f64,
}

impl Default for BuildSettings {
    fn default() -> Self {
        BuildSettings {
            cell_mm: 25.0,
            direction_cells: 32,
            arm_step_deg: 0.7,
            wrist_step_deg: 1.5,
        }
    }
}

/// Figures of a finished build.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BuildStats {
    /// Sampled configurations.
    pub samples: u64,
    /// Wall time, seconds.
    pub seconds: f64,
    /// Set direction bits after dilation.
    pub set_bits: u64,
    /// Position error bound eps_p, mm.
    pub eps_position_mm: f64,
    /// Direction error bound without the azimuth term.
    pub eps_direction: f64,
}

/// A map in memory: grid, direction bits per block, azimuth-offset interval per block.
#[derive(Debug, Clone)]
pub struct MapData {
    /// Cell layout.
    pub grid: Grid,
    /// The direction set of every block, packed by [`SphereLayout`]: `blocks * words` words.
    pub bits: Vec<u64>,
    /// Per block `[lo, hi]` (rad) of `psi0 - side * pi`; `lo > hi` when empty.
    pub azimuth: Vec<[f32; 2]>,
    /// Per block and azimuth cell (`grid::AZIMUTH_CELLS`), the part of the block's interval that
    /// configurations pointing the flange there use (`grid::encode_offsets`).
    pub azimuth_cells: Vec<[u8; 2]>,
    /// Joint 1 limits, rad.
    pub q1_limits: [f64; 2],
    /// Model hash the map belongs to.
    pub robot_hash: u64,
    /// Build settings.
    pub settings: BuildSettings,
    /// Build figures.
    pub stats: BuildStats,
}

/// Why a build cannot start.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BuildError {
    /// A setting is out of range.
    #[error("{0}")]
    Settings(String),
}

/// Grid values covering `[lo, hi]` with steps of at most `step`, endpoints included.
fn closed_grid(lo: f64, hi: f64, step: f64) -> (usize, f64) {
    if hi <= lo {
        return (1, 0.0);
    }
    let n = ((hi - lo) / step).ceil().max(1.0) as usize;
    (n + 1, (hi - lo) / n as f64)
}

/// Admissible intervals of q5: its limits minus the wrist margin around every singular value.
pub fn q5_intervals(model: &Model) -> Vec<[f64; 2]> {
    let r = model.limits()[4];
    let w = model.wrist();
    let mut cuts = vec![r.min, r.max];
    for s in &w.singular_q5 {
        let mut k = ((r.min - s - w.margin) / TAU).floor() - 1.0;
        while s + k * TAU - w.margin <= r.max + TAU {
            for c in [s + k * TAU - w.margin, s + k * TAU + w.margin] {
                if c > r.min && c < r.max {
                    cuts.push(c);
                }
            }
            k += 1.0;
        }
    }
    cuts.sort_by(f64::total_cmp);
    cuts.windows(2)
        .filter(|c| c[1] > c[0] && w.ok(0.5 * (c[0] + c[1])))
        .map(|c| [c[0], c[1]])
        .collect()
}

/// The map's decomposition of the chain (method section 8): the flange pose is
/// `shoulder(q1) * RotZ(phi_row) * wrist(q4, q5) * RotZ(q6)` plus the upper arm's offset, with
/// `phi_row` the row angle of q2 + q3. The shoulder frame is row 1 at q1 = 0 times row 2's
/// fixed part.
fn shoulder_frame(model: &Model) -> Pose {
    let l = model.links();
    l[0].at_angle(l[0].offset) * l[1].fixed
}

/// Rows 4 to the flange composed (by the reference chain), for q4 and q5 at q6 = 0.
fn wrist_transform(model: &Model, q4: f64, q5: f64) -> Pose {
    model.chain_product(3..CHAIN_ROWS, &Joints::new(0.0, 0.0, 0.0, q4, q5, 0.0))
}

/// The build settings, checked against their documented ranges.
fn check_settings(s: &BuildSettings) -> Result<(), BuildError> {
    if !(s.cell_mm >= 1.0 && s.cell_mm <= 1000.0) {
        return Err(BuildError::Settings(format!(
            "cell size {} mm is outside [1, 1000]",
            s.cell_mm
        )));
    }
    if !(2..=MAX_DIRECTION_CELLS).contains(&s.direction_cells) {
        return Err(BuildError::Settings(format!(
            "direction cells {} is outside [2, {MAX_DIRECTION_CELLS}]",
            s.direction_cells
        )));
    }
    if !(s.arm_step_deg >= 0.01
        && s.arm_step_deg <= 10.0
        && s.wrist_step_deg >= 0.01
        && s.wrist_step_deg <= 20.0)
    {
        return Err(BuildError::Settings(
            "steps must be in [0.01, 10] (arm) and [0.01, 20] (wrist) degrees".into(),
        ));
    }
    Ok(())
}

/// The joint samples of a build: the Phi (q2 + q3) grid, the q4 and q5 values, their steps,
/// and the dilation bounds they imply.
struct Sampling {
    phi_lo: f64,
    n_phi: usize,
    d_phi: f64,
    arm: f64,
    q4_values: Vec<f64>,
    q5_values: Vec<f64>,
    /// Dilation bound of positions, mm.
    eps_p: f64,
    /// Dilation bound of directions (chord).
    eps_a0: f64,
    /// The arm's reach from the shoulder plus `eps_p`, mm.
    reach: f64,
}

impl Sampling {
    fn new(model: &Model, s: &BuildSettings) -> Sampling {
        let (l, lim) = (model.links(), model.limits());
        let tn: Vec<f64> = l
            .iter()
            .map(|k| k.fixed.translation.vector.norm())
            .collect();
        let after = |i: usize| tn[i + 1..].iter().sum::<f64>();
        let (l_q2, l_phi, l_q4, l_q5) = (tn[2], after(2), after(3), after(4) + after(5));
        let (phi_lo, phi_hi) = (lim[1].min + lim[2].min, lim[1].max + lim[2].max);
        let arm = s.arm_step_deg.to_radians();
        let wrist = s.wrist_step_deg.to_radians();
        let (n_phi, d_phi) = closed_grid(phi_lo, phi_hi, arm);
        let q4_values: Vec<f64> = if lim[3].span() >= TAU {
            let n = (TAU / wrist).ceil() as usize;
            (0..n).map(|i| -PI + TAU * i as f64 / n as f64).collect()
        } else {
            let (n, d) = closed_grid(lim[3].min, lim[3].max, wrist);
            (0..n).map(|i| lim[3].min + d * i as f64).collect()
        };
        let d_q4 = if q4_values.len() > 1 {
            q4_values[1] - q4_values[0]
        } else {
            0.0
        };
        let mut q5_values = Vec::new();
        let mut d_q5: f64 = 0.0;
        for [lo, hi] in q5_intervals(model) {
            let (n, d) = closed_grid(lo, hi, wrist);
            d_q5 = d_q5.max(d);
            q5_values.extend((0..n).map(|i| lo + d * i as f64));
        }
        // Joint 5 turns row 5 by +q5 and row 5b by -q5: its angular velocity is z5 - z5b,
        // whose length follows from the twist between the two axes.
        let w5 = model.joint5_turn_rate();
        let eps_p = 0.5 * (l_phi * d_phi + l_q2 * arm + l_q4 * d_q4 + l_q5 * d_q5);
        Sampling {
            phi_lo,
            n_phi,
            d_phi,
            arm,
            q4_values,
            q5_values,
            eps_p,
            eps_a0: 0.5 * (d_phi + d_q4 + w5 * d_q5),
            reach: tn[1..].iter().sum::<f64>() + eps_p,
        }
    }

    /// The map's grid around the shoulder for cells of `cell` mm.
    fn grid(&self, model: &Model, s: &BuildSettings) -> Grid {
        let cell = s.cell_mm;
        let z0 = model.links()[0].fixed.translation.vector.z;
        Grid {
            cell_mm: cell,
            n_r: (self.reach / cell).ceil() as usize + 2,
            n_z: ((2.0 * self.reach + 4.0 * cell) / cell).ceil() as usize,
            z_min_mm: z0 - self.reach - 2.0 * cell,
            n_d: s.direction_cells,
        }
    }
}

/// Most direction bits a map may hold (256 MB, about a robot reaching 9 m at the default
/// resolution; the build holds a few copies at once), checked before anything is allocated.
pub const MAX_MAP_BITS: f64 = 2.048e9;

/// Marks every sampled configuration's flange pose in an accumulator (in parallel over
/// chunks of Phi slices, one accumulator each: an accumulator is the whole map).
fn sample(
    model: &Model,
    sm: &Sampling,
    grid: &Grid,
    layout: &SphereLayout,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Acc {
    let (l, lim) = (model.links(), model.limits());
    let (off2, off3) = (l[1].offset, l[2].offset);
    let base = shoulder_frame(model);
    let br = *base.rotation.matrix();
    let bt = base.translation.vector;
    let t2 = l[2].fixed.translation.vector;
    let wrists: Vec<Pose> = sm
        .q4_values
        .iter()
        .flat_map(|&q4| sm.q5_values.iter().map(move |&q5| (q4, q5)))
        .map(|(q4, q5)| wrist_transform(model, q4, q5))
        .collect();
    let geometry = Geometry::new(grid, sm.eps_p);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let (n_phi, d_phi) = (sm.n_phi, sm.d_phi);
    let chunk = n_phi.div_ceil(2 * rayon::current_num_threads());
    (0..n_phi.div_ceil(chunk))
        .into_par_iter()
        .map(|ci| {
            let mut acc = Acc::new(grid, layout);
            for ip in ci * chunk..((ci + 1) * chunk).min(n_phi) {
                let phi_joint = sm.phi_lo + d_phi * ip as f64; // q2 + q3
                let phi_row = phi_joint + off2 + off3;
                // The slice's q2 interval, widened by half a Phi step so that every admissible
                // (Phi, q2) lies within half a q2 step of a sample of the nearest slice.
                let q2_lo = lim[1].min.max(phi_joint - lim[2].max) - 0.5 * d_phi;
                let q2_hi = lim[1].max.min(phi_joint - lim[2].min) + 0.5 * d_phi;
                let (n_q2, d_q2) = closed_grid(q2_lo, q2_hi.max(q2_lo), sm.arm);
                let rp = br * rot_z(phi_row);
                // Wrist contributions of this slice, then q2 outermost: for one q2 the flange
                // stays within the wrist's reach, so the cells touched stay in cache.
                let slice = Slice::new(&wrists, &rp, &bt);
                let mut located = Located::default();
                for i in 0..n_q2 {
                    let (s, c) = (q2_lo + off2 + d_q2 * i as f64).sin_cos();
                    let u = br * Vector3::new(c * t2.x - s * t2.y, s * t2.x + c * t2.y, t2.z);
                    for start in (0..slice.len()).step_by(CHUNK) {
                        let n = CHUNK.min(slice.len() - start);
                        let batch = Batch {
                            slice: &slice,
                            range: start..start + n,
                            u,
                        };
                        locate(&geometry, &batch, &mut located);
                        mark(grid, layout, &mut acc, &located, n);
                    }
                }
                acc.samples += (n_q2 * slice.len()) as u64;
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(d, n_phi);
            }
            acc
        })
        .reduce(|| Acc::new(grid, layout), Acc::merge)
}

/// Builds the map of `model`. `progress(done, total)` is called as slices of Phi finish.
pub fn build(
    model: &Model,
    settings: &BuildSettings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<MapData, BuildError> {
    check_settings(settings)?;
    let t0 = Instant::now();
    let sm = Sampling::new(model, settings);
    let grid = sm.grid(model, settings);
    let bits = grid.n_r as f64 * grid.n_z as f64 * (grid.n_d as f64).powi(3);
    if bits.is_nan() || bits > MAX_MAP_BITS {
        return Err(BuildError::Settings(format!(
            "the robot reaches {:.0} mm: a map of {}x{} cells of {} mm with {}^3 directions \
             would need {:.2} GB (at most 0.26 GB); check the link lengths, or build with a \
             larger --cell-mm",
            sm.reach,
            grid.n_r,
            grid.n_z,
            grid.cell_mm,
            grid.n_d,
            bits / 8e9
        )));
    }
    let layout = SphereLayout::new(&grid);
    let acc = sample(model, &sm, &grid, &layout, progress);
    let (bits, azimuth, azimuth_cells) =
        crate::dilate::dilate(&grid, &layout, &acc, sm.eps_p, sm.eps_a0);
    let set_bits = bits.iter().map(|w| u64::from(w.count_ones())).sum();
    let lim = model.limits();
    Ok(MapData {
        grid,
        bits,
        azimuth,
        azimuth_cells,
        q1_limits: [lim[0].min, lim[0].max],
        robot_hash: model.kinematic_hash(),
        settings: *settings,
        stats: BuildStats {
            samples: acc.samples,
            seconds: t0.elapsed().as_secs_f64(),
            set_bits,
            eps_position_mm: sm.eps_p,
            eps_direction: sm.eps_a0,
        },
    })
}

/// Samples located per batch: enough to fill the vector units, few enough to stay in L1.
const CHUNK: usize = 128;

/// One Phi slice's wrist contributions, as structure of arrays: flange offset `k` (before the
/// upper arm's `U(q2)`) and flange z axis `a`, mm and unit vectors in the arm's frame at q1 = 0.
struct Slice {
    k: [Vec<f64>; 3],
    a: [Vec<f64>; 3],
}

impl Slice {
    fn new(wrists: &[Pose], rp: &nalgebra::Matrix3<f64>, bt: &Vector3<f64>) -> Slice {
        let mut s = Slice {
            k: std::array::from_fn(|_| Vec::with_capacity(wrists.len())),
            a: std::array::from_fn(|_| Vec::with_capacity(wrists.len())),
        };
        for w in wrists {
            let k = rp * w.translation.vector + bt;
            let a = rp * w.rotation.matrix().column(2);
            for j in 0..3 {
                s.k[j].push(k[j]);
                s.a[j].push(a[j]);
            }
        }
        s
    }

    fn len(&self) -> usize {
        self.k[0].len()
    }
}

/// The grid's numbers the locating loop needs, as plain floats.
struct Geometry {
    cell_mm: f64,
    z_min_mm: f64,
    n_r: f64,
    n_z: f64,
    n_z_cells: u32,
    n_d: f64,
    n_d_cells: u32,
    eps_p: f64,
}

impl Geometry {
    fn new(grid: &Grid, eps_p: f64) -> Geometry {
        Geometry {
            cell_mm: grid.cell_mm,
            z_min_mm: grid.z_min_mm,
            n_r: grid.n_r as f64,
            n_z: grid.n_z as f64,
            n_z_cells: grid.n_z as u32,
            n_d: grid.n_d as f64,
            n_d_cells: grid.n_d as u32,
            eps_p,
        }
    }
}

/// Where a batch of samples falls: per sample the position cell `ir * n_z + iz` (`u32::MAX`
/// outside the grid), the dense direction cell `(ix * n_d + iy) * n_d + iz` of the canonical
/// direction, the azimuth cell, the sides (bit 0: side 0, bit 1: side 1) and `sin psi0` in f32.
struct Located {
    cell: [u32; CHUNK],
    dense: [u32; CHUNK],
    azimuth: [u8; CHUNK],
    sides: [u8; CHUNK],
    s: [f32; CHUNK],
}

impl Default for Located {
    fn default() -> Self {
        Located {
            cell: [0; CHUNK],
            dense: [0; CHUNK],
            azimuth: [0; CHUNK],
            sides: [0; CHUNK],
            s: [0.0; CHUNK],
        }
    }
}

/// A batch of samples: `range` of a slice's wrist samples with the upper arm at `u`.
struct Batch<'a> {
    slice: &'a Slice,
    range: std::ops::Range<usize>,
    u: Vector3<f64>,
}

/// Locates a batch: the canonical form ([`canonical`]) and the cells of
/// [`Grid::position_cell`], [`Grid::direction_cell`] and [`Grid::azimuth_cell`], by the same
/// arithmetic in the same order (so the same bits), in a branch-free loop the compiler
/// vectorises; with AVX2 when the processor has it.
fn locate(g: &Geometry, batch: &Batch, out: &mut Located) {
    #[cfg(target_arch = "x86_64")]
    if let Some(token) = Avx2::detect() {
        // SAFETY: the token exists, so this processor has AVX2.
        unsafe { locate_avx2(token, g, batch, out) };
        return;
    }
    locate_lanes(g, batch, out);
}

/// [`locate_lanes`] compiled for AVX2.
///
/// # Safety
///
/// The processor must have AVX2; holding an [`Avx2`] token proves it.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn locate_avx2(_token: Avx2, g: &Geometry, batch: &Batch, out: &mut Located) {
    locate_lanes(g, batch, out);
}

#[inline(always)]
fn locate_lanes(g: &Geometry, batch: &Batch, out: &mut Located) {
    let (slice, r, u) = (batch.slice, batch.range.clone(), &batch.u);
    let n = r.len();
    let (kx, ky, kz) = (
        &slice.k[0][r.clone()],
        &slice.k[1][r.clone()],
        &slice.k[2][r.clone()],
    );
    let (ax, ay, az) = (
        &slice.a[0][r.clone()],
        &slice.a[1][r.clone()],
        &slice.a[2][r],
    );
    let top = g.n_d - 1.0;
    let az_top = (crate::grid::AZIMUTH_AXIS_CELLS - 1) as f64;
    let az_n = crate::grid::AZIMUTH_AXIS_CELLS as f64;
    // `v` clamped to [0, hi] and truncated: what `v.clamp(0.0, hi) as i32` gives (0 for NaN,
    // which `max` turns into 0), written so that the conversion vectorises.
    #[inline(always)]
    fn floor_in(v: f64, hi: f64) -> u32 {
        let v = v.max(0.0).min(hi);
        // SAFETY: `v` is finite and within [0, hi], and every `hi` here is below 2^31.
        unsafe { v.to_int_unchecked::<i32>() as u32 }
    }
    for i in 0..n {
        let (px, py, pz) = (kx[i] + u.x, ky[i] + u.y, kz[i] + u.z);
        let rr = (px * px + py * py).sqrt();
        let far = rr > 1e-12;
        let inv = 1.0 / rr;
        let c = if far { px * inv } else { 1.0 };
        let s = if far { py * inv } else { 0.0 };
        let (a_x, a_y, a_z) = (ax[i] * c + ay[i] * s, -ax[i] * s + ay[i] * c, az[i]);
        let ir = rr / g.cell_mm;
        let iz = (pz - g.z_min_mm) / g.cell_mm;
        let inside = ir >= 0.0 && iz >= 0.0 && ir < g.n_r && iz < g.n_z;
        let cell = floor_in(ir, g.n_r) * g.n_z_cells + floor_in(iz, g.n_z);
        out.cell[i] = if inside { cell } else { u32::MAX };
        let dense = |v: f64| floor_in((v + 1.0) * 0.5 * g.n_d, top);
        out.dense[i] = (dense(a_x) * g.n_d_cells + dense(a_y)) * g.n_d_cells + dense(a_z);
        let axis = |v: f64| floor_in((v + 1.0) * 0.5 * az_n, az_top);
        let n = crate::grid::AZIMUTH_AXIS_CELLS as u32;
        out.azimuth[i] = ((axis(a_x) * n + axis(a_y)) * n + axis(a_z)) as u8;
        out.sides[i] = u8::from(px >= -g.eps_p) | (u8::from(px <= g.eps_p) << 1);
        // sin psi0 in f32, to the nearest; the dilation widens by more than the rounding.
        out.s[i] = s as f32;
    }
}

/// Marks a located batch in the accumulator: its direction bit in each side's block, and its
/// `sin psi0` (its negative on side 1) in the block's azimuth-cell range.
fn mark(grid: &Grid, layout: &SphereLayout, acc: &mut Acc, located: &Located, n: usize) {
    let (words, per_side) = (layout.words(), grid.n_r * grid.n_z);
    for i in 0..n {
        let cell = located.cell[i];
        if cell == u32::MAX {
            continue;
        }
        // A unit vector's cell always meets the sphere (tested in `grid`); queries agree.
        let Some(index) = layout.dense_index(located.dense[i] as usize) else {
            continue;
        };
        let (word, mask) = (index / 64, 1u64 << (index % 64));
        let s = located.s[i];
        for side in 0..2 {
            if located.sides[i] & (1 << side) == 0 {
                continue;
            }
            let b = side * per_side + cell as usize;
            acc.bits[b * words + word] |= mask;
            let u = if side == 0 { s } else { -s };
            let j = b * AZIMUTH_CELLS + usize::from(located.azimuth[i]);
            acc.umin[j] = acc.umin[j].min(u);
            acc.umax[j] = acc.umax[j].max(u);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use basepos_kinematics::Robot;

    #[test]
    fn q5_intervals_keep_the_wrist_margin() {
        let m = Robot::irb5500();
        let iv = q5_intervals(&m);
        assert_eq!(iv.len(), 2);
        let deg = |v: f64| (v.to_degrees() * 1e6).round() / 1e6;
        assert_eq!([deg(iv[0][0]), deg(iv[0][1])], [-170.0, -10.0]);
        assert_eq!([deg(iv[1][0]), deg(iv[1][1])], [10.0, 170.0]);
    }

    #[test]
    fn decomposition_matches_forward_kinematics() {
        // Against the reference chain (basepos_kinematics::chain), over random joints.
        let model = Robot::irb5500();
        let l = model.links();
        let base = shoulder_frame(&model);
        let mut rng = basepos_kinematics::sample::SplitMix64(11);
        for _ in 0..500 {
            let mut r = || 8.0 * (rng.next_f64() - 0.5);
            let (q2, q3, q4, q5) = (r(), r(), r(), r());
            let q = Joints::new(0.0, q2, q3, q4, q5, 0.0);
            let f = model.flange_reference(&q);
            let phi_row = q2 + q3 + l[1].offset + l[2].offset;
            let rp = base.rotation.matrix() * rot_z(phi_row);
            let w = wrist_transform(&model, q4, q5);
            let t2 = l[2].fixed.translation.vector;
            let u = base.rotation.matrix() * rot_z(q2 + l[1].offset) * t2;
            let p = rp * w.translation.vector + base.translation.vector + u;
            assert!((p - f.translation.vector).norm() < 1e-9);
            let a = rp * w.rotation.matrix().column(2);
            assert!((a - f.rotation.matrix().column(2)).norm() < 1e-12);
        }
    }
}
