//! `basepos booth --format json`: the cycle, its bound, each robot's stations, runs and
//! timeline, the interlocks and what nobody paints (docs/booth.md).

use basepos_booth::{BoothPlan, Conflict, State};
use serde::Serialize;

#[cfg(test)]
use schemars::JsonSchema;

use super::{degrees, searched_words, xyz};

/// Largest step between a timeline's samples, s.
pub const TIMELINE_STEP_S: f64 = 0.05;

/// `basepos booth --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct BoothOut {
    /// The cycle time: when the last robot finishes, s.
    pub cycle_s: f64,
    /// A lower bound of any cycle of these robots' stations, s: the larger of the shared and
    /// the one-robot bounds (docs/booth.md, "The bound").
    pub lower_bound_s: f64,
    /// The shortest painting time of everything over the number of robots, s.
    pub shared_bound_s: f64,
    /// The painting time of what only one robot reaches (the largest), s.
    pub only_one_bound_s: f64,
    /// `cycle_s / lower_bound_s - 1`: how far above the bound the cycle is (0 at the bound).
    pub gap: Option<f64>,
    /// The clearance kept between any two robots' solids, mm.
    pub clearance_mm: f64,
    /// The smallest distance between two robots' solids over the whole cycle (at the instants
    /// checked), mm; `null` with one robot.
    pub min_robot_distance_mm: Option<f64>,
    /// When and between which robots it occurs.
    pub closest: Option<ClosestOut>,
    /// Each robot, in `[[robot]]` order.
    pub robots: Vec<BoothRobotOut>,
    /// Each robot's timeline, in `[[robot]]` order.
    pub timeline: Vec<TimelineOut>,
    /// The interlocks.
    pub interlocks: Vec<InterlockOut>,
    /// The first instant at which two robots would come too close without interlocks (or could
    /// not be proven not to).
    pub naive_conflict: Option<ConflictOut>,
    /// Where two robots come closest in the schedule without interlocks, mm (negative: their
    /// solids would overlap), at the instants checked.
    pub naive_closest: Option<ConflictOut>,
    /// Poses no robot can paint, per work (empty when all is painted).
    pub unassigned: Vec<UnassignedOut>,
    /// Wall time of the plan, ms.
    pub timing_ms: f64,
}

/// Where two robots come closest.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct ClosestOut {
    /// When, s.
    pub t_s: f64,
    /// The two robots' names.
    pub robots: [String; 2],
}

/// Two robots too close.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct ConflictOut {
    /// When, s.
    pub t_s: f64,
    /// The two robots' names.
    pub robots: [String; 2],
    /// Their distance, mm (negative: the solids overlap).
    pub distance_mm: f64,
}

/// One robot's answer.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct BoothRobotOut {
    /// Its name.
    pub name: String,
    /// Time painting, moving and in transitions, s.
    pub busy_s: f64,
    /// Time waiting at interlocks, s.
    pub wait_s: f64,
    /// When it finishes, s.
    pub end_s: f64,
    /// Its stations, in the order it visits them.
    pub stations: Vec<BoothStationOut>,
}

/// A station: where the robot stands and its runs there.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct BoothStationOut {
    /// Base position (F1's origin in F0), mm.
    pub position_mm: [f64; 3],
    /// Base yaw, degrees.
    pub yaw_deg: f64,
    /// Its runs, in painting order.
    pub runs: Vec<BoothRunOut>,
}

/// A run: poses `first..=last` of one work, painted from the station.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct BoothRunOut {
    /// The work: 0-based index into `[[work]]`.
    pub work: usize,
    /// The first pose, 0-based in the work file's order.
    pub first: usize,
    /// The last pose, inclusive.
    pub last: usize,
    /// When each pose is painted, s from the cycle's start.
    pub t_s: Vec<f64>,
    /// The joints at each pose, degrees, one row per pose.
    pub joints_deg: Vec<[f64; 6]>,
}

/// Where a robot is over the cycle.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct TimelineOut {
    /// The robot's name.
    pub robot: String,
    /// Samples at most 50 ms apart from 0 to the cycle's end.
    pub samples: Vec<SampleOut>,
}

/// Where a robot is at one instant (painting, moving, waiting or done).
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct SampleOut {
    /// The instant, s.
    pub t_s: f64,
    /// Base position, mm.
    pub position_mm: [f64; 3],
    /// Base yaw, degrees.
    pub yaw_deg: f64,
    /// Joints, degrees.
    pub joints_deg: [f64; 6],
}

/// A run named by its work and poses.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct ZoneRunOut {
    /// The work.
    pub work: usize,
    /// Its first pose.
    pub first: usize,
    /// Its last pose.
    pub last: usize,
}

