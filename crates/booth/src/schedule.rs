//! Each robot's timed work (docs/booth.md, "Schedule"): its runs station by station in the order
//! it meets them along its rail, each station's runs in the files' order; a run paints its
//! poses at the times the gun-speed simulation gives; between runs a transition (same station)
//! or a station move ([`crate::moves`]); before an activity, any interlock it waits at.
//! An interlock (`WaitSyncTask` in the programs) holds both robots until both reach it: each
//! goes on at the later of their arrivals. Where a robot is at any instant follows: during a run
//! its joints go linearly from pose to pose at their times, during a move linearly from the
//! start to the end over the move's time; waiting or done, it stands still.

use basepos_kinematics::Joints;
use nalgebra::Vector3;

use crate::assign::Assignment;
use crate::moves::MoveModel;
use crate::reach::Reach;

/// A run: consecutive poses of one stroke, painted from one station.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunRef {
    /// The station (index into [`Reach::stations`]).
    pub station: usize,
    /// The work.
    pub work: usize,
    /// The first pose (0-based, the file's order).
    pub first: usize,
    /// The last pose, inclusive.
    pub last: usize,
}

/// What a robot does in one activity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActivityKind {
    /// It paints a run.
    Paint(RunRef),
    /// It moves the arm to the next run's first pose at the same station.
    Transition,
    /// Its rail takes it to the next station while the arm moves to the next run's first pose.
    Move,
}

/// Where a robot is: its base and its joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Base position, F0, mm.
    pub base_mm: Vector3<f64>,
    /// Joints, radians.
    pub joints: Joints,
}

/// One timed activity.
#[derive(Debug, Clone, PartialEq)]
pub struct Activity {
    /// What it is.
    pub kind: ActivityKind,
    /// When the robot was ready for it (the previous activity's end), s.
    pub arrival_s: f64,
    /// When it starts (later than `arrival_s` when the robot waits at an interlock), s.
    pub start_s: f64,
    /// When it ends, s.
    pub end_s: f64,
    /// Where the robot is at each of its instants `times_s` (relative to `start_s`): a run's
    /// poses, a move's two ends.
    pub path: Vec<(f64, State)>,
}

/// An interlock: robot `a` waits before its activity `before_a` and robot `b` before its
/// activity `before_b` (the number of its activities: after its last), until both are there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sync {
    /// The robot that must wait for the other to leave.
    pub a: usize,
    /// The activity of `a` it waits before.
    pub before_a: usize,
    /// The robot that must first leave.
    pub b: usize,
    /// The activity of `b` after which it signals (it waits there until `a` arrives).
    pub before_b: usize,
}

#[cfg(test)]
impl Sync {
    /// Robot `a` waits before its activity `before_a` for robot `b` before its `before_b`.
    pub(crate) fn new(a: usize, before_a: usize, b: usize, before_b: usize) -> Sync {
        Sync {
            a,
            before_a,
            b,
            before_b,
        }
    }
}

/// Every robot's activities, timed.
#[derive(Debug, Clone)]
pub struct Schedule {
    /// Each robot's activities, in order.
    pub robots: Vec<Vec<Activity>>,
    /// The interlocks.
    pub syncs: Vec<Sync>,
}

/// The runs of robot `r` in `a`, in the order it paints them: stations by their position along
/// `along` (the robot's rail direction), a station's runs in the files' order; all of it the
/// other way round when `reversed`.
pub(crate) fn runs_of(
    reach: &Reach,
    a: &Assignment,
    r: usize,
    along: &Vector3<f64>,
    reversed: bool,
) -> Vec<RunRef> {
    let mut runs: Vec<(RunRef, usize)> = Vec::new();
    for (u, &s) in a.units.iter().zip(&a.chosen) {
        if reach.stations[s].robot != r {
            continue;
        }
        match runs.last_mut() {
            Some((run, stroke))
                if run.station == s && *stroke == u.stroke && run.last + 1 == u.first =>
            {
                run.last = u.last
            }
            _ => runs.push((
                RunRef {
                    station: s,
                    work: u.work,
                    first: u.first,
                    last: u.last,
                },
                u.stroke,
            )),
        }
    }
    let key = |run: &RunRef| {
        let b = reach.stations[run.station].base_mm;
        // Stations within 1 mm of each other along the rail are one stop.
        ((b.dot(along)).round(), run.work, run.first)
    };
    runs.sort_by(|x, y| {
        let (a, b) = (key(&x.0), key(&y.0));
        a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2))
    });
    if reversed {
        runs.reverse();
    }
    runs.into_iter().map(|(run, _)| run).collect()
}

