//! What `--format json` prints: one `#[derive(Serialize)]` type per object, built from the
//! libraries' answers in one place each. `docs/json.md` is generated from these types (their
//! doc comments are the field descriptions; see the test at the end).

use basepos_collision::Cell;
use basepos_kinematics::Pose;
use basepos_kinematics::pose::{quaternion_wxyz, ypr_of};
use std::path::PathBuf;

use basepos_planner::check::{Coverage, Cut, Run, SegmentCheck, Verdict};
use basepos_planner::cover::{Cover, SearchedBases};
use basepos_planner::plan::{Assessed, CandidateResult, Counts, Plan, RankedBase, Status, Timing};
use basepos_planner::speed::SpeedProfile;
use basepos_planner::track::Rule;
use basepos_planner::{Candidate, Failure, Reason, Track, Xi};
use basepos_report::names;
use nalgebra::Vector3;
use serde::Serialize;

#[cfg(test)]
use schemars::JsonSchema;

fn xyz(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A candidate base: F1's origin in F0 and its yaw.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct Base {
    /// Base position in F0, mm: the robot frame F1's origin.
    pub position_mm: [f64; 3],
    /// Base yaw about F0's z axis, degrees (the base frame is Trans(p) Rz(yaw) M).
    pub yaw_deg: f64,
    /// Index within the candidate set (method section 14): cone [k, l, q], box [i, j, k],
    /// rail [i, 0, 0], a file's 0-based row [row, 0, 0]; every yaw of a position shares it.
    pub index: [usize; 3],
}

impl From<&Candidate> for Base {
    fn from(c: &Candidate) -> Base {
        Base {
            position_mm: xyz(&c.position_mm),
            yaw_deg: c.yaw_deg,
            index: c.index,
        }
    }
}

/// The gun's speed along a track (method section 12); the axis limits behind it may be a
/// stand-in (see `axis_limits` of the object). The first four figures describe the painted
/// length at speed: the painted length less the strokes' start and stop ramps, which are
/// given apart.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct SpeedOut {
    /// The programmed speed, mm/s.
    programmed_mm_s: f64,
    /// Painted length at speed over its time, mm/s.
    mean_mm_s: f64,
    /// Time-weighted standard deviation of the speed at speed, mm/s.
    std_mm_s: f64,
    /// Smallest speed at speed, mm/s.
    min_mm_s: f64,
    /// Share of the painted length at speed below 95 % of the programmed speed.
    slow_share: f64,
    /// Painted length in the start and stop ramps (from rest until the speed first reaches
    /// what the limits allow, and after it last does), mm; a `--run-up` moves them off the
    /// painted length.
    ramp_mm: f64,
    /// Time in those ramps, s.
    ramp_s: f64,
    /// Painting time (the painted length, ramps included), s.
    time_s: f64,
    /// Time of the run-ups before and after the strokes (gun off), s.
    run_up_s: f64,
    /// Time of the transitions between strokes, s.
    transition_s: f64,
    /// The axis (1-based) that slows the gun most; `null` when the programmed speed is kept.
    limiting_axis: Option<usize>,
}

impl From<&SpeedProfile> for SpeedOut {
    fn from(s: &SpeedProfile) -> SpeedOut {
        SpeedOut {
            programmed_mm_s: s.programmed_mm_s,
            mean_mm_s: s.mean_mm_s,
            std_mm_s: s.std_mm_s,
            min_mm_s: s.min_mm_s,
            slow_share: s.slow_share,
            ramp_mm: s.ramp_mm,
            ramp_s: s.ramp_s,
            time_s: s.time_s,
            run_up_s: s.run_up_s,
            transition_s: s.transition_s,
            limiting_axis: s.limiting_axis,
        }
    }
}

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
}

