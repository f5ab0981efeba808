//! Feasible joint tracks (paper section IV-A, method section 6), each with the values of the
//! ranking criteria ([`crate::criteria`]).

use std::f64::consts::TAU;
use std::ops::Range;

use basepos_collision::{Cell, Contact};
use basepos_kinematics::{Data, Joints, Robot, Solution};
use nalgebra::Vector3;
use serde::Serialize;

use crate::criteria::{RunningSums, Scales, TrackView, Xi, pose_cost};
use crate::gun::{Aims, Spray, nearest_in_branch};
pub use crate::path::Order;

/// A feasible joint track over consecutive path poses and its criteria.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Joint values per pose, radians, with the q4/q6 turns that minimise xi3.
    pub joints: Vec<Joints>,
    /// The values of the criteria ([`crate::criteria::CRITERIA`]).
    pub xi: Xi,
}

impl Track {
    /// The track of `joints` (ranges `strokes` of it are strokes) with its criteria.
    pub fn new(model: &Robot, joints: Vec<Joints>, strokes: &[Range<usize>]) -> Track {
        let xi = Xi::of(&TrackView {
            model,
            joints: &joints,
            strokes,
        });
        Track { joints, xi }
    }

    /// The sum of the criteria, which picks a base's track among its feasible ones.
    pub fn xi_sum(&self) -> f64 {
        self.xi.sum()
    }
}

/// Largest distance (rad, any joint) of a tracked answer from its extrapolated seed for the
/// answer to be kept: far below the joint steps, so that it is the solution the last pose leads
/// to.
const PREDICTED_RAD: f64 = 0.02;

/// The extrapolation is tried only after a step smaller than this (rad, every joint): its error
/// grows with the square of the step, and a rejected try costs a second tracking.
const PREDICT_BELOW_RAD: f64 = 0.05;

/// Whole turns `k` with `[lo, hi] + 2 pi k` inside the joint's range.
fn turn_range(model: &Robot, joint: usize, lo: f64, hi: f64) -> Range<i32> {
    let r = model.limits()[joint];
    let k_lo = ((r.min - 1e-9 - lo) / TAU).ceil() as i32;
    let k_hi = ((r.max + 1e-9 - hi) / TAU).floor() as i32;
    k_lo..(k_hi + 1).max(k_lo)
}

/// Applies the q4/q6 turns (within limits) that minimise xi3; the joint (3 or 5) whose values
/// fit no whole turn of its range otherwise.
fn choose_turns(model: &Robot, joints: &mut [Joints]) -> Result<(), usize> {
    let bounds = |j: usize| {
        joints
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                (lo.min(q[j]), hi.max(q[j]))
            })
    };
    let (lo4, hi4) = bounds(3);
    let (lo6, hi6) = bounds(5);
    let (turns4, turns6) = (
        turn_range(model, 3, lo4, hi4),
        turn_range(model, 5, lo6, hi6),
    );
    if turns4.is_empty() {
        return Err(3);
    }
    if turns6.is_empty() {
        return Err(5);
    }
    let mut best: Option<(f64, i32, i32)> = None;
    for k4 in turns4 {
        for k6 in turns6.clone() {
            let shift = TAU * f64::from(k4 + k6);
            let cost: f64 = joints.iter().map(|q| (q[3] + q[5] + shift).powi(4)).sum();
            let better = match best {
                None => true,
                Some((c, b4, b6)) => {
                    cost < c - 1e-12 * c || (cost <= c && k4.abs() + k6.abs() < b4.abs() + b6.abs())
                }
            };
            if better {
                best = Some((cost, k4, k6));
            }
        }
    }
    let (_, k4, k6) = best.expect("both turn ranges are non-empty");
    for q in joints.iter_mut() {
        q[3] += TAU * f64::from(k4);
        q[5] += TAU * f64::from(k6);
    }
    Ok(())
}

/// With q6 free (a round spray on the flange axis), `q6 = -q4` wherever that lies within q6's
/// limits: the wind-up q4 + q6 is then 0, and q6 moves exactly as much as q4.
fn unwind_q6(model: &Robot, joints: &mut [Joints]) {
    let r6 = model.limits()[5];
    if joints.iter().all(|q| r6.contains(-q[3])) {
        for q in joints.iter_mut() {
            q[5] = -q[3];
        }
    }
}

