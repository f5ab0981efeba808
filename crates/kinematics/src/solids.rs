//! The robot's collision solids: capsules fixed to frames of the chain (method section 13),
//! each optionally holding a convex hull (a link's mesh) that it bounds.
//!
//! A capsule is a segment `a`-`b` and a radius, given in the frame it moves with: the base frame
//! F1, the frame after a chain row, or the flange, or a frame turned from one of those by side
//! joints ([`crate::side`]). Which pairs of solids may not touch each other (self-collision) is
//! part of the same description.

use nalgebra::{Point3, Vector3};

use crate::links::{CHAIN_ROWS, Joints};
use crate::model::Model;
use crate::pose::Pose;
use crate::side::{MOTION_ROWS, SideJoint, after_side};

/// The frames a solid can be fixed to: the base F1 (index 0), then the frame after each chain
/// row (index k after row k), the last of them the flange.
pub const FRAME_NAMES: [&str; CHAIN_ROWS + 1] = ["base", "1", "2", "3", "4", "5", "5b", "flange"];

/// One capsule of the robot in the frame it moves with, mm.
#[derive(Debug, Clone, PartialEq)]
pub struct Solid {
    /// Its name, used in reports ("gun", "forearm").
    pub name: String,
    /// The chain frame it moves with: an index into [`FRAME_NAMES`].
    pub frame: usize,
    /// The side joints between that frame and the solid, in order (none for a solid on the
    /// chain); the solid's own frame is the one after the last.
    pub side: Vec<SideJoint>,
    /// Segment start in its own frame, mm.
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
        self.frame == 0 && self.side.is_empty()
    }
}

/// The chain's frames at one configuration, with that configuration: where each solid is.
#[derive(Debug, Clone, Copy)]
pub struct ArmFrames {
    /// The base, the frame after each chain row, the flange last ([`Model::frames_from`]).
    pub chain: [Pose; CHAIN_ROWS + 1],
    /// The joints.
    pub q: Joints,
}

