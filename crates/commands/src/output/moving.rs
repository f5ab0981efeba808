//! The JSON of a moving pass (`plan --moving`, `--conveyor`; docs/json.md): per pose of a
//! candidate with a track, where the base is and when the pose is painted; and the pass's
//! figures, the tracking window and where the passes broke.

use basepos_planner::moving::{Break, MovingPlan, PassMotion, RailMotion};
use serde::Serialize;

#[cfg(test)]
use schemars::JsonSchema;

use super::*;

/// Per pose of a moving pass, beside `joints_deg`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct PoseMotionOut {
    /// The base at each pose in the cell frame F0, mm.
    pub base_mm: Vec<[f64; 3]>,
    /// The distance along the rail from its first end at each pose, mm (`null` without a rail).
    pub rail_mm: Option<Vec<f64>>,
    /// The time each pose is painted, s from the pass's start.
    pub t_s: Vec<f64>,
    /// How far the part has moved at each pose, F0 mm (`null` without a conveyor).
    pub part_offset_mm: Option<Vec<[f64; 3]>>,
}

impl PoseMotionOut {
    /// The per-pose figures of `m`.
    pub fn new(m: &PassMotion) -> PoseMotionOut {
        PoseMotionOut {
            base_mm: m.base_mm.iter().map(xyz).collect(),
            rail_mm: m.rail.as_ref().map(|r| r.rail_mm.clone()),
            t_s: m.t_s.clone(),
            part_offset_mm: m
                .part_offset_mm
                .as_ref()
                .map(|o| o.iter().map(xyz).collect()),
        }
    }
}

/// The rail a moving plan drove.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct RailOut {
    /// Its first end (rail position 0), F0 mm.
    pub from_mm: [f64; 3],
    /// Its other end, F0 mm.
    pub to_mm: [f64; 3],
    /// Its length, mm.
    pub length_mm: f64,
    /// The grid of rail positions the profile was searched on, mm.
    pub step_mm: f64,
    /// Its speed limit, mm/s.
    pub speed_limit_mm_s: f64,
    /// Its acceleration limit, mm/s^2.
    pub accel_limit_mm_s2: f64,
    /// Whether it moved one way only.
    pub monotone: bool,
}

impl From<&RailMotion> for RailOut {
    fn from(r: &RailMotion) -> RailOut {
        RailOut {
            from_mm: xyz(&r.from_mm),
            to_mm: xyz(&r.to_mm),
            length_mm: r.length_mm(),
            step_mm: r.step_mm,
            speed_limit_mm_s: r.speed_mm_s,
            accel_limit_mm_s2: r.accel_mm_s2,
            monotone: r.monotone,
        }
    }
}

/// Where the part is when the best pass starts and ends painting (with a conveyor).
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct TrackingWindowOut {
    /// The part's offset from its place in the path file at the first pose, mm (0 at t = 0).
    pub start_offset_mm: [f64; 3],
    /// Its offset at the last pose, mm.
    pub end_offset_mm: [f64; 3],
    /// The time of the last pose, s.
    pub duration_s: f64,
}

/// The best pass's figures.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct PassOut {
    /// The time of the last pose, s (transitions included).
    pub duration_s: f64,
    /// The rail's travel, mm (0 without a rail).
    pub rail_travel_mm: f64,
    /// The rail positions it used, mm (lowest, highest; `null` without a rail).
    pub rail_range_mm: Option<[f64; 2]>,
    /// The largest rail speed, mm/s (`null` without a rail).
    pub rail_peak_speed_mm_s: Option<f64>,
    /// The largest rail acceleration, mm/s^2 (`null` without a rail).
    pub rail_peak_accel_mm_s2: Option<f64>,
    /// The rail speed at each pose, mm/s, signed along the rail (`null` without a rail).
    pub rail_speed_mm_s: Option<Vec<f64>>,
    /// Rounds of track and timing until the part's place agreed (1 without a conveyor).
    pub rounds: usize,
    /// How far the part's place the track was solved for lies from the timing's, mm.
    pub part_gap_mm: f64,
    /// With a conveyor: where the part is when painting starts and ends.
    pub tracking_window: Option<TrackingWindowOut>,
}

impl PassOut {
    fn new(m: &PassMotion) -> PassOut {
        let rail = m.rail.as_ref();
        let duration_s = m.t_s.last().copied().unwrap_or(0.0);
        PassOut {
            duration_s,
            rail_travel_mm: m.travel_mm(),
            rail_range_mm: rail.map(|r| {
                let (lo, hi) = r.range_mm();
                [lo, hi]
            }),
            rail_peak_speed_mm_s: rail.map(|r| r.peak_speed_mm_s),
            rail_peak_accel_mm_s2: rail.map(|r| r.peak_accel_mm_s2),
            rail_speed_mm_s: rail.map(|r| r.speed_mm_s.clone()),
            rounds: m.rounds,
            part_gap_mm: m.part_gap_mm,
            tracking_window: m.part_offset_mm.as_ref().and_then(|o| {
                Some(TrackingWindowOut {
                    start_offset_mm: xyz(o.first()?),
                    end_offset_mm: xyz(o.last()?),
                    duration_s,
                })
            }),
        }
    }
}