/// Which rule of method section 6 a candidate broke first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    /// No IK solution within the joint limits (pose 1 of a track), or the tracking IK lost the
    /// pose.
    Reach,
    /// A joint (0-based) left its limits.
    JointLimit(usize),
    /// q5 came closer to a singular value than the wrist margin.
    WristMargin,
    /// A joint (0-based) moved more than the largest joint step.
    JointStep(usize),
    /// At the first pose of a stroke, no solution in the track's configuration (shoulder,
    /// elbow, wrist), which is kept across the free transition between strokes.
    Configuration,
    /// The prefilter (the reachability map) rejected the pose before any IK.
    Prefilter,
    /// A robot solid came within the clearance of the part or an obstacle, or touched another
    /// solid (method section 13). A static solid (the pedestal) is found before any IK.
    Collision(Contact),
    /// A moving pass: the rail cannot get, at its speed, to any position that reaches the pose
    /// ([`crate::moving`]).
    RailSpeed,
}

/// The rule a [`Reason`] names, without its data: what the output calls it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Rule {
    /// [`Reason::Reach`].
    Reach,
    /// [`Reason::JointLimit`].
    JointLimit,
    /// [`Reason::WristMargin`].
    WristMargin,
    /// [`Reason::JointStep`].
    JointStep,
    /// [`Reason::Configuration`].
    Configuration,
    /// [`Reason::Prefilter`]: the reachability map.
    #[serde(rename = "map")]
    Prefilter,
    /// [`Reason::Collision`].
    Collision,
    /// [`Reason::RailSpeed`].
    RailSpeed,
}

impl Reason {
    /// The rule, without its data.
    pub fn rule(self) -> Rule {
        match self {
            Reason::Reach => Rule::Reach,
            Reason::JointLimit(_) => Rule::JointLimit,
            Reason::WristMargin => Rule::WristMargin,
            Reason::JointStep(_) => Rule::JointStep,
            Reason::Configuration => Rule::Configuration,
            Reason::Prefilter => Rule::Prefilter,
            Reason::Collision(_) => Rule::Collision,
            Reason::RailSpeed => Rule::RailSpeed,
        }
    }

    /// The joint concerned, 1-based, for limits and steps.
    pub fn joint(self) -> Option<usize> {
        match self {
            Reason::JointLimit(j) | Reason::JointStep(j) => Some(j + 1),
            _ => None,
        }
    }
}

/// Why a candidate is not feasible: the first pose (0-based, in the segment) at which its
/// furthest-reaching track failed, and the rule it broke there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Failure {
    /// The pose, 0-based.
    pub pose: usize,
    /// The rule.
    pub reason: Reason,
}

/// The first rule one tracked pose breaks among q1-q3 and q5 limits and the wrist margin.
fn pose_fault(model: &Robot, q: &Joints) -> Option<Reason> {
    let l = model.limits();
    if let Some(j) = (0..3).find(|&j| !l[j].contains(q[j])) {
        return Some(Reason::JointLimit(j));
    }
    if !model.wrist().ok(q[4]) {
        return Some(Reason::WristMargin);
    }
    l[4].fit_turn(q[4])
        .is_none()
        .then_some(Reason::JointLimit(4))
}

/// Whether a solution of one target (within the joint limits, as `ik_all` gives them) is
/// admissible: q1-q3 and q5 within limits and the wrist margin kept.
pub fn admissible_target(model: &Robot, q: &Joints) -> bool {
    pose_fault(model, q).is_none()
}

/// Largest joint step between consecutive poses by default, degrees (method section 6).
pub const DEFAULT_MAX_JOINT_STEP_DEG: f64 = 30.0;

/// Settings of the feasibility test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSettings {
    /// Largest change of any joint between consecutive poses of a stroke, radians.
    pub max_joint_step_rad: f64,
    /// The spray's freedom about the gun axis.
    pub spray: Spray,
    /// Path or target set.
    pub order: Order,
}

impl Default for TrackSettings {
    fn default() -> Self {
        TrackSettings {
            max_joint_step_rad: DEFAULT_MAX_JOINT_STEP_DEG.to_radians(),
            spray: Spray::Fixed,
            order: Order::Path,
        }
    }
}

/// The poses of a segment and how they are to be reached: the IK targets and the strokes.
#[derive(Debug, Clone)]
pub struct Poses<'a> {
    /// IK targets per pose.
    pub aims: &'a Aims,
    /// Strokes: consecutive ranges of poses, in path order, covering all of them.
    pub strokes: &'a [Range<usize>],
    /// The cell whose objects the robot must keep clear of, if any.
    pub cell: Option<&'a Cell>,
}

