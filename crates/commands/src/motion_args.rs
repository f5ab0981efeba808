//! The options of painting on the move (`plan --moving`, `cover --moving`, `--conveyor`;
//! docs/moving.md), checked and turned into the planner's [`Motion`].

use anyhow::{Result, bail};
use basepos_planner::candidates::CandidateSet;
use basepos_planner::moving::{Motion, RailMotion};
use clap::Args;
use nalgebra::Vector3;

use crate::options::{numbers, typed};
use crate::segment::Segment;

/// Largest rail or conveyor speed, acceleration or conveyor component taken (1 km/s).
const ABSURD_RATE: f64 = 1e6;

/// What moves while the gun paints.
#[derive(Args, Clone, Debug, Default)]
pub struct MotionArgs {
    /// Paint on the move: the rail of `--candidates rail:...` carries the robot while the gun
    /// paints, one yaw for the whole pass (docs/moving.md).
    #[arg(long)]
    pub moving: bool,
    /// The rail's largest speed, mm/s (default: the robot file's `[axes] rail_speed_mm_s`).
    #[arg(
        long,
        value_name = "MM_S",
        requires = "moving",
        allow_negative_numbers = true
    )]
    pub rail_speed: Option<f64>,
    /// The rail's largest acceleration, mm/s^2 (default: the robot file's
    /// `[axes] rail_accel_mm_s2`).
    #[arg(
        long,
        value_name = "MM_S2",
        requires = "moving",
        allow_negative_numbers = true
    )]
    pub rail_accel: Option<f64>,
    /// The rail moves one way only during a pass (either way; the better is taken).
    #[arg(long, requires = "moving")]
    pub rail_monotone: bool,
    /// The part rides a conveyor at this velocity in the cell frame, mm/s: pose `i` is painted
    /// where the part has moved by `v t_i`. The base stands still, or moves with `--moving`.
    #[arg(long, value_name = "VX,VY,VZ", allow_hyphen_values = true)]
    pub conveyor: Option<String>,
}

/// A positive rate of `option`, checked.
fn rate(option: &str, v: f64) -> Result<f64> {
    if !(v.is_finite() && v > 0.0 && v < ABSURD_RATE) {
        bail!(
            "--{option} {}: must be a positive number below 1e6",
            typed(v)
        );
    }
    Ok(v)
}

impl MotionArgs {
    /// Whether anything moves: `--moving` or `--conveyor`.
    pub fn any(&self) -> bool {
        self.moving || self.conveyor.is_some()
    }

    /// The conveyor's velocity, mm/s (zero without `--conveyor`).
    fn conveyor_mm_s(&self) -> Result<Vector3<f64>> {
        let Some(text) = &self.conveyor else {
            return Ok(Vector3::zeros());
        };
        let v = Vector3::from(numbers::<3>(text, "conveyor")?);
        if v.amax() >= ABSURD_RATE {
            bail!("--conveyor {text}: a component beyond 1e6 mm/s");
        }
        Ok(v)
    }

    /// The motion of `seg` these options ask for; `None` when nothing moves.
    pub fn motion(&self, seg: &Segment) -> Result<Option<Motion>> {
        if !self.any() {
            return Ok(None);
        }
        let conveyor_mm_s = self.conveyor_mm_s()?;
        if !self.moving {
            return Ok(Some(Motion {
                rail: None,
                conveyor_mm_s,
            }));
        }
        let CandidateSet::Rail {
            from_mm,
            to_mm,
            step_mm,
        } = seg.settings.candidates
        else {
            bail!(
                "--moving drives a rail: give it as --candidates rail:X1,Y1,Z1,X2,Y2,Z2,STEP (the step is the grid the rail's profile is searched on)"
            );
        };
        let axes = seg.model.axes();
        let from_file = |v: Option<f64>, key: &str, option: &str| match v {
            Some(v) => Ok(v),
            None => bail!(
                "--moving: the robot file's [axes] gives no {key}: add it, or give --{option}"
            ),
        };
        let speed_mm_s = match self.rail_speed {
            Some(v) => rate("rail-speed", v)?,
            None => from_file(
                axes.and_then(|a| a.rail_speed_mm_s),
                "rail_speed_mm_s",
                "rail-speed",
            )?,
        };
        let accel_mm_s2 = match self.rail_accel {
            Some(v) => rate("rail-accel", v)?,
            None => from_file(
                axes.and_then(|a| a.rail_accel_mm_s2),
                "rail_accel_mm_s2",
                "rail-accel",
            )?,
        };
        Ok(Some(Motion {
            rail: Some(RailMotion {
                from_mm,
                to_mm,
                step_mm,
                speed_mm_s,
                accel_mm_s2,
                monotone: self.rail_monotone,
            }),
            conveyor_mm_s,
        }))
    }
}
