//! Base-position planning for a mobile painting manipulator (method sections 2 and 4-7): the data
//! flow reads like the method,
//! [`path`] -> [`gun`] poses -> [`cone`] grid candidates -> prefilter -> IK [`track`]s (with
//! collisions) -> [`criteria`] -> [`critic`] weights -> ranking ([`plan`](mod@plan)); [`check`] answers
//! whether a segment fits one base position and how to cut it, and [`cover`] finds the fewest
//! stations for a larger one.

#![forbid(unsafe_code)]

pub mod candidates;
pub mod check;
pub mod cone;
pub mod cover;
pub mod criteria;
pub mod critic;
pub mod gun;
pub mod margins;
pub mod moving;
pub mod path;
pub mod path_writer;
pub mod pcd;
pub mod plan;
pub mod progress;
pub mod speed;
pub mod stroke_gaps;
pub mod thin;
pub mod track;

pub use cone::{Candidate, ConeGrid, ConeGridSpec, PlatformBox};
pub use criteria::{CRITERIA, Criterion, Xi};
pub use gun::{Aims, FlangeTargets, GunPose, Spray, gun_poses};
pub use margins::Margins;
pub use path::{
    PathError, PathFile, SurfacePoint, Units, frame_from_normal, parse_path, parse_poses, read_path,
};
pub use plan::{Plan, PlanSettings, Prefilter, RankBy, Status, plan};
pub use track::{Failure, Order, Reason, Track, TrackSettings};