/// The best feasible track of base `base_mm` (method section 6). For a path, every IK branch
/// of the first pose starts a track, followed by tracking IK within each stroke; at the first
/// pose of each later stroke (after a free transition) the track continues in the same
/// configuration, from the solution nearest to the previous pose. The feasible track with the
/// smallest xi1 + xi2 + xi3 wins. For a target set, each target takes its own best admissible
/// solution. Without a feasible track, the [`Failure`] of the one that got furthest (the first
/// such branch on a tie; a complete track that collides counts as further than any IK failure).
/// With a cell, a base whose pedestal is too close to an object fails before any IK, and a
/// track must keep the clearance along its whole motion ([`Cell::track_contact`]): the best
/// track is the best collision-free one.
pub fn best_track(
    model: &Robot,
    poses: &Poses,
    base_mm: &Vector3<f64>,
    settings: &TrackSettings,
    data: &mut Data,
) -> Result<Track, Failure> {
    if let Some(contact) = poses.cell.and_then(|c| c.pedestal_contact(model, base_mm)) {
        return Err(Failure {
            pose: 0,
            reason: Reason::Collision(contact),
        });
    }
    match settings.order {
        Order::Path => best_path_track(model, poses, base_mm, settings, data),
        Order::Targets => target_track(model, poses.aims, poses.cell, base_mm, data),
    }
}

/// A track whose partial criteria already exceed the best one's sum is dropped: the criteria's
/// term sums so far, against that bound.
struct Prefix {
    bound: f64,
    sums: RunningSums,
}

/// How following one start branch ended.
enum Followed {
    /// Every pose reached: the joints.
    Track(Vec<Joints>),
    /// A rule broken at a pose.
    Failed(usize, Reason),
    /// It can no longer beat the best track.
    Dropped,
}

/// One base's search over the start branches of a path.
struct PathSearch<'a> {
    model: &'a Robot,
    poses: &'a Poses<'a>,
    /// The base, F0 mm: one for a fixed base, one per pose for a moving one.
    bases_mm: &'a [Vector3<f64>],
    settings: &'a TrackSettings,
    scales: Scales,
    /// Steps within strokes in all.
    steps: usize,
    /// The solutions at the first pose of each later stroke, found once per base when needed.
    stroke_starts: Vec<Option<Vec<Solution>>>,
}

impl PathSearch<'_> {
    /// The base at pose `i`.
    fn base(&self, i: usize) -> &Vector3<f64> {
        match self.bases_mm {
            [one] => one,
            all => &all[i],
        }
    }

    /// The next pose `i` of a stroke from `prev` (and, where the last step was small, from
    /// the linear extrapolation of the last two poses: fewer Newton steps, kept only when it
    /// lies within PREDICTED_RAD of the prediction), checked against the rules.
    fn step(
        &self,
        i: usize,
        joints: &[Joints],
        first: usize,
        data: &mut Data,
    ) -> Result<Joints, Reason> {
        let (aims, prev) = (self.poses.aims, joints[joints.len() - 1]);
        let predicted = (i >= first + 2)
            .then(|| prev - joints[i - 2])
            .filter(|step| step.amax() < PREDICT_BELOW_RAD)
            .and_then(|step| {
                let seed = prev + step;
                aims.follow(self.model, i, self.base(i), &seed, data)
                    .filter(|q| (q - seed).amax() < PREDICTED_RAD)
            });
        let q = predicted
            .or_else(|| aims.follow(self.model, i, self.base(i), &prev, data))
            .ok_or(Reason::Reach)?;
        let step = (q - prev).abs();
        if step.amax() > self.settings.max_joint_step_rad {
            return Err(Reason::JointStep(step.imax()));
        }
        match pose_fault(self.model, &q) {
            Some(reason) => Err(reason),
            None => Ok(q),
        }
    }

    /// Follows the track from `start` through every stroke (in the start's configuration
    /// across transitions), dropping it once `prefix` proves it cannot win.
    fn follow(
        &mut self,
        start: &Solution,
        mut prefix: Option<Prefix>,
        data: &mut Data,
    ) -> Followed {
        let (model, aims, n) = (self.model, self.poses.aims, self.poses.aims.len());
        let mut joints = Vec::with_capacity(n);
        joints.push(start.joints);
        if let Some(p) = &mut prefix {
            p.sums.add_pose(&self.scales, &start.joints);
        }
        for (k, stroke) in self.poses.strokes.iter().enumerate() {
            if k > 0 {
                let base = *self.base(stroke.start);
                let sols = self.stroke_starts[k]
                    .get_or_insert_with(|| aims.solutions(model, stroke.start, &base, data));
                let ok = |q: &Joints| pose_fault(model, q).is_none();
                let prev = joints[joints.len() - 1];
                let Some(q) = nearest_in_branch(sols, start.branch, &prev, ok) else {
                    return Followed::Failed(stroke.start, Reason::Configuration);
                };
                joints.push(q);
            }
            // The stroke's first pose is placed (the track's start, or by the branch above).
            for i in stroke.start + 1..stroke.end {
                let q = match self.step(i, &joints, stroke.start, data) {
                    Ok(q) => q,
                    Err(reason) => return Followed::Failed(i, reason),
                };
                if let Some(p) = &mut prefix {
                    p.sums.add_pose(&self.scales, &q);
                    p.sums.add_step(&self.scales, &joints[i - 1], &q);
                    if i % 32 == 0 && p.sums.bound(n, self.steps) > p.bound {
                        return Followed::Dropped;
                    }
                }
                joints.push(q);
            }
            if let (true, Some(p)) = (k > 0, &mut prefix) {
                // The stroke's first pose counts (its step from the last one does not).
                p.sums.add_pose(&self.scales, &joints[stroke.start]);
            }
        }
        if aims.q6_free() {
            unwind_q6(model, &mut joints);
        }
        // Each stroke takes its own whole turns of q4 and q6: the transitions are free moves.
        for stroke in self.poses.strokes {
            if let Err(joint) = choose_turns(model, &mut joints[stroke.clone()]) {
                return Followed::Failed(stroke.end - 1, Reason::JointLimit(joint));
            }
        }
        Followed::Track(joints)
    }
}

