//! The plan of one segment, step by step as the method reads (the paper's Algorithm 1 with a
//! prefilter): search space -> prune -> IK tracks (with collisions) -> criteria and CRITIC
//! weights -> ranking (and gun speed) -> the best track's clearance -> the naive base.

use std::time::Instant;

use basepos_collision::Clearance;
use basepos_kinematics::{Data, Robot};
use nalgebra::Vector3;
use rayon::prelude::*;

use super::outcome::{CandidateResult, Counts, Feasible, Outcome};
use super::prune::prune;
use super::ranking::{Normalisation, RankBy, Ranking, better_than};
use super::settings::{PlanSettings, Prefilter, SearchSpace};
use crate::cone::{Candidate, ConeGrid};
use crate::margins::Margins;
use crate::path::SurfacePoint;
use crate::speed::{SpeedProfile, simulate};
use crate::track::{Failure, Order, Track, best_track};

/// Wall time per stage, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timing {
    /// Gun poses, flange targets and the cone grid.
    pub setup: f64,
    /// Platform box and prefilter.
    pub prune: f64,
    /// IK tracks.
    pub ik: f64,
    /// Weights and ranking.
    pub rank: f64,
    /// Gun-speed profiles of the profiled bases.
    pub speed: f64,
    /// The best track's smallest clearance (with a cell).
    pub clearance: f64,
    /// Everything.
    pub total: f64,
}

/// xi* of a base outside the feasible set, against that set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// Its xi* against the feasible set's maxima and weights.
    pub xi_star: f64,
    /// How many feasible candidates have a smaller xi*.
    pub better_candidates: usize,
}

/// A base that is not a grid candidate, with its track when feasible.
#[derive(Debug, Clone)]
pub struct Assessed {
    /// Base position in F0, mm.
    pub position_mm: Vector3<f64>,
    /// Its best track, or why it has none.
    pub track: Result<Track, Failure>,
    /// The gun's speed along the track, when feasible and the robot has axis limits.
    pub speed: Option<SpeedProfile>,
    /// Its xi* against the feasible set, when it is feasible and there is one.
    pub score: Option<Score>,
    /// Its track's absolute margins, when feasible.
    pub margins: Option<Margins>,
    /// The smallest clearance along its track, when feasible among meshes (a given base's;
    /// not measured for the naive base).
    pub clearance: Option<Clearance>,
}

/// Distance of the naive base from P'_c along n, mm.
pub const NAIVE_DISTANCE_MM: f64 = 2500.0;

/// The planner's answer.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The grid that was searched.
    pub grid: ConeGrid,
    /// Every distinct candidate in index order ([`Plan::results`]).
    pub(crate) results: Vec<CandidateResult>,
    /// The feasible set's maxima and weights; `None` when no candidate is feasible.
    pub(crate) normalisation: Option<Normalisation>,
    /// The feasible candidates, best first: indices into `results`, each a feasible one.
    pub(crate) ranking: Ranking,
    /// Counts.
    pub counts: Counts,
    /// Stage timings.
    pub timing: Timing,
    /// The paper's naive base, P'_c moved 2500 mm along the normal, for comparison.
    pub naive: Assessed,
    /// The smallest clearance along the best track, with a cell of at least one object.
    pub best_clearance: Option<Clearance>,
    /// The best track's absolute margins.
    pub best_margins: Option<Margins>,
}

impl Plan {
    /// The xi* of a track with criteria `track` against this plan's feasible set, and how many
    /// feasible candidates have a smaller one; `None` without a feasible set.
    pub fn score(&self, track: &Track) -> Option<Score> {
        let xi_star = self.normalisation.as_ref()?.xi_star(&track.xi);
        Some(Score {
            xi_star,
            better_candidates: better_than(&self.results, &self.ranking, xi_star),
        })
    }

    /// Every distinct candidate in index order, with its outcome.
    pub fn results(&self) -> &[CandidateResult] {
        &self.results
    }

    /// The feasible set's maxima and weights; `None` when no candidate is feasible.
    pub fn normalisation(&self) -> Option<&Normalisation> {
        self.normalisation.as_ref()
    }

    /// The feasible candidates, best first, as indices into [`Plan::results`].
    pub fn ranking(&self) -> &Ranking {
        &self.ranking
    }

    /// The feasible candidates, best first. The ranking holds feasible candidates only (the
    /// plan builds it from them, and its fields cannot be changed from outside).
    pub fn ranked(&self) -> impl Iterator<Item = RankedBase<'_>> {
        self.ranking.iter().map(|i| {
            let r = &self.results[i];
            RankedBase {
                result: i,
                candidate: &r.candidate,
                feasible: r
                    .outcome
                    .feasible()
                    .expect("the ranking holds feasible candidates only"),
            }
        })
    }

    /// The best candidate, if any is feasible.
    pub fn best(&self) -> Option<RankedBase<'_>> {
        self.ranked().next()
    }
}

