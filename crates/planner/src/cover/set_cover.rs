//! A target set's stations: set cover over a pool of candidate bases, map sets first and IK to
//! confirm (lazy greedy), and exact branch and bound for small instances.

use std::collections::HashMap;

use basepos_kinematics::{Data, Joints, Robot};
use nalgebra::Vector3;
use rayon::prelude::*;

use super::exact::branch;
use super::station::{Found, Station, clip, farthest_points};
use crate::cone::{Candidate, ConeGrid};
use crate::path::SurfacePoint;
use crate::plan::{PlanSettings, Prefilter, SearchSpace, evaluate_base, plan};
use crate::track::admissible_target;

/// Target sets up to this size are also covered exactly (branch and bound over whole sets).
const EXACT_COVER_TARGETS: usize = 64;

/// Beyond this many targets, the map is asked for this many spread ones to order the pool's
/// bases (the greedy's bounds are then estimates), and for the rest only during confirmation.
const SAMPLED_BOUNDS_ABOVE: usize = 256;

/// Pool bases with the best map bounds that a greedy round screens by IK on a sample of the
/// targets (four times as many in the first round, whose pick takes the most of the cover):
/// the map's bounds are loose (often by a quarter), so they only choose whom to screen.
const SCREEN_BASES: usize = 512;

/// Targets in a screening sample: the screened bases' shares of it estimate their gains.
const SCREEN_TARGETS: usize = EXACT_COVER_TARGETS;

/// Screened bases with the best estimates whose exact sets a greedy round finds, to take the
/// best exact gain among them. Each pick's targets are confirmed by IK.
const CONFIRM_BASES: usize = 16;

/// Bases screened at once (in parallel) before the screening checks whether it may stop.
const SCREEN_CHUNK: usize = 64;

/// Up to `k` targets spread by farthest-point sampling of position (mm) and normal (x 1000).
fn spread(points: &[SurfacePoint], k: usize) -> Vec<usize> {
    spread_among(points, &(0..points.len()).collect::<Vec<_>>(), k)
}

/// Up to `k` of the targets `members` spread as by [`spread`].
fn spread_among(points: &[SurfacePoint], members: &[usize], k: usize) -> Vec<usize> {
    let key = |i: usize| {
        let p = &points[members[i]];
        let n = p.frame.rotation * Vector3::z();
        (p.frame.translation.vector, n * 1000.0)
    };
    let d = |a: usize, b: usize| {
        let ((pa, na), (pb, nb)) = (key(a), key(b));
        ((pa - pb).norm_squared() + (na - nb).norm_squared()).sqrt()
    };
    farthest_points(members.len(), k, d)
        .into_iter()
        .map(|i| members[i])
        .collect()
}

/// A set of targets as bits, one word per 64 targets.
type Bits = Vec<u64>;

/// The bits of the targets in `set`, for `n` targets.
fn bits(n: usize, set: &[usize]) -> Bits {
    let mut b = vec![0u64; n.div_ceil(64)];
    for &i in set {
        b[i / 64] |= 1 << (i % 64);
    }
    b
}

fn count(b: &[u64]) -> usize {
    b.iter().map(|w| w.count_ones() as usize).sum()
}

/// How many targets of `set` are in `uncovered`.
fn gain(set: &[u64], uncovered: &[u64]) -> usize {
    set.iter()
        .zip(uncovered)
        .map(|(a, b)| (a & b).count_ones() as usize)
        .sum()
}

fn has(b: &[u64], i: usize) -> bool {
    b[i / 64] >> (i % 64) & 1 == 1
}

/// Side of the cells that keep IK seeds, mm: targets this close take each other's solution
/// as a start.
const SEED_CELL_MM: f64 = 300.0;

/// The last IK solution found in each cell of space, as a start for the targets in it: targets
/// are taken in their own order, which may jump across the part, and a start from farther
/// away fails more often than it saves (measured on 2,000 random targets: 300 mm cells, no
/// start from another cell, was the fastest of 150, 300 and 600 mm cells, and of 150 mm with
/// a start from the last target found anywhere).
#[derive(Default)]
struct SeedCells {
    cells: HashMap<[i64; 3], Joints>,
}

impl SeedCells {
    fn cell(p: &Vector3<f64>) -> [i64; 3] {
        [p.x, p.y, p.z].map(|v| (v / SEED_CELL_MM).floor() as i64)
    }

    fn near(&self, cell: [i64; 3]) -> Option<Joints> {
        self.cells.get(&cell).copied()
    }

