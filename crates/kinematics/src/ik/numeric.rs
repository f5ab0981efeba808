//! Every branch by numerical multi-start (method section 3 solved without a closed form):
//! Newton tracking ([`Model::ik_track`]) from starts spread over the joint box, each result
//! kept when it converged, lies within the limits and is new. It needs nothing of the arm's
//! shape, so it is the reference the closed-form seeds of [`Model::ik_all`] are checked
//! against (`tools/src/bin/ik_crosscheck.rs`).

use crate::fk::Data;
use crate::model::{Joints, Model};
use crate::pose::Pose;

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
            let Some(q) = self.ik_track(target, start, data) else {
                continue;
            };
            let Some(q) = self.canonical_turns(&q) else {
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
    use crate::sample::SplitMix64;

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
        let model = Model::irb5500();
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