impl Ranked {
    fn of(r: &RankedBase) -> Ranked {
        Ranked {
            base: Base::from(r.candidate),
            xi: r.feasible.track.xi.clone(),
            xi_star: r.feasible.xi_star,
            speed: r.feasible.speed.as_ref().map(SpeedOut::from),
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
    t.joints
        .iter()
        .map(|q| std::array::from_fn(|j| q[j].to_degrees()))
        .collect()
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

/// Why a candidate is not feasible.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct FailureOut {
    /// The pose (0-based) at which its furthest-reaching track failed; `null` for a collision
    /// of the pedestal, which does not depend on any pose.
    pub pose: Option<usize>,
    /// The rule: `reach`, `joint_limit`, `wrist_margin`, `joint_step`, `configuration` (none in
    /// the track's configuration at a stroke's first pose), `map` or `collision`.
    #[cfg_attr(test, schemars(with = "String"))]
    pub reason: Rule,
    /// The joint (1-based) for `joint_limit` and `joint_step`.
    pub joint: Option<usize>,
    /// For `collision`: the robot solid (its name in the robot file).
    pub solid: Option<String>,
    /// For `collision`: what it came too close to, `part NAME`, `obstacle NAME` or `robot
    /// SOLID`.
    pub object: Option<String>,
}

impl FailureOut {
    /// The JSON form of `f`; `cell` names the solids and objects of a collision.
    pub fn new(f: &Failure, cell: Option<&Cell>) -> FailureOut {
        let names = match (f.reason, cell) {
            (Reason::Collision(c), Some(cell)) => Some(names::contact(cell, &c)),
            _ => None,
        };
        FailureOut {
            pose: (!names.as_ref().is_some_and(|n| n.solid_is_static)).then_some(f.pose),
            reason: f.reason.rule(),
            joint: f.reason.joint(),
            solid: names.as_ref().map(|n| n.solid.clone()),
            object: names.map(|n| n.other),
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
        let name = |r| {
            serde_json::to_value(r)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default()
        };
        DiagnosisOut {
            candidates: d.candidates,
            outside_platform: d.outside_platform,
            by_rule: basepos_planner::plan::diagnosis::RULES
                .iter()
                .map(|&r| (name(r), d.count(r)))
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
            weights: p.normalisation.as_ref().map(|n| n.weights.clone()),
            counts: CountsOut::from(&p.counts),
            ranking: p.ranked().take(top).map(|b| Ranked::of(&b)).collect(),
            naive: NaiveOut::new(&p.naive),
            axis_limits: axis_limits.map(String::from),
            timing_ms: PlanTiming::from(&p.timing),
            mesh_load_ms: None,
            diagnosis: basepos_planner::plan::Diagnosis::of(&p.results)
                .as_ref()
                .map(DiagnosisOut::new),
            candidates: all.then(|| {
                p.results
                    .iter()
                    .map(|r| CandidateOut::new(r, cell))
                    .collect()
            }),
            refined: None,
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
            weights: grid.and_then(|g| g.normalisation.as_ref().map(|n| n.weights.clone())),
            joints_deg: t.map(joints_deg),
            speed: base.speed.as_ref().map(SpeedOut::from),
            margins: base
                .margins
                .as_ref()
                .map(|m| MarginsOut::new(m, base.clearance.as_ref(), base.speed.as_ref(), cell)),
        }
    }
}

/// How much of the segment one candidate reaches.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CoverageOut {
    /// Largest share of poses the map allows from one candidate (an upper bound).
    map_bound: f64,
    /// Share of poses that candidate reaches exactly, each on its own.
    exact: f64,
    #[serde(flatten)]
    base: Base,
}

impl From<&Coverage> for CoverageOut {
    fn from(c: &Coverage) -> CoverageOut {
        CoverageOut {
            map_bound: c.prefilter_bound,
            exact: c.exact,
            base: Base::from(&c.candidate),
        }
    }
}

/// One contiguous run of the path that one base can paint.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct RunOut {
    /// First pose, 0-based.
    first: usize,
    /// Last pose, 0-based, inclusive.
    last: usize,
    #[serde(flatten)]
    base: Base,
    /// Its xi* within the run's own plan.
    xi_star: f64,
    /// Why it cannot take the next pose (pose counted in the whole segment), from the base the
    /// search found for it; `null` for the last run.
    ends_because: Option<FailureOut>,
}

impl RunOut {
    fn new(r: &Run, cell: Option<&Cell>) -> RunOut {
        RunOut {
            first: r.first,
            last: r.last,
            base: Base::from(&r.best),
            xi_star: r.xi_star,
            ends_because: r.ends_because.as_ref().map(|f| FailureOut::new(f, cell)),
        }
    }
}

/// Wall time of `check`, milliseconds.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CheckTiming {
    /// The verdict.
    verdict: f64,
    /// The cut into runs.
    cut: f64,
}

