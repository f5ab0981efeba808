//! Segment check (method section 9): can one base position paint the whole segment, and if not,
//! the fewest contiguous runs of the path that each can be painted from one base.
//!
//! With a prefilter (the reachability map, which never rejects a reachable pose) the verdict
//! "infeasible" is certain when every candidate is rejected, before any IK; otherwise the prefilter's
//! survivors are confirmed with IK tracks, stopping at the first feasible one. Greedy longest
//! feasible prefix gives the fewest runs, since any part of a feasible run is feasible; each run's
//! end is found by bisection that keeps "feasible" below and "infeasible" above, so no run can
//! take the next pose without becoming infeasible.

use std::time::Instant;

use basepos_kinematics::{Data, Model};
use rayon::prelude::*;

use crate::cone::Candidate;
use crate::path::SurfacePoint;
use crate::plan::{PlanSettings, Prefilter, RejectionHint, Segment, plan, prefilter_rejection};
use crate::track::{Order, best_track};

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
}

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

/// The answer of a segment check.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentCheck {
    /// Whether one base position paints the whole segment.
    pub feasible: bool,
    /// Whether the prefilter alone decided "infeasible" (certain: it never rejects a reachable
    /// pose).
    pub certain_by_prefilter: bool,
    /// A feasible base when there is one: the first found, trying bases at a comfortable reach
    /// first (deterministic).
    pub witness: Option<Candidate>,
    /// When infeasible: the fewest runs, in path order; empty when some pose is unreachable
    /// from every candidate of its own grid (then no cut helps).
    pub runs: Vec<Run>,
    /// When infeasible: coverage figures.
    pub coverage: Option<Coverage>,
    /// Wall time of the verdict and of the cut, milliseconds.
    pub timing_ms: (f64, f64),
}

/// Outcome of the search for one feasible base.
struct Search {
    witness: Option<Candidate>,
    survivors: usize,
}

fn search(
    model: &Model,
    segment: &Segment,
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Search {
    let (grid, aims) = (&segment.grid, &segment.aims);
    let n = aims.len();
    let survivors: Vec<&Candidate> = grid
        .candidates
        .par_iter()
        .map_init(RejectionHint::default, |hint, c| {
            (settings.on_platform(&c.position_mm)
                && prefilter
                    .is_none_or(|f| prefilter_rejection(f, aims, &c.position_mm, hint).is_none()))
            .then_some(c)
        })
        .flatten()
        .collect();
    // Try first the bases from which the path lies at a comfortable reach (about 58 % of the
    // arm's length from the shoulder, where the examples' feasible bases cluster): the verdict
    // is the same in any order, only found sooner.
    let comfortable = 0.58 * model.arm_reach_mm();
    let shoulder = nalgebra::Vector3::new(0.0, 0.0, model.shoulder_height_mm());
    let mean_offset = |c: &Candidate| {
        let sum: nalgebra::Vector3<f64> = (0..n)
            .map(|i| aims.flange.at(i, &c.position_mm).translation.vector)
            .sum();
        ((sum / n as f64 - shoulder).norm() - comfortable).abs()
    };
    let mut survivors: Vec<(f64, &Candidate)> =
        survivors.into_iter().map(|c| (mean_offset(c), c)).collect();
    survivors.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.index.cmp(&b.1.index)));
    let witness = survivors.par_iter().map(|(_, c)| c).find_map_first(|c| {
        let mut data = Data::default();
        best_track(
            model,
            &segment.poses(),
            &c.position_mm,
            &settings.track,
            &mut data,
        )
        .ok()
        .map(|_| **c)
    });
    Search {
        witness,
        survivors: survivors.len(),
    }
}

/// A candidate of the grid of `points` with a feasible track: the first found, trying bases at a
/// comfortable reach first (deterministic).
pub fn first_feasible(
    model: &Model,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Option<Candidate> {
    search(
        model,
        &Segment::new(model, points, settings),
        settings,
        prefilter,
    )
    .witness
}

fn coverage(
    model: &Model,
    segment: &Segment,
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Option<Coverage> {
    let (grid, aims) = (&segment.grid, &segment.aims);
    let n = aims.len();
    let allowed = |c: &Candidate| {
        prefilter.map_or(n, |f| {
            (0..n)
                .filter(|&i| !aims.rejected(f, i, &c.position_mm))
                .count()
        })
    };
    let inside: Vec<&Candidate> = grid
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
    let mut data = Data::default();
    let reached = (0..n)
        .filter(|&i| {
            aims.solutions(model, i, &candidate.position_mm, &mut data)
                .iter()
                .any(|s| model.admissible(&s.joints))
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
    model: &Model,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> SegmentCheck {
    let t0 = Instant::now();
    let segment = Segment::new(model, points, settings);
    let s = search(model, &segment, settings, prefilter);
    let t_verdict = t0.elapsed().as_secs_f64() * 1e3;
    if s.witness.is_some() {
        return SegmentCheck {
            feasible: true,
            certain_by_prefilter: false,
            witness: s.witness,
            runs: Vec::new(),
            coverage: None,
            timing_ms: (t_verdict, 0.0),
        };
    }
    let certain_by_prefilter = prefilter.is_some() && s.survivors == 0;
    let t1 = Instant::now();
    if settings.track.order == Order::Targets {
        // A target set has no order to cut along: its coverage is the answer.
        return SegmentCheck {
            feasible: false,
            certain_by_prefilter,
            witness: None,
            runs: Vec::new(),
            coverage: coverage(model, &segment, settings, prefilter),
            timing_ms: (t_verdict, 0.0),
        };
    }
    let feasible = |first: usize, last: usize| {
        first_feasible(model, &points[first..=last], settings, prefilter).is_some()
    };
    let n = points.len();
    let mut runs = Vec::new();
    let mut start = 0;
    while start < n {
        if !feasible(start, start) {
            runs.clear();
            break;
        }
        // Invariant: [start, lo] feasible, [start, hi] infeasible.
        let mut lo = start;
        // The whole segment (start 0) is already known to be infeasible.
        if start > 0 && n - 1 > start && feasible(start, n - 1) {
            lo = n - 1;
        } else {
            let mut hi = n - 1;
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if feasible(start, mid) {
                    lo = mid
                } else {
                    hi = mid
                }
            }
        }
        let p = plan(model, &points[start..=lo], settings, prefilter);
        let best = p.best().expect("the run was found feasible");
        runs.push(Run {
            first: start,
            last: lo,
            best: best.candidate,
            xi_star: best.xi_star.expect("ranked"),
        });
        start = lo + 1;
    }
    let coverage = coverage(model, &segment, settings, prefilter);
    SegmentCheck {
        feasible: false,
        certain_by_prefilter,
        witness: None,
        runs,
        coverage,
        timing_ms: (t_verdict, t1.elapsed().as_secs_f64() * 1e3),
    }
}
