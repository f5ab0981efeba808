//! Feasible joint tracks (paper section IV-A, method section 6) and their criteria xi1, xi2, xi3
//! (paper eq. 7-9, method section 7).

use std::f64::consts::{PI, TAU};
use std::ops::Range;

use basepos_kinematics::{Data, Joints, Model};
use nalgebra::Vector3;

use crate::gun::FlangeTargets;

/// A feasible joint track over consecutive path poses and its criteria.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Joint values per pose, radians, with the q4/q6 turns that minimise xi3.
    pub joints: Vec<Joints>,
    /// `[xi1, xi2, xi3]`.
    pub xi: [f64; 3],
}

impl Track {
    /// `xi1 + xi2 + xi3`, which picks a base's track among its feasible ones.
    pub fn xi_sum(&self) -> f64 {
        self.xi.iter().sum()
    }
}

/// Half range `h_j` and middle `m_j` of joints 1-3 (radians).
fn half_ranges(model: &Model) -> [(f64, f64); 3] {
    let l = model.limits();
    [0, 1, 2].map(|j| ((l[j].max - l[j].min) / 2.0, (l[j].max + l[j].min) / 2.0))
}

/// xi1 (closeness to the joint limits), xi2 (joint motion), xi3 (q4 + q6 wind-up) of a track.
pub fn criteria(model: &Model, joints: &[Joints]) -> [f64; 3] {
    let hm = half_ranges(model);
    let n = joints.len() as f64;
    let mut s1 = 0.0;
    for q in joints {
        for (j, (h, m)) in hm.iter().enumerate() {
            s1 += ((q[j] - m).abs() / h).powi(4);
        }
    }
    let xi1 = (s1 / (3.0 * n)).powf(0.25);
    let xi2 = if joints.len() < 2 {
        0.0
    } else {
        let mut s2 = 0.0;
        for w in joints.windows(2) {
            for (j, (h, _)) in hm.iter().enumerate() {
                s2 += ((w[1][j] - w[0][j]) / h).powi(2);
            }
        }
        (s2 / (3.0 * (n - 1.0))).sqrt()
    };
    let s3: f64 = joints
        .iter()
        .map(|q| ((q[3] + q[5]) / (4.0 * PI)).powi(4))
        .sum();
    [xi1, xi2, (s3 / n).powf(0.25)]
}

/// Whole turns `k` with `[lo, hi] + 2 pi k` inside the joint's range.
fn turn_range(model: &Model, joint: usize, lo: f64, hi: f64) -> Range<i32> {
    let r = model.limits()[joint];
    let k_lo = ((r.min - 1e-9 - lo) / TAU).ceil() as i32;
    let k_hi = ((r.max + 1e-9 - hi) / TAU).floor() as i32;
    k_lo..(k_hi + 1).max(k_lo)
}

/// Applies the q4/q6 turns (within limits) that minimise xi3; the joint (3 or 5) whose values
/// fit no whole turn of its range otherwise.
fn choose_turns(model: &Model, mut joints: Vec<Joints>) -> Result<Vec<Joints>, usize> {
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
    for q in &mut joints {
        q[3] += TAU * f64::from(k4);
        q[5] += TAU * f64::from(k6);
    }
    Ok(joints)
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
    /// The prefilter (the reachability map) rejected the pose before any IK.
    Prefilter,
}

