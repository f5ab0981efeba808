//! What the planner is asked, with every default in one place, and the search space of one
//! segment (its gun poses' IK targets, strokes and cone grid: method sections 4 and 5).

use std::sync::Arc;

use basepos_collision::Cell;
use basepos_kinematics::{Pose, Robot};
use nalgebra::Vector3;

use super::ranking::RankBy;
use crate::candidates::{CandidateSet, YawRule, candidates};
use crate::cone::{ConeGrid, ConeGridSpec, PlatformBox};
use crate::gun::{Aims, GunPose, Spray, gun_poses};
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
    /// Cone grid size (the cone set, and the naive base's normal).
    pub grid: ConeGridSpec,
    /// Where the candidates come from.
    pub candidates: CandidateSet,
    /// How each candidate is turned about F0's z axis.
    pub yaw: YawRule,
    /// Platform motion range; `None` for unlimited.
    pub platform: Option<PlatformBox>,
    /// Track feasibility settings.
    pub track: TrackSettings,
    /// The part, the obstacles and the robot's solids, when collisions are checked.
    pub cell: Option<Arc<Cell>>,
    /// Gun speed and ranking.
    pub speed: SpeedSettings,
    /// Where long stages say how far they are (silent by default).
    pub progress: crate::progress::ProgressHook,
}

impl PlanSettings {
    /// These settings without progress: for the inner plans of a computation that says its own.
    pub fn quietly(&self) -> PlanSettings {
        PlanSettings {
            progress: Default::default(),
            ..self.clone()
        }
    }

    /// These settings with the cone set alone at yaw 0: for a search space whose only use is
    /// its targets and strokes (one given base), so that no other set is built for it.
    pub fn for_one_base(&self) -> PlanSettings {
        PlanSettings {
            progress: Default::default(),
            candidates: CandidateSet::Cone,
            yaw: YawRule::default(),
            // The smallest cone grid: only its apex and normal are used.
            grid: ConeGridSpec {
                k: 1,
                l: 1,
                q: 0,
                ..self.grid
            },
            ..self.clone()
        }
    }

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
            candidates: CandidateSet::default(),
            yaw: YawRule::default(),
            platform: None,
            track: TrackSettings::default(),
            cell: None,
            speed: SpeedSettings::default(),
            progress: Default::default(),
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

/// The robot turned to one base yaw, with the IK targets of the segment's poses for it.
#[derive(Debug, Clone)]
pub struct Yawed {
    /// The yaw, degrees.
    pub yaw_deg: f64,
    /// The robot with its mount turned by the yaw.
    pub model: Robot,
    /// IK targets in that robot's F1.
    pub aims: Aims,
}

impl Yawed {
    /// `model` turned by `yaw_deg`, with the targets of `guns` for `spray`.
    pub fn new(model: &Robot, guns: &[GunPose], spray: Spray, yaw_deg: f64) -> Yawed {
        let model = model.with_base_yaw(yaw_deg);
        let aims = Aims::new(&model, guns, spray);
        Yawed {
            yaw_deg,
            model,
            aims,
        }
    }
}

/// The search space of one segment: the IK targets of its gun poses, its strokes and its
/// candidates (a cone grid's, or another set's at each yaw).
#[derive(Debug, Clone)]
pub struct SearchSpace {
    /// The robot and the targets at yaw 0 and at each yaw the candidates take (ascending).
    pub yawed: Vec<Yawed>,
    /// Strokes: consecutive ranges of poses (one stroke without a `stroke` column).
    pub strokes: Vec<std::ops::Range<usize>>,
    /// The cone grid (its apex and normal place the naive base); its candidates are the
    /// set's, at every yaw.
    pub grid: ConeGrid,
    /// How many candidates the set names in the paper's counting (the cone grid's (K+1) L (Q+1)).
    pub paper_count: usize,
    /// The cell checked for collisions, if any.
    pub cell: Option<Arc<Cell>>,
    /// The gun poses and the spray, to aim at further yaws.
    guns: Vec<GunPose>,
    spray: Spray,
}

/// Puts the candidates of `settings`' set and yaw rule on `grid` (the cone grid of `points`),
/// facing toward the path's centre point as seen by `model`'s mount.
fn place_candidates(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    grid: &mut ConeGrid,
) {
    let centre = points[grid.center_point].frame.translation.vector;
    let x = model.mount() * Vector3::x();
    grid.candidates = candidates(
        &settings.candidates,
        &settings.yaw,
        grid,
        &centre,
        x.y.atan2(x.x),
    );
}

impl SearchSpace {
    /// Adds the robot `model` turned to each of `yaws` not yet held, so that [`Self::at_yaw`]
    /// answers for them (bases from elsewhere, such as a cover's pool).
    pub fn ensure_yaws(&mut self, model: &Robot, yaws: impl IntoIterator<Item = f64>) {
        for yaw_deg in yaws {
            if let Err(i) = self
                .yawed
                .binary_search_by(|y| y.yaw_deg.total_cmp(&yaw_deg))
            {
                let y = Yawed::new(model, &self.guns, self.spray, yaw_deg);
                self.yawed.insert(i, y);
            }
        }
    }

