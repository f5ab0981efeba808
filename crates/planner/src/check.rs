//! Segment check (SPEC section 9): can one base position paint the whole segment, and if not,
//! the fewest contiguous runs of the path that each can be painted from one base.
//!
//! Greedy longest feasible prefix gives the fewest runs, since any part of a feasible run is
//! feasible; each run's end is found by bisection that keeps "feasible" below and "infeasible"
//! above, so no run can take the next pose without becoming infeasible.

use std::time::Instant;

use basepos_kinematics::{Data, Model};
use rayon::prelude::*;

use crate::cone::{Candidate, ConeGrid};
use crate::gun::{FlangeTargets, gun_poses};
use crate::path::SurfacePoint;
use crate::plan::{PlanSettings, plan};
use crate::track::best_track;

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

/// The answer of a segment check.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentCheck {
    /// Whether one base position paints the whole segment.
    pub feasible: bool,
    /// A feasible base when there is one (the first in index order).
    pub witness: Option<Candidate>,
    /// When infeasible: the fewest runs, in path order; empty when some pose is unreachable
    /// from every candidate of its own grid (then no cut helps).
    pub runs: Vec<Run>,
    /// When infeasible: the longest run's share of the poses.
    pub coverage: Option<f64>,
    /// Wall time of the verdict and of the cut, milliseconds.
    pub timing_ms: (f64, f64),
}

/// The first candidate (index order) of the grid of `points` with a feasible track.
pub fn first_feasible(
    model: &Model,
    points: &[SurfacePoint],
    settings: &PlanSettings,
) -> Option<Candidate> {
    let guns = gun_poses(points, settings.standoff_mm);
    let targets = FlangeTargets::new(model, &guns);
    let grid = ConeGrid::new(points, settings.standoff_mm, settings.grid);
    let n = targets.len();
    grid.candidates.par_iter().find_map_first(|c| {
        if settings
            .platform
            .is_some_and(|b| !b.contains(&c.position_mm))
        {
            return None;
        }
        let mut data = Data::default();
        best_track(
            model,
            &targets,
            &c.position_mm,
            0..n,
            &settings.track,
            &mut data,
        )
        .map(|_| *c)
    })
}

/// Checks a segment and, when it is infeasible, cuts it into the fewest feasible runs.
pub fn check(model: &Model, points: &[SurfacePoint], settings: &PlanSettings) -> SegmentCheck {
    let t0 = Instant::now();
    let witness = first_feasible(model, points, settings);
    let t_verdict = t0.elapsed().as_secs_f64() * 1e3;
    if witness.is_some() {
        return SegmentCheck {
            feasible: true,
            witness,
            runs: Vec::new(),
            coverage: None,
            timing_ms: (t_verdict, 0.0),
        };
    }
    let t1 = Instant::now();
    let feasible = |first: usize, last: usize| {
        first_feasible(model, &points[first..=last], settings).is_some()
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
        if n - 1 > start && feasible(start, n - 1) {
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
        let p = plan(model, &points[start..=lo], settings, None);
        let best = p.best().expect("the run was found feasible");
        runs.push(Run {
            first: start,
            last: lo,
            best: best.candidate,
            xi_star: best.xi_star.expect("ranked"),
        });
        start = lo + 1;
    }
    let coverage = runs
        .iter()
        .map(|r| (r.last - r.first + 1) as f64 / n as f64)
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
    SegmentCheck {
        feasible: false,
        witness: None,
        runs,
        coverage,
        timing_ms: (t_verdict, t1.elapsed().as_secs_f64() * 1e3),
    }
}
