//! The robot's collision solids: capsules fixed to frames of the chain (method section 13),
//! each optionally holding a convex hull (a link's mesh) that it bounds.
//!
//! A capsule is a segment `a`-`b` and a radius, given in the frame it moves with: the base frame
//! F1, the frame after a chain row, or the flange. Which pairs of solids may not touch each
//! other (self-collision) is part of the same description.

use nalgebra::{Point3, Vector3};

use crate::model::{CHAIN_ROWS, Joints, Model};
use crate::pose::Pose;

/// The frames a solid can be fixed to: the base F1 (index 0), then the frame after each chain
/// row (index k after row k), the last of them the flange.
pub const FRAME_NAMES: [&str; CHAIN_ROWS + 1] = ["base", "1", "2", "3", "4", "5", "5b", "flange"];

/// One capsule of the robot in the frame it moves with, mm.
#[derive(Debug, Clone, PartialEq)]
pub struct Solid {
    /// Its name, used in reports ("gun", "forearm").
    pub name: String,
    /// The frame it moves with: an index into [`FRAME_NAMES`].
    pub frame: usize,
    /// Segment start in that frame, mm.
    pub a_mm: Vector3<f64>,
    /// Segment end in that frame, mm.
    pub b_mm: Vector3<f64>,
    /// Radius, mm.
    pub radius_mm: f64,
    /// The points whose convex hull the solid is, in its frame, mm (empty: the capsule
    /// itself). Every point lies within the capsule, which then bounds the hull: the sweep's
    /// proofs use the capsule, and the hull decides where the capsule would touch.
    pub hull_mm: Vec<Vector3<f64>>,
}

impl Solid {
    /// How far the hull's points lie from the segment at most, mm (0 without a hull): how far
    /// a turn of the solid's frame by one radian can move them beyond the segment's motion.
    pub fn hull_offset_mm(&self) -> f64 {
        self.hull_mm
            .iter()
            .map(|p| segment_distance(p, &self.a_mm, &self.b_mm))
            .fold(0.0, f64::max)
    }

    /// Whether the solid stands still while the joints move (it is fixed to the base frame):
    /// such solids are checked once per base, before any IK.
    pub fn is_static(&self) -> bool {
        self.frame == 0
    }
}

/// The robot's solids and the pairs of them that must not touch.
#[derive(Debug, Clone, PartialEq)]
pub struct Solids {
    /// The capsules.
    pub solids: Vec<Solid>,
    /// Pairs of indices into `solids` checked for self-collision.
    pub self_pairs: Vec<[usize; 2]>,
    /// Where the figures come from (shown with every output that uses them).
    pub source: String,
}

impl Solids {
    /// For each solid and chain row, a bound (mm) on the distance from the row's joint axis to
    /// any point of the solid, whatever the joints: how far the solid's points move per radian
    /// of that row (0 for rows that do not move it). The bound adds the lengths of the fixed
    /// transforms between the row and the solid's frame to the solid's extent in its frame.
    pub fn lever_arms_mm(&self, model: &Model) -> Vec<[f64; CHAIN_ROWS]> {
        self.arms(
            model,
            |s| s.a_mm.norm().max(s.b_mm.norm()) + s.radius_mm,
            |_| None,
        )
    }

    /// The same bound for the two ends of each solid's segment alone (no radius), and for the
    /// row that turns the solid's own frame (about that frame's z axis) their exact distance
    /// from its axis: 0 for a segment on the axis, which that row only spins in place.
    pub fn end_arms_mm(&self, model: &Model) -> Vec<[f64; CHAIN_ROWS]> {
        let off_axis = |v: &Vector3<f64>| v.x.hypot(v.y);
        self.arms(
            model,
            |s| s.a_mm.norm().max(s.b_mm.norm()),
            |s| Some(off_axis(&s.a_mm).max(off_axis(&s.b_mm))),
        )
    }

    /// Lever arms: `extent` of a solid in its frame; `own`, when known, its arm about the row
    /// that turns its frame.
    fn arms(
        &self,
        model: &Model,
        extent: impl Fn(&Solid) -> f64,
        own: impl Fn(&Solid) -> Option<f64>,
    ) -> Vec<[f64; CHAIN_ROWS]> {
        let lengths: Vec<f64> = model
            .links()
            .iter()
            .map(|l| l.fixed.translation.vector.norm())
            .collect();
        self.solids
            .iter()
            .map(|s| {
                let mut arms = [0.0; CHAIN_ROWS];
                // Row k (0-based) turns frames k+1 and later about its axis, through the origin
                // of frame k+1; the solid's frame f lies `lengths[k+1..f]` further on.
                for (k, arm) in arms.iter_mut().enumerate().take(s.frame) {
                    *arm = lengths[k + 1..s.frame].iter().sum::<f64>() + extent(s);
                }
                if let (Some(last), Some(own)) = (s.frame.checked_sub(1), own(s)) {
                    arms[last] = own;
                }
                arms
            })
            .collect()
    }
}

