//! Robots never meet (docs/booth.md, "Robots never meet"): along the timed schedule, every
//! solid of one robot stays `clearance_mm` from every solid of another, with no contact missed
//! between samples. Between two instants at which neither robot's motion changes (activity
//! ends, a run's poses, and at least every 50 ms), each moves linearly in its joints and base, so
//! a point of solid `s` moves at most `sum_rows |k_row dq_joint(row)| L_s,row + |db|` (its
//! lever arms `L`, [`basepos_kinematics::Solids::lever_arms_mm`]). With `d0` the distance of two
//! capsules at the interval's start, `d0 - m_a - m_b >= clearance` proves the interval; an
//! interval not proven is halved, down to 1/1024 of it, and what is still not proven is a
//! conflict. A hull solid counts as the capsule that bounds it.

use basepos_collision::proximity::segment_segment;
use basepos_kinematics::{MOTION_ROWS, Pose, Robot};
use nalgebra::{Point3, Translation3};
use rayon::prelude::*;

use crate::schedule::{Schedule, State};

/// Largest step between the instants checked, s.
pub const SAMPLE_S: f64 = 0.05;

/// How many times an interval not proven is halved.
const MAX_HALVINGS: usize = 10;

/// Where two robots come closest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// Their distance, mm (between the nearest solids' surfaces).
    pub distance_mm: f64,
    /// When, s.
    pub t_s: f64,
    /// The two robots.
    pub robots: [usize; 2],
}

/// An instant at which two robots come closer than the clearance (or cannot be proven not to).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conflict {
    /// When, s.
    pub t_s: f64,
    /// The robots.
    pub robots: [usize; 2],
    /// Their distance there, mm.
    pub distance_mm: f64,
}

/// A robot's solids as the check needs them.
pub(crate) struct Body<'a> {
    robot: &'a Robot,
    /// Per solid, its lever arm per motion row, mm/rad.
    levers: Vec<[f64; MOTION_ROWS]>,
    /// Per motion row, its joint and gear.
    rows: [(usize, f64); MOTION_ROWS],
}

