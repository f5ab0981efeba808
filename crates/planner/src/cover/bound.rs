//! A lower bound on the number of stations, proven by the map over the pool of bases.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::station::farthest_points;
use crate::cone::Candidate;
use crate::plan::{Prefilter, RejectionHint, SearchSpace, prefilter_rejection};

/// Lower bound on the stations: a greedy clique of poses that pairwise share no base of
/// `pool` by `prefilter` (certain: it never rejects a reachable pose), over up to 48 poses
/// spread by farthest-point sampling, and at least 2 when no pool base is allowed at every
/// pose. Without a prefilter, 1.
pub(super) fn pool_lower_bound(
    segment: &SearchSpace,
    pool: &[Candidate],
    prefilter: Option<&dyn Prefilter>,
) -> usize {
    let Some(f) = prefilter else {
        return 1;
    };
    let aims = segment.aims();
    let n = aims.len();
    // Farthest-point samples of the flange targets' positions (base at the origin).
    let at = |i: usize| aims.flange.at(i, &Vector3::zeros()).translation.vector;
    let samples = farthest_points(n, 48, |i, j| (at(i) - at(j)).norm());
    // The pool bases each sample allows, as bit sets.
    let words = pool.len().div_ceil(64);
    let sets: Vec<Vec<u64>> = samples
        .par_iter()
        .map(|&i| {
            let mut bits = vec![0u64; words];
            for (k, c) in pool.iter().enumerate() {
                if !segment
                    .at_yaw(c.yaw_deg)
                    .aims
                    .rejected(f, i, &c.position_mm)
                {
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
        let aims = &segment.at_yaw(c.yaw_deg).aims;
        prefilter_rejection(f, aims, &c.position_mm, &mut RejectionHint::default()).is_none()
    });
    clique.len().max(if one_can { 1 } else { 2 })
}