/// The best path track: the tracks are first followed without the swept check, and only the
/// best of them is checked. Where it collides, the search runs again with each track that
/// would win checked as it is found, which is the rule itself; the first pass only saves the
/// checks of tracks that a later, better one would have replaced (about half of them on the
/// door raster), so the answer is the same either way.
fn best_path_track(
    model: &Robot,
    poses: &Poses,
    base_mm: &Vector3<f64>,
    settings: &TrackSettings,
    data: &mut Data,
) -> Result<Track, Failure> {
    best_moving_track(model, poses, std::slice::from_ref(base_mm), settings, data)
}

/// [`best_track`] of a path whose base is `bases_mm[i]` at pose `i` (a rail that moves while the
/// gun paints, or a part that rides a conveyor, seen from the part): the same search, each pose
/// tracked from its own base; with a cell, the swept check of a moving base
/// ([`Cell::moving_track_contact`]). One base stands for a fixed base.
pub fn best_moving_track(
    model: &Robot,
    poses: &Poses,
    bases_mm: &[Vector3<f64>],
    settings: &TrackSettings,
    data: &mut Data,
) -> Result<Track, Failure> {
    let n = poses.aims.len();
    if let (Some(cell), [_, _, ..]) = (poses.cell, bases_mm)
        && let Some((pose, contact)) = cell.moving_pedestal_contact(model, bases_mm)
    {
        let reason = Reason::Collision(contact);
        return Err(Failure { pose, reason });
    }
    let starts = poses.aims.solutions(model, 0, &bases_mm[0], data);
    let mut search = PathSearch {
        model,
        poses,
        bases_mm,
        settings,
        scales: Scales::of(model),
        steps: n - poses.strokes.len(),
        stroke_starts: vec![None; poses.strokes.len()],
    };
    let (best, furthest) = search.tracks(&starts, None, data);
    let (best, furthest) = match (poses.cell, &best) {
        (Some(cell), Some(t)) if search.contact(cell, &t.joints).is_some() => {
            search.tracks(&starts, Some(cell), data)
        }
        _ => (best, furthest),
    };
    best.ok_or(furthest.unwrap_or(Failure {
        pose: 0,
        reason: Reason::Reach,
    }))
}

