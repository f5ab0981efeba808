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
//! by the sum of all of them, keeps their term sums as it follows a track, and drops it early by
//! the lower bound those partial sums give, which holds because every term is non-negative.

use std::f64::consts::PI;
use std::ops::Range;

use basepos_kinematics::{Joints, Model, Robot};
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

/// What the criteria's terms are scaled by: the half range `h_j` and middle `m_j` of joints 1-3
/// (radians).
#[derive(Debug, Clone, Copy)]
pub struct Scales {
    /// `(h_j, m_j)` for joints 1-3.
    pub half_ranges: [(f64, f64); 3],
}

impl Scales {
    /// The scales of `model`'s joint limits.
    pub fn of(model: &Model) -> Scales {
        let l = model.limits();
        Scales {
            half_ranges: [0, 1, 2]
                .map(|j| ((l[j].max - l[j].min) / 2.0, (l[j].max + l[j].min) / 2.0)),
        }
    }
}

/// Sums of a criterion's terms over a track, or over its part so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TermSums {
    /// The sum of its pose terms.
    pub pose: f64,
    /// The sum of its step terms.
    pub step: f64,
}

/// One ranking criterion: a mean of non-negative terms, one per pose and one per step between
/// consecutive poses of a stroke, and its value from their sums. The track search keeps the
/// sums as it goes, so a criterion is all in its own `impl`.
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
    /// One pose's term (0 for a criterion of steps only); non-negative.
    fn pose_term(&self, scales: &Scales, q: &Joints) -> f64 {
        let _ = (scales, q);
        0.0
    }
    /// One step's term, from `a` to `b` within a stroke (0 for a criterion of poses only);
    /// non-negative.
    fn step_term(&self, scales: &Scales, a: &Joints, b: &Joints) -> f64 {
        let _ = (scales, a, b);
        0.0
    }
    /// How many terms of its mean one pose term holds (3 for a sum over joints 1-3): a pose
    /// term divided by this is the pose's share of the mean, the cost by which a target's
    /// branch is chosen.
    fn terms_per_pose(&self) -> f64 {
        1.0
    }
    /// Its value from the sums of its terms over `poses` poses and `steps` steps; never
    /// decreasing as a sum grows, so that partial sums give a lower bound.
    fn of_sums(&self, sums: TermSums, poses: usize, steps: usize) -> f64;
    /// Whether its terms depend on joints 1-3 only. The track search fixes those pose by pose
    /// (it picks the wrist's whole turns at the end), so only such a criterion's partial sums
    /// bound its final value while a track is followed.
    fn fixed_while_tracking(&self) -> bool;
    /// Its value for a track: non-negative, smaller is better.
    fn value(&self, track: &TrackView) -> f64 {
        let scales = Scales::of(track.model);
        let mut sums = TermSums::default();
        for q in track.joints {
            sums.pose += self.pose_term(&scales, q);
        }
        let mut steps = 0;
        for stroke in track.strokes {
            for w in track.joints[stroke.clone()].windows(2) {
                steps += 1;
                sums.step += self.step_term(&scales, &w[0], &w[1]);
            }
        }
        self.of_sums(sums, track.joints.len(), steps)
    }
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

/// xi1 (eq. 7): `(1/(3N) sum_i sum_{j<=3} (|q_ij - m_j| / h_j)^4)^(1/4)`.
#[derive(Debug, Clone, Copy)]
pub struct JointLimits;

impl Criterion for JointLimits {
    fn name(&self) -> &'static str {
        "xi1"
    }
    fn meaning(&self) -> &'static str {
        "closeness of joints 1-3 to their limits"
    }
    /// `sum_j (|q_j - m_j| / h_j)^4` over joints 1-3.
    #[inline]
    fn pose_term(&self, scales: &Scales, q: &Joints) -> f64 {
        let mut s = 0.0;
        for (j, (h, m)) in scales.half_ranges.iter().enumerate() {
            s += ((q[j] - m).abs() / h).powi(4);
        }
        s
    }
    fn terms_per_pose(&self) -> f64 {
        3.0
    }
    fn of_sums(&self, sums: TermSums, poses: usize, _steps: usize) -> f64 {
        (sums.pose / (3.0 * poses as f64)).powf(0.25)
    }
    fn fixed_while_tracking(&self) -> bool {
        true
    }
}