/// A feasible candidate of a plan, as the ranking lists it.
#[derive(Debug, Clone, Copy)]
pub struct RankedBase<'a> {
    /// Its index in the plan's results.
    pub result: usize,
    /// The candidate.
    pub candidate: &'a Candidate,
    /// Its track, xi* and gun speed.
    pub feasible: &'a Feasible,
}

pub(crate) fn ms(a: Instant, b: Instant) -> f64 {
    (b - a).as_secs_f64() * 1e3
}

/// The best track of every candidate that the prune left undecided, each by the robot turned
/// to its yaw.
fn track_undecided(
    space: &SearchSpace,
    settings: &PlanSettings,
    decided: &[Option<Outcome>],
) -> Vec<Option<Result<Track, Failure>>> {
    space
        .grid
        .candidates
        .par_iter()
        .zip(decided)
        .map_init(Data::default, |data, (c, decided)| {
            decided.is_none().then(|| {
                let y = space.at_yaw(c.yaw_deg);
                let poses = space.poses_with(&y.aims);
                let t = best_track(&y.model, &poses, &c.position_mm, &settings.track, data);
                settings.progress.advance(1);
                t
            })
        })
        .collect()
}

/// Every candidate's outcome, feasible ones with their xi* over the feasible set's
/// normalisation (`None` when nothing is feasible).
pub(crate) fn outcomes(
    space: &SearchSpace,
    order: Order,
    decided: Vec<Option<Outcome>>,
    tracks: Vec<Option<Result<Track, Failure>>>,
) -> (Vec<CandidateResult>, Option<Normalisation>) {
    let xis: Vec<_> = tracks.iter().flatten().flatten().map(|t| &t.xi).collect();
    let feasible = !xis.is_empty();
    let norm = Normalisation::of(&xis, order);
    let results = space
        .grid
        .candidates
        .iter()
        .zip(decided.into_iter().zip(tracks))
        .map(|(c, (decided, tracked))| CandidateResult {
            candidate: *c,
            outcome: match (decided, tracked) {
                (Some(outcome), _) => outcome,
                (None, Some(t)) => Outcome::of_track(t, |t| norm.xi_star(&t.xi)),
                (None, None) => unreachable!("every undecided candidate is tracked"),
            },
        })
        .collect();
    (results, feasible.then_some(norm))
}

/// The gun speed along `track` of `space`'s strokes, for a path whose robot has axis limits.
pub(crate) fn speed_of(
    model: &Robot,
    space: &SearchSpace,
    settings: &PlanSettings,
    track: &Track,
) -> Option<SpeedProfile> {
    if settings.track.order == Order::Targets {
        return None;
    }
    let sp = &settings.speed;
    simulate(
        model,
        &space.strokes,
        track,
        sp.programmed_mm_s,
        sp.run_up_mm,
    )
}

/// Profiles the gun speed of the bases the settings ask for (the best few by xi*, or every
/// feasible one to rank by speed), in place.
fn profile_speeds(
    model: &Robot,
    space: &SearchSpace,
    settings: &PlanSettings,
    results: &mut [CandidateResult],
    by_xi: &Ranking,
) {
    let wanted: Vec<usize> = match settings.speed.rank_by {
        RankBy::Speed => by_xi.iter().collect(),
        RankBy::Xi => by_xi.iter().take(settings.speed.profiled.max(1)).collect(),
    };
    let profiles: Vec<Option<SpeedProfile>> = wanted
        .par_iter()
        .map(|&i| {
            let f = results[i].outcome.feasible()?;
            speed_of(model, space, settings, &f.track)
        })
        .collect();
    for (i, profile) in wanted.into_iter().zip(profiles) {
        if let Outcome::Feasible(f) = &mut results[i].outcome {
            f.speed = profile;
        }
    }
}

/// A base that is not a candidate, assessed by the same rules and scored against `plan`.
pub(crate) fn assess(
    model: &Robot,
    space: &SearchSpace,
    settings: &PlanSettings,
    position_mm: Vector3<f64>,
    against: Option<&Plan>,
) -> Assessed {
    let poses = space.poses();
    let track = best_track(
        model,
        &poses,
        &position_mm,
        &settings.track,
        &mut Data::default(),
    );
    let ok = track.as_ref().ok();
    Assessed {
        position_mm,
        speed: ok.and_then(|t| speed_of(model, space, settings, t)),
        score: ok.and_then(|t| against.and_then(|p| p.score(t))),
        margins: ok.map(|t| Margins::of(model, t, &space.strokes)),
        clearance: None,
        track,
    }
}