    fn keep(&mut self, cell: [i64; 3], q: Option<Joints>) {
        if let Some(q) = q {
            self.cells.insert(cell, q);
        }
    }
}

/// The set cover of one target set: its pool of bases, their map sets (upper bounds of what
/// each reaches) and the exact sets found so far (by IK).
struct TargetCover<'a> {
    points: &'a [SurfacePoint],
    progress: &'a crate::progress::ProgressHook,
    segment: &'a SearchSpace,
    prefilter: Option<&'a dyn Prefilter>,
    pool: Vec<Candidate>,
    /// Each base's map set, or, for a large target set, nothing (the map is asked as the IK
    /// goes): `bounds` then come from a sample of the targets.
    map_sets: Option<Vec<Bits>>,
    /// How many targets each base may reach by the map (the whole count, or estimated from a
    /// sample for a large set): the order in which the greedy confirms bases.
    bounds: Vec<usize>,
    exact_sets: HashMap<usize, Bits>,
    n: usize,
}

impl TargetCover<'_> {
    /// Whether the map allows target `i` from pool base `k` (always, without a map).
    fn map_allows(&self, k: usize, i: usize) -> bool {
        match &self.map_sets {
            Some(sets) => has(&sets[k], i),
            None => {
                let c = &self.pool[k];
                let aims = &self.segment.at_yaw(c.yaw_deg).aims;
                self.prefilter
                    .is_none_or(|f| !aims.rejected(f, i, &c.position_mm))
            }
        }
    }

    /// Whether target `i` has an admissible IK solution from pool base `k`: first by tracking
    /// IK from `seed` (the solution of the target before, when there is one), which proves it
    /// when it lands on an admissible solution; else by every branch. A found solution is the
    /// next seed.
    fn reaches(&self, k: usize, i: usize, seed: &mut Option<Joints>, data: &mut Data) -> bool {
        let c = &self.pool[k];
        let y = self.segment.at_yaw(c.yaw_deg);
        let admissible = |q: Joints| {
            let l = y.model.limits();
            let mut q = q;
            q[3] = l[3].fit_turn(q[3])?;
            q[5] = l[5].fit_turn(q[5])?;
            admissible_target(&y.model, &q).then_some(q)
        };
        let tracked = seed
            .and_then(|s| y.aims.follow(&y.model, i, &c.position_mm, &s, data))
            .and_then(admissible);
        let found = tracked.or_else(|| {
            let all = y.aims.solutions(&y.model, i, &c.position_mm, data);
            all.iter()
                .map(|s| s.joints)
                .find(|q| admissible_target(&y.model, q))
        });
        if found.is_some() {
            *seed = found;
        }
        found.is_some()
    }

    /// [`Self::reaches`] started from the solution kept in target `i`'s cell of `seeds`,
    /// which keeps the solution found.
    fn reaches_near(&self, k: usize, i: usize, seeds: &mut SeedCells, data: &mut Data) -> bool {
        let cell = SeedCells::cell(&self.segment.gun_position_mm(i));
        let mut seed = seeds.near(cell);
        let reached = self.reaches(k, i, &mut seed, data);
        if reached {
            seeds.keep(cell, seed);
        }
        reached
    }

    /// The exact set of pool base `k` over the targets in `within` (those with an admissible
    /// solution from it; only those its map set allows), unless it cannot reach `beat` of
    /// them: then the most it could still reach when the IK stopped (less than `beat`).
    fn exact_unless_below(&self, k: usize, within: &[u64], beat: usize) -> Result<Bits, usize> {
        let mut data = Data::default();
        let allowed: Vec<usize> = (0..self.n)
            .filter(|&i| has(within, i) && self.map_allows(k, i))
            .collect();
        let mut reached = Vec::with_capacity(allowed.len());
        let mut seeds = SeedCells::default();
        for (done, &i) in allowed.iter().enumerate() {
            if self.reaches_near(k, i, &mut seeds, &mut data) {
                reached.push(i);
            }
            let most = reached.len() + allowed.len() - done - 1;
            if most < beat {
                return Err(most);
            }
        }
        Ok(bits(self.n, &reached))
    }

    /// Whether pool base `k` reaches every target of `needed` (by its map set, then by IK,
    /// stopping at the first miss).
    fn covers(&self, k: usize, needed: &[u64]) -> bool {
        if (0..self.n).any(|i| has(needed, i) && !self.map_allows(k, i)) {
            return false;
        }
        let (mut data, mut seeds) = (Data::default(), SeedCells::default());
        (0..self.n)
            .filter(|&i| has(needed, i))
            .all(|i| self.reaches_near(k, i, &mut seeds, &mut data))
    }

    /// Merges chosen stations two at a time while one pool base reaches every target that
    /// only the two of them cover: the greedy's picks are confirmed among the best map bounds
    /// only, and a pair it split can often be one station. Returns the chosen bases.
    fn merge_pairs(&mut self, mut chosen: Vec<usize>) -> Vec<usize> {
        'again: while chosen.len() > 1 {
            let mut pairs: Vec<(usize, usize, Bits)> = Vec::new();
            for a in 0..chosen.len() {
                for b in a + 1..chosen.len() {
                    let others = chosen
                        .iter()
                        .enumerate()
                        .filter(|(i, _)| *i != a && *i != b)
                        .fold(vec![0u64; self.n.div_ceil(64)], |acc, (_, k)| {
                            acc.iter()
                                .zip(&self.exact_sets[k])
                                .map(|(x, y)| x | y)
                                .collect()
                        });
                    let (sa, sb) = (&self.exact_sets[&chosen[a]], &self.exact_sets[&chosen[b]]);
                    let needed: Bits = sa
                        .iter()
                        .zip(sb)
                        .zip(&others)
                        .map(|((x, y), o)| (x | y) & !o)
                        .collect();
                    pairs.push((a, b, needed));
                }
            }
            pairs.sort_by_key(|p| count(&p.2));
            for (a, b, needed) in pairs {
                let mut order: Vec<usize> = (0..self.pool.len())
                    .filter(|k| !chosen.contains(k))
                    .collect();
                order.sort_by(|&x, &y| self.bounds[y].cmp(&self.bounds[x]).then(x.cmp(&y)));
                let found = order.par_iter().find_first(|&&k| self.covers(k, &needed));
                self.progress.advance(1);
                if let Some(&k) = found {
                    self.exact_sets.insert(k, needed);
                    chosen.remove(b);
                    chosen.remove(a);
                    chosen.push(k);
                    continue 'again;
                }
            }
            break;
        }
        chosen
    }

    /// The pool bases worth confirming this round, best estimated gain first: the bases with
    /// the best map bounds (`bound`, lowered here where IK shows less) are screened by IK on
    /// up to [`SCREEN_TARGETS`] targets of `within` spread over the part, and their share of
    /// the sample, scaled to the uncovered targets, is their estimated gain. A sample that is
    /// all of `within` gives exact sets, which are kept.
    fn screen(
        &mut self,
        bound: &mut [usize],
        within: &[u64],
        uncovered: &[u64],
        first: bool,
    ) -> Vec<(usize, usize)> {
        let mut order: Vec<usize> = (0..self.pool.len()).filter(|&k| bound[k] > 0).collect();
        order.sort_by(|&a, &b| bound[b].cmp(&bound[a]).then(a.cmp(&b)));
        order.truncate(if first { 4 } else { 1 } * SCREEN_BASES);
        let open = count(uncovered);
        let members: Vec<usize> = (0..self.n).filter(|&i| has(within, i)).collect();
        let sample = spread_among(self.points, &members, SCREEN_TARGETS);
        let whole = sample.len() == members.len();
        let sample_bits = bits(self.n, &sample);
        let to_screen: Vec<usize> = order
            .iter()
            .copied()
            .filter(|k| !self.exact_sets.contains_key(k))
            .collect();
        // Screened in chunks, each base only while it can still make the shortlist; the
        // screening stops once the shortlist's estimates reach the next map bound.
        // A base's share of the sample, scaled to the uncovered targets: its estimated gain.
        let scale = |h: usize| h as f64 / sample.len().max(1) as f64 * open as f64;
        let mut estimates: Vec<(usize, usize)> = Vec::with_capacity(order.len());
        let mut hits: Vec<usize> = Vec::new();
        for chunk in to_screen.chunks(SCREEN_CHUNK) {
            let beat = if whole || hits.len() < CONFIRM_BASES {
                0
            } else {
                hits[CONFIRM_BASES - 1]
            };
            if beat > 0 && scale(beat) >= bound[chunk[0]] as f64 {
                break;
            }
            let done: Vec<(usize, Bits)> = chunk
                .par_iter()
                .filter_map(|&k| Some((k, self.exact_unless_below(k, &sample_bits, beat).ok()?)))
                .collect();
            self.progress.advance(chunk.len() as u64);
            // A sample that is all of `within` gives exact sets; else only the counts matter.
            for (k, set) in done {
                let h = count(&set);
                hits.push(h);
                if whole {
                    self.exact_sets.insert(k, set);
                } else {
                    estimates.push((k, scale(h).round() as usize));
                }
            }
            hits.sort_unstable_by(|a, b| b.cmp(a));
        }
        for &k in &order {
            if let Some(set) = self.exact_sets.get(&k) {
                let g = gain(set, uncovered);
                bound[k] = g;
                estimates.push((k, g));
            }
        }
        estimates.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        estimates.truncate(CONFIRM_BASES);
        estimates
    }

    /// The best exact gain on `uncovered` among `shortlist` (screened bases, best first): the
    /// first base's exact set over `within` is found whole, the others' only while they can
    /// still beat the best gain so far (a base that cannot gets its bound lowered).
    fn confirm(
        &mut self,
        bound: &mut [usize],
        shortlist: &[(usize, usize)],
        within: &[u64],
        uncovered: &[u64],
        small: bool,
    ) -> Option<(usize, usize)> {
        let mut pick: Option<(usize, usize)> = None;
        for batch in std::iter::once(&shortlist[..shortlist.len().min(1)])
            .chain(std::iter::once(&shortlist[shortlist.len().min(1)..]))
        {
            let beat = if small { 0 } else { pick.map_or(0, |p| p.1) };
            let fresh: Vec<(usize, Result<Bits, usize>)> = batch
                .par_iter()
                .filter(|(k, _)| !self.exact_sets.contains_key(k))
                .map(|&(k, _)| (k, self.exact_unless_below(k, within, beat)))
                .collect();
            self.progress.advance(fresh.len() as u64);
            for (k, r) in fresh {
                match r {
                    Ok(set) => {
                        self.exact_sets.insert(k, set);
                    }
                    Err(most) => bound[k] = most,
                }
            }
            for &(k, _) in batch {
                let Some(set) = self.exact_sets.get(&k) else {
                    continue;
                };
                let g = gain(set, uncovered);
                bound[k] = g;
                if pick.is_none_or(|(best_k, best)| g > best || g == best && k < best_k) {
                    pick = Some((k, g));
                }
            }
        }
        pick
    }

    /// Lazy greedy on exact gains: each round screens the best map bounds by IK on a sample,
    /// confirms the best estimates by IK on every target, and takes the best exact gain. Small
    /// instances take whole exact sets (for the exact search); large ones only the uncovered
    /// targets, which is all the gains ever need.
    fn greedy(&mut self, all: &[u64]) -> Vec<usize> {
        let small = self.n <= EXACT_COVER_TARGETS;
        let mut uncovered = all.to_vec();
        let mut bound: Vec<usize> = self.bounds.clone();
        let mut chosen = Vec::new();
        while count(&uncovered) > 0 {
            let within = if small {
                all.to_vec()
            } else {
                uncovered.clone()
            };
            let shortlist = self.screen(&mut bound, &within, &uncovered, chosen.is_empty());
            match self.confirm(&mut bound, &shortlist, &within, &uncovered, small) {
                Some((k, g)) if g > 0 => {
                    for (u, s) in uncovered.iter_mut().zip(&self.exact_sets[&k]) {
                        *u &= !s;
                    }
                    chosen.push(k);
                }
                _ => break,
            }
        }
        chosen
    }

    /// Branch and bound over the exact sets found, for a smaller count than `chosen`.
    fn exact_cover(&self, chosen: Vec<usize>) -> Vec<usize> {
        let words = self.n.div_ceil(64);
        let sets: Vec<(usize, Bits)> = self
            .exact_sets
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
            best
        } else {
            chosen
        }
    }
}

