//! A paint booth: several robots on one part at once (docs/booth.md). The data flow reads like
//! the method: each robot's stations and what it can paint from them (`reach`), the strokes
//! split among the robots for the shortest cycle (`assign`), each robot's timed work
//! (`schedule`), the check that no two robots come closer than the clearance at any instant
//! (`meet`), and the interlocks that make one robot wait where they would (`interlock`).
//! The cycle time is the time at which the last robot finishes; a lower bound (`bound`) says
//! how far from the best it can be.
#![forbid(unsafe_code)]

mod assign;
mod bound;
mod interlock;
mod meet;
mod moves;
mod plan;
mod reach;
mod schedule;

pub use assign::Assignment;
pub use bound::LowerBound;
pub use meet::{Closest, Conflict};
pub use moves::{MoveModel, trapezoid_s};
pub use plan::{BoothPlan, Interlock, RobotPlan, Run, StationPlan, plan_booth};
pub use reach::{BoothRobot, BoothWork, Reach, RobotStation};
pub use schedule::{Activity, ActivityKind, RunRef, Schedule, State, Sync};

/// Why a booth cannot be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BoothError {
    /// A booth needs at least one robot and one work.
    #[error("a booth needs at least one [[robot]] and one [[work]]")]
    Empty,
    /// A robot without collision solids cannot be kept apart from the others.
    #[error("robot `{0}` has no collision solids: a booth keeps the robots apart by them")]
    NoSolids(String),
    /// A robot without axis limits has no timed track.
    #[error(
        "robot `{0}` has no axis limits ([axes] in its robot file): a booth times every motion"
    )]
    NoAxisLimits(String),
    /// A rail speed or acceleration that is not a positive number.
    #[error("robot `{name}`: {what} {value} is not a positive number")]
    RailLimit {
        /// The robot.
        name: String,
        /// `rail_speed_mm_s` or `rail_accel_mm_s2`.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A booth robot keeps one yaw (a rail's carriage does not turn it).
    #[error("robot `{0}`: its stations stand at different yaws, and a booth robot keeps one")]
    SeveralYaws(String),
    /// The clearance between robots is not a non-negative number.
    #[error("clearance_mm {0} is not a non-negative number")]
    Clearance(f64),
    /// Interlocks could not keep two robots apart.
    #[error(
        "robots `{a}` and `{b}` come within {distance_mm:.0} mm at {t_s:.2} s and no interlock separates them: {why}"
    )]
    Unresolved {
        /// One robot.
        a: String,
        /// The other.
        b: String,
        /// When, s from the cycle's start.
        t_s: f64,
        /// How close, mm (negative: the solids overlap).
        distance_mm: f64,
        /// Why waiting does not help.
        why: &'static str,
    },
}
