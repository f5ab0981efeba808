//! Refinement of a plan's best base between the candidates (method section 14): a compass
//! search from the best few feasible candidates over the position (along the rail for a rail)
//! and, when the yaw rule tries more than one yaw, the yaw. Every step is scored by the same
//! exact rules as a candidate (IK tracks, limits, wrist margin, collisions) and by xi* against
//! the plan's own normalisation (its feasible set's maxima and CRITIC weights), so a refined
//! base is never worse than the grid's best, and `plan --base` scores it the same.

use basepos_kinematics::Robot;
use nalgebra::Vector3;
use rayon::prelude::*;

use std::sync::{Arc, Mutex};

use basepos_kinematics::Data;

use super::search::{Plan, speed_of};
use super::settings::{PlanSettings, SearchSpace, Yawed};
use crate::candidates::{CandidateSet, YawRule};
use crate::criteria::Xi;
use crate::gun::{GunPose, gun_poses};
use crate::margins::Margins;
use crate::path::SurfacePoint;
use crate::speed::SpeedProfile;
use crate::track::Track;
use crate::track::best_track;

/// How many of the best feasible candidates a refinement starts from.
pub const REFINE_STARTS: usize = 2;

/// The smallest position step, mm, and yaw step, degrees, before a start stops.
const SMALLEST_STEP_MM: f64 = 4.0;
const SMALLEST_STEP_DEG: f64 = 0.5;

/// Most evaluations per start.
const MOST_EVALUATIONS: usize = 400;

/// A refined base.
#[derive(Debug, Clone)]
pub struct Refined {
    /// Base position in F0, mm.
    pub position_mm: Vector3<f64>,
    /// Base yaw, degrees.
    pub yaw_deg: f64,
    /// Its track.
    pub track: Track,
    /// Its criteria.
    pub xi: Xi,
    /// Its xi* against the plan's normalisation (at most the grid best's).
    pub xi_star: f64,
    /// The set index of the candidate it started from.
    pub from_index: [usize; 3],
    /// The yaw of that candidate.
    pub from_yaw_deg: f64,
    /// Bases evaluated, over all starts.
    pub evaluations: usize,
    /// Its gun speed (a path's; `None` for a target set).
    pub speed: Option<SpeedProfile>,
    /// Its track's absolute margins.
    pub margins: Margins,
}

/// The robot turned to each yaw the search has tried, with its targets.
#[derive(Default)]
struct YawCache(Mutex<Vec<Arc<Yawed>>>);

impl YawCache {
    fn get(
        &self,
        model: &Robot,
        guns: &[GunPose],
        settings: &PlanSettings,
        yaw_deg: f64,
    ) -> Arc<Yawed> {
        let mut held = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(y) = held.iter().find(|y| y.yaw_deg == yaw_deg) {
            return y.clone();
        }
        let y = Arc::new(Yawed::new(model, guns, settings.track.spray, yaw_deg));
        held.push(y.clone());
        y
    }
}

/// The xi* and track of a base (position, yaw in degrees), `None` when it is infeasible.
type Scorer<'a> = dyn Fn(&Vector3<f64>, f64) -> Option<(f64, Track)> + Sync + 'a;

/// One point of the search: position, yaw, and its xi* with its track when feasible.
#[derive(Clone)]
struct Point {
    p: Vector3<f64>,
    yaw: f64,
    score: Option<(f64, Track)>,
}

/// The directions of the search: the three axes (or the rail's direction), and the yaw when
/// the rule tries several.
fn directions(settings: &PlanSettings) -> (Vec<Vector3<f64>>, bool) {
    let axes = match &settings.candidates {
        CandidateSet::Rail { from_mm, to_mm, .. } => {
            vec![(to_mm - from_mm).try_normalize(1e-9).unwrap_or_default()]
        }
        _ => vec![Vector3::x(), Vector3::y(), Vector3::z()],
    };
    let yaw =
        matches!(&settings.yaw, YawRule::Each(y) if y.len() > 1) || settings.yaw == YawRule::Face;
    (axes, yaw)
}

/// The first steps: the set's spacing (the cone grid's radius step), and the yaw rule's step
/// (5 degrees for `face`).
fn first_steps(settings: &PlanSettings) -> (f64, f64) {
    let mm = match &settings.candidates {
        CandidateSet::Lattice { step_mm, .. } | CandidateSet::Rail { step_mm, .. } => *step_mm,
        _ => {
            let g = &settings.grid;
            ((g.r_max_mm - g.r_min_mm) / g.q.max(1) as f64).max(10.0)
        }
    };
    let deg = match &settings.yaw {
        YawRule::Each(y) if y.len() > 1 => (y[1] - y[0]).abs().max(1.0),
        _ => 5.0,
    };
    (mm / 2.0, deg / 2.0)
}

