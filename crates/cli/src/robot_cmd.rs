//! `basepos robot fk|ik`: the kinematics of method section 3 from the command line.

use std::path::PathBuf;

use crate::output::{FkOut, IkOut, IkSolution, PoseOut, to_json};
use crate::{Format, Outcome};
use anyhow::{Context, Result, bail};
use basepos_commands::robot::{RobotSource, import_urdf, load_robot};
use basepos_kinematics::pose::{pose_from_xyz_ypr, quaternion_wxyz, ypr_of};
use basepos_kinematics::{Data, Joints, Pose, Solid};
use clap::{Args, Subcommand};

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

fn finite_values(values: &[f64], what: &str) -> Result<()> {
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        bail!("{what}: {v} is not a finite number");
    }
    Ok(())
}

fn pose_text(name: &str, p: &Pose) -> String {
    let t = p.translation.vector;
    let [y, pi, r] = ypr_of(&p.rotation).map(f64::to_degrees);
    let [qw, qx, qy, qz] = quaternion_wxyz(&p.rotation);
    format!(
        "{name:<7} position_mm {:.3} {:.3} {:.3}  ypr_deg {:.4} {:.4} {:.4}  quaternion_wxyz {:.6} {:.6} {:.6} {:.6}",
        t.x, t.y, t.z, y, pi, r, qw, qx, qy, qz
    )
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
    let (mm, rad) = imported.fk_check;
    let solids = imported.model.solids().map_or(&[][..], |s| &s.solids);
    let count = |keep: fn(&Solid) -> bool| solids.iter().filter(|s| keep(s)).count();
    say!(
        "wrote {}: {}, {} link solids ({} of them convex hulls, {} on side joints); its flange matches the URDF's within {mm:.1e} mm and {rad:.1e} rad at {} random configurations",
        out.display(),
        imported.model.name(),
        solids.len(),
        count(|s| !s.hull_mm.is_empty()),
        count(|s| !s.side.is_empty()),
        basepos_commands::robot::FK_CHECKS
    );
    Ok(())
}

/// Runs a robot subcommand.
pub fn run(cmd: RobotCommand) -> Result<Outcome> {
    match cmd {
        RobotCommand::Import(a) => run_import(a)?,
        RobotCommand::Fk { joints, common } => {
            finite_values(&joints, "joint values")?;
            let model = load_robot(&common.robot)?;
            let q = Joints::from_iterator(joints.iter().map(|d| d.to_radians()));
            let flange = model.flange(&q);
            let tcp = model.tcp(&q);
            match common.format {
                Format::Json | Format::Jsonl => say!(
                    "{}",
                    to_json(&FkOut {
                        flange: PoseOut::from(&flange),
                        tcp: PoseOut::from(&tcp),
                    })
                ),
                Format::Text => {
                    say!("{}", pose_text("flange", &flange));
                    say!("{}", pose_text("tcp", &tcp));
                }
            }
        }
        RobotCommand::Ik {
            pose,
            flange,
            common,
        } => {
            finite_values(&pose, "pose values")?;
            let model = load_robot(&common.robot)?;
            let target = pose_from_xyz_ypr(
                [pose[0], pose[1], pose[2]],
                [pose[3], pose[4], pose[5]].map(f64::to_radians),
            );
            let target = if flange {
                target
            } else {
                model.flange_target(&target)
            };
            let mut data = Data::default();
            let sols = model.ik_all(&target, &mut data);
            let solutions: Vec<IkSolution> = sols
                .as_slice()
                .iter()
                .map(|s| IkSolution {
                    joints_deg: std::array::from_fn(|j| s.joints[j].to_degrees()),
                    wrist_ok: model.wrist().ok(s.joints[4]),
                })
                .collect();
            match common.format {
                Format::Json | Format::Jsonl => say!("{}", to_json(&IkOut { solutions })),
                Format::Text => {
                    say!("{} solution(s) within the joint limits", solutions.len());
                    for s in &solutions {
                        let q: Vec<String> =
                            s.joints_deg.iter().map(|v| format!("{v:9.4}")).collect();
                        say!(
                            "  q_deg {}  wrist {}",
                            q.join(" "),
                            if s.wrist_ok {
                                "ok"
                            } else {
                                "too close to singular"
                            }
                        );
                    }
                }
            }
        }
    }
    Ok(Outcome::Done)
}
