//! A booth planned: reach, assignment, schedule, interlocks, in that order, and the answer as
//! the robots' stations and runs, the cycle and its bound, the interlocks and what nobody
//! paints.

use basepos_kinematics::{Joints, Robot};
use basepos_planner::candidates::CandidateSet;
use basepos_planner::cover::SearchedBases;
use nalgebra::Vector3;

use crate::BoothError;
use crate::assign::{Assignment, improve, initial};
use crate::bound::{LowerBound, lower_bound};
use crate::interlock::{naive, resolve};
use crate::meet::{Body, Closest, Conflict};
use crate::moves::MoveModel;
use crate::reach::{BoothRobot, BoothWork, Reach, reach};
use crate::schedule::{Activity, ActivityKind, RunRef, Schedule, activities, runs_of};

/// A run in the answer: poses `first..=last` of work `work`, painted at `t_s` with `joints`.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The work (index into the booth's works).
    pub work: usize,
    /// Its first pose (0-based, the work file's order).
    pub first: usize,
    /// Its last pose, inclusive.
    pub last: usize,
    /// When each pose is painted, s from the cycle's start.
    pub t_s: Vec<f64>,
    /// The joints at each pose, radians.
    pub joints: Vec<Joints>,
}

/// A station in the answer: where a robot stands and the runs it paints there, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct StationPlan {
    /// Base position, F0, mm.
    pub position_mm: Vector3<f64>,
    /// Base yaw, degrees.
    pub yaw_deg: f64,
    /// Its runs, in painting order.
    pub runs: Vec<Run>,
}

/// One robot's part of the answer.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotPlan {
    /// Its name.
    pub name: String,
    /// Time painting, moving and in transitions, s.
    pub busy_s: f64,
    /// Time waiting at interlocks, s.
    pub wait_s: f64,
    /// When it finishes, s.
    pub end_s: f64,
    /// Its stations, in the order it visits them.
    pub stations: Vec<StationPlan>,
}

/// An interlock in the answer: robot `waits` holds before run `waits_run` until robot
/// `leaves` has painted run `leaves_run`.
#[derive(Debug, Clone, PartialEq)]
pub struct Interlock {
    /// Its number (the `syncident` of the programs), from 1.
    pub id: usize,
    /// The robot that waits.
    pub waits: usize,
    /// The robot it waits for.
    pub leaves: usize,
    /// The waiting robot's next run: (work, first, last), or none when it waits before a move.
    pub waits_run: Option<(usize, usize, usize)>,
    /// The run the other robot finishes first.
    pub leaves_run: Option<(usize, usize, usize)>,
    /// The activity of the waiting robot it holds before, and that of the other it holds after.
    pub activities: [usize; 2],
    /// How long the waiting robot waits there, s.
    pub wait_s: f64,
}

/// A booth's plan.
#[derive(Debug, Clone)]
pub struct BoothPlan {
    /// Each robot's stations, runs and times.
    pub robots: Vec<RobotPlan>,
    /// The cycle time: when the last robot finishes, s.
    pub cycle_s: f64,
    /// The lower bound of any cycle of this assignment's units.
    pub bound: LowerBound,
    /// Where two robots come closest over the whole cycle (none with one robot).
    pub closest: Option<Closest>,
    /// The interlocks.
    pub interlocks: Vec<Interlock>,
    /// The first conflict of the same schedule without interlocks, if it has one.
    pub naive_conflict: Option<Conflict>,
    /// Where the robots of that schedule come closest (negative: their solids overlap).
    pub naive_closest: Option<Closest>,
    /// Poses no robot paints, per work.
    pub unassigned: Vec<Vec<usize>>,
    /// The candidate bases each robot's stations were searched among.
    pub searched: Vec<SearchedBases>,
    /// The timed schedule.
    pub schedule: Schedule,
    /// Each robot as it stands (turned by its yaw).
    pub turned: Vec<Robot>,
}

/// The direction a robot's stations are visited along: its rail's, else x.
fn along(robot: &BoothRobot) -> Vector3<f64> {
    match robot.settings.first().map(|s| &s.candidates) {
        Some(CandidateSet::Rail { from_mm, to_mm, .. }) => (to_mm - from_mm)
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::x),
        _ => Vector3::x(),
    }
}

