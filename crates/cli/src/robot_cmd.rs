//! `basepos robot fk|ik`: the kinematics of method section 3 from the command line.

use std::path::PathBuf;

use anyhow::{Context, Result};
use basepos_commands::robot::{RobotSource, import_urdf, load_robot};
use basepos_commands::robot_queries::{fk, ik, import_summary};
use clap::{Args, Subcommand};

use crate::{Format, Outcome, print};

/// Robot subcommands.
#[derive(Subcommand)]
pub enum RobotCommand {
    /// Flange and TCP pose for joint values q1..q6 (degrees).
    Fk {
        /// Six joint values in degrees.
        #[arg(
            num_args = 6,
            value_name = "Q",
            allow_negative_numbers = true,
            required = true
        )]
        joints: Vec<f64>,
        #[command(flatten)]
        common: RobotArgs,
    },
    /// Every IK branch for a TCP pose (or a flange pose with --flange): X Y Z (mm) YAW PITCH ROLL (deg).
    Ik {
        /// X Y Z YAW PITCH ROLL.
        #[arg(
            num_args = 6,
            value_name = "V",
            allow_negative_numbers = true,
            required = true
        )]
        pose: Vec<f64>,
        /// The pose is the flange's, not the TCP's.
        #[arg(long)]
        flange: bool,
        #[command(flatten)]
        common: RobotArgs,
    },
    /// Imports a URDF as a robot file (docs/urdf.md): DH rows, limits, axis speeds and link
    /// capsules, with where each came from in its comments.
    Import(ImportArgs),
}

/// `basepos robot import`'s options.
#[derive(Args)]
pub struct ImportArgs {
    /// The URDF (xacro must be expanded first).
    urdf: PathBuf,
    /// The robot file to write (TOML).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// A TOML overlay with what the URDF lacks or states wrongly (docs/urdf.md).
    #[arg(long, value_name = "FILE")]
    robot_overlay: Option<PathBuf>,
    /// The flange link (default: the end of the longest chain).
    #[arg(long, value_name = "LINK")]
    flange_link: Option<String>,
    /// A folder holding the packages its `package://` meshes name (repeatable).
    #[arg(long, value_name = "DIR")]
    urdf_packages: Vec<PathBuf>,
    /// Read no link meshes: the robot file gets no collision solids.
    #[arg(long)]
    no_robot_meshes: bool,
    /// Each link's meshes as the capsule that bounds them, without their convex hull.
    #[arg(long, conflicts_with = "no_robot_meshes")]
    robot_capsules: bool,
}

/// Options every robot subcommand takes.
#[derive(Args)]
pub struct RobotArgs {
    #[command(flatten)]
    pub robot: RobotSource,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
}

/// `basepos robot import`: the robot file, written atomically, and what was checked.
fn run_import(a: ImportArgs) -> Result<()> {
    let out = a.out.as_path();
    let source = RobotSource {
        robot: Some(a.urdf.clone()),
        robot_overlay: a.robot_overlay,
        flange_link: a.flange_link,
        urdf_packages: a.urdf_packages,
        no_robot_meshes: a.no_robot_meshes,
        robot_capsules: a.robot_capsules,
    };
    basepos_outfile::check_writable(out).context("--out")?;
    let imported = import_urdf(&source)?;
    basepos_outfile::write_bytes(out, imported.toml.as_bytes()).context("--out")?;
    say!("{}", import_summary(&imported, out));
    Ok(())
}

/// Six values of the command line (clap gives exactly six).
fn six(values: &[f64]) -> [f64; 6] {
    std::array::from_fn(|k| values[k])
}

/// Runs a robot subcommand.
pub fn run(cmd: RobotCommand) -> Result<Outcome> {
    match cmd {
        RobotCommand::Import(a) => run_import(a)?,
        RobotCommand::Fk { joints, common } => {
            let model = load_robot(&common.robot)?;
            print(&fk(&model, &six(&joints))?, common.format);
        }
        RobotCommand::Ik {
            pose,
            flange,
            common,
        } => {
            let model = load_robot(&common.robot)?;
            print(&ik(&model, &six(&pose), flange)?, common.format);
        }
    }
    Ok(Outcome::Done)
}
