//! One candidate's moving pass: the rail's profile ([`super::profile`]), the exact IK track
//! from each pose's own base ([`crate::track::best_moving_track`]) and the timing
//! ([`super::timing`]). With a conveyor the part's place at each pose depends on the times, and
//! the times on the track: the three are repeated, each pose's time the later of the one the
//! track was solved for and the one the timing needs, until no pose needs to be later by more
//! than the part moves in [`PART_AGREEMENT_MM`] (at most [`MAX_ROUNDS`] rounds). The pass then
//! paints each pose at the time its track was solved for, which the axes allow (a pose the
//! timing would reach sooner is reached at a slower gun speed, shown in the figures).

use basepos_kinematics::{AxisLimits, Data, Robot};
use nalgebra::Vector3;

use super::profile::{Nodes, ProfileBreak, ProfileInput, profile};
use super::rail::Motion;
use super::timing::{Timed, TimingInput, time_given, time_pass};
use crate::gun::Aims;
use crate::plan::Prefilter;
use crate::plan::settings::SearchSpace;
use crate::speed::SpeedProfile;
use crate::track::{Failure, Poses, Reason, Track, TrackSettings, best_moving_track};

/// The part's place at each pose agrees with the timing within this, mm.
pub const PART_AGREEMENT_MM: f64 = 0.5;

/// Most profiles searched again around where their exact tracks broke.
pub const REPAIRS: usize = 3;

/// Most rounds of track and timing for a conveyor.
pub const MAX_ROUNDS: usize = 8;

/// What the rail does over a pass.
#[derive(Debug, Clone, PartialEq)]
pub struct RailFigures {
    /// Rail position at each pose, mm from its first end.
    pub rail_mm: Vec<f64>,
    /// Rail speed at each pose, mm/s (signed along the rail).
    pub speed_mm_s: Vec<f64>,
    /// The rail's travel over the pass, mm.
    pub travel_mm: f64,
    /// The largest rail speed, mm/s.
    pub peak_speed_mm_s: f64,
    /// The largest rail acceleration, mm/s^2.
    pub peak_accel_mm_s2: f64,
    /// The rail's speed limit, mm/s.
    pub speed_limit_mm_s: f64,
    /// The rail's acceleration limit, mm/s^2.
    pub accel_limit_mm_s2: f64,
}

/// Where the base is at each pose of a moving pass and when the pose is painted.
#[derive(Debug, Clone, PartialEq)]
pub struct PassMotion {
    /// The base at each pose in the cell frame F0, mm (where the robot stands then).
    pub base_mm: Vec<Vector3<f64>>,
    /// The time each pose is painted, s from the pass's start.
    pub t_s: Vec<f64>,
    /// How far the part has moved at each pose, F0 mm (with a conveyor).
    pub part_offset_mm: Option<Vec<Vector3<f64>>>,
    /// The rail's profile (with a rail).
    pub rail: Option<RailFigures>,
    /// Rounds of track and timing (1 without a conveyor).
    pub rounds: usize,
    /// How far the part's place that the track was solved for lies from the timing's, mm.
    pub part_gap_mm: f64,
}

impl RailFigures {
    /// The rail positions the pass uses, mm (lowest, highest).
    pub fn range_mm(&self) -> (f64, f64) {
        let r = &self.rail_mm;
        let lo = r.iter().copied().fold(f64::INFINITY, f64::min);
        (lo, r.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    }
}

impl PassMotion {
    /// The rail's travel, mm (0 without a rail).
    pub fn travel_mm(&self) -> f64 {
        self.rail.as_ref().map_or(0.0, |r| r.travel_mm)
    }
}

/// Where a moving pass breaks: the pose and rule, and the rail positions tried.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Break {
    /// The pose and the rule, as a plan's candidates fail.
    pub failure: Failure,
    /// The rail positions searched, mm from the first end (lowest, highest); `None` without a
    /// rail.
    pub tried_mm: Option<(f64, f64)>,
    /// With [`Reason::RailSpeed`]: the positions that reach the pose and those the rail can be
    /// at by then, mm.
    pub rail_speed: Option<((f64, f64), (f64, f64))>,
    /// Whether the map decided it before any IK of the candidate (a fixed base's prune).
    pub before_ik: bool,
}

