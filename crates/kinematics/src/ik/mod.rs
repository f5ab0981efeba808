//! Numerical inverse kinematics of the coupled-wrist chain (method section 3: no closed form).
//!
//! * [`Model::ik_track`]: Newton iteration on the 6x6 geometric Jacobian from a seed (the previous
//!   path pose's joints), converging to the nearest solution.
//! * [`Model::ik_all`]: every branch. The arm (q1, q2, q3) is solved in closed form for a guessed
//!   point p4 on axis 4, the wrist (q4, q5, q6) in closed form for the resulting arm rotation,
//!   and the guess is refined by a fixed-point iteration (the wrist offset seen from the flange
//!   depends only on q5 and q6); each branch is then polished by [`Model::ik_track`].
//!
//! The seeds live in [`seed`]; the linear solves in `crate::linear`.
//!
//! Both return only converged solutions: positions within 1e-5 mm and orientations within
//! 1e-8 rad, a hundred times inside the tolerances of method section 1.

mod numeric;
mod roll;
mod seed;

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use nalgebra::Vector6;

use crate::fk::{Data, RowAxis};
use crate::linear::{damped_step, solve6};
use crate::links::{CHAIN_ROWS, Joints};
use crate::model::Model;
use crate::pose::{Pose, rotation_error};
use seed::NEAR_AXIS1_MM;

/// Newton stops when the position error is below this (mm).
pub const CONVERGED_POSITION_MM: f64 = 1e-5;
/// Newton stops when the orientation error is below this (rad).
pub const CONVERGED_ORIENTATION_RAD: f64 = 1e-8;
const MAX_NEWTON_ITERATIONS: usize = 60;
const MAX_NEWTON_STEP_RAD: f64 = 0.35;
/// Most solutions one pose can have here: eight branches, some doubled near axis 1.
pub(crate) const MAX_SOLUTIONS: usize = 16;
/// Within this distance of axis 1 (mm) theta1 is scanned.
const ON_AXIS1_MM: f64 = 200.0;
/// Steps of the theta1 scan on axis 1.
const ON_AXIS1_THETA1_STEPS: usize = 12;
/// Extra wrist guesses (|q5|, q6) in radians tried near axis 1.
const NEAR_AXIS1_STARTS: [(f64, f64); 4] = [
    (FRAC_PI_4, 0.0),
    (FRAC_PI_4, PI),
    (3.0 * FRAC_PI_4, FRAC_PI_2),
    (3.0 * FRAC_PI_4, -FRAC_PI_2),
];

/// Which configuration a solution of [`Model::ik_all`] belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Branch {
    /// Shoulder: point p4 in front of axis 1 (true) or behind it.
    pub shoulder_front: bool,
    /// Elbow: `q3 + offset + beta = +acos(..)` (true; the IRB 5500's in-limit elbow) or `-acos`.
    pub elbow_up: bool,
    /// Wrist: q5 > 0 (true) or q5 < 0.
    pub q5_positive: bool,
}

impl Branch {
    /// The eight branches in the fixed order of [`Model::ik_all`].
    pub const ALL: [Branch; 8] = {
        let mut all = [Branch {
            shoulder_front: true,
            elbow_up: true,
            q5_positive: true,
        }; 8];
        let mut i = 0;
        while i < 8 {
            all[i] = Branch {
                shoulder_front: i & 4 == 0,
                elbow_up: i & 2 == 0,
                q5_positive: i & 1 == 0,
            };
            i += 1;
        }
        all
    };
}

/// One inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// Joint values, radians; q4, q5 and q6 in their canonical turn (closest to zero in limits).
    pub joints: Joints,
    /// The configuration it belongs to.
    pub branch: Branch,
}

/// The solutions of one pose, without allocation.
#[derive(Debug, Clone, Copy)]
pub struct Solutions {
    items: [Solution; MAX_SOLUTIONS],
    len: usize,
}

impl Solutions {
    /// The solutions in branch order.
    pub fn as_slice(&self) -> &[Solution] {
        &self.items[..self.len]
    }

