//! Segment check (method section 9): can one base position paint the whole segment, and if not,
//! the fewest contiguous runs of the path that each can be painted from one base.
//!
//! With a prefilter (the reachability map, which never rejects a reachable pose) the verdict
//! "infeasible" is certain when every candidate is rejected, before any IK; otherwise the prefilter's
//! survivors are confirmed with IK tracks, stopping at the first feasible one. Greedy longest
//! feasible prefixes give the fewest runs, as far as a part of a feasible run is feasible (each
//! run is judged on its own cone grid, so this is the method's assumption, not a theorem). Each
//! run's end is found by exponential search and then bisection, which keep "feasible" below and
//! "infeasible" above: about 2 log2(L) checks for a run of L poses. A cut into more than
//! [`MAX_RUNS`] runs stops there; every run says why it cannot take the next pose.

use std::time::Instant;

use basepos_kinematics::{Data, Robot};
use rayon::prelude::*;

use crate::cone::Candidate;
use crate::path::SurfacePoint;
use crate::plan::{PlanSettings, Prefilter, RejectionHint, SearchSpace, plan, prefilter_rejection};
use crate::track::{Failure, Order, Track, best_track};

/// One contiguous run of the path that one base position can paint.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// First pose, 0-based.
    pub first: usize,
    /// Last pose, 0-based, inclusive.
    pub last: usize,
    /// The run's best base (planned on the run alone).
    pub best: Candidate,
    /// Its xi* within the run's plan.
    pub xi_star: f64,
    /// Its track over the run's poses.
    pub track: Track,
    /// Why the run cannot take the next pose, seen from the base the search found for it
    /// (pose counted in the whole segment); `None` for the last run (and when that base does
    /// reach the next pose, the longer run failing on its own grid).
    pub ends_because: Option<Failure>,
}

/// A cut into more runs than this stops there: such a path is not a segment to cut but one to
/// regenerate, and each run costs a sweep of IK over its own cone grid (docs/decisions.md).
pub const MAX_RUNS: usize = 64;

/// How much of the segment one candidate can reach, when the whole cannot be painted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coverage {
    /// Largest share of poses the prefilter allows from one candidate (an upper bound);
    /// 1 without a prefilter.
    pub prefilter_bound: f64,
    /// Share of poses that the candidate with that bound reaches exactly (each pose on its own,
    /// admissible IK solution).
    pub exact: f64,
    /// That candidate.
    pub candidate: Candidate,
}

/// How an infeasible segment is cut.
#[derive(Debug, Clone, PartialEq)]
pub enum Cut {
    /// A target set has no order to cut along (`cover` finds its stations).
    Unordered,
    /// Some pose is reached by no candidate of its own grid: no cut helps.
    Impossible,
    /// The fewest runs, in path order.
    Runs {
        /// At most [`MAX_RUNS`].
        runs: Vec<Run>,
        /// Whether they cover the whole segment (false when the cut stopped at [`MAX_RUNS`]).
        complete: bool,
    },
}

/// The verdict of a segment check.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// One base paints the whole segment: the first found, trying bases at a comfortable reach
    /// first (deterministic), with its track.
    Feasible {
        /// The base.
        witness: Candidate,
        /// Its track.
        track: Track,
    },
    /// No candidate paints it all.
    Infeasible {
        /// Whether the prefilter alone decided (certain: it never rejects a reachable pose).
        certain_by_prefilter: bool,
        /// How much one candidate reaches; `None` when no candidate lies on the platform.
        coverage: Option<Coverage>,
        /// How to cut it.
        cut: Cut,
    },
}

/// The answer of a segment check.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentCheck {
    /// Feasible or not, and how to cut it.
    pub verdict: Verdict,
    /// Wall time of the verdict and of the cut, milliseconds.
    pub timing_ms: (f64, f64),
}

impl SegmentCheck {
    /// Whether one base paints the whole segment.
    pub fn feasible(&self) -> bool {
        matches!(self.verdict, Verdict::Feasible { .. })
    }

    /// The runs of the cut (none when feasible or when no cut helps).
    pub fn runs(&self) -> &[Run] {
        match &self.verdict {
            Verdict::Infeasible {
                cut: Cut::Runs { runs, .. },
                ..
            } => runs,
            _ => &[],
        }
    }
}

