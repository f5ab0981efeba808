//! A path's patches: guillotine cuts in the segment's own frame (u along the passes, v
//! across), each patch painted from one base (docs/method.md section 11).

use std::collections::HashMap;

use basepos_kinematics::Robot;
use nalgebra::Vector3;

use super::station::{Found, Station, clip};
use crate::check::first_feasible;
use crate::cone::{Candidate, ConeGrid};
use crate::path::SurfacePoint;
use crate::plan::{PlanSettings, Prefilter, SearchSpace, plan};

/// The segment's own frame: coordinates (u, v) of every pose, u along the passes (the mean
/// travel within strokes, or the points' longest spread), v across, in the plane of the normal
/// at P'_c.
pub fn plane_coordinates(points: &[SurfacePoint], grid: &ConeGrid) -> Vec<[f64; 2]> {
    let n = grid.normal;
    let flat = |d: Vector3<f64>| d - n * d.dot(&n);
    let mut travel = Vector3::zeros();
    for w in points.windows(2) {
        if w[0].stroke == w[1].stroke {
            let d = flat(w[1].frame.translation.vector - w[0].frame.translation.vector);
            // Passes run both ways: fold each step onto one half-space.
            travel += if travel.dot(&d) < 0.0 { -d } else { d };
        }
    }
    let u = if travel.norm() > 1e-9 {
        travel.normalize()
    } else {
        longest_spread(points, &n)
    };
    let v = n.cross(&u);
    points
        .iter()
        .map(|p| {
            let d = p.frame.translation.vector;
            [d.dot(&u), d.dot(&v)]
        })
        .collect()
}

/// The direction in the plane normal to `n` along which the points spread most.
fn longest_spread(points: &[SurfacePoint], n: &Vector3<f64>) -> Vector3<f64> {
    let e1 = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = (e1 - n * e1.dot(n)).normalize();
    let e2 = n.cross(&e1);
    let c: Vector3<f64> = points
        .iter()
        .map(|p| p.frame.translation.vector)
        .sum::<Vector3<f64>>()
        / points.len() as f64;
    let (mut a, mut b, mut ab) = (0.0, 0.0, 0.0);
    for p in points {
        let d = p.frame.translation.vector - c;
        let (x, y) = (d.dot(&e1), d.dot(&e2));
        a += x * x;
        b += y * y;
        ab += x * y;
    }
    let angle = 0.5 * (2.0 * ab).atan2(a - b);
    e1 * angle.cos() + e2 * angle.sin()
}

/// A rectangle of the segment's plane.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Region {
    lo: [f64; 2],
    hi: [f64; 2],
}

/// The search for the fewest guillotine patches, with its memo of regions and verdicts.
struct PatchSearch<'a> {
    model: &'a Robot,
    points: &'a [SurfacePoint],
    uv: Vec<[f64; 2]>,
    settings: &'a PlanSettings,
    progress: &'a crate::progress::ProgressHook,
    prefilter: Option<&'a dyn Prefilter>,
    overlap: f64,
    verdicts: HashMap<Vec<usize>, bool>,
    /// Patches found per region and depth class (the top two levels try more cuts): without
    /// it the search for both ends at every level is exponential in the patch count.
    found: HashMap<([u64; 4], bool), Vec<Region>>,
}