    /// Sorts the solutions into the order of [`Branch::ALL`] (stable: within a branch, the
    /// order found).
    fn sort_by_branch(&mut self) {
        let rank = |b: &Branch| Branch::ALL.iter().position(|a| a == b).unwrap_or(0);
        self.items[..self.len].sort_by_key(|s| rank(&s.branch));
    }

    /// Whether a solution within 1e-6 rad of `q` is already held (the same solution).
    fn contains(&self, q: &Joints) -> bool {
        self.as_slice().iter().any(|s| (s.joints - q).amax() < 1e-6)
    }

    fn push(&mut self, s: Solution) {
        self.items[self.len] = s;
        self.len += 1;
    }
}

/// What a Newton iteration aims at: a flange pose, fixed or chosen afresh from the current
/// flange pose at every iteration.
pub(crate) trait NewtonTarget {
    /// The flange pose to aim at from the current flange pose `current` (F1).
    fn flange_for(&self, current: &Pose) -> Pose;
}

impl NewtonTarget for Pose {
    #[inline(always)]
    fn flange_for(&self, _: &Pose) -> Pose {
        *self
    }
}

/// How a Newton run goes: its most iterations, and whether a finite step beyond the step
/// limit is shortened to `max_step_rad` (a search from far starts, where such steps are the
/// rule) rather than replaced by damped least squares (tracking, where they mean a singularity
/// is near).
#[derive(Debug, Clone, Copy)]
pub(crate) struct NewtonRun {
    pub(crate) iterations: usize,
    pub(crate) shorten_far_steps: bool,
    /// The largest step of any joint, rad.
    pub(crate) max_step_rad: f64,
}

/// The Newton run of tracking IK.
pub(crate) const TRACKING: NewtonRun = NewtonRun {
    iterations: MAX_NEWTON_ITERATIONS,
    shorten_far_steps: false,
    max_step_rad: MAX_NEWTON_STEP_RAD,
};

/// Tracking IK: [`Model::ik_track`] (and [`Model::ik_track_free_roll`]) on any lanes, run as
/// `.4` says.
struct TrackIk<'a, T>(&'a Model, &'a T, &'a Joints, &'a mut Data, NewtonRun);

impl<T: NewtonTarget> crate::lanes::LaneKernel for TrackIk<'_, T> {
    type Output = Option<Joints>;
    #[inline(always)]
    fn run<V: crate::lanes::Lanes3>(self, t: V::Token) -> Option<Joints> {
        self.0
            .ik_track_in::<V, T>(t, self.1, self.2, self.3, self.4)
    }
}

impl Model {
    /// Flange target for a TCP target: `tcp * tool^-1`.
    pub fn flange_target(&self, tcp: &Pose) -> Pose {
        tcp * self.tool.inverse()
    }

    /// Tracking IK: Newton from `seed` to the nearest joint vector whose flange pose is
    /// `target` (F1). `None` when it does not converge. Joint limits are not applied.
    pub fn ik_track(&self, target: &Pose, seed: &Joints, data: &mut Data) -> Option<Joints> {
        crate::lanes::dispatch(TrackIk(self, target, seed, data, TRACKING))
    }

    /// [`Model::ik_track`] run as `run` says.
    pub(crate) fn ik_newton(
        &self,
        target: &Pose,
        seed: &Joints,
        data: &mut Data,
        run: NewtonRun,
    ) -> Option<Joints> {
        crate::lanes::dispatch(TrackIk(self, target, seed, data, run))
    }