/// `basepos check --format json` (method section 9).
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CheckOut {
    /// Whether one base paints the whole segment.
    feasible: bool,
    /// Whether the map alone proved "infeasible" (certain).
    certain_by_map: bool,
    /// A feasible base when there is one.
    witness: Option<Base>,
    /// When infeasible: how much one candidate reaches.
    coverage: Option<CoverageOut>,
    /// When infeasible: the fewest feasible runs in path order (empty when some pose is
    /// reachable from no candidate of its own grid; for a target set, always empty).
    runs: Vec<RunOut>,
    /// Whether `runs` covers the segment: false when the cut stopped after 64 runs.
    runs_complete: bool,
    /// Wall time, ms.
    timing_ms: CheckTiming,
}

impl CheckOut {
    /// The JSON answer of a check; `cell` names the solids and objects of collisions.
    pub fn new(c: &SegmentCheck, cell: Option<&Cell>) -> CheckOut {
        let (witness, certain_by_map, coverage, runs_complete) = match &c.verdict {
            Verdict::Feasible { witness, .. } => (Some(Base::from(witness)), false, None, true),
            Verdict::Infeasible {
                certain_by_prefilter,
                coverage,
                cut,
            } => (
                None,
                *certain_by_prefilter,
                coverage.as_ref().map(CoverageOut::from),
                !matches!(
                    cut,
                    Cut::Runs {
                        complete: false,
                        ..
                    }
                ),
            ),
        };
        CheckOut {
            feasible: c.feasible(),
            certain_by_map,
            witness,
            coverage,
            runs: c.runs().iter().map(|r| RunOut::new(r, cell)).collect(),
            runs_complete,
            timing_ms: CheckTiming {
                verdict: c.timing_ms.0,
                cut: c.timing_ms.1,
            },
        }
    }
}

/// A pose in F1.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct PoseOut {
    /// Position, mm.
    position_mm: [f64; 3],
    /// Yaw, pitch, roll (R = Rz Ry Rx), degrees.
    ypr_deg: [f64; 3],
    /// Unit quaternion [w, x, y, z].
    quaternion_wxyz: [f64; 4],
    /// Rotation matrix, row by row.
    matrix: [[f64; 3]; 3],
}

impl From<&Pose> for PoseOut {
    fn from(p: &Pose) -> PoseOut {
        let m = p.rotation.matrix();
        PoseOut {
            position_mm: xyz(&p.translation.vector),
            ypr_deg: ypr_of(&p.rotation).map(f64::to_degrees),
            quaternion_wxyz: quaternion_wxyz(&p.rotation),
            matrix: std::array::from_fn(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]),
        }
    }
}

/// `basepos robot fk --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct FkOut {
    /// The flange pose.
    pub flange: PoseOut,
    /// The tool centre point.
    pub tcp: PoseOut,
}

/// One IK solution.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct IkSolution {
    /// Joint values q1..q6, degrees.
    pub joints_deg: [f64; 6],
    /// Whether q5 keeps the wrist margin.
    pub wrist_ok: bool,
}

/// `basepos robot ik --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct IkOut {
    /// Every solution within the joint limits, in branch order.
    pub solutions: Vec<IkSolution>,
}

/// The map's grid.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MapGrid {
    /// Position cell side, mm.
    pub cell_mm: f64,
    /// Cells along the radius.
    pub n_r: usize,
    /// Cells along z.
    pub n_z: usize,
    /// Lowest z, mm.
    pub z_min_mm: f64,
    /// Direction cells per axis.
    pub direction_cells: usize,
}

/// The map's build steps.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MapSteps {
    /// Largest step of q2 and q2 + q3, degrees.
    pub arm_step_deg: f64,
    /// Largest step of q4 and q5, degrees.
    pub wrist_step_deg: f64,
}

/// The map's build figures.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MapStats {
    /// Configurations sampled.
    pub samples: u64,
    /// Build time, s.
    pub build_seconds: f64,
    /// Direction bits set.
    pub set_bits: u64,
    /// Dilation bound of positions, mm.
    pub eps_position_mm: f64,
    /// Dilation bound of directions (chord of the unit sphere).
    pub eps_direction: f64,
}

/// `basepos map info --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MapInfoOut {
    /// Map file format version.
    pub format_version: u32,
    /// Hash of the robot model it was built for, hexadecimal.
    pub robot_hash: String,
    /// Whether that is the robot asked (`--robot`, default the bundled one).
    pub matches_robot: bool,
    /// File size, bytes.
    pub file_bytes: usize,
    /// Grid.
    pub grid: MapGrid,
    /// Build steps.
    pub settings: MapSteps,
    /// Build figures.
    pub stats: MapStats,
}

