//! The swept check of a track whose base moves (a rail driven while the gun paints, or a part
//! on a conveyor seen from the part): the track is cut into stretches whose bases all lie within
//! [`MOVING_DRIFT_MM`] of the stretch's middle base, and each stretch is swept from that middle
//! base with every object test keeping the clearance plus the stretch's drift. A solid at joints
//! `q` and base `b` is the solid at `q` and base `b_mid` moved by `b - b_mid`, so a stretch that
//! keeps `clearance + max |b - b_mid|` at `b_mid` keeps `clearance` at its own bases; the base's
//! motion is linear between poses, as the joints' is. Self pairs do not see the base move. The
//! pedestal (the solids on the base frame, which no joint moves) is checked at each base and at
//! the middle of each step, with the clearance grown by half the step.

use basepos_kinematics::{Joints, Robot};
use nalgebra::Vector3;

use crate::cell::{Cell, Contact};
use crate::sweep::Sweep;

/// Largest distance of a stretch's bases from its middle base, mm: the most by which the check
/// of a moving track is stricter than the clearance.
pub const MOVING_DRIFT_MM: f64 = 5.0;

/// The end (exclusive) of the stretch from pose `start`, the most poses whose bases lie within
/// [`MOVING_DRIFT_MM`] of the middle of their extremes (at least two, a step), and that middle.
fn stretch_end(bases: &[Vector3<f64>], start: usize) -> (usize, Vector3<f64>) {
    let (mut lo, mut hi) = (bases[start], bases[start]);
    let mut end = start + 1;
    while end < bases.len() {
        let (l, h) = (lo.inf(&bases[end]), hi.sup(&bases[end]));
        if end > start + 1 && (h - l).norm() / 2.0 > MOVING_DRIFT_MM {
            break;
        }
        (lo, hi) = (l, h);
        end += 1;
    }
    (end, (lo + hi) / 2.0)
}

impl Cell {
    /// [`Cell::pedestal_contact`] of a base that moves through `bases` (linearly between
    /// them): each base, and each step at its middle with the clearance grown by half the
    /// step. The pose (the step's first) and what the pedestal touches, or `None`.
    pub fn moving_pedestal_contact(
        &self,
        model: &Robot,
        bases: &[Vector3<f64>],
    ) -> Option<(usize, Contact)> {
        let at = |i: usize| self.pedestal_contact(model, &bases[i]).map(|c| (i, c));
        (0..bases.len()).find_map(at).or_else(|| {
            bases.windows(2).enumerate().find_map(|(i, w)| {
                let half = (w[1] - w[0]).norm() / 2.0;
                let middle = (w[0] + w[1]) / 2.0;
                (half > 0.0)
                    .then(|| self.pedestal_within(model, &middle, half))
                    .flatten()
                    .map(|c| (i, c))
            })
        })
    }

    /// [`Cell::track_contact`] of a swept track whose base is `bases[i]` at pose `i` (one base
    /// per configuration of `joints`), the base moving linearly between poses: the first pose
    /// found too close and what it touches, or `None`.
    pub fn moving_track_contact(
        &self,
        model: &Robot,
        bases: &[Vector3<f64>],
        joints: &[Joints],
    ) -> Option<(usize, Contact)> {
        assert_eq!(bases.len(), joints.len(), "one base per configuration");
        if self.tests().is_empty() || joints.is_empty() {
            return None;
        }
        if joints.len() == 1 {
            return self.track_contact(model, &bases[0], joints, false);
        }
        let mut start = 0;
        while start + 1 < joints.len() {
            let (end, middle) = stretch_end(bases, start);
            let drift = bases[start..end]
                .iter()
                .map(|b| (b - middle).norm())
                .fold(0.0, f64::max);
            let mut sweep = Sweep::new(self, model, &middle, &joints[start..end]);
            sweep.drift_mm = drift;
            if let Some((pose, contact)) = self.swept_contact(&sweep) {
                return Some((start + pose, contact));
            }
            // The stretches share their end poses: the step between them is swept once.
            start = end - 1;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stretches_keep_their_bases_within_the_drift_and_cover_every_step() {
        let bases: Vec<Vector3<f64>> = (0..50)
            .map(|i| Vector3::new(3.0 * i as f64, 0.0, 0.0))
            .collect();
        let mut start = 0;
        let mut steps = 0;
        while start + 1 < bases.len() {
            let (end, _) = stretch_end(&bases, start);
            assert!(end >= start + 2);
            let span = bases[end - 1].x - bases[start].x;
            assert!(span / 2.0 <= MOVING_DRIFT_MM || end == start + 2, "{span}");
            steps += end - 1 - start;
            start = end - 1;
        }
        assert_eq!(steps, bases.len() - 1);
        // A base that jumps still gets its step swept.
        let jump = [Vector3::zeros(), Vector3::new(100.0, 0.0, 0.0)];
        assert_eq!(stretch_end(&jump, 0).0, 2);
    }
}