impl Reason {
    /// The name used in JSON output and `--all`.
    pub fn name(self) -> &'static str {
        match self {
            Reason::Reach => "reach",
            Reason::JointLimit(_) => "joint_limit",
            Reason::WristMargin => "wrist_margin",
            Reason::JointStep(_) => "joint_step",
            Reason::Prefilter => "map",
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
fn pose_fault(model: &Model, q: &Joints) -> Option<Reason> {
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

/// Settings of the feasibility test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSettings {
    /// Largest change of any joint between consecutive poses, radians.
    pub max_joint_step_rad: f64,
}

impl Default for TrackSettings {
    fn default() -> Self {
        TrackSettings {
            max_joint_step_rad: 30f64.to_radians(),
        }
    }
}

/// The best feasible track of base `base_mm` over poses `poses` (method section 6): every IK
/// branch of the first pose starts a track, each is followed by tracking IK; the feasible track
/// with the smallest xi1 + xi2 + xi3 wins. Without one, the [`Failure`] of the track that got
/// furthest (the first such branch on a tie); its pose counts from `poses.start`.
pub fn best_track(
    model: &Model,
    targets: &FlangeTargets,
    base_mm: &Vector3<f64>,
    poses: Range<usize>,
    settings: &TrackSettings,
    data: &mut Data,
) -> Result<Track, Failure> {
    let first = targets.at(poses.start, base_mm);
    let starts = model.ik_all(&first, data);
    let mut best: Option<Track> = None;
    let mut furthest: Option<Failure> = None;
    let mut fail = |pose: usize, reason: Reason| {
        if furthest.is_none_or(|f| pose > f.pose) {
            furthest = Some(Failure { pose, reason });
        }
    };
    for start in starts.as_slice() {
        if let Some(reason) = pose_fault(model, &start.joints) {
            fail(0, reason);
            continue;
        }
        let mut joints = Vec::with_capacity(poses.len());
        joints.push(start.joints);
        let mut prev = start.joints;
        let mut broke = None;
        for i in poses.start + 1..poses.end {
            let target = targets.at(i, base_mm);
            let Some(q) = model.ik_track(&target, &prev, data) else {
                broke = Some((i, Reason::Reach));
                break;
            };
            let step = (q - prev).abs();
            if step.amax() > settings.max_joint_step_rad {
                broke = Some((i, Reason::JointStep(step.imax())));
                break;
            }
            if let Some(reason) = pose_fault(model, &q) {
                broke = Some((i, reason));
                break;
            }
            joints.push(q);
            prev = q;
        }
        if let Some((i, reason)) = broke {
            fail(i - poses.start, reason);
            continue;
        }
        let joints = match choose_turns(model, joints) {
            Ok(joints) => joints,
            Err(joint) => {
                fail(poses.len() - 1, Reason::JointLimit(joint));
                continue;
            }
        };
        let track = Track {
            xi: criteria(model, &joints),
            joints,
        };
        if best.as_ref().is_none_or(|b| track.xi_sum() < b.xi_sum()) {
            best = Some(track);
        }
    }
    best.ok_or(furthest.unwrap_or(Failure {
        pose: 0,
        reason: Reason::Reach,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn criteria_of_a_hand_made_track() {
        let model = Model::irb5500();
        // At the middle of joints 1-3: xi1 = 0; no motion: xi2 = 0.
        let hm = half_ranges(&model);
        let mid = Joints::new(hm[0].1, hm[1].1, hm[2].1, PI, 1.0, PI);
        let xi = criteria(&model, &[mid, mid]);
        assert!(xi[0].abs() < 1e-12 && xi[1].abs() < 1e-12);
        // q4 + q6 = 2 pi everywhere: xi3 = 2 pi / 4 pi = 0.5.
        assert!((xi[2] - 0.5).abs() < 1e-12);
        // One joint at its limit at one of two poses: xi1 = (1 / 6)^(1/4).
        let mut at_limit = mid;
        at_limit[0] = model.limits()[0].max;
        let xi = criteria(&model, &[mid, at_limit]);
        assert!((xi[0] - (1.0f64 / 6.0).powf(0.25)).abs() < 1e-12);
        // Step of h_1 on joint 1 once: xi2 = sqrt(1 / 3).
        assert!((xi[1] - (1.0f64 / 3.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn turns_minimise_wind_up_within_limits() {
        let model = Model::irb5500();
        let q = Joints::new(0.0, 0.0, 0.0, 3.0 * PI, 1.0, 0.5);
        let chosen = choose_turns(&model, vec![q]).unwrap();
        let far = Joints::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let wound = Joints::new(0.0, 0.0, 0.0, 8.1 * PI, 1.0, 0.0);
        assert_eq!(choose_turns(&model, vec![far, wound]), Err(3));
        let sum = chosen[0][3] + chosen[0][5];
        assert!(
            (sum - (PI + 0.5)).abs() < 1e-12 || (sum - (-PI + 0.5)).abs() < 1e-12,
            "{sum}"
        );
        assert!(model.limits()[3].contains(chosen[0][3]));
    }
}