/// xi2 (eq. 8): `(1/(3(N-1)) sum_{i<N} sum_{j<=3} ((q_{i+1,j} - q_ij) / h_j)^2)^(1/2)`, over
/// the steps within strokes; 0 without a step. A target set has no motion: it does not apply.
#[derive(Debug, Clone, Copy)]
pub struct JointMotion;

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
    /// `sum_j ((b_j - a_j) / h_j)^2` over joints 1-3.
    #[inline]
    fn step_term(&self, scales: &Scales, a: &Joints, b: &Joints) -> f64 {
        let mut s = 0.0;
        for (j, (h, _)) in scales.half_ranges.iter().enumerate() {
            s += ((b[j] - a[j]) / h).powi(2);
        }
        s
    }
    fn of_sums(&self, sums: TermSums, _poses: usize, steps: usize) -> f64 {
        if steps == 0 {
            0.0
        } else {
            (sums.step / (3.0 * steps as f64)).sqrt()
        }
    }
    fn fixed_while_tracking(&self) -> bool {
        true
    }
}

/// xi3 (eq. 9): `(1/N sum_i ((q_i4 + q_i6) / 720 deg)^4)^(1/4)`.
#[derive(Debug, Clone, Copy)]
pub struct WindUp;

impl Criterion for WindUp {
    fn name(&self) -> &'static str {
        "xi3"
    }
    fn meaning(&self) -> &'static str {
        "wind-up of the wrist, q4 + q6"
    }
    /// `((q4 + q6) / 4 pi)^4`.
    #[inline]
    fn pose_term(&self, _scales: &Scales, q: &Joints) -> f64 {
        ((q[3] + q[5]) / (4.0 * PI)).powi(4)
    }
    fn of_sums(&self, sums: TermSums, poses: usize, _steps: usize) -> f64 {
        (sums.pose / poses as f64).powf(0.25)
    }
    fn fixed_while_tracking(&self) -> bool {
        false
    }
}

/// The criteria's term sums along a track as the track search follows it.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct RunningSums {
    sums: [TermSums; CRITERIA.len()],
}

impl RunningSums {
    /// Adds pose `q`'s terms.
    #[inline]
    pub(crate) fn add_pose(&mut self, scales: &Scales, q: &Joints) {
        for (c, s) in CRITERIA.iter().zip(&mut self.sums) {
            s.pose += c.pose_term(scales, q);
        }
    }

    /// Adds the terms of the step from `a` to `b`.
    #[inline]
    pub(crate) fn add_step(&mut self, scales: &Scales, a: &Joints, b: &Joints) {
        for (c, s) in CRITERIA.iter().zip(&mut self.sums) {
            s.step += c.step_term(scales, a, b);
        }
    }

    /// A lower bound of the final sum of the criteria of a track of `poses` poses and `steps`
    /// steps: the criteria fixed while tracking, from the sums so far (never more than the final
    /// sum, since every term is non-negative, up to rounding, which the caller's relative
    /// margin of 1e-12 covers).
    pub(crate) fn bound(&self, poses: usize, steps: usize) -> f64 {
        CRITERIA
            .iter()
            .zip(&self.sums)
            .filter(|(c, _)| c.fixed_while_tracking())
            .map(|(c, s)| c.of_sums(*s, poses, steps))
            .sum()
    }
}

/// Pose `q`'s share of the criteria's means, the cost by which a target's branch is chosen.
pub(crate) fn pose_cost(scales: &Scales, q: &Joints) -> f64 {
    CRITERIA
        .iter()
        .map(|c| c.pose_term(scales, q) / c.terms_per_pose())
        .sum()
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
        let hm = Scales::of(&model).half_ranges;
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
    fn the_running_bound_never_exceeds_the_criteria_and_reaches_the_fixed_ones() {
        let model = Robot::irb5500();
        let scales = Scales::of(&model);
        let joints: Vec<Joints> = (0..7)
            .map(|i| Joints::new(0.1 * i as f64, -0.2, 0.3, 0.5, 1.0, -0.5))
            .collect();
        let x = xi(&model, &joints);
        let mut running = RunningSums::default();
        running.add_pose(&scales, &joints[0]);
        for w in joints.windows(2) {
            running.add_pose(&scales, &w[1]);
            running.add_step(&scales, &w[0], &w[1]);
            assert!(running.bound(7, 6) <= x.sum());
        }
        // Over the whole track the bound is the criteria fixed while tracking: xi1 + xi2.
        assert!((running.bound(7, 6) - (x[0] + x[1])).abs() < 1e-15);
        // A target's cost is its share of xi1^4 (over three joints) and xi3^4.
        let q = joints[3];
        let share = JointLimits.pose_term(&scales, &q) / 3.0 + WindUp.pose_term(&scales, &q);
        assert_eq!(pose_cost(&scales, &q), share);
    }
}