/// One candidate: the robot at its yaw and what it paints.
pub struct PassInput<'a> {
    /// The robot turned to the candidate's yaw.
    pub model: &'a Robot,
    /// Its targets and strokes, and the cell (seen from the part).
    pub poses: Poses<'a>,
    /// TCP distance from the previous pose on the part, mm (0 for the first).
    pub step_mm: &'a [f64],
    /// The rail and the conveyor.
    pub motion: &'a Motion,
    /// The base without a rail, F0 mm.
    pub fixed_base_mm: Vector3<f64>,
    /// Track rules.
    pub track: &'a TrackSettings,
    /// The programmed gun speed, mm/s.
    pub programmed_mm_s: f64,
    /// The axes' limits.
    pub axes: &'a AxisLimits,
    /// The reachability map's test, if any.
    pub prefilter: Option<&'a dyn Prefilter>,
}

/// A pass painted: its track, where the base is at each pose and when, and the gun's speed.
pub type Painted = (Track, PassMotion, SpeedProfile);

/// One round's answer: the rail position (empty without a rail) and the base (F0) at each
/// pose, and the track.
struct Round {
    rail_mm: Vec<f64>,
    base_mm: Vec<Vector3<f64>>,
    track: Track,
}

/// The TCP's distance from the previous pose on the part, per pose of `space` (0 for the
/// first; between strokes, the straight gap).
pub(crate) fn steps_mm(space: &SearchSpace) -> Vec<f64> {
    (0..space.aims().len())
        .map(|i| match i {
            0 => 0.0,
            _ => (space.gun_position_mm(i) - space.gun_position_mm(i - 1)).norm(),
        })
        .collect()
}

/// The distinct yaws of `space`'s candidates, ascending.
pub(crate) fn distinct_yaws(space: &SearchSpace) -> Vec<f64> {
    let mut yaws: Vec<f64> = space.grid.candidates.iter().map(|c| c.yaw_deg).collect();
    yaws.sort_by(f64::total_cmp);
    yaws.dedup();
    yaws
}

/// The times of the poses with the gun at speed `v` from pose to pose, each stroke's first pose
/// reached from the last one's by a straight move at that speed (the first round's guess).
pub fn nominal_times(step_mm: &[f64], v: f64) -> Vec<f64> {
    let mut t = vec![0.0; step_mm.len()];
    for i in 1..t.len() {
        t[i] = t[i - 1] + step_mm[i] / v;
    }
    t
}

/// The break of a profile, as a failure with the positions tried.
fn profile_break(b: ProfileBreak, length_mm: f64) -> Break {
    let (reason, rail_speed) = match b {
        ProfileBreak::Unreachable { map: true, .. } => (Reason::Prefilter, None),
        ProfileBreak::Unreachable { map: false, .. } => (Reason::Reach, None),
        ProfileBreak::RailSpeed {
            reachable_mm,
            attainable_mm,
            ..
        } => (Reason::RailSpeed, Some((reachable_mm, attainable_mm))),
    };
    Break {
        failure: Failure {
            pose: b.pose(),
            reason,
        },
        tried_mm: Some((0.0, length_mm)),
        rail_speed,
        before_ik: false,
    }
}

