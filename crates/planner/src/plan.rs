//! The planner (the paper's Algorithm 1 with an optional reachability prefilter):
//! path -> gun poses -> cone-grid candidates -> prefilter -> IK tracks -> criteria -> CRITIC
//! weights -> ranking.

use std::sync::Arc;
use std::time::Instant;

use basepos_collision::{Cell, Clearance};
use basepos_kinematics::{Data, Model, Pose};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::cone::{Candidate, ConeGrid, ConeGridSpec, PlatformBox};
use crate::critic::{critic_weights_of, maxima, normalise, weighted};
use crate::gun::{Aims, gun_poses};
use crate::path::SurfacePoint;
use crate::track::{Failure, Order, Poses, Reason, Track, TrackSettings, best_track};

/// A cheap test that rejects flange poses (F1) the robot cannot reach; it must never reject a
/// reachable one. Any `Fn(&Pose) -> bool` is one; the command line passes the reachability map's
/// query.
pub trait Prefilter: Sync {
    /// `false` only when the flange pose is certainly unreachable.
    fn allows(&self, flange_in_f1: &Pose) -> bool;
}

impl<F: Fn(&Pose) -> bool + Sync> Prefilter for F {
    fn allows(&self, flange_in_f1: &Pose) -> bool {
        self(flange_in_f1)
    }
}

/// What the planner is asked.
#[derive(Debug, Clone)]
pub struct PlanSettings {
    /// Gun standoff d_gun, mm.
    pub standoff_mm: f64,
    /// Cone grid size.
    pub grid: ConeGridSpec,
    /// Platform motion range; `None` for unlimited.
    pub platform: Option<PlatformBox>,
    /// Track feasibility settings.
    pub track: TrackSettings,
    /// The part, the obstacles and the robot's solids, when collisions are checked.
    pub cell: Option<Arc<Cell>>,
}

impl PlanSettings {
    /// Whether a base position lies within the platform's motion range (always, without one).
    pub fn on_platform(&self, base_mm: &Vector3<f64>) -> bool {
        self.platform.is_none_or(|b| b.contains(base_mm))
    }
}

/// The strokes of `points`: ranges of consecutive poses with one stroke number.
pub fn strokes_of(points: &[SurfacePoint]) -> Vec<std::ops::Range<usize>> {
    let mut strokes = Vec::new();
    let mut start = 0;
    for i in 1..=points.len() {
        if i == points.len() || points[i].stroke != points[i - 1].stroke {
            strokes.push(start..i);
            start = i;
        }
    }
    strokes
}

/// The search space of one segment: the IK targets of its gun poses, its strokes and its cone
/// grid.
#[derive(Debug, Clone)]
pub struct Segment {
    /// IK targets in F1, one per pose, for the spray's freedom.
    pub aims: Aims,
    /// Strokes: consecutive ranges of poses (one stroke without a `stroke` column).
    pub strokes: Vec<std::ops::Range<usize>>,
    /// The cone grid of candidate bases.
    pub grid: ConeGrid,
    /// The cell checked for collisions, if any.
    pub cell: Option<Arc<Cell>>,
}

impl Segment {
    /// Gun poses, IK targets, strokes and cone grid of `points`.
    pub fn new(model: &Model, points: &[SurfacePoint], settings: &PlanSettings) -> Segment {
        let guns = gun_poses(points, settings.standoff_mm);
        Segment {
            aims: Aims::new(model, &guns, settings.track.spray),
            strokes: strokes_of(points),
            grid: ConeGrid::new(points, settings.standoff_mm, settings.grid),
            cell: settings.cell.clone(),
        }
    }

    /// The poses as the track search sees them.
    pub fn poses(&self) -> Poses<'_> {
        Poses {
            aims: &self.aims,
            strokes: &self.strokes,
            cell: self.cell.as_deref(),
        }
    }
}

impl Default for PlanSettings {
    fn default() -> Self {
        PlanSettings {
            standoff_mm: 250.0,
            grid: ConeGridSpec::default(),
            platform: None,
            track: TrackSettings::default(),
            cell: None,
        }
    }
}

/// What became of one candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Outside the platform box.
    OutsidePlatform,
    /// Rejected by the prefilter before any IK.
    Pruned,
    /// IK found no feasible track.
    Infeasible,
    /// Every track that IK allows, or the pedestal, comes too close to the part, an obstacle
    /// or the robot itself.
    Collision,
    /// A feasible track exists.
    Feasible,
}

impl Status {
    /// The name used in JSON output.
    pub fn name(self) -> &'static str {
        match self {
            Status::OutsidePlatform => "outside_platform",
            Status::Pruned => "pruned",
            Status::Infeasible => "infeasible",
            Status::Collision => "collision",
            Status::Feasible => "feasible",
        }
    }
}

/// One candidate's outcome.
#[derive(Debug, Clone)]
pub struct CandidateResult {
    /// The candidate.
    pub candidate: Candidate,
    /// What became of it.
    pub status: Status,
    /// Its best track when feasible.
    pub track: Option<Track>,
    /// Why it is not feasible (for IK and prefilter failures; `None` outside the platform).
    pub failure: Option<Failure>,
    /// Its weighted criterion xi* when feasible.
    pub xi_star: Option<f64>,
}

