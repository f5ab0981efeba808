//! `basepos plan`'s answer: the ranked search, the best base with its margins, the
//! diagnosis when nothing is feasible, the refined base, and a given base (`--base`).

use basepos_collision::Cell;

use basepos_planner::plan::{Assessed, CandidateResult, Counts, Plan, RankedBase, Status, Timing};
use basepos_planner::{Track, Xi};
use basepos_report::names;
use serde::Serialize;

#[cfg(test)]
use schemars::JsonSchema;

use super::*;

/// A feasible candidate with its criteria.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct Ranked {
    #[serde(flatten)]
    base: Base,
    /// Criteria [xi1, xi2, xi3] of its track (method section 7).
    #[cfg_attr(test, schemars(with = "Vec<f64>"))]
    xi: Xi,
    /// Weighted, normalised criterion xi* (smaller is better).
    xi_star: f64,
    /// The gun's speed along its track (best, `--top` entries, `--rank-by speed`).
    speed: Option<SpeedOut>,
    /// On a moving pass: where the base is at each pose and when (absent otherwise).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    motion: Option<PoseMotionOut>,
}

impl Ranked {
    fn of(r: &RankedBase) -> Ranked {
        Ranked {
            base: Base::from(r.candidate),
            xi: r.feasible.track.xi.clone(),
            xi_star: r.feasible.xi_star,
            speed: r.feasible.speed.as_ref().map(SpeedOut::from),
            motion: r.feasible.motion.as_deref().map(PoseMotionOut::new),
        }
    }
}

/// The best base position.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct Best {
    #[serde(flatten)]
    ranked: Ranked,
    /// Its joint track: one row [q1..q6] per path pose, degrees (this model's convention).
    joints_deg: Vec<[f64; 6]>,
    /// With `--part` or `--obstacle`: the smallest distance from any robot solid to any object
    /// along the track (its poses and the joint-linear motion between them, to within 5 % of it
    /// and at least 2 mm), mm.
    clearance_mm: Option<f64>,
    /// The robot solid and the object (`part NAME` or `obstacle NAME`) `clearance_mm` was
    /// measured between, and the pose nearest to where.
    clearance_at: Option<ClearanceAt>,
    /// Its absolute margins (xi* only ranks bases against each other).
    margins: Option<MarginsOut>,
}

/// A track's absolute margins: how close it comes to each rule's edge.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MarginsOut {
    /// Per joint q1..q6, the closest approach to either limit along the track, degrees.
    pub joint_limit_deg: [f64; 6],
    /// The smallest distance of q5 from a singular value (0 and +-180), degrees.
    pub wrist_deg: f64,
    /// The wrist margin `wrist_deg` must keep, degrees.
    pub wrist_margin_deg: f64,
    /// The largest change of any joint between consecutive poses of a stroke, degrees.
    pub max_step_deg: f64,
    /// The smallest clearance from any robot solid to any object along the track, mm
    /// (`null` without meshes).
    pub clearance_mm: Option<f64>,
    /// Between what `clearance_mm` was measured.
    pub clearance_at: Option<ClearanceAt>,
    /// How far the slowest gun speed at speed falls below the programmed one, mm/s (`null`
    /// without axis limits).
    pub speed_shortfall_mm_s: Option<f64>,
}

impl MarginsOut {
    /// The margins `m` with the track's clearance and gun speed.
    pub fn new(
        m: &basepos_planner::Margins,
        clearance: Option<&basepos_collision::Clearance>,
        speed: Option<&basepos_planner::speed::SpeedProfile>,
        cell: Option<&Cell>,
    ) -> MarginsOut {
        MarginsOut {
            joint_limit_deg: m.joint_limit_deg,
            wrist_deg: m.wrist_deg,
            wrist_margin_deg: m.wrist_margin_deg,
            max_step_deg: m.max_step_deg,
            clearance_mm: clearance.map(|c| c.distance_mm),
            clearance_at: clearance.and_then(|c| clearance_at(c, cell)),
            speed_shortfall_mm_s: speed.map(|s| (s.programmed_mm_s - s.min_mm_s).max(0.0)),
        }
    }
}

