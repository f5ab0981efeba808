//! The robot a command plans for: a robot file (TOML, docs/robot-file.md), a URDF imported on
//! the fly (docs/urdf.md), or the bundled IRB 5500.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
pub use basepos_kinematics::{Model, Robot};
use basepos_outfile::input::read_text_bounded;
use std::sync::Mutex;

use crate::file_cache::{FileKey, Store, kept};
pub use basepos_urdf::FK_CHECKS;
use basepos_urdf::Overlay;
use basepos_urdf::{ImportOptions, Imported};
use basepos_urdf::{MeshSearch, SolidShape};
use clap::Args;

/// `--robot FILE` with the options of a URDF robot.
#[derive(Args, Debug, Clone, Default)]
pub struct RobotSource {
    /// Robot file: TOML (docs/robot-file.md) or URDF (docs/urdf.md); the bundled IRB 5500 when
    /// omitted.
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// With a URDF robot: a TOML overlay with what the URDF lacks or states wrongly (limits,
    /// mimic joints, joint types, the tool; docs/urdf.md).
    #[arg(long, value_name = "FILE", requires = "robot")]
    pub robot_overlay: Option<PathBuf>,
    /// With a URDF robot: the flange link (default: the end of the longest chain).
    #[arg(long, value_name = "LINK", requires = "robot")]
    pub flange_link: Option<String>,
    /// With a URDF robot: a folder holding the packages its `package://NAME/...` meshes name
    /// (repeatable; the URDF's folder and its parents are searched first).
    #[arg(long, value_name = "DIR", requires = "robot")]
    pub urdf_packages: Vec<PathBuf>,
    /// With a URDF robot: read no link meshes (the robot then has no collision solids).
    #[arg(long, requires = "robot")]
    pub no_robot_meshes: bool,
    /// With a URDF robot: each link's meshes as the capsule that bounds them instead of their
    /// convex hull (faster, fatter).
    #[arg(long, requires = "robot", conflicts_with = "no_robot_meshes")]
    pub robot_capsules: bool,
}

impl RobotSource {
    /// The bundled robot, or the robot file at `path`.
    pub fn file(path: Option<PathBuf>) -> RobotSource {
        RobotSource {
            robot: path,
            ..RobotSource::default()
        }
    }

    /// The command-line words that give this robot to another run (a cover's station command).
    pub fn words(&self) -> Vec<String> {
        let mut words = Vec::new();
        if let Some(r) = &self.robot {
            words.push(format!("--robot={}", r.display()));
        }
        if let Some(o) = &self.robot_overlay {
            words.push(format!("--robot-overlay={}", o.display()));
        }
        if let Some(f) = &self.flange_link {
            words.push(format!("--flange-link={f}"));
        }
        for d in &self.urdf_packages {
            words.push(format!("--urdf-packages={}", d.display()));
        }
        if self.no_robot_meshes {
            words.push("--no-robot-meshes".into());
        }
        if self.robot_capsules {
            words.push("--robot-capsules".into());
        }
        words
    }
}

/// Largest robot file or overlay read, bytes (the bundled robot file with its hulls is under
/// 100 KB).
pub const MAX_ROBOT_FILE_BYTES: u64 = 16 << 20;

/// Largest URDF read, bytes (a URDF of 100,000 joints is about 25 MB).
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// Whether `path` names a URDF (by its extension) rather than a TOML robot file.
pub fn is_urdf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf") || e.eq_ignore_ascii_case("xacro"))
}

/// Imports the URDF at `source.robot` with its overlay and flange link.
pub fn import_urdf(source: &RobotSource) -> Result<Imported> {
    let path = source.robot.as_deref().context("no URDF given")?;
    let text = read_text_bounded(path, MAX_URDF_BYTES, "URDF")?;
    let overlay = match &source.robot_overlay {
        Some(o) => {
            let t = read_text_bounded(o, MAX_ROBOT_FILE_BYTES, "robot overlay")?;
            Overlay::from_toml(&t).with_context(|| format!("{}", o.display()))?
        }
        None => Overlay::default(),
    };
    let meshes = (!source.no_robot_meshes).then(|| MeshSearch {
        urdf_dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
        packages: source.urdf_packages.clone(),
        shape: if source.robot_capsules {
            SolidShape::Capsule
        } else {
            SolidShape::Hull
        },
    });
    let options = ImportOptions {
        overlay,
        flange_link: source.flange_link.clone(),
        source: path.display().to_string(),
        meshes,
    };
    basepos_urdf::import(&text, &options).with_context(|| format!("{}", path.display()))
}

/// Loads the robot: the bundled IRB 5500, a robot file (errors name the file and, when known,
/// the line) or a URDF.
pub fn load_robot(source: &RobotSource) -> Result<Robot> {
    let Some(p) = source.robot.as_deref() else {
        if source.robot_overlay.is_some() || source.flange_link.is_some() {
            bail!("--robot-overlay and --flange-link need a URDF --robot");
        }
        return Ok(Robot::irb5500());
    };
    if is_urdf(p) {
        return Ok(import_urdf(source)?.robot);
    }
    static ROBOTS: Store<FileKey, Robot> = Mutex::new(Vec::new());
    kept(&ROBOTS, FileKey::of(p), || robot_file(source, p))
}

/// The robot file at `p` (TOML), read and checked.
fn robot_file(source: &RobotSource, p: &Path) -> Result<Robot> {
    if source.robot_overlay.is_some() || source.flange_link.is_some() {
        bail!(
            "{}: --robot-overlay and --flange-link apply to a URDF robot, not a robot file",
            p.display()
        );
    }
    let text = read_text_bounded(p, MAX_ROBOT_FILE_BYTES, "robot file")?;
    if text
        .trim_start_matches('\u{feff}')
        .trim_start()
        .starts_with('<')
    {
        bail!(
            "{}: is XML, not a robot file (TOML): a URDF is read by its name, FILE.urdf (docs/urdf.md)",
            p.display()
        );
    }
    // `file:line: problem` when the line is known, `file: problem` otherwise.
    Robot::from_toml(&text).map_err(|e| match e.line() {
        Some(_) => anyhow::anyhow!("{}:{e}", p.display()),
        None => anyhow::anyhow!("{}: {e}", p.display()),
    })
}