    /// [`Model::ik_track`] with FK on lanes `V` (and the rest compiled alike, when inlined into
    /// the AVX2 build).
    #[inline(always)]
    fn ik_track_in<V: crate::lanes::Lanes3, T: NewtonTarget>(
        &self,
        t: V::Token,
        target: &T,
        seed: &Joints,
        data: &mut Data,
        run: NewtonRun,
    ) -> Option<Joints> {
        let mut q = *seed;
        for _ in 0..run.iterations {
            let f = self.fk_axes_in::<V>(t, &q, data);
            let aim = target.flange_for(&f);
            let ep = aim.translation.vector - f.translation.vector;
            let er = rotation_error(aim.rotation.matrix(), f.rotation.matrix());
            if ep.norm_squared() < CONVERGED_POSITION_MM * CONVERGED_POSITION_MM
                && er.norm_squared() < CONVERGED_ORIENTATION_RAD * CONVERGED_ORIENTATION_RAD
            {
                return Some(q);
            }
            self.fill_jacobian(data);
            let e = Vector6::new(ep.x, ep.y, ep.z, er.x, er.y, er.z);
            let mut dq = match solve6(&data.jacobian, &e) {
                Some(dq)
                    if dq.iter().all(|v| v.is_finite())
                        && (dq.amax() <= MAX_NEWTON_STEP_RAD || run.shorten_far_steps) =>
                {
                    if dq.amax() <= MAX_NEWTON_STEP_RAD && self.newton_step_settles(&dq, &data.axes)
                    {
                        return Some(q + dq);
                    }
                    dq
                }
                // Near a singularity the Newton step blows up: damped least squares instead,
                // with the linear rows in metres so that both halves weigh alike.
                _ => damped_step(&data.jacobian, &e)?,
            };
            let largest = dq.amax();
            if largest > run.max_step_rad {
                dq *= run.max_step_rad / largest;
            }
            q += dq;
        }
        None
    }

    /// Whether the full Newton step `dq` (which solves `J dq = e` for the current error `e`) is
    /// so small that `q + dq` meets the convergence tolerances without another FK to confirm
    /// it. By Taylor's bound for a chain of revolute rows, the step moves the flange by `J dq`
    /// plus at most `R s^2 / 2` (mm) and, with the rotation-vector error, turns it by `J dq` plus
    /// at most `s^2` (rad), where `s` sums the rows' angle steps and `R` is the largest distance
    /// of the flange from a row origin. The step must leave each bound below a tenth of its
    /// tolerance (the rest covers rounding and the solve).
    #[inline(always)]
    fn newton_step_settles(&self, dq: &Joints, axes: &[RowAxis; CHAIN_ROWS]) -> bool {
        let s: f64 = self
            .links
            .iter()
            .map(|l| (l.coefficient * dq[l.joint]).abs())
            .sum();
        if s * s > 0.1 * CONVERGED_ORIENTATION_RAD {
            return false;
        }
        let pe = axes[CHAIN_ROWS - 1].origin_mm;
        let reach = axes
            .iter()
            .map(|a| (pe - a.origin_mm).norm_squared())
            .fold(0.0, f64::max)
            .sqrt()
            + 1.0;
        0.5 * reach * s * s <= 0.1 * CONVERGED_POSITION_MM
    }

    /// Every distinct solution for a flange `target` (F1) within the joint limits, in the branch
    /// order of [`Branch::ALL`], q4/q5/q6 in their canonical turn. The wrist margin is not
    /// applied (see [`Model::admissible`]).
    pub fn ik_all(&self, target: &Pose, data: &mut Data) -> Solutions {
        let mut out = Solutions {
            items: [Solution {
                joints: Joints::zeros(),
                branch: Branch::ALL[0],
            }; MAX_SOLUTIONS],
            len: 0,
        };
        if self.closed_form().is_none() {
            self.ik_all_general(target, &mut out, data);
            return out;
        }
        for branch in Branch::ALL {
            let side = if branch.q5_positive { 1.0 } else { -1.0 };
            let Some((seed, p4_radius)) =
                self.branch_seed(target, branch, (side * FRAC_PI_2, 0.0), 1.0, None)
            else {
                continue;
            };
            self.polish_into(&mut out, target, &seed, branch, data);
            if p4_radius < NEAR_AXIS1_MM {
                // Near axis 1 the fixed point is neither unique nor always stable: start from
                // more wrist guesses, with a damped iteration.
                for (q5, q6) in NEAR_AXIS1_STARTS {
                    if let Some((seed, _)) =
                        self.branch_seed(target, branch, (side * q5, q6), 0.5, None)
                    {
                        self.polish_into(&mut out, target, &seed, branch, data);
                    }
                }
            }
            if p4_radius < ON_AXIS1_MM && branch.shoulder_front {
                // On axis 1, theta1 follows from the wrist alone: scan it.
                for k in 0..ON_AXIS1_THETA1_STEPS {
                    let t1 = 2.0 * PI * k as f64 / ON_AXIS1_THETA1_STEPS as f64;
                    if let Some((seed, _)) =
                        self.branch_seed(target, branch, (side * FRAC_PI_2, 0.0), 0.5, Some(t1))
                    {
                        self.polish_into(&mut out, target, &seed, branch, data);
                    }
                }
            }
        }
        out
    }