/// `basepos map validate --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct ValidateOut {
    /// Random admissible configurations tried.
    pub samples: usize,
    /// Reachable flange poses the map rejected (must be 0).
    pub misses: usize,
    /// Seed of the sampler.
    pub seed: u64,
    /// Wall time, ms.
    pub ms: f64,
}

/// A station's base.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct StationBase {
    #[serde(flatten)]
    base: Base,
    /// Its xi* in the station's own plan (`null` for a target-set station whose own plan finds
    /// no base: the base is then the pool base that reaches its targets).
    xi_star: Option<f64>,
}

/// One station of `cover`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct StationOut {
    /// The poses it paints: 0-based indices into the input, in input order.
    poses: Vec<usize>,
    /// Its base.
    base: StationBase,
    /// Its path file under `--out-dir` (`null` without).
    path_file: Option<String>,
}

/// Wall time of `cover`, milliseconds.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CoverTiming {
    /// Everything but writing the files.
    pub total: f64,
}

/// `basepos cover --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CoverOut {
    /// Stations in visiting order (the least platform travel).
    stations: Vec<StationOut>,
    /// Number of stations.
    count: usize,
    /// A lower bound on the number of stations: poses that no base of the candidate pool
    /// reaches together, by the map.
    lower_bound: usize,
    /// Whether `count` equals `lower_bound` (then it is minimal over the pool).
    minimal: bool,
    /// Poses no station paints (0-based): reachable from none of the bases `searched`.
    uncovered: Vec<usize>,
    /// The candidate bases searched, which `uncovered` is said of.
    searched: SearchedOut,
    /// Platform travel through the stations in order, mm.
    travel_mm: f64,
    /// Wall time, ms.
    timing_ms: CoverTiming,
}

impl CoverOut {
    /// The cover's JSON, with each station's path file under `--out-dir` (`None` without).
    pub fn new(found: &Cover, files: &[Option<PathBuf>]) -> CoverOut {
        CoverOut {
            stations: found
                .stations
                .iter()
                .zip(files)
                .map(|(s, f)| StationOut {
                    poses: s.poses.clone(),
                    base: StationBase {
                        base: Base::from(&s.base),
                        xi_star: s.xi_star,
                    },
                    path_file: f.as_ref().map(|p| p.display().to_string()),
                })
                .collect(),
            count: found.stations.len(),
            lower_bound: found.lower_bound,
            minimal: found.lower_bound == found.stations.len(),
            uncovered: found.uncovered.clone(),
            searched: SearchedOut::from(found.searched),
            travel_mm: found.travel_mm,
            timing_ms: CoverTiming {
                total: found.timing_ms,
            },
        }
    }
}

/// The candidate bases a cover searched.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct SearchedOut {
    /// `cone_grids` (each patch's own cone grid), `rail`, `lattice` or `listed`.
    set: &'static str,
    /// How many bases the set held (`None` for the cone grids, one per patch).
    bases: Option<usize>,
}

impl From<SearchedBases> for SearchedOut {
    fn from(s: SearchedBases) -> SearchedOut {
        let (set, bases) = match s {
            SearchedBases::ConeGrids => ("cone_grids", None),
            SearchedBases::Rail(n) => ("rail", Some(n)),
            SearchedBases::Lattice(n) => ("lattice", Some(n)),
            SearchedBases::Listed(n) => ("listed", Some(n)),
        };
        SearchedOut { set, bases }
    }
}

/// Sorted pose indices as ranges: `0-147, 150, 152-160`.
pub fn index_ranges(indices: &[usize]) -> String {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for &i in indices {
        match runs.last_mut() {
            Some((_, end)) if *end + 1 == i => *end = i,
            _ => runs.push((i, i)),
        }
    }
    let run = |&(a, b): &(usize, usize)| {
        if a == b {
            a.to_string()
        } else {
            format!("{a}-{b}")
        }
    };
    runs.iter().map(run).collect::<Vec<_>>().join(", ")
}

/// The JSON name of a unit enum's value (a status, a rule), for text output.
pub fn name_of<T: Serialize>(value: &T) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        _ => String::new(),
    }
}

/// One JSON line of any of these types (for `say!`).
pub fn to_json<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value).expect("output types serialise")
}