impl PatchSearch<'_> {
    /// The poses of `r` (with the overlap around it), in input order.
    fn poses(&self, r: &Region) -> Vec<usize> {
        let o = self.overlap;
        (0..self.points.len())
            .filter(|&i| {
                let p = self.uv[i];
                (0..2).all(|a| p[a] >= r.lo[a] - o && p[a] <= r.hi[a] + o)
            })
            .collect()
    }

    /// The poses of `r` without the overlap: the ones the region owns.
    fn owned(&self, r: &Region) -> Vec<usize> {
        (0..self.points.len())
            .filter(|&i| (0..2).all(|a| self.uv[i][a] >= r.lo[a] && self.uv[i][a] <= r.hi[a]))
            .collect()
    }

    fn feasible(&mut self, poses: &[usize]) -> bool {
        if poses.is_empty() {
            return true;
        }
        if let Some(&v) = self.verdicts.get(poses) {
            return v;
        }
        let clipped = clip(self.points, poses);
        let v = first_feasible(self.model, &clipped, self.settings, self.prefilter).is_some();
        self.progress.advance(1);
        self.verdicts.insert(poses.to_vec(), v);
        v
    }

    /// The fewest patches of `r` found, as regions; `depth` counts the cuts above it.
    fn patches(&mut self, r: Region, depth: usize) -> Vec<Region> {
        let key = (
            [r.lo[0], r.lo[1], r.hi[0], r.hi[1]].map(f64::to_bits),
            depth < 2,
        );
        if let Some(found) = self.found.get(&key) {
            return found.clone();
        }
        let found = self.search_patches(r, depth);
        self.found.insert(key, found.clone());
        found
    }

    fn search_patches(&mut self, r: Region, depth: usize) -> Vec<Region> {
        let owned = self.owned(&r);
        if owned.is_empty() {
            return Vec::new();
        }
        let poses = self.poses(&r);
        if self.feasible(&poses) {
            return vec![r];
        }
        let coords = |a: usize| {
            let mut c: Vec<f64> = owned.iter().map(|&i| self.uv[i][a]).collect();
            c.sort_by(f64::total_cmp);
            c.dedup();
            c
        };
        let (cu, cv) = (coords(0), coords(1));
        let longer = if r.hi[0] - r.lo[0] >= r.hi[1] - r.lo[1] {
            0
        } else {
            1
        };
        let axes: Vec<usize> = if depth < 2 { vec![0, 1] } else { vec![longer] };
        let mut best: Option<Vec<Region>> = None;
        for a in axes {
            let c = if a == 0 { &cu } else { &cv };
            if c.len() < 2 {
                continue;
            }
            let cut = |x: f64| {
                let mut low = r;
                low.hi[a] = x;
                let mut high = r;
                high.lo[a] = x + (1e-9_f64).max(x.abs() * 1e-12);
                (low, high)
            };
            // The largest feasible prefix from the low side [lo, c[k]] or from the high side
            // [c[k], hi] (bisection; the one-coordinate end is tried first).
            for from_high in [false, true] {
                let m = c.len() - 1;
                let part = |s: &mut Self, k: usize| {
                    let (low, high) = if from_high {
                        cut(c[m - k - 1])
                    } else {
                        cut(c[k])
                    };
                    let p = s.poses(if from_high { &high } else { &low });
                    s.feasible(&p)
                };
                let option = if part(self, 0) {
                    let (mut ok, mut bad) = (0, m);
                    while bad - ok > 1 {
                        let mid = ok + (bad - ok) / 2;
                        if part(self, mid) { ok = mid } else { bad = mid }
                    }
                    let (low, high) = if from_high {
                        cut(c[m - ok - 1])
                    } else {
                        cut(c[ok])
                    };
                    let (done, rest) = if from_high { (high, low) } else { (low, high) };
                    let mut out = vec![done];
                    out.extend(self.patches(rest, depth + 1));
                    out
                } else if !from_high {
                    let (low, high) = cut(c[(c.len() - 1) / 2]);
                    let mut out = self.patches(low, depth + 1);
                    out.extend(self.patches(high, depth + 1));
                    out
                } else {
                    // The median cut does not depend on the side.
                    continue;
                };
                // Fewer patches, then the larger smallest patch (no needless slivers).
                let smallest =
                    |o: &[Region]| o.iter().map(|r| self.owned(r).len()).min().unwrap_or(0);
                let better = best.as_ref().is_none_or(|b| {
                    option.len() < b.len()
                        || option.len() == b.len() && smallest(&option) > smallest(b)
                });
                if better {
                    best = Some(option);
                }
            }
        }
        // A region with one coordinate only on each axis that is still infeasible is one pose
        // column no cut can split: it is left as one (infeasible) patch.
        best.unwrap_or_else(|| vec![r])
    }
}

pub(super) fn cover_path(
    model: &Robot,
    points: &[SurfacePoint],
    segment: &SearchSpace,
    settings: &PlanSettings,
    overlap_mm: f64,
    prefilter: Option<&dyn Prefilter>,
) -> Found {
    let uv = plane_coordinates(points, &segment.grid);
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in &uv {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    // The inner checks and plans are quiet; this search says how far it is, one step each.
    let quiet = settings.quietly();
    settings.progress.begin("cover: patches checked", 0);
    let mut search = PatchSearch {
        model,
        points,
        uv,
        settings: &quiet,
        progress: &settings.progress,
        prefilter,
        overlap: overlap_mm.max(0.0),
        verdicts: HashMap::new(),
        found: HashMap::new(),
    };
    let regions = search.patches(Region { lo, hi }, 0);
    let mut stations = Vec::new();
    let mut uncovered = Vec::new();
    let mut pool: Vec<Candidate> = segment.grid.candidates.clone();
    for r in regions {
        let poses = search.poses(&r);
        let clipped = clip(points, &poses);
        let p = plan(model, &clipped, &quiet, prefilter);
        settings.progress.advance(1);
        pool.extend(p.grid.candidates.iter().copied());
        match Station::planned(poses, clipped, p) {
            Some(station) => stations.push(station),
            None => uncovered.extend(search.owned(&r)),
        }
    }
    uncovered.sort_unstable();
    uncovered.dedup();
    (stations, uncovered, pool)
}
