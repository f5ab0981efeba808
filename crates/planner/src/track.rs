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

/// Applies the q4/q6 turns (within limits) that minimise xi3; `None` when none fit.
fn choose_turns(model: &Model, mut joints: Vec<Joints>) -> Option<Vec<Joints>> {
    let bounds = |j: usize| {
        joints
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                (lo.min(q[j]), hi.max(q[j]))
            })
    };
    let (lo4, hi4) = bounds(3);
    let (lo6, hi6) = bounds(5);
    let mut best: Option<(f64, i32, i32)> = None;
    for k4 in turn_range(model, 3, lo4, hi4) {
        for k6 in turn_range(model, 5, lo6, hi6) {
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
    let (_, k4, k6) = best?;
    for q in &mut joints {
        q[3] += TAU * f64::from(k4);
        q[5] += TAU * f64::from(k6);
    }
    Some(joints)
}

/// Whether one tracked pose keeps q1-q3 and q5 in limits and the wrist margin.
fn pose_ok(model: &Model, q: &Joints) -> bool {
    let l = model.limits();
    (0..3).all(|j| l[j].contains(q[j])) && model.wrist().ok(q[4]) && l[4].fit_turn(q[4]).is_some()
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
/// with the smallest xi1 + xi2 + xi3 wins. `None` when no track is feasible.
pub fn best_track(
    model: &Model,
    targets: &FlangeTargets,
    base_mm: &Vector3<f64>,
    poses: Range<usize>,
    settings: &TrackSettings,
    data: &mut Data,
) -> Option<Track> {
    let first = targets.at(poses.start, base_mm);
    let starts = model.ik_all(&first, data);
    let mut best: Option<Track> = None;
    for start in starts.as_slice() {
        if !pose_ok(model, &start.joints) {
            continue;
        }
        let mut joints = Vec::with_capacity(poses.len());
        joints.push(start.joints);
        let mut prev = start.joints;
        let followed = (poses.start + 1..poses.end).all(|i| {
            let target = targets.at(i, base_mm);
            match model.ik_track(&target, &prev, data) {
                Some(q)
                    if (q - prev).amax() <= settings.max_joint_step_rad && pose_ok(model, &q) =>
                {
                    joints.push(q);
                    prev = q;
                    true
                }
                _ => false,
            }
        });
        if !followed {
            continue;
        }
        let Some(joints) = choose_turns(model, joints) else {
            continue;
        };
        let track = Track {
            xi: criteria(model, &joints),
            joints,
        };
        if best.as_ref().is_none_or(|b| track.xi_sum() < b.xi_sum()) {
            best = Some(track);
        }
    }
    best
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
        let sum = chosen[0][3] + chosen[0][5];
        assert!(
            (sum - (PI + 0.5)).abs() < 1e-12 || (sum - (-PI + 0.5)).abs() < 1e-12,
            "{sum}"
        );
        assert!(model.limits()[3].contains(chosen[0][3]));
    }
}
