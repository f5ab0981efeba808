//! Kinematics of the ABB IRB 5500 with its coupled wrist (method section 3).
//!
//! An immutable [`Model`] (read from a robot file) and a reusable scratch [`Data`]: forward
//! kinematics of flange and TCP, the geometric Jacobian, and numerical inverse kinematics, both
//! path tracking ([`Model::ik_track`]) and all branches ([`Model::ik_all`]).
//! Inside the crate lengths are millimetres and angles radians.

pub mod chain;
mod f64x2;
mod fk;
mod fourier;
mod ik;
mod lanes;
mod linear;
mod model;
pub mod pose;
mod robot_file;
mod rot2;
pub mod sample;
pub mod side;
pub mod solids;
pub mod trig;

pub use chain::{SixthRow, Topology};
pub use fk::{Data, RowAxis};
pub use ik::{Branch, CONVERGED_ORIENTATION_RAD, CONVERGED_POSITION_MM, Solution, Solutions};
#[cfg(target_arch = "x86_64")]
pub use lanes::Avx2;
pub use model::{
    AxisLimits, CHAIN_ROWS, DhRow, JointRange, Joints, Link, Model, ToolLoad, WristRule,
    matrix_from_rows, wrap_angle,
};
pub use pose::Pose;
pub use robot_file::{IRB5500_TOML, MAX_HULL_POINTS, RobotFileError};
pub use side::{MAX_SIDE_JOINTS, MOTION_ROWS, SideJoint};
pub use solids::{ArmFrames, FRAME_NAMES, Solid, Solids};