impl<'a> Body<'a> {
    /// The body of `robot` (turned by its yaw), which has solids.
    pub(crate) fn new(robot: &'a Robot) -> Body<'a> {
        let solids = robot.solids().expect("a booth robot has solids");
        Body {
            robot,
            levers: solids.lever_arms_mm(robot),
            rows: solids.motion_rows(robot),
        }
    }

    /// Each solid's segment and radius in F0 at `state`.
    fn capsules(&self, state: &State) -> Vec<([Point3<f64>; 2], f64)> {
        let base = Pose::from_parts(Translation3::from(state.base_mm), *self.robot.mount());
        let frames = self.robot.solid_frames(&base, &state.joints);
        let solids = self.robot.solids().expect("a booth robot has solids");
        solids
            .solids
            .iter()
            .map(|s| (basepos_kinematics::segment_in(&frames, s), s.radius_mm))
            .collect()
    }

    /// How far each solid's points can move between `a` and `b`, moving linearly, mm.
    fn reach(&self, a: &State, b: &State) -> Vec<f64> {
        let base = (b.base_mm - a.base_mm).norm();
        self.levers
            .iter()
            .map(|arms| {
                base + self
                    .rows
                    .iter()
                    .zip(arms)
                    .map(|((j, k), l)| (k * (b.joints[*j] - a.joints[*j])).abs() * l)
                    .sum::<f64>()
            })
            .collect()
    }
}

/// The smallest distance between two sets of capsules, mm, and the margin it leaves once each
/// solid moves by its reach (`None`: not asked).
fn gap(
    a: &[([Point3<f64>; 2], f64)],
    b: &[([Point3<f64>; 2], f64)],
    reach: Option<(&[f64], &[f64])>,
) -> (f64, f64) {
    let (mut d, mut m) = (f64::INFINITY, f64::INFINITY);
    for (i, (sa, ra)) in a.iter().enumerate() {
        for (j, (sb, rb)) in b.iter().enumerate() {
            let dist = segment_segment(sa, sb) - ra - rb;
            d = d.min(dist);
            if let Some((xa, xb)) = reach {
                m = m.min(dist - xa[i] - xb[j]);
            }
        }
    }
    (d, m)
}

/// The instants to check robots `a` and `b` at: both robots' breakpoints and a grid of
/// [`SAMPLE_S`], up to the later end.
fn instants(s: &Schedule, a: usize, b: usize) -> Vec<f64> {
    let end = s.end_s(a).max(s.end_s(b));
    let mut t: Vec<f64> = s.breakpoints(a);
    t.extend(s.breakpoints(b));
    let steps = (end / SAMPLE_S).ceil() as usize;
    t.extend((0..=steps).map(|k| (k as f64 * SAMPLE_S).min(end)));
    t.retain(|x| x.is_finite() && *x >= 0.0 && *x <= end);
    t.sort_by(f64::total_cmp);
    t.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
    t
}

/// Checks robots `a` and `b` over the whole schedule: their first conflict, if any, and where
/// they come closest among the instants checked.
pub(crate) fn check_pair(
    s: &Schedule,
    bodies: &[Body],
    a: usize,
    b: usize,
    clearance_mm: f64,
) -> (Option<Conflict>, Closest) {
    let mut closest = Closest {
        distance_mm: f64::INFINITY,
        t_s: 0.0,
        robots: [a, b],
    };
    let ts = instants(s, a, b);
    for w in ts.windows(2) {
        if let Err(c) = check_interval(
            s,
            bodies,
            [a, b],
            (w[0], w[1]),
            clearance_mm,
            &mut closest,
            0,
        ) {
            return (Some(c), closest);
        }
    }
    if let Some(&t) = ts.last() {
        let at = |r: usize| bodies[r].capsules(&s.state(r, t));
        let (d, _) = gap(&at(a), &at(b), None);
        note(&mut closest, d, t);
        if d < clearance_mm {
            let robots = [a, b];
            return (
                Some(Conflict {
                    t_s: t,
                    robots,
                    distance_mm: d,
                }),
                closest,
            );
        }
    }
    (None, closest)
}

fn note(closest: &mut Closest, d: f64, t: f64) {
    if d < closest.distance_mm {
        closest.distance_mm = d;
        closest.t_s = t;
    }
}

/// Proves the interval `(t0, t1)` free of a conflict, halving it where needed.
fn check_interval(
    s: &Schedule,
    bodies: &[Body],
    [a, b]: [usize; 2],
    (t0, t1): (f64, f64),
    clearance_mm: f64,
    closest: &mut Closest,
    depth: usize,
) -> Result<(), Conflict> {
    let (sa0, sb0) = (s.state(a, t0), s.state(b, t0));
    let (sa1, sb1) = (s.state(a, t1), s.state(b, t1));
    let (ra, rb) = (bodies[a].reach(&sa0, &sa1), bodies[b].reach(&sb0, &sb1));
    let (d, margin) = gap(
        &bodies[a].capsules(&sa0),
        &bodies[b].capsules(&sb0),
        Some((&ra, &rb)),
    );
    note(closest, d, t0);
    let conflict = |t_s, distance_mm| Conflict {
        t_s,
        robots: [a, b],
        distance_mm,
    };
    if d < clearance_mm {
        return Err(conflict(t0, d));
    }
    if margin >= clearance_mm {
        return Ok(());
    }
    if depth == MAX_HALVINGS {
        return Err(conflict(t0, d));
    }
    let mid = 0.5 * (t0 + t1);
    check_interval(
        s,
        bodies,
        [a, b],
        (t0, mid),
        clearance_mm,
        closest,
        depth + 1,
    )?;
    check_interval(
        s,
        bodies,
        [a, b],
        (mid, t1),
        clearance_mm,
        closest,
        depth + 1,
    )
}

/// Where two robots of `s` come closest at the instants checked (without the proof between
/// them), over the whole schedule: what a schedule without interlocks would do.
pub(crate) fn closest_sampled(s: &Schedule, bodies: &[Body]) -> Option<Closest> {
    let n = bodies.len();
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
        .collect();
    pairs
        .par_iter()
        .map(|&(a, b)| {
            let mut closest = Closest {
                distance_mm: f64::INFINITY,
                t_s: 0.0,
                robots: [a, b],
            };
            for t in instants(s, a, b) {
                let at = |r: usize| bodies[r].capsules(&s.state(r, t));
                note(&mut closest, gap(&at(a), &at(b), None).0, t);
            }
            closest
        })
        .min_by(|x, y| x.distance_mm.total_cmp(&y.distance_mm))
}

/// The first conflict between any two robots of `s`, and where each pair comes closest.
pub(crate) fn first_conflict(
    s: &Schedule,
    bodies: &[Body],
    clearance_mm: f64,
) -> (Option<Conflict>, Vec<Closest>) {
    let n = bodies.len();
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
        .collect();
    let found: Vec<(Option<Conflict>, Closest)> = pairs
        .par_iter()
        .map(|&(a, b)| check_pair(s, bodies, a, b, clearance_mm))
        .collect();
    let first = found
        .iter()
        .filter_map(|(c, _)| *c)
        .min_by(|x, y| x.t_s.total_cmp(&y.t_s));
    (first, found.into_iter().map(|(_, c)| c).collect())
}
