//! Covering a surface too large for one base with the fewest stations (our addition to the
//! method; docs/method.md section 11).
//!
//! * A **path** is cut into patches by guillotine cuts in the segment's own frame (u along the
//!   passes, v across): a region that one base can paint is a patch; otherwise each axis is
//!   tried (at the top two levels; below, the region's longer axis) with its largest feasible
//!   prefix from either end, found by bisection over the poses' coordinates, or a cut at the
//!   median when no prefix is feasible; the option with the fewest patches wins, then the one
//!   whose smallest patch is largest. A patch's path is the
//!   original path clipped to its region: the original order, each pass piece in its direction,
//!   the pieces joined as strokes. Feasibility is the segment check's (map first, IK to confirm).
//! * A **target set** is covered by set cover over a pool of candidate bases (the cone grids
//!   around up to 16 targets spread by farthest-point sampling): the sets come from the map,
//!   then each chosen base is confirmed with IK (lazy greedy: a base's map set bounds its exact
//!   set), and small instances are solved exactly by branch and bound over the exact sets.
//! * A **lower bound** on the count: poses that no base of the pool reaches together (by the
//!   map, which never rejects a reachable pose), taken pairwise, form a clique whose size bounds
//!   the count of stations drawn from that pool.
//! * The stations are visited in the order with the least platform travel: exact (Held-Karp)
//!   for up to 12 stations, nearest neighbour and 2-opt beyond.

use std::collections::HashMap;
use std::time::Instant;

use basepos_kinematics::{Data, Model};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::check::first_feasible;
use crate::cone::{Candidate, ConeGrid};
use crate::path::SurfacePoint;
use crate::plan::{PlanSettings, Prefilter, RejectionHint, Segment, plan, prefilter_rejection};
use crate::track::{Order, admissible_target};

/// One station: a base and the poses it paints.
#[derive(Debug, Clone, PartialEq)]
pub struct Station {
    /// The poses it paints, 0-based indices into the input, in input order.
    pub poses: Vec<usize>,
    /// Its points as a path of their own (clipped, strokes renumbered), what `plan` reads.
    pub points: Vec<SurfacePoint>,
    /// The base: the best of the patch's own plan (paths) or the chosen pool base (targets).
    pub base: Candidate,
    /// Its xi* in that plan; NaN for a target-set station whose own plan finds no base (its
    /// base is then the pool base that reaches its targets).
    pub xi_star: f64,
}

/// The answer of `cover`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cover {
    /// Stations in visiting order.
    pub stations: Vec<Station>,
    /// Poses no station paints (reachable from no candidate of their own grid).
    pub uncovered: Vec<usize>,
    /// A lower bound on the number of stations (over the pool of candidate bases).
    pub lower_bound: usize,
    /// Platform travel through the stations in order, mm.
    pub travel_mm: f64,
    /// Wall time, milliseconds.
    pub timing_ms: f64,
}

/// Settings of `cover` beyond the plan's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverSettings {
    /// Poses within this distance of a cut (mm, in the segment's plane) belong to both sides.
    pub overlap_mm: f64,
}

/// The poses `indices` of `points` as a path of their own: input order kept, a new stroke
/// wherever the input skips poses or changes stroke.
pub fn clip(points: &[SurfacePoint], indices: &[usize]) -> Vec<SurfacePoint> {
    let mut out: Vec<SurfacePoint> = Vec::with_capacity(indices.len());
    let mut stroke = 0;
    for (k, &i) in indices.iter().enumerate() {
        if k > 0 {
            let j = indices[k - 1];
            if i != j + 1 || points[i].stroke != points[j].stroke {
                stroke += 1;
            }
        }
        out.push(SurfacePoint {
            stroke,
            ..points[i]
        });
    }
    out
}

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
    model: &'a Model,
    points: &'a [SurfacePoint],
    uv: Vec<[f64; 2]>,
    settings: &'a PlanSettings,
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