/// Every robot's activities for assignment `a`, robot `r` visiting its stations backwards
/// along its rail when `reversed[r]`.
fn all_activities(
    reach: &Reach,
    a: &Assignment,
    robots: &[BoothRobot],
    moves: &[MoveModel],
    reversed: &[bool],
) -> Vec<Vec<Activity>> {
    (0..robots.len())
        .map(|r| {
            let runs = runs_of(reach, a, r, &along(&robots[r]), reversed[r]);
            activities(reach, &runs, &moves[r])
        })
        .collect()
}

/// The schedule with interlocks: the robots visit their stations along their rails; where
/// interlocks cannot keep two apart (both start in each other's way), one of them, then the
/// other, visits its stations the other way round.
fn interlocked(
    reach: &Reach,
    a: &Assignment,
    robots: &[BoothRobot],
    moves: &[MoveModel],
    bodies: &[Body],
    clearance_mm: f64,
) -> Result<(Schedule, Vec<Closest>, Vec<bool>), BoothError> {
    let mut reversed = vec![false; robots.len()];
    let mut tried = Vec::new();
    loop {
        let acts = all_activities(reach, a, robots, moves, &reversed);
        let (c, why) = match resolve(acts, bodies, clearance_mm) {
            Ok((s, closest)) => return Ok((s, closest, reversed)),
            Err(e) => e,
        };
        tried.push(reversed.clone());
        let [x, y] = c.robots;
        let flip = |r: usize| {
            let mut next = reversed.clone();
            next[r] = !next[r];
            next
        };
        match [flip(y), flip(x)].into_iter().find(|n| !tried.contains(n)) {
            Some(next) => reversed = next,
            None => {
                return Err(BoothError::Unresolved {
                    a: robots[x].name.clone(),
                    b: robots[y].name.clone(),
                    t_s: c.t_s,
                    distance_mm: c.distance_mm,
                    why,
                });
            }
        }
    }
}

/// The limits of each robot's moves, checked.
fn move_models(robots: &[BoothRobot]) -> Result<Vec<MoveModel>, BoothError> {
    robots
        .iter()
        .map(|r| {
            for (what, value) in [
                ("rail_speed_mm_s", r.rail_speed_mm_s),
                ("rail_accel_mm_s2", r.rail_accel_mm_s2),
            ] {
                if !(value.is_finite() && value > 0.0) {
                    let name = r.name.clone();
                    return Err(BoothError::RailLimit { name, what, value });
                }
            }
            let axes = r
                .robot
                .axes()
                .ok_or_else(|| BoothError::NoAxisLimits(r.name.clone()))?;
            Ok(MoveModel {
                axes: axes.clone(),
                rail_speed_mm_s: r.rail_speed_mm_s,
                rail_accel_mm_s2: r.rail_accel_mm_s2,
            })
        })
        .collect()
}

/// Each robot turned by the one yaw its stations share.
fn turned_robots(reach: &Reach, robots: &[BoothRobot]) -> Result<Vec<Robot>, BoothError> {
    robots
        .iter()
        .enumerate()
        .map(|(r, robot)| {
            let mut yaws = reach
                .stations
                .iter()
                .filter(|s| s.robot == r)
                .map(|s| s.yaw_deg);
            let yaw = yaws.next().unwrap_or(0.0);
            if yaws.any(|y| y != yaw) {
                return Err(BoothError::SeveralYaws(robot.name.clone()));
            }
            Ok(robot.robot.with_base_yaw(yaw))
        })
        .collect()
}