/// The poses of a run as (time from its first pose, state).
fn run_path(reach: &Reach, run: &RunRef) -> Vec<(f64, State)> {
    let st = &reach.stations[run.station];
    let (a, b) = (
        st.slot(run.first).expect("the run's station paints it"),
        st.slot(run.last).expect("the run's station paints it"),
    );
    (a..=b)
        .map(|k| {
            let state = State {
                base_mm: st.base_mm,
                joints: st.joints[k],
            };
            (st.times_s[k] - st.times_s[a], state)
        })
        .collect()
}

/// The untimed activities of a robot painting `runs` (durations in their paths).
pub(crate) fn activities(reach: &Reach, runs: &[RunRef], moves: &MoveModel) -> Vec<Activity> {
    let mut out: Vec<Activity> = Vec::with_capacity(2 * runs.len());
    for (k, run) in runs.iter().enumerate() {
        let path = run_path(reach, run);
        if k > 0 {
            let from = out
                .last()
                .and_then(|a| a.path.last())
                .expect("a run before")
                .1;
            let to = path[0].1;
            let t = moves.time_s(&from.joints, &to.joints, &from.base_mm, &to.base_mm);
            let kind = match from.base_mm == to.base_mm {
                true => ActivityKind::Transition,
                false => ActivityKind::Move,
            };
            out.push(untimed(kind, vec![(0.0, from), (t, to)]));
        }
        out.push(untimed(ActivityKind::Paint(*run), path));
    }
    out
}

fn untimed(kind: ActivityKind, path: Vec<(f64, State)>) -> Activity {
    Activity {
        kind,
        arrival_s: 0.0,
        start_s: 0.0,
        end_s: 0.0,
        path,
    }
}

/// Times every robot's activities under the interlocks `syncs`: each activity starts when the
/// robot is ready and every interlock before it is released (both its robots there). `None`
/// when the interlocks wait for each other in a circle.
pub(crate) fn timed(mut robots: Vec<Vec<Activity>>, syncs: Vec<Sync>) -> Option<Schedule> {
    let mut release = vec![0.0f64; syncs.len()];
    for _ in 0..=4 * syncs.len() + 2 {
        let mut arrivals: Vec<Vec<f64>> = Vec::with_capacity(robots.len());
        for (r, acts) in robots.iter_mut().enumerate() {
            let mut t = 0.0;
            let mut arrived = Vec::with_capacity(acts.len() + 1);
            for (i, a) in acts.iter_mut().enumerate() {
                let gate = gate_of(&syncs, &release, r, i);
                a.arrival_s = t;
                a.start_s = t.max(gate);
                a.end_s = a.start_s + a.path.last().map_or(0.0, |p| p.0);
                arrived.push(t);
                t = a.end_s;
            }
            arrived.push(t);
            arrivals.push(arrived);
        }
        let next: Vec<f64> = syncs
            .iter()
            .map(|s| arrivals[s.a][s.before_a].max(arrivals[s.b][s.before_b]))
            .collect();
        if next == release {
            return Some(Schedule { robots, syncs });
        }
        release = next;
    }
    None
}

/// The latest release of the interlocks robot `r` waits at before activity `i`.
fn gate_of(syncs: &[Sync], release: &[f64], r: usize, i: usize) -> f64 {
    syncs
        .iter()
        .zip(release)
        .filter(|(s, _)| (s.a == r && s.before_a == i) || (s.b == r && s.before_b == i))
        .map(|(_, t)| *t)
        .fold(0.0, f64::max)
}

impl Schedule {
    /// When robot `r` finishes, s.
    pub fn end_s(&self, r: usize) -> f64 {
        self.robots[r].last().map_or(0.0, |a| a.end_s)
    }

    /// The cycle time: when the last robot finishes, s.
    pub fn cycle_s(&self) -> f64 {
        (0..self.robots.len())
            .map(|r| self.end_s(r))
            .fold(0.0, f64::max)
    }

    /// The activity robot `r` is in or waiting for at `t` (its number of activities once done).
    pub fn activity_at(&self, r: usize, t: f64) -> usize {
        let acts = &self.robots[r];
        acts.partition_point(|a| a.end_s < t).min(acts.len())
    }