/// Where clearance `c` was measured, named by `cell`.
fn clearance_at(c: &basepos_collision::Clearance, cell: Option<&Cell>) -> Option<ClearanceAt> {
    let n = names::contact(cell?, &c.contact());
    Some(ClearanceAt {
        solid: n.solid,
        object: n.other,
        pose: c.pose,
    })
}

/// Where the smallest clearance of the best track is.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct ClearanceAt {
    /// The robot solid.
    pub solid: String,
    /// The object.
    pub object: String,
    /// The nearest pose, 0-based.
    pub pose: usize,
}

/// The joint track in degrees, one row per pose.
pub fn joints_deg(t: &Track) -> Vec<[f64; 6]> {
    t.joints.iter().map(degrees).collect()
}

/// Candidate counts (method section 5).
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CountsOut {
    /// The paper's count (K+1) L (Q+1).
    candidates: usize,
    /// Distinct candidates evaluated (k = 0 counted once).
    distinct: usize,
    /// Outside the platform box.
    outside_platform: usize,
    /// Rejected by the reachability map before any IK.
    pruned_by_map: usize,
    /// Checked with IK tracks.
    ik_checked: usize,
    /// Failed only by a collision (pedestal, or every track IK allows); 0 without meshes.
    collision: usize,
    /// Feasible.
    feasible: usize,
}

impl From<&Counts> for CountsOut {
    fn from(c: &Counts) -> CountsOut {
        CountsOut {
            candidates: c.candidates,
            distinct: c.distinct,
            outside_platform: c.outside_platform,
            pruned_by_map: c.pruned,
            ik_checked: c.ik_checked,
            collision: c.collision,
            feasible: c.feasible,
        }
    }
}

/// The paper's naive base, P'c + 2500 mm along the normal, for comparison.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct NaiveOut {
    /// Its position in F0, mm.
    position_mm: [f64; 3],
    /// Whether it has a feasible track.
    feasible: bool,
    /// Its criteria [xi1, xi2, xi3] when feasible.
    #[cfg_attr(test, schemars(with = "Option<Vec<f64>>"))]
    xi: Option<Xi>,
    /// Its xi* against the feasible set's maxima and weights.
    xi_star: Option<f64>,
    /// How many feasible candidates have a smaller xi*.
    better_candidates: Option<usize>,
    /// The gun's speed along its track, when feasible.
    speed: Option<SpeedOut>,
}

impl NaiveOut {
    fn new(n: &Assessed) -> NaiveOut {
        NaiveOut {
            position_mm: xyz(&n.position_mm),
            feasible: n.track.is_ok(),
            xi: n.track.as_ref().ok().map(|t| t.xi.clone()),
            xi_star: n.score.map(|s| s.xi_star),
            better_candidates: n.score.map(|s| s.better_candidates),
            speed: n.speed.as_ref().map(SpeedOut::from),
        }
    }
}

/// Wall time per stage of `plan`, milliseconds.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct PlanTiming {
    /// Gun poses, flange targets and the cone grid.
    setup: f64,
    /// Platform box and map.
    prune: f64,
    /// IK tracks.
    ik: f64,
    /// Weights and ranking.
    rank: f64,
    /// Gun-speed profiles of the best bases (and of every feasible one with `--rank-by
    /// speed`).
    speed: f64,
    /// The best track's smallest clearance (with `--part` or `--obstacle`).
    clearance: f64,
    /// Everything.
    total: f64,
}

impl From<&Timing> for PlanTiming {
    fn from(t: &Timing) -> PlanTiming {
        PlanTiming {
            setup: t.setup,
            prune: t.prune,
            ik: t.ik,
            rank: t.rank,
            speed: t.speed,
            clearance: t.clearance,
            total: t.total,
        }
    }
}

