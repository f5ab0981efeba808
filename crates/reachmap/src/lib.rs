//! Reachability map of the robot (method section 8): built once per robot model, stored in a
//! file, memory-mapped, and queried "may this flange pose (F1) be reached within the limits and
//! the wrist margin?". It never rejects a reachable pose ([`build`](mod@build) says why), so pruning the
//! cone grid with it (as the planner's prefilter) leaves the feasible set and ranking unchanged.

mod acc;
pub mod build;
mod dilate;
pub mod file;
pub mod grid;

use std::f64::consts::{PI, TAU};
use std::path::Path;

use basepos_kinematics::sample::SplitMix64;
use basepos_kinematics::{Model, Pose};

pub use build::{BuildSettings, BuildStats, MapData, build};
pub use file::{MapFile, MapFileError, write_map};
use grid::{AZIMUTH_CELLS, Grid, SphereLayout, canonical, decode_offsets, direction_bound};

#[derive(Debug)]
enum Storage {
    Owned(MapData),
    File(MapFile),
}

/// A reachability map ready for queries, in memory or memory-mapped from a file.
#[derive(Debug)]
pub struct ReachMap {
    storage: Storage,
    grid: Grid,
    layout: SphereLayout,
    q1: [f64; 2],
    /// Per ring of r, how far (cube coordinates) from a query's direction the azimuth cells it
    /// reads reach: the nearest sample of a reachable pose may lie in a neighbouring block
    /// (within eps_p) and points within the direction bound of that block's ring (all cells
    /// near axis 1).
    ring_reach: Vec<f64>,
}

impl ReachMap {
    fn new(
        storage: Storage,
        grid: Grid,
        layout: SphereLayout,
        q1: [f64; 2],
        stats: BuildStats,
    ) -> ReachMap {
        let (eps_p, eps_a0) = (stats.eps_position_mm, stats.eps_direction);
        let kp = (eps_p / grid.cell_mm).ceil() as usize;
        let ring_reach = (0..grid.n_r)
            .map(|ir| {
                let r_lo = ir.saturating_sub(kp) as f64 * grid.cell_mm;
                direction_bound(r_lo, eps_p, eps_a0).map_or(4.0, |e| e.min(4.0))
            })
            .collect();
        ReachMap {
            storage,
            grid,
            layout,
            q1,
            ring_reach,
        }
    }

    /// A map from a fresh build.
    pub fn from_data(data: MapData) -> ReachMap {
        let (grid, q1, stats) = (data.grid, data.q1_limits, data.stats);
        ReachMap::new(
            Storage::Owned(data),
            grid,
            SphereLayout::new(&grid),
            q1,
            stats,
        )
    }

    /// Reads a map file for `model` (refused when built for another robot model), as
    /// [`MapFile::open`] reads it.
    pub fn open(path: &Path, model: &Model) -> Result<ReachMap, MapFileError> {
        Ok(ReachMap::of_file(MapFile::open(
            path,
            Some(model.kinematic_hash()),
        )?))
    }

    /// [`ReachMap::open`] with the file mapped into memory ([`MapFile::map`]).
    ///
    /// # Safety
    ///
    /// As for [`MapFile::map`]: no process changes the file in place while the map lives.
    pub unsafe fn map(path: &Path, model: &Model) -> Result<ReachMap, MapFileError> {
        // SAFETY: the caller's promise, passed on.
        let f = unsafe { MapFile::map(path, Some(model.kinematic_hash())) }?;
        Ok(ReachMap::of_file(f))
    }

    /// The map of a checked file.
    fn of_file(f: MapFile) -> ReachMap {
        let (grid, q1, stats, layout) = (f.grid, f.q1_limits(), f.stats(), f.layout().clone());
        ReachMap::new(Storage::File(f), grid, layout, q1, stats)
    }

    /// The cell layout.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Packed direction words and azimuth cells of block `b` (`None`: empty in the file).
    #[inline]
    fn block(&self, b: usize) -> Option<(&[u64], &[[u8; 2]])> {
        match &self.storage {
            Storage::Owned(d) => {
                let w = self.layout.words();
                Some((
                    &d.bits[b * w..(b + 1) * w],
                    &d.azimuth_cells[b * AZIMUTH_CELLS..(b + 1) * AZIMUTH_CELLS],
                ))
            }
            Storage::File(f) => f.block(b),
        }
    }