/// Plans a booth: `robots` painting `works`, every two robots `clearance_mm` apart.
pub fn plan_booth(
    robots: &[BoothRobot],
    works: &[BoothWork],
    clearance_mm: f64,
) -> Result<BoothPlan, BoothError> {
    if !(clearance_mm.is_finite() && clearance_mm >= 0.0) {
        return Err(BoothError::Clearance(clearance_mm));
    }
    let moves = move_models(robots)?;
    let reach = reach(robots, works)?;
    let turned = turned_robots(&reach, robots)?;
    let first = initial(&reach, works);
    let forward = vec![false; robots.len()];
    let cycle = |a: &Assignment| {
        crate::schedule::timed(
            all_activities(&reach, a, robots, &moves, &forward),
            Vec::new(),
        )
        .map_or(f64::INFINITY, |s| s.cycle_s())
    };
    let assignment = improve(first, 12, cycle);
    let bound = lower_bound(&reach, &assignment, robots.len());
    let bodies: Vec<Body> = turned.iter().map(Body::new).collect();
    let (schedule, closest, reversed) =
        interlocked(&reach, &assignment, robots, &moves, &bodies, clearance_mm)?;
    let acts = all_activities(&reach, &assignment, robots, &moves, &reversed);
    let (naive_conflict, naive_closest) = naive(acts, &bodies, clearance_mm);
    let names: Vec<String> = robots.iter().map(|r| r.name.clone()).collect();
    let closest = closest
        .into_iter()
        .min_by(|a, b| a.distance_mm.total_cmp(&b.distance_mm));
    Ok(BoothPlan {
        robots: robot_plans(&reach, &schedule, &names),
        cycle_s: schedule.cycle_s(),
        bound,
        closest,
        interlocks: interlocks(&schedule),
        naive_conflict,
        naive_closest,
        unassigned: assignment.unassigned.clone(),
        searched: reach.searched.clone(),
        schedule,
        turned,
    })
}

/// Each robot's stations and runs as timed in `s`.
fn robot_plans(reach: &Reach, s: &Schedule, names: &[String]) -> Vec<RobotPlan> {
    (0..s.robots.len())
        .map(|r| {
            let mut stations: Vec<StationPlan> = Vec::new();
            for a in &s.robots[r] {
                let ActivityKind::Paint(run) = a.kind else {
                    continue;
                };
                let st = &reach.stations[run.station];
                let painted = Run {
                    work: run.work,
                    first: run.first,
                    last: run.last,
                    t_s: a.path.iter().map(|(t, _)| a.start_s + t).collect(),
                    joints: a.path.iter().map(|(_, p)| p.joints).collect(),
                };
                match stations.last_mut() {
                    Some(last) if last.position_mm == st.base_mm => last.runs.push(painted),
                    _ => stations.push(StationPlan {
                        position_mm: st.base_mm,
                        yaw_deg: st.yaw_deg,
                        runs: vec![painted],
                    }),
                }
            }
            RobotPlan {
                name: names[r].clone(),
                busy_s: s.busy_s(r),
                wait_s: s.wait_s(r),
                end_s: s.end_s(r),
                stations,
            }
        })
        .collect()
}

/// The run an activity paints, or the next one it leads to (a move leads to a run).
fn run_near(acts: &[Activity], i: usize, forward: bool) -> Option<(usize, usize, usize)> {
    let painted = |a: &Activity| match a.kind {
        ActivityKind::Paint(RunRef {
            work, first, last, ..
        }) => Some((work, first, last)),
        _ => None,
    };
    match forward {
        true => acts.get(i..)?.iter().find_map(painted),
        false => acts.get(..i)?.iter().rev().find_map(painted),
    }
}

/// The interlocks of `s` with what they hold and how long.
fn interlocks(s: &Schedule) -> Vec<Interlock> {
    s.syncs
        .iter()
        .enumerate()
        .map(|(k, y)| {
            let wait = s.robots[y.a]
                .get(y.before_a)
                .map_or(0.0, |a| a.start_s - a.arrival_s);
            Interlock {
                id: k + 1,
                waits: y.a,
                leaves: y.b,
                waits_run: run_near(&s.robots[y.a], y.before_a, true),
                leaves_run: run_near(&s.robots[y.b], y.before_b, false),
                activities: [y.before_a, y.before_b],
                wait_s: wait,
            }
        })
        .collect()
}

impl BoothPlan {
    /// Where robot `r` is at instants at most `step_s` apart over the whole cycle: (t, base,
    /// joints).
    pub fn timeline(&self, r: usize, step_s: f64) -> Vec<(f64, crate::schedule::State)> {
        let n = (self.cycle_s / step_s).ceil().max(1.0) as usize;
        (0..=n)
            .map(|k| {
                let t = (k as f64 * self.cycle_s / n as f64).min(self.cycle_s);
                (t, self.schedule.state(r, t))
            })
            .collect()
    }
}