/// One round: the base at each pose (F0) and the track for the times `t`.
fn round(input: &PassInput, t: &[f64], data: &mut Data) -> Result<Round, Break> {
    let (motion, n) = (input.motion, input.poses.aims.len());
    let track_from = |rail: &[f64], data: &mut Data| {
        let bases: Vec<Vector3<f64>> = match &motion.rail {
            Some(r) => rail.iter().map(|&x| r.at(x)).collect(),
            None => vec![input.fixed_base_mm; n],
        };
        let relative: Vec<Vector3<f64>> = (0..n)
            .map(|i| motion.relative_base(&bases[i], t[i]))
            .collect();
        let track = best_moving_track(input.model, &input.poses, &relative, input.track, data);
        (bases, track)
    };
    let Some(rail) = &motion.rail else {
        let (bases, track) = track_from(&[], data);
        return track
            .map(|track| Round {
                rail_mm: Vec::new(),
                base_mm: bases,
                track,
            })
            .map_err(|failure| Break {
                failure,
                tried_mm: None,
                rail_speed: None,
                before_ik: false,
            });
    };
    let aims: &Aims = input.poses.aims;
    let pin = ProfileInput {
        model: input.model,
        aims,
        rail,
        motion,
        times_s: t,
        prefilter: input.prefilter,
        cell: input.poses.cell,
    };
    // Where an exact track breaks along a profile, the nodes around it are closed and the
    // profile searched again (at most REPAIRS times); the furthest break is reported.
    let strokes = input.poses.strokes;
    let mut nodes = Nodes::of(&pin, strokes);
    let mut furthest: Option<Failure> = None;
    for _ in 0..=REPAIRS {
        let p = match profile(&nodes, &pin, strokes) {
            Ok(p) => p,
            Err(b) if furthest.is_none() => return Err(profile_break(b, rail.length_mm())),
            Err(_) => break,
        };
        let mut closed = Vec::new();
        for rail_mm in [p.rail_mm, p.raw_mm] {
            let (base_mm, track) = track_from(&rail_mm, data);
            match track {
                Ok(track) => {
                    return Ok(Round {
                        rail_mm,
                        base_mm,
                        track,
                    });
                }
                Err(f) => {
                    if furthest.is_none_or(|g| f.pose > g.pose) {
                        furthest = Some(f);
                    }
                    closed.push((f.pose, rail_mm[f.pose]));
                }
            }
        }
        nodes.close_around(&closed);
    }
    Err(Break {
        failure: furthest.expect("a track was tried"),
        tried_mm: Some((0.0, rail.length_mm())),
        rail_speed: None,
        before_ik: false,
    })
}

/// The pass of one candidate: its track, where the base is at each pose and when, and the
/// gun's speed; or where it breaks.
pub fn moving_pass(input: &PassInput, nominal_s: &[f64]) -> Result<Painted, Break> {
    let mut data = Data::default();
    let mut t = nominal_s.to_vec();
    let speed_of_conveyor = input.motion.conveyor_mm_s.norm();
    let mut rounds = 0;
    loop {
        rounds += 1;
        let Round {
            rail_mm,
            base_mm,
            track,
        } = round(input, &t, &mut data)?;
        if let Some(along) = conveyor_along_rail(input.motion) {
            return follow_conveyor(input, along, rail_mm, track, &t);
        }
        let timing = timing_input(input, &track, &rail_mm);
        let timed = time_pass(&timing);
        if !input.motion.has_conveyor() {
            let motion = pass_motion(input, rail_mm, base_mm, &timed, rounds, 0.0);
            return Ok((track, motion, timed.speed));
        }
        // Each step at least as long as the timing needs, no pose earlier than before.
        let needed = &timed.speed.pose_times_s;
        let mut later = t.clone();
        for i in 1..t.len() {
            later[i] = t[i].max(later[i - 1] + (needed[i] - needed[i - 1]));
        }
        let gap = speed_of_conveyor * later.iter().zip(&t).map(|(a, b)| a - b).fold(0.0, f64::max);
        if gap < PART_AGREEMENT_MM || rounds == MAX_ROUNDS {
            let at_t = time_given(&timing, &t, timed.limit);
            let motion = pass_motion(input, rail_mm, base_mm, &at_t, rounds, gap);
            return Ok((track, motion, at_t.speed));
        }
        t = later;
    }
}

