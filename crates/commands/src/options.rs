//! The options that `plan`, `check` and `cover` share, as clap parses them from the command
//! line (or from Python's keywords): the path segment, the robot, the grid, the meshes and the
//! feasibility settings (method sections 2, 4-6). `crate::segment` checks and reads them.

use crate::robot::RobotSource;
use std::path::PathBuf;

use anyhow::{Result, bail};
use basepos_planner::plan::{DEFAULT_GUN_SPEED_MM_S, DEFAULT_STANDOFF_MM, SpeedSettings};
use basepos_planner::track::DEFAULT_MAX_JOINT_STEP_DEG;
use clap::{Args, ValueEnum};

use crate::Format;

/// `--speed` and `--run-up`: the programmed gun speed (the speed simulation and the RAPID
/// modules).
#[derive(Args)]
pub struct SpeedArg {
    /// Programmed gun speed, mm/s.
    #[arg(
        long = "speed",
        default_value_t = DEFAULT_GUN_SPEED_MM_S,
        value_name = "MM_S",
        allow_negative_numbers = true
    )]
    pub mm_s: f64,
    /// Run-up before and after each stroke, mm: the gun moves this far straight on with the
    /// gun off, to reach its speed before it paints (and in the RAPID module).
    #[arg(
        long = "run-up",
        default_value_t = 0.0,
        value_name = "MM",
        allow_negative_numbers = true
    )]
    pub run_up_mm: f64,
}

/// The fastest programmed gun speed taken, mm/s (painting runs at 200 to 1,500).
pub const MAX_SPEED_MM_S: f64 = 10_000.0;

/// A number as a user would have typed it, for messages: whole numbers without a fraction,
/// huge or tiny ones in exponent form (`1e308`, not 309 digits).
pub fn typed(v: f64) -> String {
    let a = v.abs();
    if a >= 1e15 || (a < 1e-4 && a > 0.0) {
        format!("{v:e}")
    } else if v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        format!("{v}")
    }
}

impl SpeedArg {
    /// The speed settings, checked: a positive speed up to [`MAX_SPEED_MM_S`], a run-up of 0
    /// to 10 m.
    pub fn settings(&self, base: SpeedSettings) -> Result<SpeedSettings> {
        if !(self.mm_s.is_finite() && self.mm_s > 0.0 && self.mm_s <= MAX_SPEED_MM_S) {
            bail!(
                "--speed {}: must be a positive number of mm/s, at most {MAX_SPEED_MM_S}",
                typed(self.mm_s)
            );
        }
        if !(self.run_up_mm.is_finite() && (0.0..=10_000.0).contains(&self.run_up_mm)) {
            bail!("--run-up {}: must be 0 to 10000 mm", typed(self.run_up_mm));
        }
        Ok(SpeedSettings {
            programmed_mm_s: self.mm_s,
            run_up_mm: self.run_up_mm,
            ..base
        })
    }
}

/// `--units`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum UnitsArg {
    /// Millimetres.
    Mm,
    /// Metres.
    M,
}

/// `--spray`.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum SprayArg {
    /// The path's x axis is the ellipse's long axis.
    Fixed,
    /// x and -x paint alike (a half turn about the gun axis changes nothing).
    Symmetric,
    /// A round spray: any roll about the gun axis.
    Round,
}

/// How the robot hangs on its carriage.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Mount {
    /// Standing, F1 axes as F0's.
    Upright,
    /// Hanging from the rail carriage: F1 turned 180 degrees about x.
    Inverted,
}