/// Candidate counts (method section 10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counts {
    /// The paper's count (K+1) L (Q+1).
    pub candidates: usize,
    /// Distinct candidates evaluated.
    pub distinct: usize,
    /// Outside the platform box.
    pub outside_platform: usize,
    /// Removed by the prefilter.
    pub pruned: usize,
    /// Checked with IK tracks.
    pub ik_checked: usize,
    /// Failed only by a collision (the pedestal, or every track IK allows).
    pub collision: usize,
    /// Feasible.
    pub feasible: usize,
}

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
    /// The best track's smallest clearance (with a cell).
    pub clearance: f64,
    /// Everything.
    pub total: f64,
}

/// The paper's naive base: P'_c moved 2500 mm along the normal, for comparison.
#[derive(Debug, Clone)]
pub struct Naive {
    /// Base position, mm.
    pub position_mm: Vector3<f64>,
    /// Its best track, if feasible.
    pub track: Option<Track>,
    /// Its xi* against the feasible set's maxima and weights.
    pub xi_star: Option<f64>,
    /// How many feasible candidates have a smaller xi*.
    pub better_candidates: Option<usize>,
}

/// Distance of the naive base from P'_c along n, mm.
pub const NAIVE_DISTANCE_MM: f64 = 2500.0;

/// The planner's answer.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The grid that was searched.
    pub grid: ConeGrid,
    /// Every distinct candidate in index order.
    pub results: Vec<CandidateResult>,
    /// CRITIC weights w1..w3; `None` when no candidate is feasible.
    pub weights: Option<[f64; 3]>,
    /// Indices into `results` of the feasible candidates, best first.
    pub ranking: Vec<usize>,
    /// Counts.
    pub counts: Counts,
    /// Stage timings.
    pub timing: Timing,
    /// The paper's naive base.
    pub naive: Naive,
    /// Largest xi1, xi2, xi3 over the feasible set (what xi* normalises by).
    pub maxima: [f64; 3],
    /// The smallest clearance along the best track, with a cell of at least one object.
    pub best_clearance: Option<Clearance>,
}

impl Plan {
    /// The xi* of a track with criteria `xi` against this plan's feasible set (its maxima and
    /// weights), and how many feasible candidates have a smaller xi*; `None` without a
    /// feasible set.
    pub fn score(&self, xi: &[f64; 3]) -> Option<(f64, usize)> {
        let w = self.weights?;
        let x = weighted(&normalise(xi, &self.maxima), &w);
        let better = self
            .ranking
            .iter()
            .filter(|&&i| self.results[i].xi_star.expect("ranked") < x)
            .count();
        Some((x, better))
    }

    /// The best candidate, if any is feasible.
    pub fn best(&self) -> Option<&CandidateResult> {
        self.ranking.first().map(|&i| &self.results[i])
    }
}

/// The pose that rejected the latest candidate, which [`prefilter_rejection`] asks first:
/// neighbouring candidates tend to fall out of reach at the same pose.
#[derive(Debug, Clone, Copy, Default)]
pub struct RejectionHint(Option<usize>);

/// A pose that `prefilter` rejects at base `base_mm`, or `None` when it allows every pose. It
/// asks first the pose in `hint`, then the others in [`FlangeTargets::rejection_order`], and
/// records the pose that rejects. Whether some pose is rejected does not depend on the order;
/// which one is reported does.
pub fn prefilter_rejection(
    prefilter: &dyn Prefilter,
    aims: &Aims,
    base_mm: &Vector3<f64>,
    hint: &mut RejectionHint,
) -> Option<usize> {
    let first = hint.0.filter(|&i| i < aims.len());
    let rejected = first
        .into_iter()
        .chain(
            aims.flange
                .rejection_order()
                .iter()
                .copied()
                .filter(|&i| Some(i) != first),
        )
        .find(|&i| aims.rejected(prefilter, i, base_mm));
    if rejected.is_some() {
        hint.0 = rejected;
    }
    rejected
}

/// Candidates pruned in sequence with one [`RejectionHint`] (a fixed split of the grid).
const PRUNE_CHUNK: usize = 64;