/// Plans the base position for one path segment.
pub fn plan(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Plan {
    let t0 = Instant::now();
    let space = SearchSpace::new(model, points, settings);
    let t_setup = Instant::now();
    let decided = prune(&space, settings, prefilter);
    let t_prune = Instant::now();
    let undecided = decided.iter().filter(|d| d.is_none()).count();
    settings
        .progress
        .begin("IK tracks of the candidates", undecided as u64);
    let tracks = track_undecided(&space, settings, &decided);
    let t_ik = Instant::now();
    let (mut results, normalisation) = outcomes(&space, settings.track.order, decided, tracks);
    let by_xi = Ranking::of(&results, RankBy::Xi);
    let t_rank = Instant::now();
    profile_speeds(model, &space, settings, &mut results, &by_xi);
    let ranking = match settings.speed.rank_by {
        RankBy::Xi => by_xi,
        RankBy::Speed => Ranking::of(&results, RankBy::Speed),
    };
    let t_speed = Instant::now();
    let best_clearance = space.cell.as_ref().and_then(|cell| {
        let best = &results[ranking.first()?];
        let joints = &best.outcome.feasible()?.track.joints;
        let swept = settings.track.order == Order::Path;
        let turned = &space.at_yaw(best.candidate.yaw_deg).model;
        cell.track_clearance(turned, &best.candidate.position_mm, joints, swept)
    });
    let t_clearance = Instant::now();
    let counts = Counts::of(&results, space.paper_count);
    let naive_mm = points[space.grid.center_point].frame.translation.vector
        + space.grid.normal * NAIVE_DISTANCE_MM;
    let mut p = Plan {
        grid: space.grid.clone(),
        results,
        normalisation,
        ranking,
        counts,
        timing: Timing::default(),
        naive: assess(model, &space, settings, naive_mm, None),
        best_clearance,
        best_margins: None,
    };
    p.best_margins = p
        .best()
        .map(|b| Margins::of(model, &b.feasible.track, &space.strokes));
    p.naive.score = p.naive.track.as_ref().ok().and_then(|t| p.score(t));
    p.timing = Timing {
        setup: ms(t0, t_setup),
        prune: ms(t_setup, t_prune),
        ik: ms(t_prune, t_ik),
        rank: ms(t_ik, t_rank),
        speed: ms(t_rank, t_speed),
        clearance: ms(t_speed, t_clearance),
        total: ms(t0, Instant::now()),
    };
    p
}

/// One given base position (F0, mm) for `points`, with the same rules as every candidate's
/// (turned by `model`'s mount: give `model.with_base_yaw(yaw)` for a yawed base):
/// its track or why it has none, its gun speed, and with `against` its xi* against that
/// plan's feasible set (`basepos plan --base`).
pub fn evaluate_base(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    base_mm: &Vector3<f64>,
    against: Option<&Plan>,
) -> Assessed {
    let space = SearchSpace::new(model, points, &settings.for_one_base());
    let mut given = assess(model, &space, settings, *base_mm, against);
    given.clearance = match (&space.cell, &given.track) {
        (Some(cell), Ok(t)) => {
            let swept = settings.track.order == Order::Path;
            cell.track_clearance(model, base_mm, &t.joints, swept)
        }
        _ => None,
    };
    given
}

/// Many given bases, each a position in F0 (mm) and a yaw (degrees), assessed as
/// [`evaluate_base`] assesses `model.with_base_yaw(yaw)` at that position, without the gun
/// speed: the track or why it has none, in parallel. The targets are aimed once per yaw.
pub fn evaluate_bases(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    bases: &[(Vector3<f64>, f64)],
) -> Vec<Result<Track, Failure>> {
    let mut yaws: Vec<f64> = bases.iter().map(|b| b.1).collect();
    yaws.sort_by(f64::total_cmp);
    yaws.dedup();
    let one = settings.for_one_base();
    let spaces: Vec<(Robot, SearchSpace)> = yaws
        .par_iter()
        .map(|&yaw| {
            let turned = model.with_base_yaw(yaw);
            let space = SearchSpace::new(&turned, points, &one);
            (turned, space)
        })
        .collect();
    bases
        .par_iter()
        .map_init(Data::default, |data, (base_mm, yaw)| {
            let at = yaws.binary_search_by(|y| y.total_cmp(yaw)).unwrap_or(0);
            let (turned, space) = &spaces[at];
            best_track(turned, &space.poses(), base_mm, &settings.track, data)
        })
        .collect()
}
