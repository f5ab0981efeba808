//! The fewest moving passes of a part one pass cannot paint (`cover --moving`): passes of
//! consecutive poses in path order, each as long as a pass can be. From the first pose not yet
//! painted, the rest is planned; where no candidate paints it, the rest is cut at the pose where
//! the pass that got furthest broke, and planned again, until a pass paints its poses; then the
//! longest end between that one and the shortest end found infeasible is found by bisection.
//!
//! The lower bound: the same greedy cut on the programme's relaxation ([`super::profile::reach`]:
//! IK within limits and the rail's speed at each pose, joint steps and collisions along the
//! motion left out). Any pass paints no more than the relaxation allows from its first pose, and
//! for cuts into consecutive runs the greedy cut of a relaxation whose every sub-run of a
//! feasible run is feasible is the fewest, so no cut of the path into consecutive passes (on the
//! rail's grid, at the programmed speed) has fewer passes than it.

use std::ops::Range;

use basepos_kinematics::Robot;

use super::pass::{distinct_yaws, nominal_times, steps_mm};
use super::profile::{ProfileInput, reach};
use super::rail::Motion;
use super::search::{MovingError, MovingPlan, plan_moving};
use crate::path::SurfacePoint;
use crate::plan::settings::{PlanSettings, Prefilter, SearchSpace};

/// One pass of a cover: its poses and its plan.
#[derive(Debug, Clone)]
pub struct Pass {
    /// The poses it paints (consecutive, in path order).
    pub poses: Range<usize>,
    /// Its plan.
    pub plan: MovingPlan,
}

/// The passes of a part, in path order.
#[derive(Debug, Clone)]
pub struct MovingCover {
    /// The passes.
    pub passes: Vec<Pass>,
    /// No cut into consecutive passes has fewer (see the module's comment).
    pub lower_bound: usize,
    /// The first pose no pass can start at, when one cannot (the poses from it are unpainted).
    pub unpainted_from: Option<usize>,
}

/// The furthest pose (0-based, within the plan's poses) any candidate of `p` got to.
fn furthest_break(p: &MovingPlan) -> usize {
    p.breaks
        .iter()
        .flatten()
        .map(|b| b.failure.pose)
        .max()
        .unwrap_or(0)
}

/// What a pass over poses `start..end` of the points is: planned, or none feasible.
struct Planner<'a> {
    model: &'a Robot,
    points: &'a [SurfacePoint],
    settings: &'a PlanSettings,
    prefilter: Option<&'a dyn Prefilter>,
    motion: &'a Motion,
}

impl Planner<'_> {
    /// The plan of the pass over `start..end`.
    fn plan(&self, start: usize, end: usize) -> Result<MovingPlan, MovingError> {
        let (m, p) = (self.model, &self.points[start..end]);
        plan_moving(m, p, self.settings, self.prefilter, self.motion)
    }

    /// The longest pass from pose `start` (at least one pose), or `None` when none paints it:
    /// the rest cut at the furthest break until a pass paints it, then the longest feasible end
    /// between that one and the shortest end found infeasible, by bisection.
    fn longest_pass(&self, start: usize) -> Result<Option<Pass>, MovingError> {
        let mut end = self.points.len();
        let mut infeasible: Option<usize> = None;
        let mut pass = loop {
            let plan = self.plan(start, end)?;
            if plan.plan.best().is_some() {
                break Pass {
                    poses: start..end,
                    plan,
                };
            }
            let reached = furthest_break(&plan);
            if reached == 0 {
                return Ok(None);
            }
            infeasible = Some(end);
            end = start + reached.min(end - start - 1);
        };
        let Some(mut bad) = infeasible else {
            return Ok(Some(pass));
        };
        while bad - pass.poses.end > 1 {
            let mid = (pass.poses.end + bad) / 2;
            let plan = self.plan(start, mid)?;
            match plan.plan.best().is_some() {
                true => {
                    pass = Pass {
                        poses: start..mid,
                        plan,
                    }
                }
                false => bad = mid,
            }
        }
        Ok(Some(pass))
    }
}

/// How many leading poses of `points` the relaxation paints from some yaw of the set.
fn relaxed_reach(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
    motion: &Motion,
) -> usize {
    let Some(rail) = &motion.rail else {
        return points.len();
    };
    let space = SearchSpace::new(model, points, settings);
    let times = nominal_times(&steps_mm(&space), settings.speed.programmed_mm_s);
    distinct_yaws(&space)
        .into_iter()
        .map(|yaw| {
            let y = space.at_yaw(yaw);
            reach(
                &ProfileInput {
                    model: &y.model,
                    aims: &y.aims,
                    rail,
                    motion,
                    times_s: &times,
                    prefilter,
                    cell: space.cell.as_deref(),
                },
                &space.strokes,
            )
        })
        .max()
        .unwrap_or(0)
}

/// The fewest passes of `points` (see the module's comment).
pub fn moving_cover(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
    motion: &Motion,
) -> Result<MovingCover, MovingError> {
    let quiet = settings.quietly();
    let planner = Planner {
        model,
        points,
        settings: &quiet,
        prefilter,
        motion,
    };
    let mut passes = Vec::new();
    let mut start = 0;
    let mut unpainted_from = None;
    while start < points.len() {
        settings
            .progress
            .begin("moving passes", (points.len() - start) as u64);
        match planner.longest_pass(start)? {
            Some(pass) => {
                start = pass.poses.end;
                passes.push(pass);
            }
            None => {
                unpainted_from = Some(start);
                break;
            }
        }
    }
    let mut lower_bound = 0;
    let mut from = 0;
    while from < points.len() {
        let r = relaxed_reach(model, &points[from..], &quiet, prefilter, motion);
        if r == 0 {
            break;
        }
        lower_bound += 1;
        from += r;
    }
    Ok(MovingCover {
        passes,
        lower_bound,
        unpainted_from,
    })
}
