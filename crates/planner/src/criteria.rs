//! The criteria that rank the feasible bases (paper eq. 7-9, method section 7): each one is a
//! named formula over a base's joint track, with a doc and the inputs it applies to. CRITIC
//! ([`crate::critic`]) weighs any number of them.
//!
//! - xi1, [`JointLimits`]: how close joints 1-3 stay to their limits (eq. 7);
//! - xi2, [`JointMotion`]: how much joints 1-3 move between poses (eq. 8), a path's only;
//! - xi3, [`WindUp`]: how far the wrist winds up, q4 + q6 (eq. 9).
//!
//! A criterion is one `impl` of [`Criterion`] and one entry of [`CRITERIA`]; every value is
//! non-negative and smaller is better. The track search ([`crate::track`]) picks a base's track
//! by the sum of all of them, and drops a track early by a lower bound of xi1 + xi2 from
//! partial sums (`prefix_bound`), which holds because the other terms are non-negative.

use std::f64::consts::PI;
use std::ops::Range;

use basepos_kinematics::{Joints, Robot};
use serde::Serialize;

use crate::path::Order;

/// A joint track as the criteria see it.
#[derive(Debug, Clone, Copy)]
pub struct TrackView<'a> {
    /// The robot (its joint limits).
    pub model: &'a Robot,
    /// Joint values per pose, radians.
    pub joints: &'a [Joints],
    /// Ranges of `joints` that are strokes: motion counts within them only (the transitions
    /// between strokes are free moves).
    pub strokes: &'a [Range<usize>],
}

/// One ranking criterion.
pub trait Criterion: Sync {
    /// Its name in the output (`xi1`, ...).
    fn name(&self) -> &'static str;
    /// What it measures, in a few words.
    fn meaning(&self) -> &'static str;
    /// Whether it means anything for poses of this order; one that does not is still computed
    /// (and shown) but gets no CRITIC weight.
    fn applies_to(&self, order: Order) -> bool {
        let _ = order;
        true
    }
    /// Its value for a track: non-negative, smaller is better.
    fn value(&self, track: &TrackView) -> f64;
}

/// The planner's criteria, in output order (`xi` arrays list their values in this order).
pub const CRITERIA: &[&dyn Criterion] = &[&JointLimits, &JointMotion, &WindUp];

/// The values of [`CRITERIA`] for one track, in their order.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Xi(Vec<f64>);

impl Xi {
    /// The values of every criterion for `track`.
    pub fn of(track: &TrackView) -> Xi {
        Xi(CRITERIA.iter().map(|c| c.value(track)).collect())
    }

    /// Values given directly, one per criterion in [`CRITERIA`] order (for tests and tools).
    pub fn from_values(values: Vec<f64>) -> Xi {
        Xi(values)
    }

    /// The values, in [`CRITERIA`] order.
    pub fn values(&self) -> &[f64] {
        &self.0
    }

    /// Their sum, which picks a base's track among its feasible ones (method section 6).
    pub fn sum(&self) -> f64 {
        self.0.iter().sum()
    }
}

impl std::ops::Index<usize> for Xi {
    type Output = f64;
    fn index(&self, t: usize) -> &f64 {
        &self.0[t]
    }
}

/// Which of [`CRITERIA`] apply to poses of `order`.
pub fn applicable(order: Order) -> Vec<bool> {
    CRITERIA.iter().map(|c| c.applies_to(order)).collect()
}

/// Half range `h_j` and middle `m_j` of joints 1-3 (radians).
pub(crate) fn half_ranges(model: &Robot) -> [(f64, f64); 3] {
    let l = model.limits();
    [0, 1, 2].map(|j| ((l[j].max - l[j].min) / 2.0, (l[j].max + l[j].min) / 2.0))
}

/// xi1 (eq. 7): `(1/(3N) sum_i sum_{j<=3} (|q_ij - m_j| / h_j)^4)^(1/4)`.
#[derive(Debug, Clone, Copy)]
pub struct JointLimits;

impl JointLimits {
    /// One pose's share of the sum: `sum_j (|q_j - m_j| / h_j)^4` over joints 1-3.
    #[inline]
    pub(crate) fn pose_term(hm: &[(f64, f64); 3], q: &Joints) -> f64 {
        let mut s = 0.0;
        for (j, (h, m)) in hm.iter().enumerate() {
            s += ((q[j] - m).abs() / h).powi(4);
        }
        s
    }

    fn of_sum(s1: f64, n: usize) -> f64 {
        (s1 / (3.0 * n as f64)).powf(0.25)
    }
}

impl Criterion for JointLimits {
    fn name(&self) -> &'static str {
        "xi1"
    }
    fn meaning(&self) -> &'static str {
        "closeness of joints 1-3 to their limits"
    }
    fn value(&self, t: &TrackView) -> f64 {
        let hm = half_ranges(t.model);
        let s1: f64 = t.joints.iter().map(|q| Self::pose_term(&hm, q)).sum();
        Self::of_sum(s1, t.joints.len())
    }
}

/// xi2 (eq. 8): `(1/(3(N-1)) sum_{i<N} sum_{j<=3} ((q_{i+1,j} - q_ij) / h_j)^2)^(1/2)`, over
/// the steps within strokes; 0 without a step. A target set has no motion: it does not apply.
#[derive(Debug, Clone, Copy)]
pub struct JointMotion;