/// One candidate of `--all`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CandidateOut {
    #[serde(flatten)]
    base: Base,
    /// `outside_platform`, `pruned`, `infeasible`, `collision` or `feasible`.
    #[cfg_attr(test, schemars(with = "String"))]
    status: Status,
    /// Why it failed (pruned, infeasible and collision candidates).
    failure: Option<FailureOut>,
    /// Criteria of feasible candidates.
    #[cfg_attr(test, schemars(with = "Option<Vec<f64>>"))]
    xi: Option<Xi>,
    /// xi* of feasible candidates.
    xi_star: Option<f64>,
}

impl CandidateOut {
    fn new(r: &CandidateResult, cell: Option<&Cell>) -> CandidateOut {
        let feasible = r.outcome.feasible();
        CandidateOut {
            base: Base::from(&r.candidate),
            status: r.outcome.status(),
            failure: r.outcome.failure().map(|f| FailureOut::new(&f, cell)),
            xi: feasible.map(|f| f.track.xi.clone()),
            xi_star: feasible.map(|f| f.xi_star),
        }
    }
}

/// `basepos plan --format json` (method section 10).
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct PlanOut {
    /// The best base position; `null` when nothing is feasible.
    best: Option<Best>,
    /// CRITIC weights [w1, w2, w3]; `null` when nothing is feasible.
    weights: Option<Vec<f64>>,
    /// Candidate counts.
    counts: CountsOut,
    /// The `--top` best candidates, best first.
    ranking: Vec<Ranked>,
    /// The paper's naive base.
    naive: NaiveOut,
    /// Where the axis speed and acceleration limits behind `speed` come from (`null` when the
    /// robot file gives none, and then there is no speed).
    axis_limits: Option<String>,
    /// Wall time per stage, ms.
    timing_ms: PlanTiming,
    /// Wall time of reading the `--part` and `--obstacle` meshes and building their BVHs, ms
    /// (not in `timing_ms.total`); `null` without meshes.
    mesh_load_ms: Option<f64>,
    /// With `--all`: every distinct candidate in index order.
    #[serde(skip_serializing_if = "Option::is_none")]
    candidates: Option<Vec<CandidateOut>>,
    /// With `--refine`: the refined base (`null` when nothing is feasible).
    #[serde(skip_serializing_if = "Option::is_none")]
    refined: Option<Option<RefinedOut>>,
    /// Why no candidate is feasible and what to try; `null` when one is.
    diagnosis: Option<DiagnosisOut>,
    /// With `--moving` or `--conveyor`: the motion, the best pass's figures and the breaks.
    #[serde(skip_serializing_if = "Option::is_none")]
    moving: Option<MovingOut>,
}

/// Why a plan found no feasible base (docs/json.md): each candidate's first failure counted by
/// rule, the pose that stopped the most, and the next steps.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct DiagnosisOut {
    /// Distinct candidates.
    candidates: usize,
    /// Those outside the platform.
    outside_platform: usize,
    /// Candidates by the rule their first failure broke: `reach`, `map`, `joint_limit`,
    /// `wrist_margin`, `joint_step`, `configuration`, `collision` (each present).
    by_rule: std::collections::BTreeMap<String, usize>,
    /// The pose (0-based) at which the most candidates failed; `null` when none got to a pose.
    worst_pose: Option<usize>,
    /// How many candidates failed there.
    worst_pose_candidates: usize,
    /// What to try, the likeliest first: `bases_on_the_platform`, `wider_platform`,
    /// `check_and_cover`, `mount_or_yaw`, `other_candidates`, `collisions`.
    next: Vec<String>,
}