/// The pool: with the default candidates (the cone grid at yaw 0), the cone grids around up to
/// 16 spread targets; with any other set or yaw rule, the set's candidates (the platform's
/// region for a box grid or a rail); on the platform in either case.
fn target_pool(
    points: &[SurfacePoint],
    segment: &SearchSpace,
    settings: &PlanSettings,
) -> Vec<Candidate> {
    let default = settings.candidates == crate::candidates::CandidateSet::Cone
        && settings.yaw == crate::candidates::YawRule::default();
    if !default {
        return segment
            .grid
            .candidates
            .iter()
            .filter(|c| settings.on_platform(&c.position_mm))
            .copied()
            .collect();
    }
    let mut pool = Vec::new();
    for s in spread(points, 16) {
        let one = [points[s]];
        pool.extend(
            ConeGrid::new(&one, settings.standoff_mm, settings.grid)
                .candidates
                .into_iter()
                .filter(|c| settings.on_platform(&c.position_mm)),
        );
    }
    pool
}

pub(super) fn cover_targets(
    model: &Robot,
    points: &[SurfacePoint],
    segment: &SearchSpace,
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Found {
    let n = points.len();
    let pool = target_pool(points, segment, settings);
    settings
        .progress
        .begin("cover: map sets of the pool's bases", pool.len() as u64);
    // A large set: the map is asked for a spread sample of the targets to order the bases,
    // and for the others only as a base is confirmed.
    let sample: Vec<usize> = if n > SAMPLED_BOUNDS_ABOVE {
        spread(points, SAMPLED_BOUNDS_ABOVE)
    } else {
        (0..n).collect()
    };
    let allowed: Vec<Bits> = pool
        .par_iter()
        .map(|c| {
            settings.progress.advance(1);
            let aims = &segment.at_yaw(c.yaw_deg).aims;
            let allowed: Vec<usize> = sample
                .iter()
                .copied()
                .filter(|&i| prefilter.is_none_or(|f| !aims.rejected(f, i, &c.position_mm)))
                .collect();
            bits(n, &allowed)
        })
        .collect();
    let scale = n as f64 / sample.len().max(1) as f64;
    let bounds = allowed
        .iter()
        .map(|s| ((count(s) as f64 * scale).ceil() as usize).min(n))
        .collect();
    let map_sets = (sample.len() == n).then_some(allowed);
    settings.progress.begin("cover: bases confirmed by IK", 0);
    let mut tc = TargetCover {
        points,
        progress: &settings.progress,
        segment,
        prefilter,
        pool,
        map_sets,
        bounds,
        exact_sets: HashMap::new(),
        n,
    };
    let all = bits(n, &(0..n).collect::<Vec<_>>());
    let mut chosen = tc.greedy(&all);
    if chosen.len() > 1 && n <= EXACT_COVER_TARGETS {
        chosen = tc.exact_cover(chosen);
    } else if chosen.len() > 1 {
        chosen = tc.merge_pairs(chosen);
    }
    chosen.sort_unstable();
    // Each target goes to the first chosen base that reaches it.
    let owner: Vec<Option<usize>> = (0..n)
        .map(|i| chosen.iter().position(|k| has(&tc.exact_sets[k], i)))
        .collect();
    let stations = chosen
        .iter()
        .enumerate()
        .filter_map(|(s, &k)| {
            let poses: Vec<usize> = (0..n).filter(|&i| owner[i] == Some(s)).collect();
            station(model, points, settings, prefilter, poses, tc.pool[k])
        })
        .collect();
    let uncovered: Vec<usize> = (0..n).filter(|&i| owner[i].is_none()).collect();
    (stations, uncovered, tc.pool)
}

/// A station of `poses` with its own plan, so that `basepos plan` on its targets answers the
/// same; its base is the plan's best, or the pool base `pool_base` (without xi*) where that
/// plan finds none.
fn station(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
    poses: Vec<usize>,
    pool_base: Candidate,
) -> Option<Station> {
    let clipped = clip(points, &poses);
    let own = plan(model, &clipped, &settings.quietly(), prefilter);
    if own.best().is_some() {
        return Station::planned(poses, clipped, own);
    }
    let turned = model.with_base_yaw(pool_base.yaw_deg);
    let track = evaluate_base(&turned, &clipped, settings, &pool_base.position_mm, None);
    Some(Station {
        poses,
        points: clipped,
        plan: own,
        base: pool_base,
        track: track.track.ok(),
        xi_star: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spread_among_members_keeps_to_them_and_spreads() {
        let at = |x: f64| SurfacePoint {
            frame: basepos_kinematics::Pose::translation(x, 0.0, 0.0),
            line: 0,
            stroke: 0,
        };
        let points: Vec<SurfacePoint> = (0..10).map(|i| at(i as f64 * 100.0)).collect();
        let members = [1, 2, 3, 8, 9];
        let picked = spread_among(&points, &members, 2);
        // The first member, then the one farthest from it.
        assert_eq!(picked, vec![1, 9]);
        assert_eq!(spread_among(&points, &members, 9).len(), members.len());
    }
}
