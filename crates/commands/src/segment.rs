//! The options and files that `plan` and `check` share: the path segment, the robot, the grid
//! and the feasibility settings (method sections 2, 4-6).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use basepos_collision::{Cell, MeshFormat, MeshUnits, Object, Role, Scene, read_mesh};
use basepos_kinematics::Model;
use basepos_kinematics::pose::rotation_from_ypr;
use basepos_planner::pcd::{looks_like_pcd, read_pcd};
use basepos_planner::plan::{DEFAULT_GUN_SPEED_MM_S, DEFAULT_STANDOFF_MM, SpeedSettings};
use basepos_planner::progress::ProgressHook;
use basepos_planner::track::DEFAULT_MAX_JOINT_STEP_DEG;
use basepos_planner::{
    ConeGridSpec, Order, PathFile, PlanSettings, PlatformBox, Spray, SurfacePoint, TrackSettings,
    Units, read_path,
};
use clap::{Args, ValueEnum};
use nalgebra::Vector3;

use crate::robot::load_robot;
use crate::{Format, Notes};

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

impl SpeedArg {
    /// The speed settings, checked: a positive speed, a run-up of 0 to 10 m.
    pub fn settings(&self, base: SpeedSettings) -> Result<SpeedSettings> {
        if !(self.mm_s.is_finite() && self.mm_s > 0.0) {
            bail!("--speed {}: must be a positive number of mm/s", self.mm_s);
        }
        if !(self.run_up_mm.is_finite() && (0.0..=10_000.0).contains(&self.run_up_mm)) {
            bail!("--run-up {}: must be 0 to 10000 mm", self.run_up_mm);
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
    /// nx,ny,nz[,ax,ay,az], an optional stroke column (cell frame F0), or a PCL .pcd point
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
    /// Robot file (TOML); the bundled IRB 5500 when omitted.
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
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

/// Everything a segment command needs: robot, path points and planner settings.
pub struct Segment {
    /// The robot with the asked mount.
    pub model: Model,
    /// The path points.
    pub points: Vec<SurfacePoint>,
    /// Planner settings.
    pub settings: PlanSettings,
    /// Wall time of reading the meshes and building their BVHs, ms, when there are meshes.
    pub mesh_ms: Option<f64>,
    /// The text of a CSV path file (`None` for a point cloud).
    pub csv_text: Option<String>,
}

/// Most distinct candidates a grid may hold; each costs about [`CANDIDATE_BYTES`] while it
/// is planned (docs/limits.md).
pub const MAX_CANDIDATES: usize = 2_000_000;

/// Memory per candidate while a plan runs, bytes (its result and a share of the search).
pub const CANDIDATE_BYTES: usize = 256;

/// Largest mesh file read, bytes (a binary STL of the most triangles is 250 MB).
const MAX_MESH_FILE_BYTES: u64 = 1 << 30;

/// Largest standoff, cone radius or platform coordinate taken, mm (1 km).
const ABSURD_MM: f64 = 1e6;

/// `--grid` and `--radii`, checked: whole counts, at most [`MAX_CANDIDATES`] candidates.
fn grid_spec(a: &SegmentArgs) -> Result<ConeGridSpec> {
    let mut spec = ConeGridSpec::default();
    if let Some(grid) = &a.grid {
        let [k, l, q] = numbers::<3>(grid, "grid")?;
        if [k, l, q]
            .iter()
            .any(|v| v.fract() != 0.0 || *v < 0.0 || *v > 1000.0)
            || l < 1.0
            || k < 1.0
        {
            bail!("--grid {grid}: K and L must be whole numbers from 1 to 1000, Q from 0 to 1000");
        }
        (spec.k, spec.l, spec.q) = (k as usize, l as usize, q as usize);
    }
    if let Some(radii) = &a.radii {
        let [r_min, r_max] = numbers::<2>(radii, "radii")?;
        if r_min < 0.0 || r_max < r_min || r_max > ABSURD_MM {
            bail!("--radii {radii}: need 0 <= MIN <= MAX <= {ABSURD_MM} mm");
        }
        (spec.r_min_mm, spec.r_max_mm) = (r_min, r_max);
    }
    let n = spec.distinct();
    if n > MAX_CANDIDATES {
        bail!(
            "--grid {},{},{}: {n} distinct candidates would need about {:.1} GB; at most \
             {MAX_CANDIDATES} are planned (docs/limits.md)",
            spec.k,
            spec.l,
            spec.q,
            (n as f64) * CANDIDATE_BYTES as f64 / 1e9
        );
    }
    Ok(spec)
}

/// `--platform`, checked.
fn platform_box(a: &SegmentArgs) -> Result<Option<PlatformBox>> {
    let Some(text) = &a.platform else {
        return Ok(None);
    };
    let v = numbers::<6>(text, "platform")?;
    if v[0] > v[1] || v[2] > v[3] || v[4] > v[5] {
        bail!("--platform {text}: each minimum must not exceed its maximum");
    }
    if v.iter().any(|x| x.abs() > ABSURD_MM) {
        bail!("--platform {text}: a coordinate beyond +-{ABSURD_MM} mm (1 km): wrong unit?");
    }
    Ok(Some(PlatformBox {
        min_mm: Vector3::new(v[0], v[2], v[4]),
        max_mm: Vector3::new(v[1], v[3], v[5]),
    }))
}

/// The robot of `--robot` with the `--mount` asked.
fn robot_model(a: &SegmentArgs) -> Result<Model> {
    let model = load_robot(a.robot.as_deref())?;
    Ok(match a.mount {
        None => model,
        Some(m) => {
            let roll = if m == Mount::Inverted {
                std::f64::consts::PI
            } else {
                0.0
            };
            model.with_mount(rotation_from_ypr(0.0, 0.0, roll))
        }
    })
}

/// The spray checked against what a path file gives, and the file's notes said.
fn check_file(read: &SegmentFile, path: &Path, spray: Spray, notes: Notes) -> Result<()> {
    let file = &read.file;
    if !file.has_axis && spray == Spray::Fixed {
        bail!(
            "{}: the points give no ellipse axis (a normal only), so the spray's long axis is \
             unknown: use --spray round for a round spray, or --spray symmetric to take the cell's \
             x axis on the surface as the ellipse axis (docs/path-format.md)",
            path.display()
        );
    }
    if file.skipped > 0 {
        notes(&format!(
            "note: {}: {} invalid (NaN) points skipped",
            path.display(),
            file.skipped
        ));
    }
    if file.radians_suspected() {
        notes(&format!(
            "warning: {}: every angle lies within +-2 pi (largest {:.3}): radians? \
             The path file's angles are degrees (docs/path-format.md).",
            path.display(),
            file.largest_angle_deg.unwrap_or(0.0)
        ));
    }
    Ok(())
}

impl Segment {
    /// Another path file planned with this segment's robot and settings: the meshes and the
    /// options are not read again (a batch, `plan A.csv B.csv ...`).
    pub fn with_path(&self, a: &SegmentArgs, path: &Path, notes: Notes) -> Result<Segment> {
        let read = read_segment_file(path, a.units)?;
        check_file(&read, path, self.settings.track.spray, notes)?;
        let order = if a.targets || read.is_pcd {
            Order::Targets
        } else {
            Order::Path
        };
        let mut settings = self.settings.clone();
        settings.track.order = order;
        Ok(Segment {
            model: self.model.clone(),
            points: merged_targets(a, path, read.file.points, order, notes)?,
            settings,
            mesh_ms: None,
            csv_text: read.csv_text,
        })
    }
}

/// Reads and checks the options and files of a segment command: the path file `path`, the
/// robot and the meshes. Notes (skipped points, merged targets, mesh slivers) go to `notes`;
/// the plan's progress goes to `progress`.
pub fn load_segment(
    a: &SegmentArgs,
    path: &Path,
    notes: Notes,
    progress: ProgressHook,
) -> Result<Segment> {
    let read = read_segment_file(path, a.units)?;
    segment_of(a, read, path, notes, progress)
}

/// [`load_segment`] of a path already read (`name` is what the notes call it).
pub fn segment_of(
    a: &SegmentArgs,
    read: SegmentFile,
    name: &Path,
    notes: Notes,
    progress: ProgressHook,
) -> Result<Segment> {
    let grid = grid_spec(a)?;
    let platform = platform_box(a)?;
    let candidates = crate::candidates_arg::candidate_set(&a.candidates, platform.as_ref())?;
    let yaw = crate::candidates_arg::yaw_rule(a.yaw.as_deref())?;
    crate::candidates_arg::check_count(&candidates, &yaw, grid.distinct())?;
    if !(a.standoff.is_finite() && (0.0..=ABSURD_MM).contains(&a.standoff)) {
        bail!(
            "--standoff {}: must be a non-negative number of mm, at most {ABSURD_MM}",
            a.standoff
        );
    }
    if !(a.max_joint_step > 0.0 && a.max_joint_step <= 360.0) {
        bail!(
            "--max-joint-step {}: must be in (0, 360] degrees",
            a.max_joint_step
        );
    }
    let model = robot_model(a)?;
    let spray = match a.spray {
        SprayArg::Fixed => Spray::Fixed,
        SprayArg::Symmetric => Spray::Symmetric,
        SprayArg::Round => Spray::Round,
    };
    check_file(&read, name, spray, notes)?;
    let t_mesh = std::time::Instant::now();
    let cell = load_cell(a, &model, notes)?;
    let mesh_ms = (!(a.part.is_empty() && a.obstacle.is_empty()))
        .then(|| t_mesh.elapsed().as_secs_f64() * 1e3);
    let order = if a.targets || read.is_pcd {
        Order::Targets
    } else {
        Order::Path
    };
    let points = merged_targets(a, name, read.file.points, order, notes)?;
    let settings = PlanSettings {
        standoff_mm: a.standoff,
        grid,
        candidates,
        yaw,
        platform,
        cell,
        speed: Default::default(),
        progress,
        track: TrackSettings {
            max_joint_step_rad: a.max_joint_step.to_radians(),
            spray,
            order,
        },
    };
    Ok(Segment {
        model,
        points,
        settings,
        mesh_ms,
        csv_text: read.csv_text,
    })
}

/// `--target-spacing`: the targets kept after merging near-duplicates, said on standard error.
fn merged_targets(
    a: &SegmentArgs,
    path: &Path,
    points: Vec<SurfacePoint>,
    order: Order,
    notes: Notes,
) -> Result<Vec<SurfacePoint>> {
    let Some(mm) = a.target_spacing else {
        return Ok(points);
    };
    if !(mm.is_finite() && mm > 0.0 && mm <= ABSURD_MM) {
        bail!("--target-spacing {mm}: must be a positive number of mm");
    }
    if order == Order::Path {
        bail!(
            "--target-spacing merges the targets of a target set; a path's poses are its order (give --targets, or a .pcd)"
        );
    }
    let kept = basepos_planner::thin::merge_targets(&points, mm);
    notes(&format!(
        "note: --target-spacing {mm} mm: {} targets of {} merged to {} (each within {mm} mm and {} degrees of a kept one); pose numbers count the kept targets",
        points.len(),
        path.display(),
        kept.len(),
        basepos_planner::thin::MERGE_ANGLE_DEG
    ));
    Ok(kept.into_iter().map(|i| points[i]).collect())
}

/// Reads the `--part` and `--obstacle` meshes and sets up the collision check, when any mesh
/// or `--self-collision` is given.
fn load_cell(a: &SegmentArgs, model: &Model, notes: Notes) -> Result<Option<Arc<Cell>>> {
    if !(a.clearance.is_finite() && a.clearance >= 0.0) {
        bail!(
            "--clearance {}: must be a non-negative number of mm",
            a.clearance
        );
    }
    if a.part.is_empty() && a.obstacle.is_empty() && !a.self_collision {
        return Ok(None);
    }
    let units = match a.mesh_units {
        UnitsArg::Mm => MeshUnits::Millimetres,
        UnitsArg::M => MeshUnits::Metres,
    };
    let mut scene = Scene::default();
    let files = a.part.iter().map(|f| (f, Role::Part));
    for (file, role) in files.chain(a.obstacle.iter().map(|f| (f, Role::Obstacle))) {
        scene.objects.push(
            load_object(file, role, units, notes).with_context(|| file.display().to_string())?,
        );
    }
    let robot = a
        .robot
        .as_ref()
        .map_or("the bundled robot file".to_string(), |r| {
            r.display().to_string()
        });
    let cell = Cell::new(model, scene, a.clearance).with_context(|| robot)?;
    Ok(Some(Arc::new(cell)))
}

/// One mesh file as a cell object, named by the file's name.
fn load_object(file: &Path, role: Role, units: MeshUnits, notes: Notes) -> Result<Object> {
    let format = file
        .extension()
        .and_then(|e| e.to_str())
        .and_then(MeshFormat::from_extension)
        .ok_or_else(|| anyhow::anyhow!("unknown mesh format: name it .stl or .obj"))?;
    let size = std::fs::metadata(file)?.len();
    if size > MAX_MESH_FILE_BYTES {
        bail!(
            "{size} bytes is more than a mesh file may hold ({MAX_MESH_FILE_BYTES}; docs/limits.md)"
        );
    }
    let bytes = std::fs::read(file)?;
    let mesh = read_mesh(&bytes, format, units)?;
    if let Some((first, _)) = mesh.slivers.first() {
        notes(&format!(
            "note: {}: {} of {} triangles have zero area and are left out (first: triangle {first})",
            file.display(),
            mesh.slivers.len(),
            mesh.slivers.len() + mesh.triangles.len()
        ));
    }
    let name = file.file_name().map_or_else(
        || file.display().to_string(),
        |n| n.to_string_lossy().into(),
    );
    Ok(Object::new(name, role, mesh)?)
}

/// A segment file as read: its points and, for a CSV path, its text (the station files of
/// `cover` copy their rows from it).
#[derive(Clone)]
pub struct SegmentFile {
    /// The points, and what the file gave of them.
    pub file: PathFile,
    /// Whether it is a point cloud (a target set by default).
    pub is_pcd: bool,
    /// The text of a CSV path.
    pub csv_text: Option<String>,
}

/// Reads a path file: a PCD point cloud (by its `.pcd` name or its first line) or a CSV path,
/// in the asked unit or the format's default.
pub fn read_segment_file(path: &Path, units: Option<UnitsArg>) -> Result<SegmentFile> {
    let size = std::fs::metadata(path)
        .with_context(|| path.display().to_string())?
        .len();
    let limit = basepos_planner::path::MAX_PATH_FILE_BYTES;
    if size > limit {
        bail!(
            "{}: {size} bytes is more than a path file may hold ({limit}; docs/limits.md)",
            path.display()
        );
    }
    let bytes = std::fs::read(path).with_context(|| path.display().to_string())?;
    let named_pcd = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("pcd"));
    let is_pcd = named_pcd || looks_like_pcd(&bytes);
    let unit = |default| match units {
        None => default,
        Some(UnitsArg::Mm) => Units::Millimetres,
        Some(UnitsArg::M) => Units::Metres,
    };
    let (file, csv_text) = if is_pcd {
        (read_pcd(&bytes, unit(Units::Metres)), None)
    } else {
        let text = String::from_utf8(bytes)
            .map_err(|_| anyhow::anyhow!("{}: not UTF-8 text", path.display()))?;
        (read_path(&text, unit(Units::Millimetres)), Some(text))
    };
    Ok(SegmentFile {
        file: file.map_err(|e| path_error(path, &e))?,
        is_pcd,
        csv_text,
    })
}

/// `file:line: problem`, or `file: problem` for the file as a whole.
pub fn path_error(file: &Path, e: &basepos_planner::PathError) -> anyhow::Error {
    if e.line > 0 {
        anyhow::anyhow!("{}:{e}", file.display())
    } else {
        anyhow::anyhow!("{}: {e}", file.display())
    }
}