impl ArmFrames {
    /// The frame `solid` is given in: its chain frame, turned by its side joints.
    pub fn of(&self, solid: &Solid) -> Pose {
        let frame = &self.chain[solid.frame];
        if solid.side.is_empty() {
            *frame
        } else {
            after_side(frame, &solid.side, &self.q)
        }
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
    /// For each solid and motion row ([`MOTION_ROWS`]: the chain's rows, then the side
    /// joints), a bound (mm) on the distance from the row's joint axis to any point of the
    /// solid, whatever the joints: how far the solid's points move per radian of that row (0
    /// for rows that do not move it). The bound adds the lengths of the fixed transforms
    /// between the row and the solid's frame to the solid's extent in its frame.
    pub fn lever_arms_mm(&self, model: &Model) -> Vec<[f64; MOTION_ROWS]> {
        self.arms(
            model,
            |s| s.a_mm.norm().max(s.b_mm.norm()) + s.radius_mm,
            |_| None,
        )
    }

    /// The same bound for the two ends of each solid's segment alone (no radius), and for the
    /// row that turns the solid's own frame last (about that frame's z axis) their exact
    /// distance from its axis: 0 for a segment on the axis, which that row only spins in place.
    pub fn end_arms_mm(&self, model: &Model) -> Vec<[f64; MOTION_ROWS]> {
        let off_axis = |v: &Vector3<f64>| v.x.hypot(v.y);
        self.arms(
            model,
            |s| s.a_mm.norm().max(s.b_mm.norm()),
            |s| Some(off_axis(&s.a_mm).max(off_axis(&s.b_mm))),
        )
    }

    /// How many motion rows the robot uses: the chain's, then every side joint.
    pub fn rows_used(&self) -> usize {
        CHAIN_ROWS + self.solids.iter().map(|s| s.side.len()).sum::<usize>()
    }

    /// The motion rows of solid `s`'s side joints, in order: after the chain's rows, each
    /// solid's side joints in turn.
    pub fn side_rows(&self, s: usize) -> std::ops::Range<usize> {
        let start = CHAIN_ROWS + self.solids[..s].iter().map(|x| x.side.len()).sum::<usize>();
        start..start + self.solids[s].side.len()
    }

    /// Which motion rows move solid `s`: the chain rows before its frame, and its side joints.
    pub fn moving_rows(&self, s: usize) -> [bool; MOTION_ROWS] {
        let mut moving = [false; MOTION_ROWS];
        moving[..self.solids[s].frame].fill(true);
        moving[self.side_rows(s)].fill(true);
        moving
    }

    /// Per motion row, the joint that drives it and its angle per unit of that joint: the
    /// chain's rows, then the side joints (unused rows turn by nothing).
    pub fn motion_rows(&self, model: &Model) -> [(usize, f64); MOTION_ROWS] {
        let mut rows = [(0, 0.0); MOTION_ROWS];
        for (r, link) in rows.iter_mut().zip(model.links()) {
            *r = (link.joint, link.coefficient);
        }
        let side = self.solids.iter().flat_map(|s| &s.side);
        for (r, j) in rows[CHAIN_ROWS..].iter_mut().zip(side) {
            *r = (j.axis, j.multiplier);
        }
        rows
    }

    /// Lever arms: `extent` of a solid in its frame; `own`, when known, its arm about the row
    /// that turns its frame last.
    fn arms(
        &self,
        model: &Model,
        extent: impl Fn(&Solid) -> f64,
        own: impl Fn(&Solid) -> Option<f64>,
    ) -> Vec<[f64; MOTION_ROWS]> {
        let lengths: Vec<f64> = model
            .links()
            .iter()
            .map(|l| l.fixed.translation.vector.norm())
            .collect();
        self.solids
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let mut arms = [0.0; MOTION_ROWS];
                // The side joints' origins lie this far on from the solid's chain frame, each
                // from the one before.
                let reach: Vec<f64> = s.side.iter().map(SideJoint::reach_mm).collect();
                let beyond = |n: usize| reach[n..].iter().sum::<f64>() + extent(s);
                // Row k (0-based) turns frames k+1 and later about its axis, through the origin
                // of frame k+1; the solid's frame f lies `lengths[k+1..f]` further on.
                for (k, arm) in arms.iter_mut().enumerate().take(s.frame) {
                    *arm = lengths[k + 1..s.frame].iter().sum::<f64>() + beyond(0);
                }
                let rows = self.side_rows(i);
                for (n, r) in rows.clone().enumerate() {
                    arms[r] = beyond(n + 1);
                }
                let last = rows.last().or(s.frame.checked_sub(1));
                if let (Some(last), Some(own)) = (last, own(s)) {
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

    /// [`Self::frames_from`] with the joints: where each solid is ([`ArmFrames::of`]).
    pub fn solid_frames(&self, base: &Pose, q: &Joints) -> ArmFrames {
        ArmFrames {
            chain: self.frames_from(base, q),
            q: *q,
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

/// The segment of `solid` where `frames` put it, mm.
pub fn segment_in(frames: &ArmFrames, solid: &Solid) -> [Point3<f64>; 2] {
    let f = frames.of(solid);
    [f * Point3::from(solid.a_mm), f * Point3::from(solid.b_mm)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Robot;

    #[test]
    fn frames_end_at_the_flange() {
        let m = Robot::irb5500();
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
        let m = Robot::irb5500();
        let solids = m.solids().expect("bundled solids");
        let arms = solids.end_arms_mm(&m);
        let q = Joints::new(0.2, -0.3, 0.4, 1.0, 0.8, -0.5);
        let h = 1e-4;
        for (k, link) in m.links().iter().enumerate() {
            let mut q2 = q;
            q2[link.joint] += h / link.coefficient;
            let (f1, f2) = (
                m.solid_frames(&Pose::identity(), &q),
                m.solid_frames(&Pose::identity(), &q2),
            );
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

    /// The bundled robot with a solid on two side joints (driven by axes 2 and 5) on frame 3.
    fn with_side_solid() -> Robot {
        use crate::pose::pose_from_xyz_ypr;
        let m = Robot::irb5500();
        let mut solids = m.solids().unwrap().clone();
        let side = |xyz, ypr, axis, multiplier| SideJoint {
            origin: pose_from_xyz_ypr(xyz, ypr),
            axis,
            multiplier,
            offset_rad: 0.3,
        };
        solids.solids.push(Solid {
            name: "piston".into(),
            frame: 3,
            side: vec![
                side([100.0, -50.0, 300.0], [0.2, 1.2, 0.0], 1, -1.25),
                side([300.0, 40.0, 0.0], [0.7, 0.0, 0.4], 4, 2.0),
            ],
            a_mm: Vector3::new(50.0, 20.0, 0.0),
            b_mm: Vector3::new(600.0, -30.0, 100.0),
            radius_mm: 60.0,
            hull_mm: Vec::new(),
        });
        m.with_solids(Some(solids))
    }

    #[test]
    fn arms_bound_the_motion_of_solids_on_side_joints() {
        // Each joint moved by a small step moves no end of any solid by more than the sum, over
        // the motion rows it drives, of arm times that row's turn.
        let m = with_side_solid();
        let solids = m.solids().unwrap();
        let (arms, ends) = (solids.lever_arms_mm(&m), solids.end_arms_mm(&m));
        let rows = solids.motion_rows(&m);
        let h = 1e-4;
        let at = |q: &Joints| m.solid_frames(&Pose::identity(), q);
        for q in [
            Joints::new(0.2, -0.3, 0.4, 1.0, 0.8, -0.5),
            Joints::new(-1.0, 0.6, -0.2, -2.0, -1.1, 2.5),
        ] {
            for joint in 0..6 {
                let mut q2 = q;
                q2[joint] += h;
                for (s, solid) in solids.solids.iter().enumerate() {
                    let moved = segment_in(&at(&q), solid)
                        .iter()
                        .zip(segment_in(&at(&q2), solid))
                        .map(|(p1, p2)| (p2 - p1).norm())
                        .fold(0.0, f64::max);
                    let bound = |arms: &[f64; MOTION_ROWS]| -> f64 {
                        (0..MOTION_ROWS)
                            .filter(|&r| rows[r].0 == joint)
                            .map(|r| arms[r] * (rows[r].1 * h).abs())
                            .sum()
                    };
                    let (b, e) = (bound(&arms[s]), bound(&ends[s]));
                    assert!(moved <= e * 1.0001 + 1e-9, "{} joint {joint}", solid.name);
                    assert!(e <= b + 1e-9, "{} joint {joint}", solid.name);
                }
            }
        }
        // The side solid moves with axes 1 to 3 (the chain) and 2 and 5 (its side joints).
        let piston = solids.solids.len() - 1;
        let moving = solids.moving_rows(piston);
        assert_eq!(solids.side_rows(piston), CHAIN_ROWS..CHAIN_ROWS + 2);
        assert_eq!(moving.iter().filter(|&&m| m).count(), 5);
        assert_eq!(rows[CHAIN_ROWS], (1, -1.25));
        assert!(arms[piston][CHAIN_ROWS + 1] > 0.0);
    }

    #[test]
    fn lever_arms_bound_the_motion_of_every_solid() {
        // Turning one row by a small angle moves no point of a solid by more than its lever arm
        // times the angle.
        let m = Robot::irb5500();
        let solids = m.solids().expect("bundled solids");
        let arms = solids.lever_arms_mm(&m);
        let q = Joints::new(0.2, -0.3, 0.4, 1.0, 0.8, -0.5);
        let h = 1e-4;
        let rows = m.topology().row_joints();
        for (k, &(joint, gear)) in rows.iter().enumerate() {
            let mut q2 = q;
            q2[joint] += h / gear;
            let (f1, f2) = (
                m.solid_frames(&Pose::identity(), &q),
                m.solid_frames(&Pose::identity(), &q2),
            );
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