impl DiagnosisOut {
    /// The JSON of `d`.
    pub fn new(d: &basepos_planner::plan::Diagnosis) -> DiagnosisOut {
        use basepos_planner::plan::NextStep;
        DiagnosisOut {
            candidates: d.candidates,
            outside_platform: d.outside_platform,
            by_rule: basepos_planner::plan::diagnosis::RULES
                .iter()
                .map(|&r| (name_of(&r), d.count(r)))
                .collect(),
            worst_pose: d.worst_pose.map(|w| w.0),
            worst_pose_candidates: d.worst_pose.map_or(0, |w| w.1),
            next: d
                .next
                .iter()
                .map(|s| {
                    match s {
                        NextStep::BasesOnThePlatform => "bases_on_the_platform",
                        NextStep::WiderPlatform => "wider_platform",
                        NextStep::CheckAndCover => "check_and_cover",
                        NextStep::MountOrYaw => "mount_or_yaw",
                        NextStep::OtherCandidates => "other_candidates",
                        NextStep::Collisions => "collisions",
                    }
                    .to_string()
                })
                .collect(),
        }
    }
}

/// The base `--refine` found between the candidates (method section 14).
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct RefinedOut {
    /// Base position in F0, mm.
    pub position_mm: [f64; 3],
    /// Base yaw, degrees.
    pub yaw_deg: f64,
    /// Criteria [xi1, xi2, xi3] of its track (raw).
    #[cfg_attr(test, schemars(with = "Vec<f64>"))]
    pub xi: Xi,
    /// Its xi* against the grid's normalisation (the feasible set's maxima and CRITIC
    /// weights): at most the best candidate's.
    pub xi_star: f64,
    /// The set index of the candidate it started from.
    pub from_index: [usize; 3],
    /// That candidate's yaw, degrees.
    pub from_yaw_deg: f64,
    /// Bases evaluated.
    pub evaluations: usize,
    /// Wall time of the refinement, ms (not in `timing_ms.total`).
    pub time_ms: f64,
    /// Its track, one row per pose, degrees.
    pub joints_deg: Vec<[f64; 6]>,
    /// Its track's absolute margins (no clearance: it is measured for the grid's best).
    pub margins: MarginsOut,
}

impl RefinedOut {
    /// The JSON of a refinement that took `time_ms`.
    pub fn new(r: &basepos_planner::plan::Refined, time_ms: f64) -> RefinedOut {
        RefinedOut {
            position_mm: xyz(&r.position_mm),
            yaw_deg: r.yaw_deg,
            xi: r.xi.clone(),
            xi_star: r.xi_star,
            from_index: r.from_index,
            from_yaw_deg: r.from_yaw_deg,
            evaluations: r.evaluations,
            time_ms,
            joints_deg: joints_deg(&r.track),
            margins: MarginsOut::new(&r.margins, None, r.speed.as_ref(), None),
        }
    }
}

impl PlanOut {
    /// The same answer, with `--refine`'s result.
    pub fn with_refined(self, refined: Option<Option<RefinedOut>>) -> PlanOut {
        PlanOut { refined, ..self }
    }

    /// The JSON answer of a plan, with the `top` best and, with `all`, every candidate;
    /// `axis_limits` says where the speed limits come from.
    pub fn new(
        p: &Plan,
        top: usize,
        all: bool,
        axis_limits: Option<&str>,
        cell: Option<&Cell>,
    ) -> PlanOut {
        PlanOut {
            best: p.best().map(|b| Best {
                ranked: Ranked::of(&b),
                joints_deg: joints_deg(&b.feasible.track),
                clearance_mm: p.best_clearance.map(|c| c.distance_mm),
                clearance_at: p
                    .best_clearance
                    .as_ref()
                    .and_then(|c| clearance_at(c, cell)),
                margins: p.best_margins.as_ref().map(|m| {
                    let speed = b.feasible.speed.as_ref();
                    MarginsOut::new(m, p.best_clearance.as_ref(), speed, cell)
                }),
            }),
            weights: p.normalisation().map(|n| n.weights.clone()),
            counts: CountsOut::from(&p.counts),
            ranking: p.ranked().take(top).map(|b| Ranked::of(&b)).collect(),
            naive: NaiveOut::new(&p.naive),
            axis_limits: axis_limits.map(String::from),
            timing_ms: PlanTiming::from(&p.timing),
            mesh_load_ms: None,
            diagnosis: basepos_planner::plan::Diagnosis::of(p.results())
                .as_ref()
                .map(DiagnosisOut::new),
            candidates: all.then(|| {
                p.results()
                    .iter()
                    .map(|r| CandidateOut::new(r, cell))
                    .collect()
            }),
            refined: None,
            moving: None,
        }
    }