/// Lower bound on the stations: a greedy clique of poses that pairwise share no base of
/// `pool` by `prefilter` (certain: it never rejects a reachable pose), over up to 48 poses
/// spread by farthest-point sampling, and at least 2 when no pool base is allowed at every
/// pose. Without a prefilter, 1.
fn pool_lower_bound(
    segment: &Segment,
    pool: &[Candidate],
    prefilter: Option<&dyn Prefilter>,
) -> usize {
    let Some(f) = prefilter else {
        return 1;
    };
    let aims = &segment.aims;
    let n = aims.len();
    // Farthest-point samples of the flange targets' positions (base at the origin).
    let at = |i: usize| aims.flange.at(i, &Vector3::zeros()).translation.vector;
    let mut samples = vec![0usize];
    let mut dist: Vec<f64> = (0..n).map(|i| (at(i) - at(0)).norm()).collect();
    while samples.len() < 48.min(n) {
        let (far, d) = dist
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("poses");
        if *d <= 0.0 {
            break;
        }
        samples.push(far);
        for (i, d) in dist.iter_mut().enumerate() {
            *d = d.min((at(i) - at(far)).norm());
        }
    }
    // The pool bases each sample allows, as bit sets.
    let words = pool.len().div_ceil(64);
    let sets: Vec<Vec<u64>> = samples
        .par_iter()
        .map(|&i| {
            let mut bits = vec![0u64; words];
            for (k, c) in pool.iter().enumerate() {
                if !aims.rejected(f, i, &c.position_mm) {
                    bits[k / 64] |= 1 << (k % 64);
                }
            }
            bits
        })
        .collect();
    let disjoint = |a: &[u64], b: &[u64]| a.iter().zip(b).all(|(x, y)| x & y == 0);
    // Greedy clique, most conflicted sample first.
    let degree: Vec<usize> = (0..sets.len())
        .map(|a| {
            (0..sets.len())
                .filter(|&b| b != a && disjoint(&sets[a], &sets[b]))
                .count()
        })
        .collect();
    let mut order: Vec<usize> = (0..sets.len()).collect();
    order.sort_by(|&a, &b| degree[b].cmp(&degree[a]).then(a.cmp(&b)));
    let mut clique: Vec<usize> = Vec::new();
    for a in order {
        if clique.iter().all(|&b| disjoint(&sets[a], &sets[b])) {
            clique.push(a);
        }
    }
    // No pool base allowed at every pose: one station cannot do.
    let one_can = pool.par_iter().any(|c| {
        prefilter_rejection(f, aims, &c.position_mm, &mut RejectionHint::default()).is_none()
    });
    clique.len().max(if one_can { 1 } else { 2 })
}