/// Outcome of the search for one feasible base.
struct Search {
    witness: Option<(Candidate, Track)>,
    survivors: usize,
}

/// The candidates on the platform that the prefilter allows at every pose, those from which
/// the path lies at a comfortable reach first (about 58 % of the arm's length from the
/// shoulder, where the examples' feasible bases cluster): the verdict is the same in any
/// order, only found sooner.
fn survivors<'a>(
    segment: &'a SearchSpace,
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Vec<&'a Candidate> {
    let survivors: Vec<&Candidate> = segment
        .grid
        .candidates
        .par_iter()
        .map_init(RejectionHint::default, |hint, c| {
            let aims = &segment.at_yaw(c.yaw_deg).aims;
            (settings.on_platform(&c.position_mm)
                && prefilter
                    .is_none_or(|f| prefilter_rejection(f, aims, &c.position_mm, hint).is_none()))
            .then_some(c)
        })
        .flatten()
        .collect();
    // The arm's reach and shoulder height do not depend on how the base is turned.
    let model = &segment.at_yaw(0.0).model;
    let comfortable = 0.58 * model.arm_reach_mm();
    let shoulder = nalgebra::Vector3::new(0.0, 0.0, model.shoulder_height_mm());
    let mean_offset = |c: &Candidate| {
        let y = segment.at_yaw(c.yaw_deg);
        let n = y.aims.len();
        let sum: nalgebra::Vector3<f64> = (0..n)
            .map(|i| y.aims.flange.at(i, &c.position_mm).translation.vector)
            .sum();
        ((sum / n as f64 - shoulder).norm() - comfortable).abs()
    };
    let mut keyed: Vec<(f64, &Candidate)> =
        survivors.into_iter().map(|c| (mean_offset(c), c)).collect();
    keyed.sort_by(|a, b| {
        a.0.total_cmp(&b.0)
            .then(a.1.index.cmp(&b.1.index))
            .then(a.1.yaw_deg.total_cmp(&b.1.yaw_deg))
    });
    keyed.into_iter().map(|(_, c)| c).collect()
}

