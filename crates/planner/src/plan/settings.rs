//! What the planner is asked, with every default in one place, and the search space of one
//! segment (its gun poses' IK targets, strokes and cone grid: method sections 4 and 5).

use std::sync::Arc;

use basepos_collision::Cell;
use basepos_kinematics::{Model, Pose};
use nalgebra::Vector3;

use super::ranking::RankBy;
use crate::cone::{ConeGrid, ConeGridSpec, PlatformBox};
use crate::gun::{Aims, gun_poses};
use crate::path::SurfacePoint;
use crate::track::{Poses, TrackSettings};

/// Gun standoff d_gun by default, mm (method section 4).
pub const DEFAULT_STANDOFF_MM: f64 = 250.0;

/// Programmed gun speed by default, mm/s.
pub const DEFAULT_GUN_SPEED_MM_S: f64 = 500.0;

/// How many of the best bases get a gun-speed profile by default (ranking by xi*).
pub const DEFAULT_PROFILED: usize = 10;

/// A cheap test that rejects flange poses (F1) the robot cannot reach; it must never reject a
/// reachable one. Any `Fn(&Pose) -> bool` is one; the command line passes the reachability map's
/// query.
pub trait Prefilter: Sync {
    /// `false` only when the flange pose is certainly unreachable.
    fn allows(&self, flange_in_f1: &Pose) -> bool;
}

impl<F: Fn(&Pose) -> bool + Sync> Prefilter for F {
    fn allows(&self, flange_in_f1: &Pose) -> bool {
        self(flange_in_f1)
    }
}

/// The gun speed the plan reports and may rank by (method section 12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedSettings {
    /// The programmed gun speed, mm/s.
    pub programmed_mm_s: f64,
    /// The run-up before and after each stroke (the gun off), mm: the gun reaches its speed
    /// before it paints, as paint programs do.
    pub run_up_mm: f64,
    /// How the feasible bases are ranked.
    pub rank_by: RankBy,
    /// How many of the best bases get a speed profile when ranking by xi* (every feasible one
    /// when ranking by speed).
    pub profiled: usize,
}

impl Default for SpeedSettings {
    fn default() -> Self {
        SpeedSettings {
            programmed_mm_s: DEFAULT_GUN_SPEED_MM_S,
            run_up_mm: 0.0,
            rank_by: RankBy::Xi,
            profiled: DEFAULT_PROFILED,
        }
    }
}

/// What the planner is asked.
#[derive(Debug, Clone)]
pub struct PlanSettings {
    /// Gun standoff d_gun, mm.
    pub standoff_mm: f64,
    /// Cone grid size.
    pub grid: ConeGridSpec,
    /// Platform motion range; `None` for unlimited.
    pub platform: Option<PlatformBox>,
    /// Track feasibility settings.
    pub track: TrackSettings,
    /// The part, the obstacles and the robot's solids, when collisions are checked.
    pub cell: Option<Arc<Cell>>,
    /// Gun speed and ranking.
    pub speed: SpeedSettings,
}

impl PlanSettings {
    /// Whether a base position lies within the platform's motion range (always, without one).
    pub fn on_platform(&self, base_mm: &Vector3<f64>) -> bool {
        self.platform.is_none_or(|b| b.contains(base_mm))
    }
}

impl Default for PlanSettings {
    fn default() -> Self {
        PlanSettings {
            standoff_mm: DEFAULT_STANDOFF_MM,
            grid: ConeGridSpec::default(),
            platform: None,
            track: TrackSettings::default(),
            cell: None,
            speed: SpeedSettings::default(),
        }
    }
}

/// The strokes of `points`: ranges of consecutive poses with one stroke number.
pub fn strokes_of(points: &[SurfacePoint]) -> Vec<std::ops::Range<usize>> {
    let mut strokes = Vec::new();
    let mut start = 0;
    for i in 1..=points.len() {
        if i == points.len() || points[i].stroke != points[i - 1].stroke {
            strokes.push(start..i);
            start = i;
        }
    }
    strokes
}

/// The search space of one segment: the IK targets of its gun poses, its strokes and its cone
/// grid.
#[derive(Debug, Clone)]
pub struct SearchSpace {
    /// IK targets in F1, one per pose, for the spray's freedom.
    pub aims: Aims,
    /// Strokes: consecutive ranges of poses (one stroke without a `stroke` column).
    pub strokes: Vec<std::ops::Range<usize>>,
    /// The cone grid of candidate bases.
    pub grid: ConeGrid,
    /// The cell checked for collisions, if any.
    pub cell: Option<Arc<Cell>>,
}

impl SearchSpace {
    /// Gun poses, IK targets, strokes and cone grid of `points`.
    pub fn new(model: &Model, points: &[SurfacePoint], settings: &PlanSettings) -> SearchSpace {
        let guns = gun_poses(points, settings.standoff_mm);
        SearchSpace {
            aims: Aims::new(model, &guns, settings.track.spray),
            strokes: strokes_of(points),
            grid: ConeGrid::new(points, settings.standoff_mm, settings.grid),
            cell: settings.cell.clone(),
        }
    }

    /// The poses as the track search sees them.
    pub fn poses(&self) -> Poses<'_> {
        Poses {
            aims: &self.aims,
            strokes: &self.strokes,
            cell: self.cell.as_deref(),
        }
    }
}
