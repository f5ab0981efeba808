//! `basepos robot fk` and `ik`'s answers: poses and IK branches.

use basepos_kinematics::Pose;
use basepos_kinematics::pose::{quaternion_wxyz, ypr_of};

use serde::Serialize;

#[cfg(test)]
use schemars::JsonSchema;

use super::*;

/// A pose in F1.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct PoseOut {
    /// Position, mm.
    position_mm: [f64; 3],
    /// Yaw, pitch, roll (R = Rz Ry Rx), degrees.
    ypr_deg: [f64; 3],
    /// Unit quaternion [w, x, y, z].
    quaternion_wxyz: [f64; 4],
    /// Rotation matrix, row by row.
    matrix: [[f64; 3]; 3],
}

impl From<&Pose> for PoseOut {
    fn from(p: &Pose) -> PoseOut {
        let m = p.rotation.matrix();
        PoseOut {
            position_mm: xyz(&p.translation.vector),
            ypr_deg: ypr_of(&p.rotation).map(f64::to_degrees),
            quaternion_wxyz: quaternion_wxyz(&p.rotation),
            matrix: std::array::from_fn(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]),
        }
    }
}

/// `basepos robot fk --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct FkOut {
    /// The flange pose.
    pub flange: PoseOut,
    /// The tool centre point.
    pub tcp: PoseOut,
}

/// One IK solution.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct IkSolution {
    /// Joint values q1..q6, degrees.
    pub joints_deg: [f64; 6],
    /// Whether q5 keeps the wrist margin.
    pub wrist_ok: bool,
}

/// `basepos robot ik --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct IkOut {
    /// Every solution within the joint limits, in branch order.
    pub solutions: Vec<IkSolution>,
}
