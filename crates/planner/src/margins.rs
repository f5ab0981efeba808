//! A track's absolute margins, beside xi*, which only ranks bases against each other: per joint
//! the closest approach to its limits, `min_i min(q_ij - min_j, max_j - q_ij)`; the wrist's
//! closest approach to a singular value, `min_i d(q_i5)` (method section 3), to hold against the
//! wrist margin; and the largest joint step within a stroke, `max_i max_j |q_{i+1,j} - q_ij|`,
//! to hold against the largest allowed step.

use std::ops::Range;

use basepos_kinematics::Robot;

use crate::track::Track;

/// The margins of one track, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    /// Per joint, the smallest distance to either limit over the track, degrees.
    pub joint_limit_deg: [f64; 6],
    /// The smallest distance of q5 from a singular value over the track, degrees (at least the
    /// wrist margin on a feasible track).
    pub wrist_deg: f64,
    /// The wrist margin it is held against, degrees.
    pub wrist_margin_deg: f64,
    /// The largest change of any joint between consecutive poses of a stroke, degrees (0 when
    /// no stroke has two poses).
    pub max_step_deg: f64,
}

impl Margins {
    /// The margins of `track` by `model`'s limits and wrist rule; `strokes` are the ranges of
    /// poses painted continuously (steps between strokes are free transitions, not counted).
    pub fn of(model: &Robot, track: &Track, strokes: &[Range<usize>]) -> Margins {
        let mut joint_limit = [f64::INFINITY; 6];
        let mut wrist = f64::INFINITY;
        for q in &track.joints {
            for (j, m) in joint_limit.iter_mut().enumerate() {
                let r = model.limits()[j];
                *m = m.min((q[j] - r.min).min(r.max - q[j]));
            }
            wrist = wrist.min(model.wrist().distance(q[4]));
        }
        let mut step: f64 = 0.0;
        for s in strokes {
            for i in s.start
                ..s.end
                    .saturating_sub(1)
                    .min(track.joints.len().saturating_sub(1))
            {
                let (a, b) = (&track.joints[i], &track.joints[i + 1]);
                for j in 0..6 {
                    step = step.max((b[j] - a[j]).abs());
                }
            }
        }
        Margins {
            joint_limit_deg: joint_limit.map(f64::to_degrees),
            wrist_deg: wrist.to_degrees(),
            wrist_margin_deg: model.wrist().margin.to_degrees(),
            max_step_deg: step.to_degrees(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use basepos_kinematics::Joints;

    #[test]
    fn margins_are_the_closest_approaches_along_the_track() {
        let model = Robot::irb5500();
        let deg = |v: [f64; 6]| {
            Joints::new(
                v[0].to_radians(),
                v[1].to_radians(),
                v[2].to_radians(),
                v[3].to_radians(),
                v[4].to_radians(),
                v[5].to_radians(),
            )
        };
        let joints = vec![
            deg([100.0, 0.0, 0.0, 0.0, 30.0, 0.0]),
            deg([90.0, 10.0, 0.0, 0.0, 160.0, 0.0]),
            deg([0.0, 10.0, 60.0, 0.0, -45.0, 0.0]),
        ];
        let track = Track::new(&model, joints, &[0..2, 2..3]);
        let m = Margins::of(&model, &track, &[0..2, 2..3]);
        // q1 [-104, 104]: 4 deg at 100; q3 [-70, 70]: 10 deg at 60; q5: 20 deg from 180 at 160.
        assert!((m.joint_limit_deg[0] - 4.0).abs() < 1e-9);
        assert!((m.joint_limit_deg[2] - 10.0).abs() < 1e-9);
        assert!((m.wrist_deg - 20.0).abs() < 1e-9);
        assert!((m.wrist_margin_deg - 10.0).abs() < 1e-9);
        // Within the first stroke q5 moves 130 deg; the jump to the second stroke is free.
        assert!((m.max_step_deg - 130.0).abs() < 1e-9);
    }
}