/// The shortest open route through `points` (any start): its order and length.
pub fn route(points: &[Vector3<f64>]) -> (Vec<usize>, f64) {
    let n = points.len();
    let d = |a: usize, b: usize| (points[a] - points[b]).norm();
    let length = |order: &[usize]| order.windows(2).map(|w| d(w[0], w[1])).sum::<f64>();
    if n <= 1 {
        return ((0..n).collect(), 0.0);
    }
    if n <= 12 {
        // Held-Karp over subsets: cost[set][last] of the shortest path visiting `set`.
        let full = 1usize << n;
        let mut cost = vec![f64::INFINITY; full * n];
        let mut from = vec![usize::MAX; full * n];
        for s in 0..n {
            cost[(1 << s) * n + s] = 0.0;
        }
        for set in 1..full {
            for last in 0..n {
                let c = cost[set * n + last];
                if set & (1 << last) == 0 || !c.is_finite() {
                    continue;
                }
                for next in 0..n {
                    if set & (1 << next) != 0 {
                        continue;
                    }
                    let (ns, nc) = (set | (1 << next), c + d(last, next));
                    if nc < cost[ns * n + next] {
                        cost[ns * n + next] = nc;
                        from[ns * n + next] = last;
                    }
                }
            }
        }
        let all = full - 1;
        let mut last = (0..n)
            .min_by(|&a, &b| cost[all * n + a].total_cmp(&cost[all * n + b]))
            .expect("stations");
        let mut order = vec![last];
        let mut set = all;
        while from[set * n + last] != usize::MAX {
            let prev = from[set * n + last];
            set &= !(1 << last);
            last = prev;
            order.push(last);
        }
        order.reverse();
        let l = length(&order);
        return (order, l);
    }
    // Nearest neighbour from every start, then 2-opt.
    let mut best: Option<(Vec<usize>, f64)> = None;
    for start in 0..n {
        let mut order = vec![start];
        let mut left: Vec<usize> = (0..n).filter(|&i| i != start).collect();
        while !left.is_empty() {
            let last = *order.last().expect("non-empty");
            let (k, _) = left
                .iter()
                .enumerate()
                .min_by(|a, b| d(last, *a.1).total_cmp(&d(last, *b.1)))
                .expect("left");
            order.push(left.swap_remove(k));
        }
        let mut improved = true;
        while improved {
            improved = false;
            for i in 0..n - 1 {
                for j in i + 2..n {
                    let before = d(order[i], order[i + 1])
                        + if j + 1 < n {
                            d(order[j], order[j + 1])
                        } else {
                            0.0
                        };
                    let after = d(order[i], order[j])
                        + if j + 1 < n {
                            d(order[i + 1], order[j + 1])
                        } else {
                            0.0
                        };
                    if after < before - 1e-9 {
                        order[i + 1..=j].reverse();
                        improved = true;
                    }
                }
            }
        }
        let l = length(&order);
        if best.as_ref().is_none_or(|b| l < b.1) {
            best = Some((order, l));
        }
    }
    best.expect("a route")
}

