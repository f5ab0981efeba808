//! Kinematics of the ABB IRB 5500 with its coupled wrist (method section 3), and of any chain a
//! robot file or URDF describes.
//!
//! Data apart from algorithms: an immutable [`Model`] (the chain's rows, joint ranges, wrist
//! rule, tool and mount, and the IK kernel chosen once when it is assembled), a [`Robot`] that
//! holds a model and what the kinematics does not depend on (axis limits, tool load, collision
//! solids), and a reusable scratch [`Data`]. The algorithms beside them take the model: forward
//! kinematics of flange and TCP, the geometric Jacobian, and inverse kinematics, both path
//! tracking ([`Model::ik_track`]) and all branches ([`Model::ik_all`]).
//! Inside the crate lengths are millimetres and angles radians.

mod chain;
mod f64x2;
mod fk;
mod fourier;
mod ik;
mod ik_geometry;
mod lanes;
mod linear;
mod links;
mod model;
pub mod pose;
mod robot;
mod robot_file;
mod rot2;
pub mod sample;
mod side;
mod solids;
mod topology;
mod trig;

pub use fk::{Data, RowAxis};
pub use ik::{Branch, CONVERGED_ORIENTATION_RAD, CONVERGED_POSITION_MM, Solution, Solutions};
#[cfg(target_arch = "x86_64")]
pub use lanes::Avx2;
pub use links::{
    CHAIN_ROWS, DhRow, JointRange, Joints, Link, MAX_LINK_MM, WristRule, matrix_from_rows,
    product_at_angles, wrap_angle,
};
pub use model::Model;
pub use pose::Pose;
pub use robot::{AxisLimits, Robot, ToolLoad, ToolLoadError};
pub use robot_file::{IRB5500_TOML, MAX_HULL_POINTS, RobotFileError};
pub use side::{MAX_SIDE_JOINTS, MAX_SIDE_MULTIPLIER, MOTION_ROWS, SideJoint, after_side};
pub use solids::{ArmFrames, FRAME_NAMES, Solid, Solids, segment_distance, segment_in};
pub use topology::{NoKernel, SixthRow, Topology};
pub use trig::{sin_cos, sin_cos6};