    /// The same answer, with a moving plan's figures.
    pub fn with_moving(self, moving: MovingOut) -> PlanOut {
        PlanOut {
            moving: Some(moving),
            ..self
        }
    }

    /// The same answer, with the time the meshes took to load.
    pub fn with_mesh_time(self, mesh_load_ms: Option<f64>) -> PlanOut {
        PlanOut {
            mesh_load_ms,
            ..self
        }
    }
}

/// `basepos plan --base X,Y,Z[,YAW] --format json`: one given base, scored with the same rules.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct GivenBaseOut {
    /// The base position in F0, mm.
    pub position_mm: [f64; 3],
    /// The base yaw about F0's z axis, degrees.
    pub yaw_deg: f64,
    /// Whether it has a feasible track.
    pub feasible: bool,
    /// Why not, when it has none.
    pub failure: Option<FailureOut>,
    /// Criteria [xi1, xi2, xi3] of its track (raw, not normalised).
    #[cfg_attr(test, schemars(with = "Option<Vec<f64>>"))]
    pub xi: Option<Xi>,
    /// Its xi* against the grid's feasible set (with `--grid` only; `null` otherwise or when the
    /// grid has no feasible candidate).
    pub xi_star: Option<f64>,
    /// How many feasible grid candidates have a smaller xi* (with `--grid`).
    pub better_candidates: Option<usize>,
    /// The grid's CRITIC weights used for xi* (with `--grid`).
    pub weights: Option<Vec<f64>>,
    /// Its joint track, one row per pose, degrees.
    pub joints_deg: Option<Vec<[f64; 6]>>,
    /// The gun's speed along its track.
    pub speed: Option<SpeedOut>,
    /// Its track's absolute margins, when feasible.
    pub margins: Option<MarginsOut>,
}

impl GivenBaseOut {
    /// The answer for a given base, scored against `grid` when it was planned.
    pub fn new(
        base: &Assessed,
        yaw_deg: f64,
        grid: Option<&Plan>,
        cell: Option<&Cell>,
    ) -> GivenBaseOut {
        let t = base.track.as_ref().ok();
        GivenBaseOut {
            position_mm: xyz(&base.position_mm),
            yaw_deg,
            feasible: t.is_some(),
            failure: base.track.as_ref().err().map(|f| FailureOut::new(f, cell)),
            xi: t.map(|t| t.xi.clone()),
            xi_star: base.score.map(|s| s.xi_star),
            better_candidates: base.score.map(|s| s.better_candidates),
            weights: grid.and_then(|g| g.normalisation().map(|n| n.weights.clone())),
            joints_deg: t.map(joints_deg),
            speed: base.speed.as_ref().map(SpeedOut::from),
            margins: base
                .margins
                .as_ref()
                .map(|m| MarginsOut::new(m, base.clearance.as_ref(), base.speed.as_ref(), cell)),
        }
    }
}

/// One line of a JSON batch: the segment's path and its plan's JSON, or its error.
#[derive(Serialize)]
pub struct BatchLine {
    /// The path file, as found.
    pub path: String,
    /// Why the segment was not planned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The plan, as `plan --format json` gives it.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub plan: Option<PlanOut>,
}