    fn azimuth(&self) -> &[[f32; 2]] {
        match &self.storage {
            Storage::Owned(d) => &d.azimuth,
            Storage::File(f) => f.azimuth(),
        }
    }

    /// `false` only when no admissible configuration reaches the flange pose (F1).
    pub fn allows(&self, flange: &Pose) -> bool {
        let p = flange.translation.vector;
        let a = flange.rotation.matrix().column(2).into_owned();
        let c = canonical(&p, &a);
        let Some((ir, iz)) = self.grid.position_cell(c.r_mm, c.z_mm) else {
            return false;
        };
        let (row, bit) = self.grid.direction_cell(&c.a_rel);
        // A unit vector always lands in a cell that meets the sphere (tested in `grid`).
        let Some(index) = self.layout.index(row, bit) else {
            return false;
        };
        let (word, shift) = (index / 64, index % 64);
        let az = self.azimuth();
        let eps = self.ring_reach[ir];
        let mut psi = None;
        (0..2).any(|side| {
            let b = self.grid.block(side, ir, iz);
            let Some((bits, cells)) = self.block(b) else {
                return false;
            };
            if bits[word] >> shift & 1 == 0 {
                return false;
            }
            // The hull of the cells' stored byte pairs (decoding is monotonic), decoded once.
            let mut hull = [u8::MAX, 0];
            Grid::azimuth_cells_near(&c.a_rel, eps, |cell| {
                let [lo, hi] = cells[cell];
                if lo <= hi {
                    hull = [hull[0].min(lo), hull[1].max(hi)];
                }
            });
            decode_offsets(az[b], hull).is_some_and(|hull| {
                let psi = *psi.get_or_insert_with(|| c.psi());
                self.azimuth_ok(hull, side, psi)
            })
        })
    }

    /// Whether some q1 within limits and some stored offset psi0 in `[lo, hi]` give azimuth
    /// `psi` (rad, in [-pi, pi]).
    #[inline]
    fn azimuth_ok(&self, (lo, hi): (f64, f64), side: usize, psi: f64) -> bool {
        // psi = q1 + psi0: the sum of the two intervals, on the circle.
        let width = (self.q1[1] - self.q1[0]) + (hi - lo);
        if width >= TAU {
            return true;
        }
        let centre = 0.5 * (self.q1[0] + self.q1[1] + lo + hi) + if side == 1 { PI } else { 0.0 };
        // psi - centre lies within a few turns: wrapped to [-pi, pi] without a call into libm.
        let mut d = psi - centre;
        while d > PI {
            d -= TAU;
        }
        while d < -PI {
            d += TAU;
        }
        d.abs() <= 0.5 * width + 1e-9
    }

    /// Build settings of this map.
    pub fn settings(&self) -> BuildSettings {
        match &self.storage {
            Storage::Owned(d) => d.settings,
            Storage::File(f) => f.settings(),
        }
    }

    /// Build statistics of this map.
    pub fn stats(&self) -> BuildStats {
        match &self.storage {
            Storage::Owned(d) => d.stats,
            Storage::File(f) => f.stats(),
        }
    }
}

