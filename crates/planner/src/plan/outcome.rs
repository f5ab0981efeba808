//! What became of each candidate (method section 10): an outcome that carries exactly the data
//! of its case, and the counts over them.

use basepos_collision::Contact;
use serde::Serialize;

use crate::cone::Candidate;
use crate::speed::SpeedProfile;
use crate::track::{Failure, Reason, Track};

/// The name of an outcome, as the output shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Outside the platform box.
    OutsidePlatform,
    /// Rejected by the prefilter before any IK.
    Pruned,
    /// IK found no feasible track.
    Infeasible,
    /// Every track that IK allows, or the pedestal, comes too close to the part, an obstacle
    /// or the robot itself.
    Collision,
    /// A feasible track exists.
    Feasible,
}

impl Status {
    /// Every status, in the order of the pipeline.
    pub const ALL: [Status; 5] = [
        Status::OutsidePlatform,
        Status::Pruned,
        Status::Infeasible,
        Status::Collision,
        Status::Feasible,
    ];
}

/// A feasible candidate's track and how it ranks.
#[derive(Debug, Clone)]
pub struct Feasible {
    /// Its best track (method section 6).
    pub track: Track,
    /// Its weighted criterion xi* over the feasible set (method section 7).
    pub xi_star: f64,
    /// The gun's speed along its track, for the bases the plan profiles.
    pub speed: Option<SpeedProfile>,
    /// On a moving pass ([`crate::moving`]): where the base is at each pose and when.
    pub motion: Option<Box<crate::moving::PassMotion>>,
}

/// What became of one candidate.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// Outside the platform box: not looked at.
    OutsidePlatform,
    /// The prefilter rejected this pose (0-based) before any IK.
    Pruned {
        /// The pose.
        pose: usize,
    },
    /// No feasible track: the furthest-reaching one failed here, by a rule of section 6 other
    /// than a collision.
    Infeasible(Failure),
    /// Every track IK allows (or the pedestal, at pose 0) comes within the clearance.
    Collision {
        /// The pose (0 for the pedestal, which does not depend on any).
        pose: usize,
        /// What touched what.
        contact: Contact,
    },
    /// A feasible track.
    Feasible(Feasible),
}

impl Outcome {
    /// The outcome of an IK track search.
    pub(crate) fn of_track(
        tracked: Result<Track, Failure>,
        xi_star: impl Fn(&Track) -> f64,
    ) -> Outcome {
        match tracked {
            Ok(track) => Outcome::Feasible(Feasible {
                xi_star: xi_star(&track),
                track,
                speed: None,
                motion: None,
            }),
            Err(Failure {
                pose,
                reason: Reason::Collision(contact),
            }) => Outcome::Collision { pose, contact },
            Err(f) => Outcome::Infeasible(f),
        }
    }

    /// Its status.
    pub fn status(&self) -> Status {
        match self {
            Outcome::OutsidePlatform => Status::OutsidePlatform,
            Outcome::Pruned { .. } => Status::Pruned,
            Outcome::Infeasible(_) => Status::Infeasible,
            Outcome::Collision { .. } => Status::Collision,
            Outcome::Feasible(_) => Status::Feasible,
        }
    }

    /// Why it is not feasible: the pose and the rule (`None` when feasible or outside the
    /// platform).
    pub fn failure(&self) -> Option<Failure> {
        match *self {
            Outcome::Pruned { pose } => Some(Failure {
                pose,
                reason: Reason::Prefilter,
            }),
            Outcome::Infeasible(f) => Some(f),
            Outcome::Collision { pose, contact } => Some(Failure {
                pose,
                reason: Reason::Collision(contact),
            }),
            Outcome::OutsidePlatform | Outcome::Feasible(_) => None,
        }
    }

    /// Its track and rank, when feasible.
    pub fn feasible(&self) -> Option<&Feasible> {
        match self {
            Outcome::Feasible(f) => Some(f),
            _ => None,
        }
    }
}

/// One candidate and its outcome.
#[derive(Debug, Clone)]
pub struct CandidateResult {
    /// The candidate.
    pub candidate: Candidate,
    /// What became of it.
    pub outcome: Outcome,
}

/// Candidate counts (method section 10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counts {
    /// The paper's count (K+1) L (Q+1).
    pub candidates: usize,
    /// Distinct candidates evaluated.
    pub distinct: usize,
    /// Outside the platform box.
    pub outside_platform: usize,
    /// Removed by the prefilter.
    pub pruned: usize,
    /// Checked with IK tracks.
    pub ik_checked: usize,
    /// Failed only by a collision (the pedestal, or every track IK allows).
    pub collision: usize,
    /// Feasible.
    pub feasible: usize,
}

impl Counts {
    /// The counts of `results`, a grid of `paper_count` candidates in the paper's counting.
    pub fn of(results: &[CandidateResult], paper_count: usize) -> Counts {
        let count = |s: Status| results.iter().filter(|r| r.outcome.status() == s).count();
        let (outside, pruned) = (count(Status::OutsidePlatform), count(Status::Pruned));
        Counts {
            candidates: paper_count,
            distinct: results.len(),
            outside_platform: outside,
            pruned,
            ik_checked: results.len() - outside - pruned,
            collision: count(Status::Collision),
            feasible: count(Status::Feasible),
        }
    }
}
