//! A target set's stations: set cover over a pool of candidate bases, map sets first and IK to
//! confirm (lazy greedy), and exact branch and bound for small instances.

use std::collections::HashMap;

use basepos_kinematics::{Data, Model};
use nalgebra::Vector3;
use rayon::prelude::*;

use super::stations::{Found, Station, clip};
use crate::cone::{Candidate, ConeGrid};
use crate::path::SurfacePoint;
use crate::plan::{PlanSettings, Prefilter, SearchSpace, evaluate_base, plan};
use crate::track::admissible_target;

/// Target sets up to this size are also covered exactly (branch and bound over whole sets).
const EXACT_COVER_TARGETS: usize = 64;

/// Pool bases whose exact sets the greedy evaluates at once (in parallel).
const GREEDY_BATCH: usize = 16;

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

pub(super) fn cover_targets(
    model: &Model,
    points: &[SurfacePoint],
    segment: &SearchSpace,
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
        let station = if own.best().is_some() {
            Station::planned(poses, clipped, own)
        } else {
            let base = pool[k];
            let track = evaluate_base(model, &clipped, settings, &base.position_mm, None);
            Some(Station {
                poses,
                points: clipped,
                plan: own,
                base,
                track: track.track.ok(),
                xi_star: None,
            })
        };
        stations.extend(station);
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
