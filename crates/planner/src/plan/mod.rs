//! The planner (the paper's Algorithm 1 with an optional reachability prefilter), one step per
//! file: the settings and search space ([`settings`]), candidates decided before IK
//! ([`prune`]), each candidate's outcome ([`outcome`]), the ranking ([`ranking`]) and the plan
//! that runs them in the method's order ([`search`]).

pub mod diagnosis;
pub mod outcome;
pub mod prune;
pub mod ranking;
pub mod refine;
pub mod search;
pub mod settings;

pub use diagnosis::{Diagnosis, NextStep};
pub use outcome::{CandidateResult, Counts, Feasible, Outcome, Status};
pub use prune::{RejectionHint, prefilter_rejection};
pub use ranking::{Normalisation, RankBy, Ranking};
pub use refine::{Refined, refine};
pub use search::{
    Assessed, NAIVE_DISTANCE_MM, Plan, RankedBase, Score, Timing, evaluate_base, evaluate_bases,
    plan,
};
pub use settings::{
    DEFAULT_GUN_SPEED_MM_S, DEFAULT_PROFILED, DEFAULT_STANDOFF_MM, PlanSettings, Prefilter,
    SearchSpace, SpeedSettings, strokes_of,
};