fn search(
    segment: &SearchSpace,
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Search {
    let survivors = survivors(segment, settings, prefilter);
    let witness = survivors.par_iter().find_map_first(|c| {
        let mut data = Data::default();
        let y = segment.at_yaw(c.yaw_deg);
        best_track(
            &y.model,
            &segment.poses_with(&y.aims),
            &c.position_mm,
            &settings.track,
            &mut data,
        )
        .ok()
        .map(|t| (**c, t))
    });
    Search {
        witness,
        survivors: survivors.len(),
    }
}

/// A candidate of the grid of `points` with a feasible track: the first found, trying bases at a
/// comfortable reach first (deterministic).
pub fn first_feasible(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Option<Candidate> {
    let space = SearchSpace::new(model, points, settings);
    search(&space, settings, prefilter).witness.map(|(c, _)| c)
}

fn coverage(
    segment: &SearchSpace,
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Option<Coverage> {
    let n = segment.aims().len();
    let allowed = |c: &Candidate| {
        let aims = &segment.at_yaw(c.yaw_deg).aims;
        prefilter.map_or(n, |f| {
            (0..n)
                .filter(|&i| !aims.rejected(f, i, &c.position_mm))
                .count()
        })
    };
    let inside: Vec<&Candidate> = segment
        .grid
        .candidates
        .iter()
        .filter(|c| settings.on_platform(&c.position_mm))
        .collect();
    let counts: Vec<usize> = inside.par_iter().map(|c| allowed(c)).collect();
    let (best_i, best_count) = counts
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))?;
    let candidate = *inside[best_i];
    let y = segment.at_yaw(candidate.yaw_deg);
    let mut data = Data::default();
    let reached = (0..n)
        .filter(|&i| {
            y.aims
                .solutions(&y.model, i, &candidate.position_mm, &mut data)
                .iter()
                .any(|s| y.model.admissible(&s.joints))
        })
        .count();
    Some(Coverage {
        prefilter_bound: *best_count as f64 / n as f64,
        exact: reached as f64 / n as f64,
        candidate,
    })
}

/// Checks a segment and, when it is infeasible, cuts it into the fewest feasible runs.
pub fn check(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> SegmentCheck {
    let t0 = Instant::now();
    let segment = SearchSpace::new(model, points, settings);
    let s = search(&segment, settings, prefilter);
    let t_verdict = t0.elapsed().as_secs_f64() * 1e3;
    if let Some((witness, track)) = s.witness {
        return SegmentCheck {
            verdict: Verdict::Feasible { witness, track },
            timing_ms: (t_verdict, 0.0),
        };
    }
    let t1 = Instant::now();
    let cut = match settings.track.order {
        Order::Targets => Cut::Unordered,
        Order::Path => cut(model, points, settings, prefilter),
    };
    SegmentCheck {
        verdict: Verdict::Infeasible {
            certain_by_prefilter: prefilter.is_some() && s.survivors == 0,
            coverage: coverage(&segment, settings, prefilter),
            cut,
        },
        timing_ms: (t_verdict, t1.elapsed().as_secs_f64() * 1e3),
    }
}

/// The fewest runs of an infeasible path: greedy longest feasible prefixes (see the module).
fn cut(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Cut {
    let quiet = settings.quietly();
    settings.progress.begin("check: runs tried", 0);
    let witness = |first: usize, last: usize| {
        settings.progress.advance(1);
        first_feasible(model, &points[first..=last], &quiet, prefilter)
    };
    let n = points.len();
    let mut runs = Vec::new();
    let mut start = 0;
    while start < n {
        if runs.len() == MAX_RUNS {
            return Cut::Runs {
                runs,
                complete: false,
            };
        }
        let Some(base) = witness(start, start) else {
            return Cut::Impossible;
        };
        let (last, base) = longest_run(start, n, base, &witness);
        runs.push(run(model, points, &quiet, prefilter, start..=last, &base));
        start = last + 1;
    }
    Cut::Runs {
        runs,
        complete: true,
    }
}

/// The last pose of the longest feasible run from `start` (of `n` poses), and its base:
/// exponential search, then bisection. Invariant: [start, lo] feasible (from `base`) and,
/// once found, [start, hi] infeasible; a run of L poses costs about 2 log2(L) checks.
fn longest_run(
    start: usize,
    n: usize,
    mut base: Candidate,
    witness: &dyn Fn(usize, usize) -> Option<Candidate>,
) -> (usize, Candidate) {
    let mut lo = start;
    let mut hi = None;
    while lo < n - 1 {
        let next = (start + 2 * (lo - start + 1) - 1).min(n - 1);
        // The whole segment (start 0) is already known to be infeasible.
        let found = (start > 0 || next < n - 1)
            .then(|| witness(start, next))
            .flatten();
        match found {
            Some(b) => (lo, base) = (next, b),
            None => {
                hi = Some(next);
                break;
            }
        }
    }
    if let Some(mut hi) = hi {
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            match witness(start, mid) {
                Some(b) => (lo, base) = (mid, b),
                None => hi = mid,
            }
        }
    }
    (lo, base)
}

/// The run of poses `poses`, planned on its own, and why it cannot take the next pose, seen
/// from `base`, the base its search found (which need not be a candidate of the longer run's
/// grid, so it may even reach the next pose: then no reason is given).
fn run(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
    poses: std::ops::RangeInclusive<usize>,
    base: &Candidate,
) -> Run {
    let (start, last) = (*poses.start(), *poses.end());
    let p = plan(model, &points[poses], settings, prefilter);
    let ends_because = (last + 1 < points.len())
        .then(|| {
            let turned = model.with_base_yaw(base.yaw_deg);
            let longer =
                SearchSpace::new(&turned, &points[start..=last + 1], &settings.for_one_base());
            let mut data = Data::default();
            best_track(
                &turned,
                &longer.poses(),
                &base.position_mm,
                &settings.track,
                &mut data,
            )
            .err()
            .map(|f| Failure {
                pose: start + f.pose,
                ..f
            })
        })
        .flatten();
    // The run was found feasible on its own grid, the grid its plan searches.
    let (best, xi_star, track) = match p.best() {
        Some(b) => (*b.candidate, b.feasible.xi_star, b.feasible.track.clone()),
        None => unreachable!("a run is found feasible on its own grid, which its plan searches"),
    };
    Run {
        first: start,
        last,
        best,
        xi_star,
        track,
        ends_because,
    }
}