/// Options shared by `plan` and `check`.
#[derive(Args)]
pub struct SegmentArgs {
    /// Path segment: CSV with x,y,z and yaw,pitch,roll (degrees) or qw,qx,qy,qz or
    /// nx,ny,nz (optionally ax,ay,az), an optional stroke column (cell frame F0), or a PCL .pcd point
    /// cloud with normals (a target set); see docs/path-format.md.
    pub path: PathBuf,
    /// Length unit of the file's coordinates (default: mm for CSV, m for .pcd).
    #[arg(long, value_enum)]
    pub units: Option<UnitsArg>,
    /// How the spray depends on the gun's roll: `fixed` (the path's x axis is the ellipse's
    /// long axis), `symmetric` (x and -x alike), `round` (any roll).
    #[arg(long, value_enum, default_value = "fixed")]
    pub spray: SprayArg,
    /// Treat the poses as a target set: no order, no continuity, each reached on its own (the
    /// default for .pcd files).
    #[arg(long)]
    pub targets: bool,
    /// Gun standoff d_gun, mm.
    #[arg(
        long,
        default_value_t = DEFAULT_STANDOFF_MM,
        value_name = "MM",
        allow_negative_numbers = true
    )]
    pub standoff: f64,
    /// Cone grid K,L,Q (default 10,20,20).
    #[arg(long, value_name = "K,L,Q", allow_hyphen_values = true)]
    pub grid: Option<String>,
    /// Cone radii MIN,MAX, mm (default 600,3000).
    #[arg(long, value_name = "MIN,MAX", allow_hyphen_values = true)]
    pub radii: Option<String>,
    /// Where the robot may stand (docs/method.md section 14): `cone` (the paper's grid,
    /// `--grid`), `box:STEP_MM` (a lattice filling `--platform`),
    /// `rail:X1,Y1,Z1,X2,Y2,Z2,STEP_MM` (points along a straight rail), or a CSV file of
    /// `x,y,z[,yaw_deg]` rows.
    #[arg(
        long,
        value_name = "SET",
        default_value = "cone",
        allow_hyphen_values = true
    )]
    pub candidates: String,
    /// Base yaw about F0's z axis, degrees: `MIN,MAX,STEP` (every candidate at each), one
    /// angle, or `face` (each candidate's x axis toward the surface's centre). Default 0.
    #[arg(long, value_name = "MIN,MAX,STEP|DEG|face", allow_hyphen_values = true)]
    pub yaw: Option<String>,
    /// Platform motion range in F0, mm.
    #[arg(
        long,
        value_name = "XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX",
        allow_hyphen_values = true
    )]
    pub platform: Option<String>,
    /// Robot mount (default: the robot file's).
    #[arg(long, value_enum)]
    pub mount: Option<Mount>,
    /// Largest joint change between consecutive poses, degrees.
    #[arg(
        long,
        default_value_t = DEFAULT_MAX_JOINT_STEP_DEG,
        value_name = "DEG",
        allow_negative_numbers = true
    )]
    pub max_joint_step: f64,
    #[allow(missing_docs)] // clap shows a flattened group's own options, not this field.
    #[command(flatten)]
    pub robot: RobotSource,
    /// Reachability map file (default: the cached map of the robot, built on first use).
    #[arg(long, value_name = "FILE")]
    pub map: Option<PathBuf>,
    /// The part to paint: an STL (binary or ASCII) or OBJ mesh in F0 (repeatable). With any
    /// mesh, the robot's solids must keep --clearance from it (docs/collision.md).
    #[arg(long, value_name = "FILE")]
    pub part: Vec<PathBuf>,
    /// Anything else in the cell (floor, booth walls, rail, fixtures): STL or OBJ in F0
    /// (repeatable).
    #[arg(long, value_name = "FILE")]
    pub obstacle: Vec<PathBuf>,
    /// Length unit of the mesh files.
    #[arg(long, value_enum, default_value = "mm")]
    pub mesh_units: UnitsArg,
    /// Smallest distance every robot solid keeps from the part and the obstacles, mm.
    #[arg(
        long,
        default_value_t = 20.0,
        value_name = "MM",
        allow_negative_numbers = true
    )]
    pub clearance: f64,
    /// Check the robot's self-collision pairs even without a mesh.
    #[arg(long)]
    pub self_collision: bool,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    /// A step between consecutive poses of one stroke longer than this (mm) splits the stroke
    /// there, the gun off across the gap, said on standard error. Default: 4 times the path's
    /// median step within a stroke (docs/path-format.md).
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    pub max_gap: Option<f64>,
    /// Merge near-duplicate targets of a target set: keep one of each group within this many
    /// mm (and 10 degrees of normal), said on standard error (docs/method.md section 11).
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    pub target_spacing: Option<f64>,
    /// No progress bar (one appears on a terminal when a plan, check or cover runs past 2 s).
    #[arg(long)]
    pub quiet: bool,
    /// Also write a self-contained HTML report here: 3-D view, joint and speed plots,
    /// criteria and the text summary (docs/report.md; `-` for standard output).
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
}

/// Parses a count option (a whole number, 0 or more), naming what is wrong.
pub fn count(text: &str) -> Result<usize, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a whole number of 0 or more"))
}

/// Parses `N` comma-separated finite numbers of option `--option`, naming what is wrong.
pub fn numbers<const N: usize>(text: &str, option: &str) -> Result<[f64; N]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        bail!(
            "--{option} {text}: expected {N} comma-separated numbers, found {}",
            parts.len()
        );
    }
    let mut out = [0.0f64; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse()
            .map_err(|_| anyhow::anyhow!("--{option} {text}: `{p}` is not a number"))?;
        if !o.is_finite() {
            bail!("--{option} {text}: `{p}` is not a finite number");
        }
    }
    Ok(out)
}

#[cfg(test)]
mod typed_tests {
    use super::typed;

    #[test]
    fn numbers_read_as_typed() {
        assert_eq!(typed(1e308), "1e308");
        assert_eq!(typed(500.0), "500");
        assert_eq!(typed(-2.5), "-2.5");
        assert_eq!(typed(1e-7), "1e-7");
    }
}
