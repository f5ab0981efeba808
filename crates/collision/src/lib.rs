//! The part and the cell are solid (method section 13): meshes read from STL and OBJ files, the
//! robot's capsules on the chain's frames, and the rule that every solid keeps a clearance from
//! every object along a whole joint track.
//!
//! Geometry queries are parry's (`parry3d-f64`, its BVH over each triangle mesh); lengths are
//! millimetres in the cell frame F0.

#![forbid(unsafe_code)]

pub mod cell;
mod clearance;
pub mod hull;
pub mod mesh;
mod moving;
mod proven;
pub mod proximity;
pub mod scene;
mod span;
mod sweep;
mod track_check;
mod world_capsule;

pub use cell::{
    Cell, CellError, Clearance, Contact, Other, SWEEP_TOLERANCE_MM, clearance_tolerance_mm,
};
pub use hull::{ConvexHull, NoHull};
pub use mesh::{MAX_MESH_FILE_BYTES, Mesh, MeshError, MeshFormat, MeshUnits, read_mesh};
pub use moving::MOVING_DRIFT_MM;
pub use scene::{Object, Role, Scene, WorldCapsule};