/// An interlock: `waits` holds before its run until `leaves` has painted its own.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct InterlockOut {
    /// Its number: the programs' `sync{id}` and `tl{id}`.
    pub id: usize,
    /// The robot that waits, then the one it waits for.
    pub robots: [String; 2],
    /// The zone: the waiting robot's next run, then the run the other finishes first.
    pub zone: [Option<ZoneRunOut>; 2],
    /// How long the waiting robot waits, s.
    pub wait_s: f64,
}

/// Poses of one work that no robot paints.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct UnassignedOut {
    /// The work.
    pub work: usize,
    /// The poses (0-based).
    pub poses: Vec<usize>,
    /// What was searched: each robot's candidate bases, in words.
    pub searched: Vec<String>,
}

fn sample(t: f64, s: &State, yaw_deg: f64) -> SampleOut {
    SampleOut {
        t_s: t,
        position_mm: xyz(&s.base_mm),
        yaw_deg,
        joints_deg: degrees(&s.joints),
    }
}

impl BoothOut {
    /// The JSON answer of `plan`, which took `timing_ms`.
    pub fn new(plan: &BoothPlan, clearance_mm: f64, timing_ms: f64) -> BoothOut {
        let names: Vec<String> = plan.robots.iter().map(|r| r.name.clone()).collect();
        let pair = |r: [usize; 2]| [names[r[0]].clone(), names[r[1]].clone()];
        let conflict = |c: &Conflict| ConflictOut {
            t_s: c.t_s,
            robots: pair(c.robots),
            distance_mm: c.distance_mm,
        };
        let bound = plan.bound.bound_s;
        BoothOut {
            cycle_s: plan.cycle_s,
            lower_bound_s: bound,
            shared_bound_s: plan.bound.shared_s,
            only_one_bound_s: plan.bound.only_one_s,
            gap: (bound > 0.0).then(|| plan.cycle_s / bound - 1.0),
            clearance_mm,
            min_robot_distance_mm: plan.closest.map(|c| c.distance_mm),
            closest: plan.closest.map(|c| ClosestOut {
                t_s: c.t_s,
                robots: pair(c.robots),
            }),
            robots: plan.robots.iter().map(robot).collect(),
            timeline: timelines(plan),
            interlocks: plan
                .interlocks
                .iter()
                .map(|l| InterlockOut {
                    id: l.id,
                    robots: pair([l.waits, l.leaves]),
                    zone: [zone(l.waits_run), zone(l.leaves_run)],
                    wait_s: l.wait_s,
                })
                .collect(),
            naive_conflict: plan.naive_conflict.as_ref().map(conflict),
            naive_closest: plan.naive_closest.map(|c| ConflictOut {
                t_s: c.t_s,
                robots: pair(c.robots),
                distance_mm: c.distance_mm,
            }),
            unassigned: plan
                .unassigned
                .iter()
                .enumerate()
                .filter(|(_, p)| !p.is_empty())
                .map(|(work, poses)| UnassignedOut {
                    work,
                    poses: poses.clone(),
                    searched: plan
                        .searched
                        .iter()
                        .zip(&plan.robots)
                        .map(|(s, r)| searched_words(*s, r.stations.first().map(|s| s.yaw_deg)))
                        .collect(),
                })
                .collect(),
            timing_ms,
        }
    }
}

fn zone(run: Option<(usize, usize, usize)>) -> Option<ZoneRunOut> {
    run.map(|(work, first, last)| ZoneRunOut { work, first, last })
}

fn robot(r: &basepos_booth::RobotPlan) -> BoothRobotOut {
    BoothRobotOut {
        name: r.name.clone(),
        busy_s: r.busy_s,
        wait_s: r.wait_s,
        end_s: r.end_s,
        stations: r
            .stations
            .iter()
            .map(|s| BoothStationOut {
                position_mm: xyz(&s.position_mm),
                yaw_deg: s.yaw_deg,
                runs: s
                    .runs
                    .iter()
                    .map(|run| BoothRunOut {
                        work: run.work,
                        first: run.first,
                        last: run.last,
                        t_s: run.t_s.clone(),
                        joints_deg: run.joints.iter().map(degrees).collect(),
                    })
                    .collect(),
            })
            .collect(),
    }
}

fn timelines(plan: &BoothPlan) -> Vec<TimelineOut> {
    (0..plan.robots.len())
        .map(|r| {
            let yaw = plan.robots[r].stations.first().map_or(0.0, |s| s.yaw_deg);
            TimelineOut {
                robot: plan.robots[r].name.clone(),
                samples: plan
                    .timeline(r, TIMELINE_STEP_S)
                    .iter()
                    .map(|(t, s)| sample(*t, s, yaw))
                    .collect(),
            }
        })
        .collect()
}