/// Where one candidate's pass broke.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct BreakOut {
    /// The candidate's set index.
    pub index: [usize; 3],
    /// Its yaw, degrees.
    pub yaw_deg: f64,
    /// The pose (0-based) where it broke.
    pub pose: usize,
    /// The rule: `reach`, `map`, `joint_limit`, `wrist_margin`, `joint_step`,
    /// `configuration`, `collision` or `rail_speed`.
    pub rule: String,
    /// The rail positions searched, mm from the first end (`null` without a rail).
    pub tried_mm: Option<[f64; 2]>,
    /// With `rail_speed`: the positions that reach the pose, mm.
    pub reachable_mm: Option<[f64; 2]>,
    /// With `rail_speed`: the positions the rail can be at by then, mm.
    pub attainable_mm: Option<[f64; 2]>,
}

impl BreakOut {
    fn new(c: &basepos_planner::Candidate, b: &Break) -> BreakOut {
        let pair = |p: (f64, f64)| [p.0, p.1];
        BreakOut {
            index: c.index,
            yaw_deg: c.yaw_deg,
            pose: b.failure.pose,
            rule: name_of(&b.failure.reason.rule()),
            tried_mm: b.tried_mm.map(pair),
            reachable_mm: b.rail_speed.map(|r| pair(r.0)),
            attainable_mm: b.rail_speed.map(|r| pair(r.1)),
        }
    }
}

/// `moving` in `basepos plan --moving --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MovingOut {
    /// The rail driven (`null` for a fixed base on a conveyor).
    pub rail: Option<RailOut>,
    /// The conveyor's velocity, F0 mm/s (zero without one).
    pub conveyor_mm_s: [f64; 3],
    /// The best pass's figures (`null` when no pass is feasible).
    pub best: Option<PassOut>,
    /// Every candidate whose pass broke, where and why.
    pub breaks: Vec<BreakOut>,
    /// How far the part moves over the pass at the programmed speed (transitions as straight
    /// moves at it): the tracking window a pass needs at least, mm (0 without a conveyor).
    pub nominal_part_travel_mm: f64,
}

impl MovingOut {
    /// The JSON of `m`.
    pub fn new(m: &MovingPlan) -> MovingOut {
        MovingOut {
            rail: m.motion.rail.as_ref().map(RailOut::from),
            conveyor_mm_s: xyz(&m.motion.conveyor_mm_s),
            best: m.best_motion().map(PassOut::new),
            breaks: m
                .plan
                .results()
                .iter()
                .zip(&m.breaks)
                .filter_map(|(r, b)| Some(BreakOut::new(&r.candidate, b.as_ref()?)))
                .collect(),
            nominal_part_travel_mm: m.motion.conveyor_mm_s.norm() * m.nominal_s,
        }
    }
}

/// One pass of `basepos cover --moving --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct PassEntryOut {
    /// Its first pose in the input (0-based).
    pub first: usize,
    /// Its last pose in the input (0-based).
    pub last: usize,
    /// Its pose count.
    pub poses: usize,
    /// The robot's yaw on the rail, degrees.
    pub yaw_deg: f64,
    /// Its xi* within its own plan.
    pub xi_star: f64,
    /// Its figures, as `plan --moving` gives them.
    #[serde(flatten)]
    pub pass: PassOut,
    /// With `--out-dir`: its path file.
    pub path_file: Option<String>,
}

/// `basepos cover --moving --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MovingCoverOut {
    /// The passes, in path order.
    pub passes: Vec<PassEntryOut>,
    /// How many.
    pub count: usize,
    /// No cut of the path into consecutive passes has fewer (the relaxation's greedy cut, on
    /// the rail's grid, at the programmed speed).
    pub lower_bound: usize,
    /// Whether `count` is the lower bound.
    pub minimal: bool,
    /// The first pose no pass can start at (the poses from it are not painted); `null` when
    /// every pose is.
    pub unpainted_from: Option<usize>,
    /// The rail.
    pub rail: Option<RailOut>,
    /// The passes' durations added, s (the moves between passes not included).
    pub duration_s: f64,
}

impl MovingCoverOut {
    /// The JSON of `c`, with each pass's path file when written.
    pub fn new(
        c: &basepos_planner::moving::MovingCover,
        files: &[Option<String>],
    ) -> MovingCoverOut {
        let passes: Vec<PassEntryOut> = c
            .passes
            .iter()
            .zip(files)
            .filter_map(|(p, file)| {
                let best = p.plan.plan.best()?;
                let motion = best.feasible.motion.as_deref()?;
                Some(PassEntryOut {
                    first: p.poses.start,
                    last: p.poses.end - 1,
                    poses: p.poses.len(),
                    yaw_deg: best.candidate.yaw_deg,
                    xi_star: best.feasible.xi_star,
                    pass: PassOut::new(motion),
                    path_file: file.clone(),
                })
            })
            .collect();
        MovingCoverOut {
            count: passes.len(),
            duration_s: passes.iter().map(|p| p.pass.duration_s).sum::<f64>() + 0.0,
            passes,
            lower_bound: c.lower_bound,
            minimal: c.passes.len() == c.lower_bound && c.unpainted_from.is_none(),
            unpainted_from: c.unpainted_from,
            rail: c
                .passes
                .first()
                .and_then(|p| p.plan.motion.rail.as_ref())
                .map(RailOut::from),
        }
    }
}