/// Covers `points` with the fewest stations found (see the module).
pub fn cover(
    model: &Model,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    cover: &CoverSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Cover {
    let t0 = Instant::now();
    let segment = Segment::new(model, points, settings);
    let (stations, uncovered, pool) = match settings.track.order {
        Order::Path => cover_path(model, points, &segment, settings, cover, prefilter),
        Order::Targets => cover_targets(model, points, &segment, settings, prefilter),
    };
    let lower_bound = pool_lower_bound(&segment, &pool, prefilter).min(stations.len().max(1));
    let (order, travel_mm) = route(
        &stations
            .iter()
            .map(|s| s.base.position_mm)
            .collect::<Vec<_>>(),
    );
    let ordered: Vec<Station> = order.iter().map(|&i| stations[i].clone()).collect();
    Cover {
        stations: ordered,
        uncovered,
        lower_bound,
        travel_mm,
        timing_ms: t0.elapsed().as_secs_f64() * 1e3,
    }
}

type Found = (Vec<Station>, Vec<usize>, Vec<Candidate>);

/// Target sets up to this size are also covered exactly (branch and bound over whole sets).
const EXACT_COVER_TARGETS: usize = 64;

/// Pool bases whose exact sets the greedy evaluates at once (in parallel).
const GREEDY_BATCH: usize = 16;

fn cover_path(
    model: &Model,
    points: &[SurfacePoint],
    segment: &Segment,
    settings: &PlanSettings,
    cover: &CoverSettings,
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
    let mut search = PatchSearch {
        model,
        points,
        uv,
        settings,
        prefilter,
        overlap: cover.overlap_mm.max(0.0),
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
        let p = plan(model, &clipped, settings, prefilter);
        pool.extend(p.grid.candidates.iter().copied());
        match p.best() {
            Some(b) => stations.push(Station {
                poses,
                points: clipped,
                base: b.candidate,
                xi_star: b.xi_star.expect("ranked"),
            }),
            None => uncovered.extend(search.owned(&r)),
        }
    }
    uncovered.sort_unstable();
    uncovered.dedup();
    (stations, uncovered, pool)
}

/// Up to `k` targets spread by farthest-point sampling of position (mm) and normal (x 1000).
fn spread(points: &[SurfacePoint], k: usize) -> Vec<usize> {
    let key = |p: &SurfacePoint| {
        let n = p.frame.rotation * Vector3::z();
        (p.frame.translation.vector, n * 1000.0)
    };
    let d = |a: &SurfacePoint, b: &SurfacePoint| {
        let ((pa, na), (pb, nb)) = (key(a), key(b));
        ((pa - pb).norm_squared() + (na - nb).norm_squared()).sqrt()
    };
    let mut chosen = vec![0];
    let mut dist: Vec<f64> = points.iter().map(|p| d(p, &points[0])).collect();
    while chosen.len() < k.min(points.len()) {
        let (far, dd) = dist
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("points");
        if *dd <= 0.0 {
            break;
        }
        chosen.push(far);
        for (i, p) in points.iter().enumerate() {
            dist[i] = dist[i].min(d(p, &points[far]));
        }
    }
    chosen
}

fn cover_targets(
    model: &Model,
    points: &[SurfacePoint],
    segment: &Segment,
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Found {
    let n = points.len();
    let aims = &segment.aims;
    // The pool: the cone grids around spread targets, on the platform.
    let mut pool: Vec<Candidate> = Vec::new();
    for s in spread(points, 16) {
        let one = [points[s]];
        pool.extend(
            ConeGrid::new(&one, settings.standoff_mm, settings.grid)
                .candidates
                .into_iter()
                .filter(|c| settings.on_platform(&c.position_mm)),
        );
    }
    let words = n.div_ceil(64);
    let bits = |set: &[usize]| {
        let mut b = vec![0u64; words];
        for &i in set {
            b[i / 64] |= 1 << (i % 64);
        }
        b
    };
    let count = |b: &[u64]| b.iter().map(|w| w.count_ones() as usize).sum::<usize>();
    // Map sets (upper bounds of the exact sets).
    let map_sets: Vec<Vec<u64>> = pool
        .par_iter()
        .map(|c| {
            let allowed: Vec<usize> = (0..n)
                .filter(|&i| prefilter.is_none_or(|f| !aims.rejected(f, i, &c.position_mm)))
                .collect();
            bits(&allowed)
        })
        .collect();
    // The exact set of a pool base over the targets in `within`: those with an admissible
    // solution from it. Small instances take whole sets (for the exact search); large ones only
    // the uncovered targets, which is all the greedy's gains ever need (they only shrink).
    let small = n <= EXACT_COVER_TARGETS;
    let exact = |k: usize, within: &[u64]| -> Vec<u64> {
        let mut data = Data::default();
        let c = &pool[k];
        let reached: Vec<usize> = (0..n)
            .filter(|&i| (map_sets[k][i / 64] & within[i / 64]) >> (i % 64) & 1 == 1)
            .filter(|&i| {
                aims.solutions(model, i, &c.position_mm, &mut data)
                    .iter()
                    .any(|s| admissible_target(model, &s.joints))
            })
            .collect();
        bits(&reached)
    };
    let all = {
        let mut u = vec![u64::MAX; words];
        if !n.is_multiple_of(64) {
            u[words - 1] = (1u64 << (n % 64)) - 1;
        }
        u
    };
    // Lazy greedy on exact gains, with the map sets as upper bounds, evaluated in parallel
    // batches of the best bounds.
    let mut uncovered = all.clone();
    let gain = |set: &[u64], unc: &[u64]| {
        set.iter()
            .zip(unc)
            .map(|(a, b)| (a & b).count_ones() as usize)
            .sum::<usize>()
    };
    let mut bound: Vec<usize> = map_sets.iter().map(|s| count(s)).collect();
    let mut exact_sets: HashMap<usize, Vec<u64>> = HashMap::new();
    let mut chosen: Vec<usize> = Vec::new();
    while count(&uncovered) > 0 {
        let mut order: Vec<usize> = (0..pool.len()).filter(|&k| bound[k] > 0).collect();
        order.sort_by(|&a, &b| bound[b].cmp(&bound[a]).then(a.cmp(&b)));
        let mut pick: Option<(usize, usize)> = None;
        for batch in order.chunks(GREEDY_BATCH) {
            if pick.is_some_and(|(_, g)| g >= bound[batch[0]]) {
                break;
            }
            let within = if small { &all } else { &uncovered };
            let fresh: Vec<(usize, Vec<u64>)> = batch
                .par_iter()
                .filter(|k| !exact_sets.contains_key(k))
                .map(|&k| (k, exact(k, within)))
                .collect();
            exact_sets.extend(fresh);
            for &k in batch {
                let g = gain(&exact_sets[&k], &uncovered);
                bound[k] = g;
                if pick.is_none_or(|(_, best)| g > best || g == best && k < pick.expect("some").0) {
                    pick = Some((k, g));
                }
            }
        }
        match pick {
            Some((k, g)) if g > 0 => {
                for (u, s) in uncovered.iter_mut().zip(&exact_sets[&k]) {
                    *u &= !s;
                }
                chosen.push(k);
            }
            _ => break,
        }
    }
    // Small instances: branch and bound over the exact sets found, for a smaller count.
    if chosen.len() > 1 && small {
        let sets: Vec<(usize, Vec<u64>)> = exact_sets
            .iter()
            .filter(|(_, s)| count(s) > 0)
            .map(|(k, s)| (*k, s.clone()))
            .collect();
        let mut target = vec![0u64; words];
        for (_, s) in &sets {
            for (a, b) in target.iter_mut().zip(s) {
                *a |= b;
            }
        }
        let mut best = chosen.clone();
        let mut nodes = 0usize;
        branch(
            &sets,
            &target,
            &vec![0u64; words],
            &mut Vec::new(),
            &mut best,
            &mut nodes,
        );
        if best.len() < chosen.len() {
            chosen = best;
        }
    }
    chosen.sort_unstable();
    // Each target goes to the first chosen base that reaches it.
    let mut owner = vec![usize::MAX; n];
    for (s, &k) in chosen.iter().enumerate() {
        let set = &exact_sets[&k];
        for (i, o) in owner.iter_mut().enumerate() {
            if *o == usize::MAX && set[i / 64] >> (i % 64) & 1 == 1 {
                *o = s;
            }
        }
    }
    // Each station's base: the best of its own plan, so that `basepos plan` on the station's
    // targets answers the same; the pool base (without xi*) where that plan finds none.
    let mut stations = Vec::new();
    for (s, &k) in chosen.iter().enumerate() {
        let poses: Vec<usize> = (0..n).filter(|&i| owner[i] == s).collect();
        let clipped = clip(points, &poses);
        let own = plan(model, &clipped, settings, prefilter);
        let (base, xi_star) = own.best().map_or((pool[k], f64::NAN), |b| {
            (b.candidate, b.xi_star.expect("ranked"))
        });
        stations.push(Station {
            poses,
            points: clipped,
            base,
            xi_star,
        });
    }
    let uncovered: Vec<usize> = (0..n).filter(|&i| owner[i] == usize::MAX).collect();
    (stations, uncovered, pool)
}

/// Exact set cover by branch and bound: the fewest of `sets` whose union is `target`, better
/// than `best`; branches on the uncovered element with the fewest covering sets. Stops after
/// 200,000 nodes (then `best` is the best found).
fn branch(
    sets: &[(usize, Vec<u64>)],
    target: &[u64],
    covered: &[u64],
    taken: &mut Vec<usize>,
    best: &mut Vec<usize>,
    nodes: &mut usize,
) {
    *nodes += 1;
    if *nodes > 200_000 || taken.len() + 1 >= best.len() && !is_covered(covered, target) {
        return;
    }
    if is_covered(covered, target) {
        if taken.len() < best.len() {
            *best = taken.clone();
        }
        return;
    }
    // The uncovered element with the fewest sets.
    let mut pick: Option<(usize, usize)> = None;
    for (w, (t, c)) in target.iter().zip(covered).enumerate() {
        let mut free = t & !c;
        while free != 0 {
            let b = free.trailing_zeros() as usize;
            free &= free - 1;
            let e = w * 64 + b;
            let k = sets.iter().filter(|(_, s)| s[w] >> b & 1 == 1).count();
            if pick.is_none_or(|(_, best_k)| k < best_k) {
                pick = Some((e, k));
            }
        }
    }
    let Some((e, _)) = pick else {
        return;
    };
    let (w, b) = (e / 64, e % 64);
    let mut options: Vec<&(usize, Vec<u64>)> =
        sets.iter().filter(|(_, s)| s[w] >> b & 1 == 1).collect();
    options.sort_by_key(|(_, s)| {
        std::cmp::Reverse(
            s.iter()
                .zip(covered)
                .map(|(x, c)| (x & !c).count_ones())
                .sum::<u32>(),
        )
    });
    for (k, s) in options {
        let next: Vec<u64> = covered.iter().zip(s).map(|(a, b)| a | b).collect();
        taken.push(*k);
        branch(sets, target, &next, taken, best, nodes);
        taken.pop();
    }
}

fn is_covered(covered: &[u64], target: &[u64]) -> bool {
    covered.iter().zip(target).all(|(c, t)| t & !c == 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn route_is_exact_for_few_stations_and_good_beyond() {
        let pts: Vec<Vector3<f64>> = [0.0, 3.0, 1.0, 2.0]
            .iter()
            .map(|&x| Vector3::new(x * 1000.0, 0.0, 0.0))
            .collect();
        let (order, len) = route(&pts);
        assert!((len - 3000.0).abs() < 1e-9);
        assert!(order == [0, 2, 3, 1] || order == [1, 3, 2, 0]);
        let line: Vec<Vector3<f64>> = (0..20)
            .map(|i| Vector3::new(((i * 7) % 20) as f64 * 100.0, 0.0, 0.0))
            .collect();
        let (_, len) = route(&line);
        assert!((len - 1900.0).abs() < 1e-6, "{len}");
    }

    #[test]
    fn clipping_keeps_order_and_makes_strokes_of_pieces() {
        let p = |stroke| SurfacePoint {
            frame: basepos_kinematics::Pose::identity(),
            line: 0,
            stroke,
        };
        let points = [p(0), p(0), p(0), p(1), p(1), p(1)];
        let c = clip(&points, &[0, 1, 3, 4, 5]);
        assert_eq!(
            c.iter().map(|s| s.stroke).collect::<Vec<_>>(),
            [0, 0, 1, 1, 1]
        );
        let c = clip(&points, &[0, 2, 3]);
        assert_eq!(c.iter().map(|s| s.stroke).collect::<Vec<_>>(), [0, 1, 2]);
    }

    #[test]
    fn exact_cover_beats_greedy() {
        // Greedy takes the big middle set first and needs three; two suffice.
        let mk = |e: &[usize]| {
            let mut b = vec![0u64; 1];
            for &i in e {
                b[0] |= 1 << i;
            }
            b
        };
        let sets = vec![
            (0, mk(&[0, 1, 2, 3])),
            (1, mk(&[2, 3, 4, 5, 6])),
            (2, mk(&[4, 5, 6, 7])),
            (3, mk(&[0, 1, 7])),
        ];
        let target = mk(&[0, 1, 2, 3, 4, 5, 6, 7]);
        let mut best = vec![1, 0, 2];
        let mut nodes = 0;
        branch(&sets, &target, &[0], &mut Vec::new(), &mut best, &mut nodes);
        assert_eq!(best.len(), 2);
    }
}