impl JointMotion {
    /// One step's share of the sum: `sum_j ((b_j - a_j) / h_j)^2` over joints 1-3.
    #[inline]
    pub(crate) fn step_term(hm: &[(f64, f64); 3], a: &Joints, b: &Joints) -> f64 {
        let mut s = 0.0;
        for (j, (h, _)) in hm.iter().enumerate() {
            s += ((b[j] - a[j]) / h).powi(2);
        }
        s
    }

    fn of_sum(s2: f64, steps: usize) -> f64 {
        if steps == 0 {
            0.0
        } else {
            (s2 / (3.0 * steps as f64)).sqrt()
        }
    }
}

impl Criterion for JointMotion {
    fn name(&self) -> &'static str {
        "xi2"
    }
    fn meaning(&self) -> &'static str {
        "motion of joints 1-3 between poses"
    }
    fn applies_to(&self, order: Order) -> bool {
        order == Order::Path
    }
    fn value(&self, t: &TrackView) -> f64 {
        let hm = half_ranges(t.model);
        let (mut s2, mut steps) = (0.0, 0usize);
        for stroke in t.strokes {
            for w in t.joints[stroke.clone()].windows(2) {
                steps += 1;
                s2 += Self::step_term(&hm, &w[0], &w[1]);
            }
        }
        Self::of_sum(s2, steps)
    }
}

/// xi3 (eq. 9): `(1/N sum_i ((q_i4 + q_i6) / 720 deg)^4)^(1/4)`.
#[derive(Debug, Clone, Copy)]
pub struct WindUp;

impl WindUp {
    /// One pose's share of the sum: `((q4 + q6) / 4 pi)^4`.
    #[inline]
    pub(crate) fn pose_term(q: &Joints) -> f64 {
        ((q[3] + q[5]) / (4.0 * PI)).powi(4)
    }
}

impl Criterion for WindUp {
    fn name(&self) -> &'static str {
        "xi3"
    }
    fn meaning(&self) -> &'static str {
        "wind-up of the wrist, q4 + q6"
    }
    fn value(&self, t: &TrackView) -> f64 {
        let s3: f64 = t.joints.iter().map(Self::pose_term).sum();
        (s3 / t.joints.len() as f64).powf(0.25)
    }
}

/// xi1 + xi2 from partial sums (of `n` poses and `steps` steps in all): never more than the
/// final sum of the criteria, since every term is non-negative (up to rounding, which the
/// caller's relative margin of 1e-12 covers).
pub(crate) fn prefix_bound(s1: f64, s2: f64, n: usize, steps: usize) -> f64 {
    JointLimits::of_sum(s1, n) + JointMotion::of_sum(s2, steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn xi(model: &Robot, joints: &[Joints]) -> Xi {
        Xi::of(&TrackView {
            model,
            joints,
            strokes: std::slice::from_ref(&(0..joints.len())),
        })
    }

    #[test]
    fn criteria_of_a_hand_made_track() {
        let model = Robot::irb5500();
        // At the middle of joints 1-3: xi1 = 0; no motion: xi2 = 0.
        let hm = half_ranges(&model);
        let mid = Joints::new(hm[0].1, hm[1].1, hm[2].1, PI, 1.0, PI);
        let x = xi(&model, &[mid, mid]);
        assert!(x[0].abs() < 1e-12 && x[1].abs() < 1e-12);
        // q4 + q6 = 2 pi everywhere: xi3 = 2 pi / 4 pi = 0.5.
        assert!((x[2] - 0.5).abs() < 1e-12);
        // One joint at its limit at one of two poses: xi1 = (1 / 6)^(1/4).
        let mut at_limit = mid;
        at_limit[0] = model.limits()[0].max;
        let x = xi(&model, &[mid, at_limit]);
        assert!((x[0] - (1.0f64 / 6.0).powf(0.25)).abs() < 1e-12);
        // Step of h_1 on joint 1 once: xi2 = sqrt(1 / 3).
        assert!((x[1] - (1.0f64 / 3.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn motion_counts_within_strokes_only_and_applies_to_paths() {
        let model = Robot::irb5500();
        let a = Joints::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let b = Joints::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let joints = [a, b];
        let apart = [0..1, 1..2];
        let t = TrackView {
            model: &model,
            joints: &joints,
            strokes: &apart,
        };
        assert_eq!(JointMotion.value(&t), 0.0);
        assert_eq!(applicable(Order::Targets), [true, false, true]);
        assert_eq!(
            CRITERIA.iter().map(|c| c.name()).collect::<Vec<_>>(),
            ["xi1", "xi2", "xi3"]
        );
    }

    #[test]
    fn the_prefix_bound_never_exceeds_the_criteria() {
        let model = Robot::irb5500();
        let hm = half_ranges(&model);
        let joints: Vec<Joints> = (0..7)
            .map(|i| Joints::new(0.1 * i as f64, -0.2, 0.3, 0.5, 1.0, -0.5))
            .collect();
        let x = xi(&model, &joints);
        let s1: f64 = joints[..4]
            .iter()
            .map(|q| JointLimits::pose_term(&hm, q))
            .sum();
        let s2: f64 = joints[..4]
            .windows(2)
            .map(|w| JointMotion::step_term(&hm, &w[0], &w[1]))
            .sum();
        assert!(prefix_bound(s1, s2, 7, 6) <= x.sum());
    }
}