    /// The yaws that `settings`' yaw rule gives a base at a position (the rule as it turns a
    /// listed base without a yaw of its own: `plan --base X,Y,Z --yaw ...`), as a function of
    /// the position: the path's cone grid and centre are found once for any number of bases.
    pub fn yaws_at(
        model: &Robot,
        points: &[SurfacePoint],
        settings: &PlanSettings,
    ) -> impl Fn(Vector3<f64>) -> Vec<f64> + use<> {
        // The smallest grid: only the path's centre point is used.
        let one = settings.for_one_base();
        let grid = ConeGrid::new(points, one.standoff_mm, one.grid);
        let centre = points[grid.center_point].frame.translation.vector;
        let x = model.mount() * Vector3::x();
        let (rule, heading) = (settings.yaw.clone(), x.y.atan2(x.x));
        move |position_mm| {
            let listed = crate::candidates::ListedBase {
                position_mm,
                yaw_deg: None,
            };
            let set = CandidateSet::Listed(vec![listed]);
            let placed = candidates(&set, &rule, &grid, &centre, heading);
            placed.iter().map(|c| c.yaw_deg).collect()
        }
    }

    /// The one yaw `face` gives every base of a rail: the turn that faces the whole of
    /// `points` from the rail (`None` for an empty rail).
    pub fn rail_facing_yaw(
        model: &Robot,
        points: &[SurfacePoint],
        settings: &PlanSettings,
    ) -> Option<f64> {
        let mut grid = ConeGrid::new(points, settings.standoff_mm, settings.grid);
        place_candidates(model, points, settings, &mut grid);
        grid.candidates.first().map(|c| c.yaw_deg)
    }

    /// Gun poses, IK targets, strokes and candidates of `points`.
    pub fn new(model: &Robot, points: &[SurfacePoint], settings: &PlanSettings) -> SearchSpace {
        let guns = gun_poses(points, settings.standoff_mm);
        let mut grid = ConeGrid::new(points, settings.standoff_mm, settings.grid);
        let (cone_paper, cone_distinct) = (grid.paper_count(), grid.candidates.len());
        place_candidates(model, points, settings, &mut grid);
        // Yaw 0 always: the segment's own targets ([`Self::aims`]).
        let mut yaws: Vec<f64> = grid.candidates.iter().map(|c| c.yaw_deg).collect();
        yaws.push(0.0);
        yaws.sort_by(f64::total_cmp);
        yaws.dedup();
        let spray = settings.track.spray;
        let yawed = yaws
            .into_iter()
            .map(|yaw_deg| Yawed::new(model, &guns, spray, yaw_deg))
            .collect();
        // The paper's count of the cone grid at each yaw; any other set's own count.
        // A base listed twice counts twice here and is one distinct candidate.
        let per_place = match &settings.yaw {
            YawRule::Each(yaws) => yaws.len().max(1),
            YawRule::Face => 1,
        };
        let paper_count = match &settings.candidates {
            CandidateSet::Cone => cone_paper * (grid.candidates.len() / cone_distinct.max(1)),
            CandidateSet::Listed(rows) => rows
                .iter()
                .map(|r| if r.yaw_deg.is_some() { 1 } else { per_place })
                .sum(),
            set => set.positions(cone_distinct) * per_place,
        };
        SearchSpace {
            yawed,
            strokes: strokes_of(points),
            grid,
            paper_count,
            cell: settings.cell.clone(),
            guns,
            spray,
        }
    }

    /// The gun's position at pose `i` in F0, mm.
    pub fn gun_position_mm(&self, i: usize) -> Vector3<f64> {
        self.guns[i].0.translation.vector
    }

    /// The IK targets in F1 at yaw 0, one per pose, for the spray's freedom.
    pub fn aims(&self) -> &Aims {
        &self.at_yaw(0.0).aims
    }

    /// The robot and the targets at `yaw_deg`: one of the candidates' yaws, or one added by
    /// [`Self::ensure_yaws`] (asking for another is a bug, caught in debug builds).
    pub fn at_yaw(&self, yaw_deg: f64) -> &Yawed {
        let found = self
            .yawed
            .binary_search_by(|y| y.yaw_deg.total_cmp(&yaw_deg));
        debug_assert!(found.is_ok(), "yaw {yaw_deg} was not prepared");
        &self.yawed[found.unwrap_or_else(|i| i.min(self.yawed.len().saturating_sub(1)))]
    }

    /// The poses as the track search sees them at the targets `aims`.
    pub fn poses_with<'a>(&'a self, aims: &'a Aims) -> Poses<'a> {
        Poses {
            aims,
            strokes: &self.strokes,
            cell: self.cell.as_deref(),
        }
    }

    /// The poses as the track search sees them.
    pub fn poses(&self) -> Poses<'_> {
        Poses {
            aims: self.aims(),
            strokes: &self.strokes,
            cell: self.cell.as_deref(),
        }
    }
}
