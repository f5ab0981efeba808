//! The plan of a moving pass (`plan --moving`, `plan --conveyor`): every candidate gets its
//! pass ([`super::pass`]): on a rail, the rail at each yaw the yaw rule gives (one yaw for a
//! whole pass); with a conveyor and no rail, each base of the candidate set, first pruned by the
//! map at its bases seen from the part. The feasible passes are ranked by xi* with CRITIC weights
//! (paper eq. 10-13) over the paper's criteria of the moving track and, on a rail, a fourth: the
//! rail's travel per millimetre of rail. The answer is a [`Plan`] whose feasible candidates carry
//! their motion, with each candidate's break.

use std::time::Instant;

use basepos_kinematics::{AxisLimits, Robot};
use rayon::prelude::*;

use super::pass::{
    Break, Painted, PassInput, PassMotion, distinct_yaws, moving_pass, nominal_times, steps_mm,
};
use super::rail::Motion;
use crate::cone::Candidate;
use crate::criteria::{Xi, applicable};
use crate::critic::{critic_weights, maxima, normalise};
use crate::margins::Margins;
use crate::path::SurfacePoint;
use crate::plan::outcome::{CandidateResult, Counts, Feasible, Outcome};
use crate::plan::prune::prefilter_rejection;
use crate::plan::ranking::{Normalisation, Ranking};
use crate::plan::search::{NAIVE_DISTANCE_MM, Plan, Timing, assess, ms};
use crate::plan::settings::{PlanSettings, Prefilter, SearchSpace};
use crate::track::{Failure, Order};

/// Why a moving plan cannot be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MovingError {
    /// The timing needs the axes' limits.
    #[error(
        "painting on the move needs the axes' speed and acceleration limits ([axes] in the robot file)"
    )]
    NoAxisLimits,
    /// A moving pass is a path's.
    #[error("painting on the move needs a path (poses in order), not a target set")]
    NotAPath,
}

/// The plan of a moving pass: a plan whose feasible candidates carry their motion.
#[derive(Debug, Clone)]
pub struct MovingPlan {
    /// The plan: candidates, ranking, the best's track and figures.
    pub plan: Plan,
    /// Per result (in the plan's order), where its pass broke, if it did.
    pub breaks: Vec<Option<Break>>,
    /// What moved.
    pub motion: Motion,
    /// The pass's time at the programmed speed, transitions as straight moves at it, s (the
    /// first round's times).
    pub nominal_s: f64,
}

impl MovingPlan {
    /// The best pass's motion, if any is feasible.
    pub fn best_motion(&self) -> Option<&PassMotion> {
        self.plan.best()?.feasible.motion.as_deref()
    }
}

/// The candidates of a moving plan: the rail's first end at each distinct yaw of the set (on a
/// rail; a feasible one is then shown where its pass starts), or the set's own bases moved with
/// the part by half the pass's nominal time `half_s` (a fixed base beside a conveyor stands
/// where the part is halfway through; at zero speed, the set's own bases).
fn moving_candidates(space: &SearchSpace, motion: &Motion, half_s: f64) -> Vec<Candidate> {
    let Some(rail) = &motion.rail else {
        let shift = motion.conveyor_mm_s * half_s;
        let mut out = space.grid.candidates.clone();
        for c in &mut out {
            c.position_mm += shift;
        }
        return out;
    };
    distinct_yaws(space)
        .into_iter()
        .enumerate()
        .map(|(k, yaw_deg)| Candidate {
            index: [k, 0, 0],
            position_mm: rail.from_mm,
            yaw_deg,
        })
        .collect()
}

/// Plans a moving pass of `points` (see the module's comment).
pub fn plan_moving(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
    motion: &Motion,
) -> Result<MovingPlan, MovingError> {
    let axes = model.axes().ok_or(MovingError::NoAxisLimits)?;
    if settings.track.order != Order::Path {
        return Err(MovingError::NotAPath);
    }
    let t0 = Instant::now();
    let space = SearchSpace::new(model, points, settings);
    let step_mm = steps_mm(&space);
    let v = settings.speed.programmed_mm_s;
    let nominal = nominal_times(&step_mm, v);
    let half_s = nominal.last().copied().unwrap_or(0.0) / 2.0;
    let candidates = moving_candidates(&space, motion, half_s);
    let t_setup = Instant::now();
    settings
        .progress
        .begin("moving passes of the candidates", candidates.len() as u64);
    let each = Each {
        space: &space,
        step_mm: &step_mm,
        nominal_s: &nominal,
        settings,
        motion,
        axes,
        prefilter,
    };
    let passes: Vec<Result<Painted, Break>> = candidates
        .par_iter()
        .map(|c| {
            let pass = each.pass(c);
            settings.progress.advance(1);
            pass
        })
        .collect();
    let t_passes = Instant::now();
    // A fixed base's set counts as the plan counts it; a rail's candidates are its yaws.
    let paper_count = match motion.rail {
        None => space.paper_count,
        Some(_) => candidates.len(),
    };
    let (results, breaks, normalisation) = rank_passes(&candidates, passes, motion);
    let ranking = Ranking::of(&results, settings.speed.rank_by);
    let t_rank = Instant::now();
    let naive_mm = points[space.grid.center_point].frame.translation.vector
        + space.grid.normal * NAIVE_DISTANCE_MM;
    let mut plan = Plan {
        grid: space.grid.clone(),
        counts: Counts::of(&results, paper_count),
        results,
        normalisation,
        ranking,
        timing: Timing::default(),
        naive: assess(model, &space, settings, naive_mm, None),
        best_clearance: None,
        best_margins: None,
    };
    plan.best_margins = plan.best().map(|b| {
        let turned = &space.at_yaw(b.candidate.yaw_deg).model;
        Margins::of(turned, &b.feasible.track, &space.strokes)
    });
    plan.naive.score = None;
    plan.timing = Timing {
        setup: ms(t0, t_setup),
        ik: ms(t_setup, t_passes),
        rank: ms(t_passes, t_rank),
        total: ms(t0, Instant::now()),
        ..Timing::default()
    };
    Ok(MovingPlan {
        plan,
        breaks,
        motion: *motion,
        nominal_s: 2.0 * half_s,
    })
}