/// Refines `plan`'s best base (see the module); `None` without a feasible candidate, or for a
/// listed set (its bases are the user's, not a grid to refine between).
pub fn refine(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    plan: &Plan,
) -> Option<Refined> {
    if matches!(settings.candidates, CandidateSet::Listed(_)) {
        return None;
    }
    let starts: Vec<_> = plan.ranked().take(REFINE_STARTS).collect();
    let space = SearchSpace::new(model, points, &settings.for_one_base());
    let guns = gun_poses(points, settings.standoff_mm);
    let turned = YawCache::default();
    let score = |p: &Vector3<f64>, yaw: f64| -> Option<(f64, Track)> {
        if !settings.on_platform(p) {
            return None;
        }
        let y = turned.get(model, &guns, settings, yaw);
        let poses = space.poses_with(&y.aims);
        let track = best_track(&y.model, &poses, p, &settings.track, &mut Data::default()).ok()?;
        Some((plan.score(&track)?.xi_star, track))
    };
    let mut evaluations = 0;
    let mut best: Option<Refined> = None;
    for s in starts {
        let start = Point {
            p: s.candidate.position_mm,
            yaw: s.candidate.yaw_deg,
            score: Some((s.feasible.xi_star, s.feasible.track.clone())),
        };
        let (end, n) = compass(start, settings, &score);
        evaluations += n;
        let Some((xi_star, track)) = end.score else {
            continue;
        };
        if best.as_ref().is_none_or(|b| xi_star < b.xi_star) {
            best = Some(Refined {
                position_mm: end.p,
                yaw_deg: end.yaw,
                xi: track.xi.clone(),
                xi_star,
                from_index: s.candidate.index,
                from_yaw_deg: s.candidate.yaw_deg,
                evaluations: 0,
                speed: None,
                margins: Margins::of(model, &track, &space.strokes),
                track,
            });
        }
    }
    best.map(|b| Refined {
        evaluations,
        speed: speed_of(model, &space, settings, &b.track),
        ..b
    })
}

/// An angle in degrees wrapped into (-180, 180].
fn wrap_deg(a: f64) -> f64 {
    let w = (a + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 { 180.0 } else { w }
}

/// A compass search from `start`: try every direction at the current steps (in parallel),
/// move to the best improvement, halve the steps when none improves.
fn compass(start: Point, settings: &PlanSettings, score: &Scorer) -> (Point, usize) {
    let (axes, turn) = directions(settings);
    let (mut step_mm, mut step_deg) = first_steps(settings);
    let mut here = start;
    let mut evaluations = 0;
    while (step_mm >= SMALLEST_STEP_MM || (turn && step_deg >= SMALLEST_STEP_DEG))
        && evaluations < MOST_EVALUATIONS
    {
        let mut moves: Vec<(Vector3<f64>, f64)> = Vec::new();
        if step_mm >= SMALLEST_STEP_MM {
            for a in &axes {
                moves.push((here.p + a * step_mm, here.yaw));
                moves.push((here.p - a * step_mm, here.yaw));
            }
        }
        if turn && step_deg >= SMALLEST_STEP_DEG {
            moves.push((here.p, wrap_deg(here.yaw + step_deg)));
            moves.push((here.p, wrap_deg(here.yaw - step_deg)));
        }
        evaluations += moves.len();
        let tried: Vec<Point> = moves
            .par_iter()
            .map(|(p, yaw)| Point {
                p: *p,
                yaw: *yaw,
                score: score(p, *yaw),
            })
            .collect();
        let current = here.score.as_ref().map_or(f64::INFINITY, |s| s.0);
        let better = tried
            .into_iter()
            .filter(|t| t.score.as_ref().is_some_and(|s| s.0 < current - 1e-12))
            .min_by(|a, b| {
                let (x, y) = (a.score.as_ref().map(|s| s.0), b.score.as_ref().map(|s| s.0));
                x.unwrap_or(f64::INFINITY)
                    .total_cmp(&y.unwrap_or(f64::INFINITY))
            });
        match better {
            Some(b) => here = b,
            None => {
                step_mm /= 2.0;
                step_deg /= 2.0;
            }
        }
    }
    (here, evaluations)
}