#[cfg(test)]
mod ranges_tests {
    use super::index_ranges;

    #[test]
    fn runs_of_consecutive_poses_are_ranges() {
        assert_eq!(index_ranges(&[]), "");
        assert_eq!(index_ranges(&[4]), "4");
        assert_eq!(index_ranges(&(0..148).collect::<Vec<_>>()), "0-147");
        assert_eq!(index_ranges(&[0, 1, 2, 5, 7, 8]), "0-2, 5, 7-8");
    }
}

#[cfg(test)]
mod tests {
    //! `docs/json.md` is generated from the types above: this test writes it afresh when
    //! `BASEPOS_BLESS=1` and otherwise fails when the file differs from the types.
    use super::*;
    use serde_json::Value;

    fn type_name(schema: &Value) -> String {
        if let Some(r) = schema.get("$ref").and_then(Value::as_str) {
            return format!("object ({})", r.rsplit('/').next().unwrap_or(r));
        }
        if let Some(any) = schema.get("anyOf").and_then(Value::as_array) {
            let parts: Vec<String> = any.iter().map(type_name).collect();
            return parts.join(" or ");
        }
        let kind = |t: &Value| match t.as_str() {
            Some("array") => {
                let item = schema.get("items").map_or("?".to_string(), type_name);
                match (schema.get("minItems"), schema.get("maxItems")) {
                    (Some(a), Some(b)) if a == b => format!("array of {a} {item}"),
                    _ => format!("array of {item}"),
                }
            }
            Some(other) => other.to_string(),
            None => "?".into(),
        };
        match schema.get("type") {
            Some(Value::Array(types)) => types.iter().map(kind).collect::<Vec<_>>().join(" or "),
            Some(t) => kind(t),
            None => "any".into(),
        }
        .replace("integer", "whole number")
    }

    fn table(title: &str, schema: &Value, out: &mut String) {
        out.push_str(&format!("\n### {title}\n\n"));
        if let Some(d) = schema.get("description").and_then(Value::as_str) {
            out.push_str(&format!("{}\n\n", d.replace('\n', " ")));
        }
        out.push_str("| field | type | meaning |\n| --- | --- | --- |\n");
        let props = schema["properties"].as_object().expect("an object");
        for (name, p) in props {
            let desc = p
                .get("description")
                .and_then(Value::as_str)
                .unwrap_or("")
                .replace('\n', " ");
            out.push_str(&format!("| `{name}` | {} | {desc} |\n", type_name(p)));
        }
    }

    fn document<T: JsonSchema>(command: &str, out: &mut String) {
        let schema = schemars::schema_for!(T);
        let v = schema.as_value();
        let empty = Value::Object(Default::default());
        let defs = v.get("$defs").unwrap_or(&empty);
        out.push_str(&format!("\n## `{command}`\n"));
        table("the object", v, out);
        if let Some(d) = defs.as_object() {
            for (name, s) in d {
                table(name, s, out);
            }
        }
    }

    #[test]
    fn json_docs_are_generated_from_the_types() {
        let mut text = String::from(
            "# JSON output\n\n\
             Generated from the output types in `crates/cli/src/output.rs` (their doc comments) by\n\
             `BASEPOS_BLESS=1 cargo test --release -p basepos-commands json_docs`; do not edit by hand.\n\
             Every command prints one JSON object on one line with `--format json`. Lengths are\n\
             millimetres, angles degrees, positions in F0 unless a field says otherwise; `null`\n\
             stands for \"none\". Objects are listed with their fields in alphabetical order.\n",
        );
        document::<PlanOut>("basepos plan", &mut text);
        document::<GivenBaseOut>("basepos plan --base", &mut text);
        document::<CheckOut>("basepos check", &mut text);
        document::<CoverOut>("basepos cover", &mut text);
        document::<FkOut>("basepos robot fk", &mut text);
        document::<IkOut>("basepos robot ik", &mut text);
        document::<MapInfoOut>("basepos map info", &mut text);
        document::<ValidateOut>("basepos map validate", &mut text);
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/json.md");
        if std::env::var_os("BASEPOS_BLESS").is_some() {
            std::fs::write(path, &text).unwrap();
        }
        let current = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            current == text,
            "docs/json.md is out of date: run BASEPOS_BLESS=1 cargo test --release -p basepos-commands json_docs"
        );
    }
}