/// Plans the base position for one path segment.
pub fn plan(
    model: &Model,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Plan {
    let t0 = Instant::now();
    let segment = Segment::new(model, points, settings);
    let (grid, poses) = (&segment.grid, segment.poses());
    let t_setup = Instant::now();

    // Outside the platform, or pruned at a pose: decided before any IK.
    // Fixed chunks, each with its own hint, so that the pose reported for a pruned candidate
    // does not depend on how the threads share the work.
    let aims = &segment.aims;
    let pre: Vec<Option<(Status, Option<Failure>)>> = grid
        .candidates
        .par_chunks(PRUNE_CHUNK)
        .flat_map_iter(|chunk| {
            let mut hint = RejectionHint::default();
            chunk.iter().map(move |c| {
                if !settings.on_platform(&c.position_mm) {
                    return Some((Status::OutsidePlatform, None));
                }
                let pose = prefilter
                    .and_then(|f| prefilter_rejection(f, aims, &c.position_mm, &mut hint))?;
                let reason = Reason::Prefilter;
                Some((Status::Pruned, Some(Failure { pose, reason })))
            })
        })
        .collect();
    let t_prune = Instant::now();

    let tracks: Vec<Option<Result<Track, Failure>>> = grid
        .candidates
        .par_iter()
        .zip(&pre)
        .map_init(Data::default, |data, (c, decided)| match decided {
            Some(_) => None,
            None => Some(best_track(
                model,
                &poses,
                &c.position_mm,
                &settings.track,
                data,
            )),
        })
        .collect();
    let t_ik = Instant::now();

    let mut results: Vec<CandidateResult> = grid
        .candidates
        .iter()
        .zip(pre)
        .zip(tracks)
        .map(|((c, decided), tracked)| {
            let (status, track, failure) = match (decided, tracked) {
                (Some((status, failure)), _) => (status, None, failure),
                (None, Some(Ok(track))) => (Status::Feasible, Some(track), None),
                (None, Some(Err(failure))) => {
                    let status = match failure.reason {
                        Reason::Collision(_) => Status::Collision,
                        _ => Status::Infeasible,
                    };
                    (status, None, Some(failure))
                }
                (None, None) => unreachable!("every undecided candidate is tracked"),
            };
            CandidateResult {
                candidate: *c,
                status,
                track,
                failure,
                xi_star: None,
            }
        })
        .collect();
    let feasible: Vec<usize> = (0..results.len())
        .filter(|&i| results[i].track.is_some())
        .collect();
    let xis: Vec<[f64; 3]> = feasible
        .iter()
        .map(|&i| results[i].track.as_ref().expect("feasible").xi)
        .collect();
    let max = maxima(&xis);
    let normalised: Vec<[f64; 3]> = xis.iter().map(|x| normalise(x, &max)).collect();
    // A target set has no joint motion: its weights are CRITIC's over xi1 and xi3 alone.
    let used = [true, settings.track.order == Order::Path, true];
    let weights = critic_weights_of(&normalised, used);
    for (&i, x) in feasible.iter().zip(&normalised) {
        results[i].xi_star = Some(weighted(x, &weights));
    }
    let mut ranking = feasible.clone();
    ranking.sort_by(|&a, &b| {
        let (xa, xb) = (
            results[a].xi_star.expect("ranked"),
            results[b].xi_star.expect("ranked"),
        );
        xa.total_cmp(&xb)
            .then(results[a].candidate.index.cmp(&results[b].candidate.index))
    });
    let t_rank = Instant::now();
    let best_clearance = segment.cell.as_ref().and_then(|cell| {
        let best = &results[*ranking.first()?];
        let joints = &best.track.as_ref().expect("feasible").joints;
        let swept = settings.track.order == Order::Path;
        cell.track_clearance(model, &best.candidate.position_mm, joints, swept)
    });
    let t_clearance = Instant::now();

    let naive_position =
        points[grid.center_point].frame.translation.vector + grid.normal * NAIVE_DISTANCE_MM;
    let naive_track = best_track(
        model,
        &poses,
        &naive_position,
        &settings.track,
        &mut Data::default(),
    )
    .ok();
    let count = |s: Status| results.iter().filter(|r| r.status == s).count();
    let counts = Counts {
        candidates: grid.paper_count(),
        distinct: results.len(),
        outside_platform: count(Status::OutsidePlatform),
        pruned: count(Status::Pruned),
        ik_checked: results.len() - count(Status::OutsidePlatform) - count(Status::Pruned),
        collision: count(Status::Collision),
        feasible: feasible.len(),
    };
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    let timing = Timing {
        setup: ms(t0, t_setup),
        prune: ms(t_setup, t_prune),
        ik: ms(t_prune, t_ik),
        rank: ms(t_ik, t_rank),
        clearance: ms(t_rank, t_clearance),
        total: ms(t0, Instant::now()),
    };
    let mut p = Plan {
        grid: segment.grid.clone(),
        results,
        weights: (!feasible.is_empty()).then_some(weights),
        ranking,
        counts,
        timing,
        naive: Naive {
            position_mm: naive_position,
            track: naive_track,
            xi_star: None,
            better_candidates: None,
        },
        maxima: max,
        best_clearance,
    };
    // The naive base scored against the feasible set just ranked.
    if let Some((x, better)) = p.naive.track.as_ref().and_then(|t| p.score(&t.xi)) {
        p.naive.xi_star = Some(x);
        p.naive.better_candidates = Some(better);
    }
    p
}

/// The best feasible track of one given base position (F0, mm) for `points`, with the same
/// rules as every candidate's, or why it has none (`basepos plan --base`).
pub fn evaluate_base(
    model: &Model,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    base_mm: &Vector3<f64>,
) -> Result<Track, Failure> {
    let segment = Segment::new(model, points, settings);
    best_track(
        model,
        &segment.poses(),
        base_mm,
        &settings.track,
        &mut Data::default(),
    )
}
