//! Side joints: joints off the chain that turn a collision solid with one of the six axes (a
//! URDF `<mimic>` joint on a side branch, such as a balancing cylinder and its piston; method
//! section 13, docs/robot-file.md "Side joints").
//!
//! A side joint sits `origin` after the frame before it (the solid's chain frame, or the side
//! joint before it) and turns about its own z axis by `multiplier * q[axis] + offset`. The solid
//! it carries is given in the frame after its last side joint.

use nalgebra::{Rotation3, Translation3, Vector3};

use crate::links::{CHAIN_ROWS, Joints};
use crate::pose::Pose;

/// Most side joints of one robot, over all its solids.
pub const MAX_SIDE_JOINTS: usize = 8;

/// Rows that can move a solid: the chain's rows, then every solid's side joints in turn.
pub const MOTION_ROWS: usize = CHAIN_ROWS + MAX_SIDE_JOINTS;

/// Largest |multiplier| of a side joint (radians of the side joint per radian, or per mm, of
/// its axis).
pub const MAX_SIDE_MULTIPLIER: f64 = 100.0;

/// One joint between a solid's chain frame and the solid, driven by an axis of the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct SideJoint {
    /// The frame before to this joint's frame at angle zero, mm; it turns about its z axis.
    pub origin: Pose,
    /// The axis (0-based) that drives it.
    pub axis: usize,
    /// Its angle per unit of that axis (radian per radian, or per mm).
    pub multiplier: f64,
    /// Its angle when that axis is at zero, radians.
    pub offset_rad: f64,
}

impl SideJoint {
    /// The joint's angle at joints `q`, radians.
    pub fn angle(&self, q: &Joints) -> f64 {
        self.multiplier * q[self.axis] + self.offset_rad
    }

    /// The frame before to the frame after the joint at joints `q`.
    pub fn at(&self, q: &Joints) -> Pose {
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), self.angle(q));
        self.origin * Pose::from_parts(Translation3::identity(), turn)
    }

    /// How far its origin lies from the frame before's origin, mm.
    pub fn reach_mm(&self) -> f64 {
        self.origin.translation.vector.norm()
    }
}

/// The frame after `side` (in order) on `frame`, at joints `q`.
pub fn after_side(frame: &Pose, side: &[SideJoint], q: &Joints) -> Pose {
    side.iter().fold(*frame, |f, s| f * s.at(q))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::pose_from_xyz_ypr;

    #[test]
    fn a_side_joint_turns_about_its_z_by_its_gear() {
        let s = SideJoint {
            origin: pose_from_xyz_ypr([100.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
            axis: 1,
            multiplier: -0.25,
            offset_rad: 0.1,
        };
        let q = Joints::new(0.0, 0.4, 0.0, 0.0, 0.0, 0.0);
        assert!((s.angle(&q) - 0.0).abs() < 1e-15);
        let q = Joints::new(0.0, 0.8, 0.0, 0.0, 0.0, 0.0);
        let p = after_side(&Pose::identity(), std::slice::from_ref(&s), &q)
            * nalgebra::Point3::new(10.0, 0.0, 0.0);
        let a = -0.1_f64;
        assert!(
            (p - nalgebra::Point3::new(100.0 + 10.0 * a.cos(), 10.0 * a.sin(), 0.0)).norm() < 1e-12
        );
        assert_eq!(s.reach_mm(), 100.0);
    }
}
