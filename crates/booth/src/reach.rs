//! What each robot can paint, and from where: for each robot and work, the fewest stations of
//! the robot's own candidate set that paint what it reaches (`cover`, method section 11), each
//! with its base, its track (exact IK, collisions with the cell) and the gun-speed
//! simulation's time at each pose (method section 12).

use basepos_kinematics::{Joints, Robot};
use basepos_planner::cover::{CoverSettings, SearchedBases, cover};
use basepos_planner::plan::strokes_of;
use basepos_planner::speed::simulate;
use basepos_planner::{PlanSettings, Prefilter, SurfacePoint};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::BoothError;

/// One robot of a booth, its inputs read.
pub struct BoothRobot<'a> {
    /// Its name (`[[robot]] name`).
    pub name: String,
    /// The robot, with its solids and axis limits.
    pub robot: Robot,
    /// The plan's settings for each work, in `[[work]]` order (candidates, yaw rule, cell,
    /// spray ... as `plan` takes them).
    pub settings: Vec<PlanSettings>,
    /// Whether it may paint each work (`[[robot]] works`; all by default).
    pub paints: Vec<bool>,
    /// The map that prunes its candidates, if any.
    pub prefilter: Option<&'a dyn Prefilter>,
    /// How fast its rail (or vehicle) moves between stations, mm/s.
    pub rail_speed_mm_s: f64,
    /// How fast its rail speeds up and slows down, mm/s^2.
    pub rail_accel_mm_s2: f64,
}

/// One work of a booth: a path to paint.
pub struct BoothWork {
    /// Its name (the path file, for messages).
    pub name: String,
    /// Its points, in the file's order.
    pub points: Vec<SurfacePoint>,
}

/// A station of one robot for one work: where it stands and what it paints there.
#[derive(Debug, Clone)]
pub struct RobotStation {
    /// The robot (index into the booth's robots).
    pub robot: usize,
    /// The work (index into the booth's works).
    pub work: usize,
    /// Base position, F0, mm.
    pub base_mm: Vector3<f64>,
    /// Base yaw, degrees.
    pub yaw_deg: f64,
    /// The work's poses it paints (0-based, in the file's order).
    pub poses: Vec<usize>,
    /// The joints at each of `poses`, radians.
    pub joints: Vec<Joints>,
    /// The simulated time at each of `poses`, s from the station's first pose.
    pub times_s: Vec<f64>,
}

impl RobotStation {
    /// The position of input pose `pose` in this station's lists.
    pub fn slot(&self, pose: usize) -> Option<usize> {
        self.poses.binary_search(&pose).ok()
    }
}

/// What the robots can paint: every station of every robot, and for each work's pose the
/// stations that paint it.
#[derive(Debug, Clone)]
pub struct Reach {
    /// Every station, robot by robot.
    pub stations: Vec<RobotStation>,
    /// For each work and pose, the stations that paint it (indices into `stations`).
    pub options: Vec<Vec<Vec<usize>>>,
    /// For each robot, the candidate bases its covers searched.
    pub searched: Vec<SearchedBases>,
}

/// The stations of robot `r` for work `w`.
fn robot_stations(
    r: usize,
    robot: &BoothRobot,
    w: usize,
    work: &BoothWork,
) -> (Vec<RobotStation>, SearchedBases) {
    let settings = &robot.settings[w];
    let covered = cover(
        &robot.robot,
        &work.points,
        settings,
        &CoverSettings { overlap_mm: 0.0 },
        robot.prefilter,
    );
    let speed = settings.speed;
    let stations = covered
        .stations
        .iter()
        .filter_map(|s| {
            let track = s.track.as_ref()?;
            let turned = robot.robot.with_base_yaw(s.base.yaw_deg);
            let strokes = strokes_of(&s.points);
            let profile = simulate(
                &turned,
                &strokes,
                track,
                speed.programmed_mm_s,
                speed.run_up_mm,
            )?;
            let t0 = profile.pose_times_s.first().copied().unwrap_or(0.0);
            Some(RobotStation {
                robot: r,
                work: w,
                base_mm: s.base.position_mm,
                yaw_deg: s.base.yaw_deg,
                poses: s.poses.clone(),
                joints: track.joints.clone(),
                times_s: profile.pose_times_s.iter().map(|t| t - t0).collect(),
            })
        })
        .collect();
    (stations, covered.searched)
}

/// What each robot of `robots` can paint of `works`, and from where.
pub fn reach(robots: &[BoothRobot], works: &[BoothWork]) -> Result<Reach, BoothError> {
    if robots.is_empty() || works.is_empty() {
        return Err(BoothError::Empty);
    }
    for r in robots {
        if r.robot.solids().is_none() {
            return Err(BoothError::NoSolids(r.name.clone()));
        }
        if r.robot.axes().is_none() {
            return Err(BoothError::NoAxisLimits(r.name.clone()));
        }
    }
    let pairs: Vec<(usize, usize)> = (0..robots.len())
        .flat_map(|r| (0..works.len()).map(move |w| (r, w)))
        .filter(|&(r, w)| robots[r].paints[w])
        .collect();
    let found: Vec<(Vec<RobotStation>, SearchedBases)> = pairs
        .par_iter()
        .map(|&(r, w)| robot_stations(r, &robots[r], w, &works[w]))
        .collect();
    let mut stations = Vec::new();
    let mut searched = vec![SearchedBases::ConeGrids; robots.len()];
    for ((r, _), (list, set)) in pairs.iter().zip(found) {
        searched[*r] = set;
        stations.extend(list);
    }
    let mut options: Vec<Vec<Vec<usize>>> = works
        .iter()
        .map(|w| vec![Vec::new(); w.points.len()])
        .collect();
    for (k, s) in stations.iter().enumerate() {
        for &p in &s.poses {
            options[s.work][p].push(k);
        }
    }
    Ok(Reach {
        stations,
        options,
        searched,
    })
}
