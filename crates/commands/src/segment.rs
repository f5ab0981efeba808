//! A segment command's inputs, checked and read from its options: the path segment, the robot
//! with its mount, the grid or candidate set, the meshes and the feasibility settings (method
//! sections 2, 4-6).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use anyhow::{Context, Result, bail};
use basepos_collision::{
    Cell, MAX_MESH_FILE_BYTES, MeshFormat, MeshUnits, Object, Role, Scene, read_mesh,
};
use basepos_kinematics::Robot;
use basepos_kinematics::pose::rotation_from_ypr;
use basepos_outfile::input::read_bounded;
use basepos_planner::pcd::{looks_like_pcd, read_pcd};
use basepos_planner::progress::ProgressHook;
use basepos_planner::stroke_gaps::{GAP_FACTOR, Gap, MaxGap, split_at_gaps};
use basepos_planner::{
    ConeGridSpec, Order, PathFile, PlanSettings, PlatformBox, Spray, SurfacePoint, TrackSettings,
    Units, read_path,
};
use nalgebra::Vector3;

use crate::Notes;
use crate::file_cache::{FileKey, Store, kept};
use crate::options::{Mount, SegmentArgs, SprayArg, UnitsArg, numbers, typed};
use crate::robot::load_robot;
/// Everything a segment command needs: robot, path points and planner settings.
pub struct Segment {
    /// The robot with the asked mount.
    pub model: Robot,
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
fn robot_model(a: &SegmentArgs) -> Result<Robot> {
    let model = load_robot(&a.robot)?;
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
    /// Whether its poses are a path, painted in the file's order (not a set of targets).
    pub fn is_path(&self) -> bool {
        self.settings.track.order == Order::Path
    }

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
        let points = path_points(a, path, read.file.points, order, notes)?;
        say_misfits(settings.cell.as_deref(), &points, path, notes);
        Ok(Segment {
            model: self.model.clone(),
            points,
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
            typed(a.standoff)
        );
    }
    if !(a.max_joint_step > 0.0 && a.max_joint_step <= 360.0) {
        bail!(
            "--max-joint-step {}: must be in (0, 360] degrees",
            typed(a.max_joint_step)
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
    let points = path_points(a, name, read.file.points, order, notes)?;
    say_misfits(cell.as_deref(), &points, name, notes);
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

/// The warnings of meshes that do not fit the path (see [`crate::fit`]).
fn say_misfits(cell: Option<&Cell>, points: &[SurfacePoint], path: &Path, notes: Notes) {
    let Some(cell) = cell else { return };
    let name = path.display().to_string();
    for w in crate::fit::misfit_warnings(&cell.scene().objects, points, &name) {
        notes(&w);
    }
}

/// The poses of a path file as planned: a path's strokes split at their gaps (`--max-gap`), a
/// target set's near-duplicates merged (`--target-spacing`).
fn path_points(
    a: &SegmentArgs,
    path: &Path,
    mut points: Vec<SurfacePoint>,
    order: Order,
    notes: Notes,
) -> Result<Vec<SurfacePoint>> {
    let max_gap = match a.max_gap {
        None => MaxGap::Auto,
        Some(mm) if mm.is_finite() && mm > 0.0 && mm <= ABSURD_MM => MaxGap::Mm(mm),
        Some(mm) => bail!(
            "--max-gap {}: must be a positive number of mm, at most {ABSURD_MM}",
            typed(mm)
        ),
    };
    if order == Order::Targets && a.max_gap.is_some() {
        bail!("--max-gap splits a path's strokes; a target set (--targets, a .pcd) has none");
    }
    if order == Order::Path {
        let gaps = split_at_gaps(&mut points, max_gap);
        say_gaps(path, &gaps, a.max_gap.is_some(), notes);
    }
    merged_targets(a, path, points, order, notes)
}

/// The most gaps named one by one; the rest are counted.
const GAPS_NAMED: usize = 5;

/// A warning for each stroke split at a gap (the first [`GAPS_NAMED`], then a count).
fn say_gaps(path: &Path, gaps: &[Gap], given: bool, notes: Notes) {
    for g in gaps.iter().take(GAPS_NAMED) {
        let why = if given {
            format!("beyond --max-gap {} mm", fmt_mm(g.max_gap_mm))
        } else {
            format!(
                "over {GAP_FACTOR} times the path's median step of {} mm; --max-gap MM sets the limit",
                fmt_mm(g.median_step_mm)
            )
        };
        notes(&format!(
            "warning: {}: stroke {} jumps {} mm between lines {} and {} ({why}): split there, the gun off across the gap",
            path.display(),
            g.stroke,
            fmt_mm(g.jump_mm),
            g.lines.0,
            g.lines.1
        ));
    }
    if gaps.len() > GAPS_NAMED {
        notes(&format!(
            "warning: {}: {} more strokes split at gaps",
            path.display(),
            gaps.len() - GAPS_NAMED
        ));
    }
}

/// A length in mm as a person reads it: whole mm, or one decimal below 10 mm.
fn fmt_mm(mm: f64) -> String {
    if mm.abs() < 10.0 {
        format!("{mm:.1}")
    } else {
        format!("{mm:.0}")
    }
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
        bail!(
            "--target-spacing {}: must be a positive number of mm",
            typed(mm)
        );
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
fn load_cell(a: &SegmentArgs, model: &Robot, notes: Notes) -> Result<Option<Arc<Cell>>> {
    if !(a.clearance.is_finite() && a.clearance >= 0.0) {
        bail!(
            "--clearance {}: must be a non-negative number of mm",
            typed(a.clearance)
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
        scene.objects.push(load_object(file, role, units, notes)?);
    }
    let robot = a
        .robot
        .robot
        .as_ref()
        .map_or("the bundled robot file".to_string(), |r| {
            r.display().to_string()
        });
    let cell = Cell::new(model, scene, a.clearance).with_context(|| robot)?;
    Ok(Some(Arc::new(cell)))
}

/// One mesh file as a cell object, named by the file's name (kept by the process once read).
fn load_object(file: &Path, role: Role, units: MeshUnits, notes: Notes) -> Result<Object> {
    type Key = (FileKey, Role, MeshUnits, PathBuf);
    static OBJECTS: Store<Key, Object> = Mutex::new(Vec::new());
    let key = FileKey::of(file).map(|k| (k, role, units, file.to_path_buf()));
    kept(&OBJECTS, key, || read_object(file, role, units, notes))
}

/// [`load_object`] from the file.
fn read_object(file: &Path, role: Role, units: MeshUnits, notes: Notes) -> Result<Object> {
    let format = file
        .extension()
        .and_then(|e| e.to_str())
        .and_then(MeshFormat::from_extension)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "{}: unknown mesh format: name it .stl or .obj",
                file.display()
            )
        })?;
    let bytes = read_bounded(file, MAX_MESH_FILE_BYTES, "mesh file")?;
    let mesh = read_mesh(&bytes, format, units).with_context(|| file.display().to_string())?;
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
    Object::new(name, role, mesh).with_context(|| file.display().to_string())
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
    let limit = basepos_planner::path::MAX_PATH_FILE_BYTES;
    let bytes = read_bounded(path, limit, "path file")?;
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