impl Model {
    /// The frames of the chain in F1 at joints `q`: the base (identity), then after each row
    /// (by the reference chain), the flange last.
    pub fn frames(&self, q: &Joints) -> [Pose; CHAIN_ROWS + 1] {
        self.frames_from(&Pose::identity(), q)
    }

    /// [`Self::frames`] with the chain standing at `base`: `base * frames(q)[k]` for each.
    pub fn frames_from(&self, base: &Pose, q: &Joints) -> [Pose; CHAIN_ROWS + 1] {
        let mut frames = [*base; CHAIN_ROWS + 1];
        for (k, link) in self.links().iter().enumerate() {
            frames[k + 1] = link.after(&frames[k], link.angle(q));
        }
        frames
    }

    /// The robot's collision solids, when the robot file gives them.
    pub fn solids(&self) -> Option<&Solids> {
        self.solids.as_ref()
    }

    /// A copy of this model with these solids.
    pub fn with_solids(&self, solids: Option<Solids>) -> Model {
        Model {
            solids,
            ..self.clone()
        }
    }
}

/// Distance from `p` to the segment `a`-`b`, mm.
pub fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 {
        ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// The segment of `solid` in F1 given the chain's frames, mm.
pub fn segment_in(frames: &[Pose; CHAIN_ROWS + 1], solid: &Solid) -> [Point3<f64>; 2] {
    let f = &frames[solid.frame];
    [f * Point3::from(solid.a_mm), f * Point3::from(solid.b_mm)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_end_at_the_flange() {
        let m = Model::irb5500();
        let q = Joints::new(0.3, 0.4, -0.2, 0.5, 0.7, 0.1);
        let f = m.frames(&q);
        let (d, a) = crate::pose::pose_distance(&f[CHAIN_ROWS], &m.flange_reference(&q));
        assert!(d < 1e-9 && a < 1e-12);
        assert_eq!(f[0], Pose::identity());
    }

    #[test]
    fn end_arms_bound_the_motion_of_the_segments_ends() {
        // Turning any one row (the flange's included) by a small angle moves no end of a
        // solid's segment by more than its end arm times the angle; the gun on the flange's
        // axis does not move when the flange turns.
        let m = Model::irb5500();
        let solids = m.solids().expect("bundled solids");
        let arms = solids.end_arms_mm(&m);
        let q = Joints::new(0.2, -0.3, 0.4, 1.0, 0.8, -0.5);
        let h = 1e-4;
        for (k, link) in m.links().iter().enumerate() {
            let mut q2 = q;
            q2[link.joint] += h / link.coefficient;
            let (f1, f2) = (m.frames(&q), m.frames(&q2));
            for (s, solid) in solids.solids.iter().enumerate() {
                for (p1, p2) in segment_in(&f1, solid).iter().zip(segment_in(&f2, solid)) {
                    // Rows sharing a joint (5 and 5b) both turn: bound by their sum.
                    let bound: f64 = (0..CHAIN_ROWS)
                        .filter(|&r| m.links()[r].joint == link.joint)
                        .map(|r| arms[s][r])
                        .sum();
                    let moved = (p2 - p1).norm();
                    assert!(moved <= bound * h * 1.0001 + 1e-9, "{} row {k}", solid.name);
                }
            }
        }
        let gun = solids
            .solids
            .iter()
            .position(|s| s.name == "gun")
            .expect("a gun");
        assert_eq!(arms[gun][CHAIN_ROWS - 1], 0.0);
    }

    #[test]
    fn lever_arms_bound_the_motion_of_every_solid() {
        // Turning one row by a small angle moves no point of a solid by more than its lever arm
        // times the angle.
        let m = Model::irb5500();
        let solids = m.solids().expect("bundled solids");
        let arms = solids.lever_arms_mm(&m);
        let q = Joints::new(0.2, -0.3, 0.4, 1.0, 0.8, -0.5);
        let h = 1e-4;
        let rows = m.topology().row_joints();
        for (k, &(joint, gear)) in rows.iter().enumerate() {
            let mut q2 = q;
            q2[joint] += h / gear;
            let (f1, f2) = (m.frames(&q), m.frames(&q2));
            for (s, solid) in solids.solids.iter().enumerate() {
                for (p1, p2) in segment_in(&f1, solid).iter().zip(segment_in(&f2, solid)) {
                    let moved = (p2 - p1).norm();
                    // Rows sharing a joint (5 and 5b) both turn: bound by their sum.
                    let bound: f64 = rows
                        .iter()
                        .enumerate()
                        .filter(|(_, (j, _))| *j == joint)
                        .map(|(r, _)| arms[s][r])
                        .sum();
                    assert!(moved <= bound * h * 1.0001 + 1e-9, "{} row {k}", solid.name);
                }
            }
        }
    }
}