/// Counts the flange poses of `samples` random admissible configurations (seeded `seed`) that
/// the map rejects: the measurement of "no false negatives".
pub fn count_misses(map: &ReachMap, model: &Model, samples: usize, seed: u64) -> usize {
    use rayon::prelude::*;
    let chunks = 64usize;
    (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut rng = SplitMix64(seed ^ (c as u64).wrapping_mul(0xa076_1d64_78bd_642f));
            let n = samples / chunks + usize::from(c < samples % chunks);
            (0..n)
                .filter(|_| !map.allows(&model.flange(&model.random_admissible(&mut rng))))
                .count()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use basepos_kinematics::Robot;
    use basepos_kinematics::pose::pose_from_xyz_ypr;

    fn coarse() -> BuildSettings {
        BuildSettings {
            cell_mm: 100.0,
            direction_cells: 12,
            arm_step_deg: 3.0,
            wrist_step_deg: 6.0,
        }
    }

    #[test]
    fn coarse_map_never_rejects_a_reachable_pose_and_rejects_far_ones() {
        let model = Robot::irb5500();
        let map = ReachMap::from_data(build(&model, &coarse(), &|_, _| {}).unwrap());
        assert_eq!(count_misses(&map, &model, 20_000, 99), 0);
        assert!(!map.allows(&pose_from_xyz_ypr([5000.0, 0.0, 0.0], [0.0, 0.0, 0.0])));
        // Behind the robot, beyond the q1 limits, reached only by leaning back or not at all.
        let behind = pose_from_xyz_ypr([-2500.0, 0.0, 400.0], [0.0, 1.57, 0.0]);
        let front = pose_from_xyz_ypr([2500.0, 0.0, 400.0], [0.0, 1.57, 0.0]);
        assert!(map.allows(&front));
        assert!(!map.allows(&behind));
    }

    fn coarse_map() -> &'static ReachMap {
        static MAP: std::sync::OnceLock<ReachMap> = std::sync::OnceLock::new();
        MAP.get_or_init(|| {
            ReachMap::from_data(build(&Robot::irb5500(), &coarse(), &|_, _| {}).unwrap())
        })
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// The map never rejects a pose that FK of an admissible configuration produced.
        #[test]
        fn never_rejects_an_admissible_pose(
            q1 in -1.815f64..1.815, q2 in -1.134f64..2.618, q3 in -1.221f64..1.221,
            q4 in -12.56f64..12.56, q5 in 0.1746f64..2.967, neg in proptest::bool::ANY, q6 in -12.56f64..12.56,
        ) {
            let model = Robot::irb5500();
            let q = basepos_kinematics::Joints::new(q1, q2, q3, q4, if neg { -q5 } else { q5 }, q6);
            proptest::prop_assume!(model.admissible(&q));
            proptest::prop_assert!(coarse_map().allows(&model.flange(&q)));
        }
    }

    #[test]
    fn file_round_trip_and_damage_is_refused() {
        let model = Robot::irb5500();
        let data = build(&model, &coarse(), &|_, _| {}).unwrap();
        let dir = std::env::temp_dir().join(format!("basepos-map-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.bpmap");
        write_map(&data, &path, basepos_outfile::Links::Follow).unwrap();
        let map = ReachMap::open(&path, &model).unwrap();
        // SAFETY: the test's own file, not changed while the map lives.
        let mapped = unsafe { ReachMap::map(&path, &model) }.unwrap();
        let mut rng = SplitMix64(5);
        let owned = ReachMap::from_data(data);
        for _ in 0..2000 {
            let q = model.random_admissible(&mut rng);
            let mut f = model.flange(&q);
            f.translation.vector.x += 300.0 * (rng.next_f64() - 0.5);
            assert_eq!(map.allows(&f), owned.allows(&f));
            assert_eq!(mapped.allows(&f), owned.allows(&f));
        }
        let bytes = std::fs::read(&path).unwrap();
        for at in [0, 9, 40, 200, bytes.len() / 2, bytes.len() - 1] {
            let mut b = bytes.clone();
            b[at] ^= 0x10;
            let p = dir.join(format!("flip{at}.bpmap"));
            std::fs::write(&p, &b).unwrap();
            assert!(ReachMap::open(&p, &model).is_err(), "flip at {at}");
        }
        let p = dir.join("short.bpmap");
        std::fs::write(&p, &bytes[..bytes.len() - 8]).unwrap();
        assert!(
            ReachMap::open(&p, &model)
                .unwrap_err()
                .to_string()
                .contains("truncated")
        );
        let other = model.with_tool(Pose::identity());
        assert!(
            ReachMap::open(&path, &other).is_ok(),
            "the tool does not change the map"
        );
        let text = basepos_kinematics::IRB5500_TOML
            .replace("q1 = [-104.0, 104.0]", "q1 = [-100.0, 100.0]");
        let narrower = Robot::from_toml(&text).unwrap();
        assert!(
            ReachMap::open(&path, &narrower)
                .unwrap_err()
                .to_string()
                .contains("another robot")
        );
        assert!(
            ReachMap::open(&dir, &model)
                .unwrap_err()
                .to_string()
                .contains("directory")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
