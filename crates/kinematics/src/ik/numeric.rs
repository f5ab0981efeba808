//! Every branch by numerical multi-start (method section 3 solved without a closed form):
//! Newton tracking ([`Model::ik_track`]) from starts spread over the joint box, each result
//! kept when it converged, lies within the limits and is new. It needs nothing of the arm's
//! shape, so it is the reference the closed-form seeds of [`Model::ik_all`] are checked
//! against (`tools/src/bin/ik_crosscheck.rs`).

use nalgebra::Vector3;

use super::{Branch, Solution, Solutions};
use crate::fk::Data;
use crate::links::Joints;
use crate::model::Model;
use crate::pose::Pose;

/// The Newton run from each start of [`Model::ik_all`] for a general chain: far steps are
/// shortened to 1 rad, not damped; a start that converges at all mostly does so within 12
/// steps, and one that has not within 24 rarely does. Steps of 1 rad instead of tracking's
/// 0.35 took 39 % fewer iterations from 36 starts than 0.35 rad from 40 and found more
/// solutions, on the IRB 5500 with `ik = "numeric"` and on the UR5 (docs/robot-file.md).
const GENERAL_RUN: super::NewtonRun = super::NewtonRun {
    iterations: 24,
    shorten_far_steps: true,
    max_step_rad: 1.0,
};

/// The first primes: the bases of the Halton sequence, one per joint.
const HALTON_BASES: [u64; 6] = [2, 3, 5, 7, 11, 13];

/// Element `index` of the Halton sequence in `base`, in [0, 1).
fn halton(mut index: u64, base: u64) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while index > 0 {
        f /= base as f64;
        r += f * (index % base) as f64;
        index /= base;
    }
    r
}

impl Model {
    /// [`Model::ik_all`] for a chain without a closed-form kernel ([`crate::Topology::General`]):
    /// Newton from each of the model's spread starts, each distinct solution within the limits
    /// (canonical turns) kept with the branch its geometry gives ([`Model::branch_of`]), then
    /// sorted into branch order.
    pub(super) fn ik_all_general(&self, target: &Pose, out: &mut Solutions, data: &mut Data) {
        for start in self.general().map_or(&[][..], |(_, starts)| starts) {
            if out.as_slice().len() == super::MAX_SOLUTIONS {
                break;
            }
            let Some(q) = self.newton_in_turns(target, start, GENERAL_RUN, data) else {
                continue;
            };
            if !out.contains(&q) {
                out.push(Solution {
                    joints: q,
                    branch: self.branch_of(&q),
                });
            }
        }
        out.sort_by_branch();
    }

    /// The configuration `q` is in, by the arm's geometry: the wrist point (frame 4's origin) in
    /// front of axis 1 along frame 1's x axis or behind it; the elbow bent one way or the other
    /// about axis 2 (the turn from the upper arm, frame 2 to frame 3, to the forearm, frame 3
    /// to the wrist point); q5's sign.
    pub fn branch_of(&self, q: &Joints) -> Branch {
        let f = self.frames(q);
        let o = |k: usize| f[k].translation.vector;
        let (x1, z2) = (f[1].rotation * Vector3::x(), f[2].rotation * Vector3::z());
        let wrist = o(4);
        Branch {
            shoulder_front: (wrist - o(1)).dot(&x1) >= 0.0,
            elbow_up: (o(3) - o(2)).cross(&(wrist - o(3))).dot(&z2) >= 0.0,
            q5_positive: q[4] >= 0.0,
        }
    }

    /// `count` starts spread evenly (a Halton sequence) over the joint box, each joint within
    /// its limits or, when they span more than a turn, within one turn about zero.
    pub fn spread_starts(&self, count: usize) -> Vec<Joints> {
        (1..=count as u64)
            .map(|i| {
                Joints::from_fn(|j, _| {
                    let r = self.limits[j];
                    let (lo, hi) = if r.span() > std::f64::consts::TAU {
                        (-std::f64::consts::PI, std::f64::consts::PI)
                    } else {
                        (r.min, r.max)
                    };
                    lo + (hi - lo) * halton(i, HALTON_BASES[j])
                })
            })
            .collect()
    }