/// The conveyor's speed along the rail, mm/s, when it moves the part along the rail (and
/// there is a rail).
fn conveyor_along_rail(motion: &Motion) -> Option<f64> {
    let rail = motion.rail.as_ref()?;
    let (c, u) = (motion.conveyor_mm_s, rail.direction());
    let along = c.dot(&u);
    (motion.has_conveyor() && (c - u * along).norm() <= 1e-9 * c.norm()).then_some(along)
}

/// A rail along the conveyor: the track solved at the times `t` keeps the base where it is
/// relative to the part, `r_i - c t_i`, and only the rail's positions follow the times: the
/// timing runs on that relative motion (the conveyor's share is a constant speed), and the
/// rail is at `r_i - c t_i + c t'_i` at the times `t'` it gives. The joints do not change.
fn follow_conveyor(
    input: &PassInput,
    along_mm_s: f64,
    rail_mm: Vec<f64>,
    track: Track,
    t: &[f64],
) -> Result<Painted, Break> {
    let rail = input.motion.rail.as_ref().expect("a rail");
    let relative: Vec<f64> = rail_mm
        .iter()
        .zip(t)
        .map(|(r, t)| r - along_mm_s * t)
        .collect();
    let timed = time_pass(&TimingInput {
        conveyor_along_mm_s: along_mm_s,
        ..timing_input(input, &track, &relative)
    });
    let times = &timed.speed.pose_times_s;
    let moved: Vec<f64> = relative
        .iter()
        .zip(times)
        .map(|(r, t)| r + along_mm_s * t)
        .collect();
    if let Some(pose) = moved
        .iter()
        .position(|r| !(0.0..=rail.length_mm()).contains(r))
    {
        return Err(Break {
            failure: Failure {
                pose,
                reason: Reason::RailSpeed,
            },
            tried_mm: Some((0.0, rail.length_mm())),
            rail_speed: None,
            before_ik: false,
        });
    }
    let bases = moved.iter().map(|&r| rail.at(r)).collect();
    let motion = pass_motion(input, moved, bases, &timed, 1, 0.0);
    Ok((track, motion, timed.speed))
}

/// The timing's view of a round's track.
fn timing_input<'a>(input: &'a PassInput, track: &'a Track, rail_mm: &'a [f64]) -> TimingInput<'a> {
    TimingInput {
        conveyor_along_mm_s: 0.0,
        joints: &track.joints,
        rail_mm: input.motion.rail.as_ref().map(|_| rail_mm),
        step_mm: input.step_mm,
        strokes: input.poses.strokes,
        axes: input.axes,
        rail: input.motion.rail.as_ref(),
        programmed_mm_s: input.programmed_mm_s,
    }
}

/// The motion of a finished pass.
fn pass_motion(
    input: &PassInput,
    rail_mm: Vec<f64>,
    base_mm: Vec<Vector3<f64>>,
    timed: &Timed,
    rounds: usize,
    part_gap_mm: f64,
) -> PassMotion {
    let t_s = timed.speed.pose_times_s.clone();
    let c = input.motion.conveyor_mm_s;
    PassMotion {
        part_offset_mm: input
            .motion
            .has_conveyor()
            .then(|| t_s.iter().map(|&t| c * t).collect()),
        rail: input.motion.rail.as_ref().map(|r| RailFigures {
            travel_mm: rail_mm.windows(2).map(|w| (w[1] - w[0]).abs()).sum(),
            speed_mm_s: timed.rail_speed_mm_s.clone(),
            peak_speed_mm_s: timed.rail_peak_speed_mm_s,
            peak_accel_mm_s2: timed.rail_peak_accel_mm_s2,
            speed_limit_mm_s: r.speed_mm_s,
            accel_limit_mm_s2: r.accel_mm_s2,
            rail_mm,
        }),
        base_mm,
        t_s,
        rounds,
        part_gap_mm,
    }
}