impl PathSearch<'_> {
    /// The first pose of `joints` too close to `cell`'s objects, from this search's base(s).
    fn contact(&self, cell: &Cell, joints: &[Joints]) -> Option<(usize, Contact)> {
        match self.bases_mm {
            [one] => cell.track_contact(self.model, one, joints, true),
            all => cell.moving_track_contact(self.model, all, joints),
        }
    }

    /// Every start followed into a track: the best (smallest xi1 + xi2 + xi3, the first on a
    /// tie) and the failure that got furthest. With `cell`, a track that would win is checked
    /// for collisions first, and one that collides counts as further than any IK failure.
    fn tracks(
        &mut self,
        starts: &[Solution],
        cell: Option<&Cell>,
        data: &mut Data,
    ) -> (Option<Track>, Option<Failure>) {
        let (model, n) = (self.model, self.poses.aims.len());
        let mut best: Option<Track> = None;
        let mut furthest: Option<Failure> = None;
        let reach = |f: &Failure| match f.reason {
            Reason::Collision(_) => n + f.pose,
            _ => f.pose,
        };
        let mut fail = |pose: usize, reason: Reason| {
            let new = Failure { pose, reason };
            if furthest.is_none_or(|f| reach(&new) > reach(&f)) {
                furthest = Some(new);
            }
        };
        for start in starts {
            if let Some(reason) = pose_fault(model, &start.joints) {
                fail(0, reason);
                continue;
            }
            // Partial sums bound the final sum from below, so that a track which can no longer
            // beat the best one found is dropped (the answer is the same: only a strictly
            // smaller sum wins). Only a track after the first feasible one can be dropped.
            let prefix = best.as_ref().map(|b| Prefix {
                bound: b.xi_sum() * (1.0 + 1e-12),
                sums: RunningSums::default(),
            });
            let joints = match self.follow(start, prefix, data) {
                Followed::Track(joints) => joints,
                Followed::Failed(pose, reason) => {
                    fail(pose, reason);
                    continue;
                }
                Followed::Dropped => continue,
            };
            let track = Track::new(model, joints, self.poses.strokes);
            if best.as_ref().is_none_or(|b| track.xi_sum() < b.xi_sum()) {
                if let Some((pose, contact)) = cell.and_then(|c| self.contact(c, &track.joints)) {
                    fail(pose, Reason::Collision(contact));
                    continue;
                }
                best = Some(track);
            }
        }
        (best, furthest)
    }
}

/// A target set's track: at each target the admissible (and, with a cell, collision-free)
/// solution, with its best whole turns of q4 and q6 (and q6 = -q4 when q6 is free), whose share
/// of the criteria's means is smallest (a target set has no steps).
fn target_track(
    model: &Robot,
    aims: &Aims,
    cell: Option<&Cell>,
    base_mm: &Vector3<f64>,
    data: &mut Data,
) -> Result<Track, Failure> {
    let scales = Scales::of(model);
    let cost = |q: &Joints| pose_cost(&scales, q);
    let mut joints = Vec::with_capacity(aims.len());
    for i in 0..aims.len() {
        let sols = aims.solutions(model, i, base_mm, data);
        let mut first_fault = None;
        let mut admissible: Vec<(f64, Joints)> = Vec::with_capacity(sols.len());
        for s in &sols {
            if let Some(reason) = pose_fault(model, &s.joints) {
                first_fault.get_or_insert(reason);
                continue;
            }
            let mut one = [s.joints];
            if aims.q6_free() {
                unwind_q6(model, &mut one);
            }
            if let Err(joint) = choose_turns(model, &mut one) {
                first_fault.get_or_insert(Reason::JointLimit(joint));
                continue;
            }
            admissible.push((cost(&one[0]), one[0]));
        }
        // The cheapest first; with a cell, the cheapest that keeps the clearance.
        admissible.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut collided = None;
        let chosen = admissible.iter().find(|(_, q)| {
            let contact = cell.and_then(|c| c.track_contact(model, base_mm, &[*q], false));
            collided = collided.or(contact.map(|(_, c)| Reason::Collision(c)));
            contact.is_none()
        });
        match chosen {
            Some((_, q)) => joints.push(*q),
            None => {
                return Err(Failure {
                    pose: i,
                    reason: collided.or(first_fault).unwrap_or(Reason::Reach),
                });
            }
        }
    }
    let singles: Vec<Range<usize>> = (0..joints.len()).map(|i| i..i + 1).collect();
    Ok(Track::new(model, joints, &singles))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn turns_minimise_wind_up_within_limits() {
        let model = Robot::irb5500();
        let q = Joints::new(0.0, 0.0, 0.0, 3.0 * PI, 1.0, 0.5);
        let mut chosen = [q];
        choose_turns(&model, &mut chosen).unwrap();
        let far = Joints::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let wound = Joints::new(0.0, 0.0, 0.0, 8.1 * PI, 1.0, 0.0);
        assert_eq!(choose_turns(&model, &mut [far, wound]), Err(3));
        let sum = chosen[0][3] + chosen[0][5];
        assert!(
            (sum - (PI + 0.5)).abs() < 1e-12 || (sum - (-PI + 0.5)).abs() < 1e-12,
            "{sum}"
        );
        assert!(model.limits()[3].contains(chosen[0][3]));
    }
}