    fn polish_into(
        &self,
        out: &mut Solutions,
        target: &Pose,
        seed: &Joints,
        branch: Branch,
        data: &mut Data,
    ) {
        if out.len == MAX_SOLUTIONS || !self.arm_roughly_within_limits(seed, 0.05) {
            return;
        }
        let Some(q) = self.newton_in_turns(target, seed, TRACKING, data) else {
            return;
        };
        if !out.contains(&q) {
            out.push(Solution { joints: q, branch });
        }
    }

    /// Newton from `start` as `run` says, moved into canonical turns; `None` when it does not
    /// converge or some joint fits no turn within its limits.
    pub(crate) fn newton_in_turns(
        &self,
        target: &Pose,
        start: &Joints,
        run: NewtonRun,
        data: &mut Data,
    ) -> Option<Joints> {
        self.canonical_turns(&self.ik_newton(target, start, data, run)?)
    }

    /// `q` with every joint moved by whole turns into its limits, closest to zero; `None` when
    /// some joint fits no turn.
    pub fn canonical_turns(&self, q: &Joints) -> Option<Joints> {
        let mut out = *q;
        for j in 0..6 {
            out[j] = self.limits[j].fit_turn(q[j])?;
        }
        Some(out)
    }

    /// Whether q1..q3, moved by whole turns, come within `slack` radians of their limits.
    pub(super) fn arm_roughly_within_limits(&self, q: &Joints, slack: f64) -> bool {
        (0..3).all(|j| {
            let r = &self.limits[j];
            let v = r.min + (q[j] - r.min + slack).rem_euclid(2.0 * PI) - slack;
            (v >= r.min - slack && v <= r.max + slack) || r.span() >= 2.0 * PI - 2.0 * slack
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Robot;
    use crate::links::wrap_angle;
    use crate::pose::poses_match;
    use proptest::prelude::*;

    use crate::sample::SplitMix64;

    fn same_up_to_turns(a: &Joints, b: &Joints) -> bool {
        (0..6).all(|j| wrap_angle(a[j] - b[j]).abs() < 1e-6)
    }

    #[test]
    fn all_branches_recover_the_generating_configuration() {
        let model = Robot::irb5500();
        let mut data = Data::default();
        let mut rng = SplitMix64(7);
        let n = 10_000;
        let mut found = 0;
        for _ in 0..n {
            let q = model.random_admissible(&mut rng);
            let target = model.flange(&q);
            let sols = model.ik_all(&target, &mut data);
            for s in sols.as_slice() {
                assert!(poses_match(&model.flange(&s.joints), &target));
                assert!(model.within_limits(&s.joints));
            }
            if sols
                .as_slice()
                .iter()
                .any(|s| same_up_to_turns(&s.joints, &q))
            {
                found += 1;
            }
        }
        let share = found as f64 / n as f64;
        eprintln!("all-branches IK recovered {found} of {n} generating configurations");
        assert!(share >= 0.999, "recovered {found} of {n}");
    }

    #[test]
    fn tracking_converges_from_nearby_seed() {
        let model = Robot::irb5500();
        let mut data = Data::default();
        let mut rng = SplitMix64(11);
        for _ in 0..2000 {
            let q = model.random_admissible(&mut rng);
            let seed = q + Joints::from_fn(|_, _| (rng.next_f64() * 2.0 - 1.0) * 2f64.to_radians());
            let target = model.flange(&q);
            let got = model
                .ik_track(&target, &seed, &mut data)
                .expect("converges");
            assert!(poses_match(&model.flange(&got), &target));
        }
    }

    #[test]
    fn tracking_answers_meet_the_convergence_tolerances() {
        // Also the answers that a small last Newton step settles without another FK.
        let model = Robot::irb5500();
        let mut data = Data::default();
        let mut rng = SplitMix64(12);
        let mut converged = 0;
        for i in 0..20_000 {
            let q = model.random_admissible(&mut rng);
            let spread: f64 = [1e-4, 0.01, 0.5, 2.0, 20.0][i % 5];
            let seed =
                q + Joints::from_fn(|_, _| (rng.next_f64() * 2.0 - 1.0) * spread.to_radians());
            let target = model.flange(&q);
            if let Some(got) = model.ik_track(&target, &seed, &mut data) {
                let (dp, dr) = crate::pose::pose_distance(&model.flange(&got), &target);
                assert!(
                    dp < CONVERGED_POSITION_MM && dr < CONVERGED_ORIENTATION_RAD,
                    "{dp:e} mm {dr:e} rad"
                );
                converged += 1;
            }
        }
        assert!(converged > 19_000, "{converged}");
    }

    #[test]
    fn both_lane_builds_track_alike() {
        // The SSE2 build runs on processors without AVX2; it must agree bit for bit with the
        // best build of this processor.
        use crate::lanes::{Isa, dispatch_on};
        let model = Robot::irb5500();
        let (mut a, mut b) = (Data::default(), Data::default());
        let mut rng = SplitMix64(13);
        for _ in 0..2000 {
            let q = model.random_admissible(&mut rng);
            let seed = q + Joints::from_fn(|_, _| (rng.next_f64() * 2.0 - 1.0) * 5f64.to_radians());
            let target = model.flange(&q);
            let sse2 = dispatch_on(Isa::Sse2, TrackIk(&model, &target, &seed, &mut a, TRACKING));
            let best = dispatch_on(
                Isa::detect(),
                TrackIk(&model, &target, &seed, &mut b, TRACKING),
            );
            assert_eq!(sse2, best);
        }
    }

    #[test]
    fn unreachable_pose_has_no_solution() {
        let model = Robot::irb5500();
        let mut data = Data::default();
        let far = crate::pose::pose_from_xyz_ypr([9000.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
        assert!(model.ik_all(&far, &mut data).as_slice().is_empty());
        assert!(model.ik_track(&far, &Joints::zeros(), &mut data).is_none());
    }

    #[test]
    fn zero_configuration_is_among_the_branches() {
        let model = Robot::irb5500();
        let mut data = Data::default();
        let q = Joints::new(0.0, 0.0, 0.0, 0.0, 1.2, 0.0);
        let sols = model.ik_all(&model.flange(&q), &mut data);
        assert!(
            sols.as_slice()
                .iter()
                .any(|s| same_up_to_turns(&s.joints, &q))
        );
        // Deterministic branch order.
        let branches: Vec<_> = sols.as_slice().iter().map(|s| s.branch).collect();
        let mut sorted = branches.clone();
        sorted.sort_by_key(|b| Branch::ALL.iter().position(|a| a == b));
        assert_eq!(branches, sorted);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn fk_ik_round_trip(
            q1 in -1.8f64..1.8, q2 in -1.1f64..2.6, q3 in -1.2f64..1.2,
            q4 in -12.0f64..12.0, q5 in 0.18f64..2.96, neg in any::<bool>(), q6 in -12.0f64..12.0,
        ) {
            let model = Robot::irb5500();
            let mut data = Data::default();
            let q = Joints::new(q1, q2, q3, q4, if neg { -q5 } else { q5 }, q6);
            let target = model.flange(&q);
            let sols = model.ik_all(&target, &mut data);
            prop_assert!(!sols.as_slice().is_empty());
            for s in sols.as_slice() {
                prop_assert!(poses_match(&model.flange(&s.joints), &target));
            }
        }
    }
}
