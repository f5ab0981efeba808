//! A lower bound of the cycle time (docs/booth.md, "The bound"): every unit is painted by one
//! robot, in at least its shortest painting time over the stations that reach it, so the
//! robots paint at least the sum of those times between them, and one of them at least its
//! share, `T >= sum_u min_s t(u, s) / robots`; a robot paints at least what only it reaches,
//! `T >= max_r sum_{u only r reaches} min_s t(u, s)`. Moves, transitions and waits only add.

use crate::assign::{Assignment, unit_time_s};
use crate::reach::Reach;

/// The lower bound and its two terms, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowerBound {
    /// The shortest painting time of everything, shared by all robots.
    pub shared_s: f64,
    /// The painting time of what only one robot reaches, the largest over the robots.
    pub only_one_s: f64,
    /// The bound: the larger of the two.
    pub bound_s: f64,
}

/// The lower bound of any schedule of the units of `a` by `robots` robots.
pub(crate) fn lower_bound(reach: &Reach, a: &Assignment, robots: usize) -> LowerBound {
    let mut total = 0.0;
    let mut only = vec![0.0; robots];
    for u in &a.units {
        let t = u
            .options
            .iter()
            .map(|&s| unit_time_s(reach, u, s))
            .fold(f64::INFINITY, f64::min);
        total += t;
        let first = reach.stations[u.options[0]].robot;
        if u.options.iter().all(|&s| reach.stations[s].robot == first) {
            only[first] += t;
        }
    }
    let shared_s = total / robots as f64;
    let only_one_s = only.into_iter().fold(0.0, f64::max);
    LowerBound {
        shared_s,
        only_one_s,
        bound_s: shared_s.max(only_one_s),
    }
}