    /// Where robot `r` is at `t`, s (its first state before the cycle starts, its last after it
    /// finishes).
    pub fn state(&self, r: usize, t: f64) -> State {
        let acts = &self.robots[r];
        let i = self.activity_at(r, t);
        let Some(a) = acts.get(i) else {
            return acts
                .last()
                .and_then(|a| a.path.last())
                .expect("a robot paints")
                .1;
        };
        let dt = t - a.start_s;
        if dt <= 0.0 {
            return a.path[0].1;
        }
        let k = a.path.partition_point(|p| p.0 <= dt);
        if k >= a.path.len() {
            return a.path[a.path.len() - 1].1;
        }
        let ((t0, s0), (t1, s1)) = (a.path[k - 1], a.path[k]);
        let f = if t1 > t0 { (dt - t0) / (t1 - t0) } else { 1.0 };
        State {
            base_mm: s0.base_mm + (s1.base_mm - s0.base_mm) * f,
            joints: s0.joints + (s1.joints - s0.joints) * f,
        }
    }

    /// Every instant at which robot `r`'s motion changes: activity starts and ends, and a run's
    /// pose times.
    pub fn breakpoints(&self, r: usize) -> Vec<f64> {
        let mut out = Vec::new();
        for a in &self.robots[r] {
            out.push(a.arrival_s);
            out.extend(a.path.iter().map(|(t, _)| a.start_s + t));
        }
        out
    }

    /// Robot `r`'s time spent moving or painting, s (not waiting).
    pub fn busy_s(&self, r: usize) -> f64 {
        self.robots[r].iter().map(|a| a.end_s - a.start_s).sum()
    }

    /// Robot `r`'s time waiting at interlocks, s.
    pub fn wait_s(&self, r: usize) -> f64 {
        self.robots[r].iter().map(|a| a.start_s - a.arrival_s).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still(at: f64, seconds: f64) -> Activity {
        let s = State {
            base_mm: Vector3::new(at, 0.0, 0.0),
            joints: Joints::zeros(),
        };
        untimed(ActivityKind::Transition, vec![(0.0, s), (seconds, s)])
    }

    fn moving(from: f64, to: f64, seconds: f64) -> Activity {
        let at = |x: f64| State {
            base_mm: Vector3::new(x, 0.0, 0.0),
            joints: Joints::from_element(x / 1000.0),
        };
        untimed(ActivityKind::Move, vec![(0.0, at(from)), (seconds, at(to))])
    }

    #[test]
    fn an_interlock_holds_both_robots_until_both_are_there() {
        // Robot 0 is ready for its second activity at 2 s, robot 1 for its second at 5 s.
        let robots = vec![
            vec![still(0.0, 2.0), still(0.0, 1.0)],
            vec![still(9.0, 5.0), still(9.0, 1.0)],
        ];
        let sync = Sync::new(0, 1, 1, 1);
        let s = timed(robots, vec![sync]).unwrap();
        assert_eq!(s.robots[0][1].arrival_s, 2.0);
        assert_eq!(s.robots[0][1].start_s, 5.0);
        assert_eq!(s.robots[1][1].start_s, 5.0);
        assert_eq!((s.wait_s(0), s.wait_s(1)), (3.0, 0.0));
        assert_eq!(s.cycle_s(), 6.0);
    }

    #[test]
    fn interlocks_that_wait_for_each_other_have_no_schedule() {
        let robots = vec![
            vec![still(0.0, 1.0), still(0.0, 1.0)],
            vec![still(9.0, 1.0), still(9.0, 1.0)],
        ];
        // 0 waits before its 2nd until 1 is past its 2nd, and 1 before its 2nd until 0 is.
        let a = Sync::new(0, 1, 1, 2);
        let b = Sync::new(1, 1, 0, 2);
        assert!(timed(robots, vec![a, b]).is_none());
    }

    #[test]
    fn a_robot_moves_continuously_through_its_activities_and_waits() {
        let robots = vec![
            vec![moving(0.0, 1000.0, 2.0), moving(1000.0, 3000.0, 1.0)],
            vec![still(9.0, 4.0), still(9.0, 1.0)],
        ];
        let sync = Sync::new(0, 1, 1, 1);
        let s = timed(robots, vec![sync]).unwrap();
        let x = |t: f64| s.state(0, t).base_mm.x;
        assert_eq!(x(1.0), 500.0);
        // Waiting from 2 s to 4 s at the end of its first move, then on.
        assert_eq!((x(2.0), x(3.0), x(4.0)), (1000.0, 1000.0, 1000.0));
        assert_eq!(x(4.5), 2000.0);
        assert_eq!(x(10.0), 3000.0);
        assert!(s.breakpoints(0).contains(&4.0));
    }
}
