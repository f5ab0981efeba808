//! Painting on the move (docs/moving.md): the base moves relative to the part while the gun
//! paints, because a rail carries the robot along the pass, or because the part rides a
//! conveyor, or both. At pose `i`, painted at time `t_i`, the robot stands at
//! `b_i = from + r_i u` on its rail (`r_i` the rail position, `u` the rail's direction) and the
//! part has moved by `c t_i` (`c` the conveyor's velocity), so that seen from the part the base
//! is at `b_i - c t_i`. One candidate is a rail and a yaw (a carriage does not turn its robot),
//! or a fixed base on a conveyor.
//!
//! The steps, each in its file: the rail positions each pose can be painted from and a
//! dynamic programme over (pose, rail position) for the rail's profile ([`profile`]); the
//! exact IK track along it ([`crate::track::best_moving_track`]); the timing at the gun's
//! programmed speed with the rail as a seventh axis ([`timing`]); one candidate's pass, which
//! repeats these until the times that place the part agree with the times of the timing
//! ([`pass`]); the plan of every candidate, ranked with CRITIC over the paper's criteria and
//! the rail's travel ([`search`]); and the fewest passes of a larger part ([`passes`]).

pub mod pass;
pub mod passes;
pub mod profile;
pub mod rail;
pub mod search;
pub mod timing;

pub use pass::{Break, PassMotion, RailFigures};
pub use passes::{MovingCover, Pass, moving_cover};
pub use rail::{Motion, RailMotion};
pub use search::{MovingPlan, plan_moving};