/// What every candidate's pass is planned with.
struct Each<'a> {
    space: &'a SearchSpace,
    step_mm: &'a [f64],
    nominal_s: &'a [f64],
    settings: &'a PlanSettings,
    motion: &'a Motion,
    axes: &'a AxisLimits,
    prefilter: Option<&'a dyn Prefilter>,
}

impl Each<'_> {
    /// The pass of candidate `c` (a fixed base is first pruned by the map), or where it breaks.
    fn pass(&self, c: &Candidate) -> Result<Painted, Break> {
        let y = self.space.at_yaw(c.yaw_deg);
        let input = PassInput {
            model: &y.model,
            poses: self.space.poses_with(&y.aims),
            step_mm: self.step_mm,
            motion: self.motion,
            fixed_base_mm: c.position_mm,
            track: &self.settings.track,
            programmed_mm_s: self.settings.speed.programmed_mm_s,
            axes: self.axes,
            prefilter: self.prefilter,
        };
        match (self.motion.rail, self.prefilter) {
            (None, Some(f)) => match pruned(f, &input, self.nominal_s) {
                Some(pose) => Err(Break::pruned(pose)),
                None => moving_pass(&input, self.nominal_s),
            },
            _ => moving_pass(&input, self.nominal_s),
        }
    }
}

/// The first pose the map rules out from a fixed base on a conveyor, at the nominal times.
fn pruned(f: &dyn Prefilter, input: &PassInput, nominal: &[f64]) -> Option<usize> {
    let aims = input.poses.aims;
    let mut hint = Default::default();
    if input.motion.has_conveyor() {
        return (0..aims.len()).find(|&i| {
            let base = input.motion.relative_base(&input.fixed_base_mm, nominal[i]);
            aims.rejected(f, i, &base)
        });
    }
    prefilter_rejection(f, aims, &input.fixed_base_mm, &mut hint)
}

impl Break {
    /// The map ruled out `pose` before any IK.
    fn pruned(pose: usize) -> Break {
        Break {
            failure: Failure {
                pose,
                reason: crate::track::Reason::Prefilter,
            },
            tried_mm: None,
            rail_speed: None,
            before_ik: true,
        }
    }
}

/// The results of the passes, their breaks and the normalisation of the feasible ones: the
/// paper's criteria and, on a rail, the rail's travel per millimetre of rail.
fn rank_passes(
    candidates: &[Candidate],
    passes: Vec<Result<Painted, Break>>,
    motion: &Motion,
) -> (
    Vec<CandidateResult>,
    Vec<Option<Break>>,
    Option<Normalisation>,
) {
    let rail_length = motion.rail.map(|r| r.length_mm().max(1e-9));
    let passes: Vec<_> = passes
        .into_iter()
        .map(|p| {
            p.map(|(mut track, m, speed)| {
                if let Some(length) = rail_length {
                    let mut values = track.xi.values().to_vec();
                    values.push(m.travel_mm() / length);
                    track.xi = Xi::from_values(values);
                }
                (track, m, speed)
            })
        })
        .collect();
    let xis: Vec<&Xi> = passes.iter().flatten().map(|p| &p.0.xi).collect();
    let mut used = applicable(Order::Path);
    if rail_length.is_some() {
        used.push(true);
    }
    let maxima = maxima(&xis);
    let rows: Vec<Vec<f64>> = xis.iter().map(|x| normalise(x, &maxima)).collect();
    let norm = Normalisation {
        weights: critic_weights(&rows, &used),
        maxima,
    };
    let feasible = !xis.is_empty();
    let mut breaks = Vec::with_capacity(passes.len());
    let results = candidates
        .iter()
        .zip(passes)
        .map(|(c, p)| CandidateResult {
            // A rail's candidate stands, in the answer, where its pass starts.
            candidate: match (&p, motion.rail) {
                (Ok((_, m, _)), Some(_)) => Candidate {
                    position_mm: m.base_mm[0],
                    ..*c
                },
                _ => *c,
            },
            outcome: match p {
                Ok((track, m, speed)) => {
                    breaks.push(None);
                    Outcome::Feasible(Feasible {
                        xi_star: norm.xi_star(&track.xi),
                        track,
                        speed: Some(speed),
                        motion: Some(Box::new(m)),
                    })
                }
                Err(b) => {
                    breaks.push(Some(b));
                    match b.before_ik {
                        true => Outcome::Pruned {
                            pose: b.failure.pose,
                        },
                        false => Outcome::of_track(Err(b.failure), |_| 0.0),
                    }
                }
            },
        })
        .collect();
    (results, breaks, feasible.then_some(norm))
}