    /// Every distinct solution for a flange `target` (F1) that Newton reaches from `starts`,
    /// within the joint limits and in canonical turns, in the order found. The wrist margin is
    /// not applied (as in [`Model::ik_all`]).
    pub fn ik_all_numeric(&self, target: &Pose, starts: &[Joints], data: &mut Data) -> Vec<Joints> {
        let mut found: Vec<Joints> = Vec::new();
        for start in starts {
            let Some(q) = self.newton_in_turns(target, start, super::TRACKING, data) else {
                continue;
            };
            if !found.iter().any(|s| (s - q).amax() < 1e-6) {
                found.push(q);
            }
        }
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Robot;
    use crate::sample::SplitMix64;

    /// A chain no kernel fits: a UR5-like arm (twists 0, 90, 0, 0, 90, -90: axes 2, 3 and 4
    /// parallel, an offset wrist), its sixth row the fixed row to axis 6.
    fn offset_wrist_arm() -> Robot {
        let text = crate::IRB5500_TOML;
        let start = text.find("[[dh]]").unwrap();
        let end = text.find("[flange]").unwrap();
        let rows = [
            ("1", 0.0, 0.0, 89.2),
            ("2", 90.0, 0.0, 0.0),
            ("3", 0.0, -425.0, 0.0),
            ("4", 0.0, -392.0, 109.3),
            ("5", 90.0, 0.0, 94.75),
            ("6", -90.0, 0.0, 82.5),
        ];
        let dh: String = rows
            .iter()
            .map(|(r, alpha, a, d)| {
                format!("[[dh]]\nrow = \"{r}\"\nalpha_deg = {alpha:?}\na_mm = {a:?}\nd_mm = {d:?}\noffset_deg = 0.0\n\n")
            })
            .collect();
        let text = format!("{}{dh}{}", &text[..start], &text[end..])
            .replace("q4 = [-720.0, 720.0]", "q4 = [-360.0, 360.0]")
            .replace("q6 = [-720.0, 720.0]", "q6 = [-360.0, 360.0]");
        let no_solids = text.split("\n[collision]").next().unwrap().to_string();
        Robot::from_toml(&no_solids).unwrap()
    }

    #[test]
    fn a_chain_no_kernel_fits_is_general_and_its_ik_finds_the_configuration() {
        let model = offset_wrist_arm();
        assert!(matches!(model.topology(), crate::Topology::General(_)));
        assert!(
            model.general_because().unwrap().contains("alpha_deg"),
            "{:?}",
            model.general_because()
        );
        let mut rng = SplitMix64(11);
        let mut data = Data::default();
        let (mut found, tries) = (0, 200);
        for _ in 0..tries {
            let q = model.random_admissible(&mut rng);
            let target = model.flange(&q);
            // FK by rows agrees with the reference chain.
            let (d, a) = crate::pose::pose_distance(&target, &model.flange_reference(&q));
            assert!(d < 1e-9 && a < 1e-12);
            let sols = model.ik_all(&target, &mut data);
            for s in sols.as_slice() {
                let (d, a) = crate::pose::pose_distance(&model.flange(&s.joints), &target);
                assert!(d < 1e-3 && a < 1e-6);
                assert_eq!(s.branch, model.branch_of(&s.joints));
            }
            let same = |s: &Joints| {
                model
                    .canonical_turns(&q)
                    .is_some_and(|c| (s - c).amax() < 1e-5)
            };
            found += usize::from(sols.as_slice().iter().any(|s| same(&s.joints)));
        }
        // Newton from 36 spread starts: nearly every generating configuration is found.
        assert!(found * 100 >= tries * 95, "{found} of {tries}");
    }

    #[test]
    fn halton_points_fill_the_unit_interval() {
        let points: Vec<f64> = (1..=8).map(|i| halton(i, 2)).collect();
        assert_eq!(
            points,
            [0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875, 0.0625]
        );
    }

    #[test]
    fn numerical_branches_are_among_the_closed_form_ones_of_the_irb5500() {
        let model = Robot::irb5500();
        let starts = model.spread_starts(64);
        let mut rng = SplitMix64(7);
        let mut data = Data::default();
        for _ in 0..50 {
            let q = model.random_admissible(&mut rng);
            let target = model.flange(&q);
            let closed = model.ik_all(&target, &mut data);
            let numeric = model.ik_all_numeric(&target, &starts, &mut data);
            assert!(numeric.iter().any(|s| {
                (s - q).amax() < 1e-5
                    || model
                        .canonical_turns(&q)
                        .is_some_and(|c| (s - c).amax() < 1e-5)
            }));
            for s in &numeric {
                assert!(
                    closed
                        .as_slice()
                        .iter()
                        .any(|c| (c.joints - s).amax() < 1e-5),
                    "the closed-form seeds missed {s:?} of {q:?}"
                );
            }
        }
    }
}
