//! Why a plan found no feasible base: every candidate's first failure counted by the rule it
//! broke (method section 6, the map's prune, the collision rule, the platform), the pose that
//! stopped the most candidates, and what to try next.

use super::outcome::{CandidateResult, Outcome};
use crate::track::Rule;

/// The rules a candidate can fail by, in the order they are reported.
pub const RULES: [Rule; 8] = [
    Rule::Reach,
    Rule::Prefilter,
    Rule::JointLimit,
    Rule::WristMargin,
    Rule::JointStep,
    Rule::Configuration,
    Rule::Collision,
    Rule::RailSpeed,
];

/// A next step for a plan without a feasible base.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NextStep {
    /// Every candidate lies outside the platform: a set of bases on it.
    BasesOnThePlatform,
    /// Some candidates lie outside the platform: a larger platform or a set within it.
    WiderPlatform,
    /// Out of reach or pruned by the map: the segment may be too large for one base (`check`
    /// says; `cover` cuts it).
    CheckAndCover,
    /// Limits, wrist or steps: another mount (`--mount inverted`), a yaw, or the other spray
    /// directions.
    MountOrYaw,
    /// Another candidate set (`--candidates box:`, `rail:`, a file) or wider `--radii`.
    OtherCandidates,
    /// Collisions took them: `--all` names the solids and objects; move or leave out a mesh.
    Collisions,
}

/// The diagnosis of a plan without a feasible base.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    /// Candidates evaluated (distinct).
    pub candidates: usize,
    /// Those outside the platform.
    pub outside_platform: usize,
    /// Per rule of [`RULES`], the candidates whose first failure broke it.
    pub by_rule: [usize; RULES.len()],
    /// The pose (0-based) at which the most candidates failed, and how many; `None` when no
    /// candidate got as far as a pose.
    pub worst_pose: Option<(usize, usize)>,
    /// What to try, the likeliest first.
    pub next: Vec<NextStep>,
}

impl Diagnosis {
    /// The diagnosis of `results`, each candidate's outcome; `None` when one is feasible.
    pub fn of(results: &[CandidateResult]) -> Option<Diagnosis> {
        let mut by_rule = [0; RULES.len()];
        let mut at_pose: Vec<usize> = Vec::new();
        let mut outside = 0;
        for r in results {
            let (rule, pose) = match &r.outcome {
                Outcome::Feasible(_) => return None,
                Outcome::OutsidePlatform => {
                    outside += 1;
                    continue;
                }
                Outcome::Pruned { pose } => (Rule::Prefilter, *pose),
                Outcome::Infeasible(f) => (f.reason.rule(), f.pose),
                Outcome::Collision { pose, .. } => (Rule::Collision, *pose),
            };
            let k = RULES.iter().position(|&x| x == rule).unwrap_or(0);
            by_rule[k] += 1;
            if at_pose.len() <= pose {
                at_pose.resize(pose + 1, 0);
            }
            at_pose[pose] += 1;
        }
        let worst_pose = (0..at_pose.len())
            .filter(|&i| at_pose[i] > 0)
            .max_by(|&a, &b| at_pose[a].cmp(&at_pose[b]).then(b.cmp(&a)))
            .map(|i| (i, at_pose[i]));
        let mut d = Diagnosis {
            candidates: results.len(),
            outside_platform: outside,
            by_rule,
            worst_pose,
            next: Vec::new(),
        };
        d.next = d.next_steps();
        Some(d)
    }

    /// Candidates whose first failure broke `rule`.
    pub fn count(&self, rule: Rule) -> usize {
        RULES
            .iter()
            .position(|&x| x == rule)
            .map_or(0, |k| self.by_rule[k])
    }

    /// What to try, from the rules that took the most candidates.
    fn next_steps(&self) -> Vec<NextStep> {
        if self.candidates > 0 && self.outside_platform == self.candidates {
            return vec![NextStep::BasesOnThePlatform, NextStep::OtherCandidates];
        }
        let reach =
            self.count(Rule::Reach) + self.count(Rule::Prefilter) + self.count(Rule::RailSpeed);
        let joints = self.count(Rule::JointLimit)
            + self.count(Rule::WristMargin)
            + self.count(Rule::JointStep)
            + self.count(Rule::Configuration);
        let collision = self.count(Rule::Collision);
        let mut weighted = [
            (reach, NextStep::CheckAndCover),
            (joints, NextStep::MountOrYaw),
            (collision, NextStep::Collisions),
        ];
        weighted.sort_by_key(|w| std::cmp::Reverse(w.0));
        let mut next: Vec<NextStep> = weighted
            .iter()
            .filter(|(n, _)| *n > 0)
            .map(|&(_, s)| s)
            .collect();
        if self.outside_platform > 0 {
            next.push(NextStep::WiderPlatform);
        }
        next.push(NextStep::OtherCandidates);
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cone::Candidate;
    use crate::track::{Failure, Reason};
    use nalgebra::Vector3;

    fn result(outcome: Outcome) -> CandidateResult {
        CandidateResult {
            candidate: Candidate {
                index: [0, 0, 0],
                position_mm: Vector3::zeros(),
                yaw_deg: 0.0,
            },
            outcome,
        }
    }

    #[test]
    fn failures_are_counted_by_rule_and_pose() {
        let fail = |pose, reason| result(Outcome::Infeasible(Failure { pose, reason }));
        let results = vec![
            result(Outcome::OutsidePlatform),
            result(Outcome::Pruned { pose: 3 }),
            fail(3, Reason::WristMargin),
            fail(3, Reason::WristMargin),
            fail(5, Reason::JointLimit(1)),
            fail(0, Reason::Reach),
        ];
        let d = Diagnosis::of(&results).unwrap();
        assert_eq!(d.candidates, 6);
        assert_eq!(d.outside_platform, 1);
        assert_eq!(d.count(Rule::WristMargin), 2);
        assert_eq!(d.count(Rule::Prefilter), 1);
        assert_eq!(d.count(Rule::JointLimit), 1);
        assert_eq!(d.count(Rule::Reach), 1);
        assert_eq!(d.worst_pose, Some((3, 3)));
        assert_eq!(
            d.next,
            [
                NextStep::MountOrYaw,
                NextStep::CheckAndCover,
                NextStep::WiderPlatform,
                NextStep::OtherCandidates
            ]
        );
    }

    #[test]
    fn a_set_wholly_off_the_platform_asks_for_bases_on_it() {
        let results = vec![result(Outcome::OutsidePlatform)];
        let all_out = Diagnosis::of(&results).unwrap();
        assert_eq!(all_out.next[0], NextStep::BasesOnThePlatform);
        assert_eq!(all_out.worst_pose, None);
    }
}
