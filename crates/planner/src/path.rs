//! The path file (method section 2, docs/path-format.md): surface points with frames, read
//! from CSV, and the point-and-normal forms that generators write.
//!
//! Orientation columns, one form per file, in any column order: `yaw,pitch,roll` (degrees,
//! `R = Rz Ry Rx`), `qw,qx,qy,qz`, or `nx,ny,nz` (the outward normal) with an optional ellipse
//! axis `ax,ay,az`. An optional integer `stroke` column groups consecutive poses into strokes.
//! `#` lines and blank lines are skipped; a UTF-8 BOM and CRLF line ends are accepted.

use basepos_kinematics::Pose;
use basepos_kinematics::pose::rotation_from_ypr;
use nalgebra::{Matrix3, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3};
use thiserror::Error;

/// Whether the poses are a path (in order, continuous within strokes) or a target set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Order {
    /// A path: one continuous joint track per stroke (method section 6).
    #[default]
    Path,
    /// A target set (a point cloud): no order and no continuity; each target is reached on its
    /// own by any admissible configuration.
    Targets,
}

/// A surface path point: frame F'_i in F0, z along the outward normal, x along the spray
/// ellipse's long axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// The frame in F0 (mm).
    pub frame: Pose,
    /// 1-based line of the file it came from (for a binary file, the 1-based point number).
    pub line: usize,
    /// The stroke it belongs to, numbered 0, 1, ... in path order (0 without strokes).
    pub stroke: usize,
}

/// What is wrong with a path file; `line` is 1-based (0 when the file as a whole is wrong).
#[derive(Debug, Error, PartialEq)]
#[error("{}{message}", if *line > 0 { format!("{line}: ") } else { String::new() })]
pub struct PathError {
    /// Line of the problem, 1-based; 0 for the whole file.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

pub(crate) fn err(line: usize, message: impl Into<String>) -> PathError {
    PathError {
        line,
        message: message.into(),
    }
}

/// Farther than this from the origin (mm) a coordinate is taken for a unit mistake.
pub const ABSURD_COORDINATE_MM: f64 = 1.0e6;
/// A path of several points spanning less than this (mm) is taken for metres given as mm.
pub const TINY_PATH_SPAN_MM: f64 = 10.0;
/// Largest allowed deviation of a quaternion's norm from 1.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

/// The length unit of a file's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Units {
    /// Millimetres (the default of CSV paths).
    Millimetres,
    /// Metres (the default of PCL's `.pcd`).
    Metres,
}

impl Units {
    /// Millimetres per unit.
    pub fn mm(self) -> f64 {
        match self {
            Units::Millimetres => 1.0,
            Units::Metres => 1000.0,
        }
    }
}

#[derive(Clone, Copy)]
enum Orientation {
    Ypr([usize; 3]),
    Quat([usize; 4]),
    Normal([usize; 3], Option<[usize; 3]>),
}

#[derive(Clone, Copy)]
struct Layout {
    position: [usize; 3],
    orientation: Orientation,
    stroke: Option<usize>,
}

const COLUMNS: [&str; 17] = [
    "x", "y", "z", "yaw", "pitch", "roll", "qw", "qx", "qy", "qz", "nx", "ny", "nz", "ax", "ay",
    "az", "stroke",
];

fn layout(header: &[&str], line: usize) -> Result<Layout, PathError> {
    let find = |name: &str| header.iter().position(|h| h.eq_ignore_ascii_case(name));
    for h in header {
        if !COLUMNS.iter().any(|k| h.eq_ignore_ascii_case(k)) {
            return Err(err(
                line,
                format!(
                    "unknown column `{h}` (expected x,y,z with yaw,pitch,roll or qw,qx,qy,qz or \
                     nx,ny,nz[,ax,ay,az], and an optional stroke)"
                ),
            ));
        }
    }
    for (i, h) in header.iter().enumerate() {
        if header[..i].iter().any(|g| g.eq_ignore_ascii_case(h)) {
            return Err(err(line, format!("column `{h}` appears twice")));
        }
    }
    let need = |names: [&str; 3]| -> Result<[usize; 3], PathError> {
        let v: Result<Vec<usize>, PathError> = names
            .iter()
            .map(|n| find(n).ok_or_else(|| err(line, format!("missing column `{n}`"))))
            .collect();
        Ok(v?.try_into().expect("three"))
    };
    let any = |names: &[&str]| names.iter().any(|n| find(n).is_some());
    let forms = [
        any(&["yaw", "pitch", "roll"]),
        any(&["qw", "qx", "qy", "qz"]),
        any(&["nx", "ny", "nz", "ax", "ay", "az"]),
    ];
    if forms.iter().filter(|f| **f).count() > 1 {
        return Err(err(
            line,
            "give one orientation form: yaw,pitch,roll or qw,qx,qy,qz or nx,ny,nz[,ax,ay,az]",
        ));
    }
    let position = need(["x", "y", "z"])?;
    let orientation = if forms[1] {
        let [w, x, y] = need(["qw", "qx", "qy"])?;
        let z = find("qz").ok_or_else(|| err(line, "missing column `qz`"))?;
        Orientation::Quat([w, x, y, z])
    } else if forms[2] {
        let normal = need(["nx", "ny", "nz"])?;
        let axis = any(&["ax", "ay", "az"])
            .then(|| need(["ax", "ay", "az"]))
            .transpose()?;
        Orientation::Normal(normal, axis)
    } else {
        Orientation::Ypr(need(["yaw", "pitch", "roll"])?)
    };
    Ok(Layout {
        position,
        orientation,
        stroke: find("stroke"),
    })
}

/// The frame of a surface point from its outward normal `n` and, if given, the ellipse axis
/// `a` (any length; its part along the normal is dropped). Without an axis, x is the cell's x
/// axis projected on the tangent plane (its y axis when the normal is within 26 degrees of x),
/// as the cone grid's e1 (method section 5).
pub fn frame_from_normal(
    n: &Vector3<f64>,
    a: Option<&Vector3<f64>>,
) -> Result<Rotation3<f64>, String> {
    let len = n.norm();
    // NaN fails every comparison: it lands here too.
    if len.is_nan() || len <= 1e-9 || !len.is_finite() {
        return Err(format!(
            "the normal ({}, {}, {}) has no direction",
            n.x, n.y, n.z
        ));
    }
    let z = n / len;
    let along = |v: &Vector3<f64>| v - z * v.dot(&z);
    let x = match a {
        Some(a) => {
            let t = along(a);
            let along = t.norm();
            if along.is_nan() || along <= 1e-6 * a.norm().max(1e-300) {
                return Err(format!(
                    "the ellipse axis ({}, {}, {}) is parallel to the normal",
                    a.x, a.y, a.z
                ));
            }
            t.normalize()
        }
        None if z.x.abs() < 0.9 => along(&Vector3::x()).normalize(),
        None => along(&Vector3::y()).normalize(),
    };
    let y = z.cross(&x);
    Ok(Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
        x, y, z,
    ])))
}

/// Reads pose rows (any column form) from CSV text, with no path-level checks; used for path
/// files and for `basepos map query`. Any error rejects the whole text.
pub fn parse_poses(text: &str) -> Result<Vec<SurfacePoint>, PathError> {
    parse_rows(text, Units::Millimetres).map(|f| f.points)
}

/// The rows of a CSV path, in `units`.
/// The lines of `text`, ended by `\n`, `\r\n` or a lone `\r` (as old spreadsheets write).
pub fn text_lines(text: &str) -> Vec<&str> {
    let bytes = text.as_bytes();
    let (mut lines, mut start, mut i) = (Vec::new(), 0, 0);
    while i < bytes.len() {
        match bytes[i] {
            b'\n' | b'\r' => {
                lines.push(&text[start..i]);
                i += if bytes[i] == b'\r' && bytes.get(i + 1) == Some(&b'\n') {
                    2
                } else {
                    1
                };
                start = i;
            }
            _ => i += 1,
        }
    }
    if start < bytes.len() {
        lines.push(&text[start..]);
    }
    lines
}

/// Most poses a path file or point cloud may hold (docs/limits.md): past it the plan's tracks
/// (6 joints per pose for every feasible base) outgrow the machine.
pub const MAX_POSES: usize = 200_000;

/// Largest path file read, bytes (a CSV row of 17 columns at full precision is under 400).
pub const MAX_PATH_FILE_BYTES: u64 = 256 << 20;

/// Largest |yaw|, |pitch| or |roll| taken, degrees.
const ABSURD_ANGLE_DEG: f64 = 1e4;

/// A row's numbers, each finite.
fn row_values(fields: &[&str], line: usize) -> Result<[f64; 17], PathError> {
    let mut values = [0.0f64; 17];
    for (k, f) in fields.iter().enumerate() {
        let v: f64 = f
            .parse()
            .map_err(|_| err(line, format!("`{f}` is not a number")))?;
        if !v.is_finite() {
            return Err(err(line, format!("`{f}` is not a finite number")));
        }
        values[k] = v;
    }
    Ok(values)
}

/// A row's rotation in its layout's form; raises `largest_angle` for the angle form.
fn row_rotation(
    orientation: &Orientation,
    values: &[f64; 17],
    line: usize,
    largest_angle: &mut Option<f64>,
) -> Result<Rotation3<f64>, PathError> {
    let pick = |idx: &[usize]| idx.iter().map(|&k| values[k]).collect::<Vec<f64>>();
    Ok(match orientation {
        Orientation::Ypr(idx) => {
            let v = pick(idx);
            let most = v[0].abs().max(v[1].abs()).max(v[2].abs());
            if most > ABSURD_ANGLE_DEG {
                return Err(err(
                    line,
                    format!("angle {most} degrees is beyond +-{ABSURD_ANGLE_DEG}: wrong unit?"),
                ));
            }
            *largest_angle = Some(largest_angle.map_or(most, |m| m.max(most)));
            rotation_from_ypr(v[0].to_radians(), v[1].to_radians(), v[2].to_radians())
        }
        Orientation::Quat(idx) => {
            let v = pick(idx);
            let q = Quaternion::new(v[0], v[1], v[2], v[3]);
            let n = q.norm();
            if (n - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
                return Err(err(line, format!("quaternion norm is {n:.6}, not 1")));
            }
            UnitQuaternion::from_quaternion(q).to_rotation_matrix()
        }
        Orientation::Normal(n_idx, a_idx) => {
            let n = Vector3::from_vec(pick(n_idx));
            let a = a_idx.map(|a| Vector3::from_vec(pick(&a)));
            frame_from_normal(&n, a.as_ref()).map_err(|m| err(line, m))?
        }
    })
}

/// Stroke ids met so far, each with its first line: each stroke's poses must be consecutive.
#[derive(Default)]
struct StrokeIds(Vec<(i64, usize)>);

impl StrokeIds {
    /// The stroke number (0, 1, ... in path order) of id `v` (the text `field`) on `line`.
    fn number(&mut self, v: f64, field: &str, line: usize) -> Result<usize, PathError> {
        if v.fract() != 0.0 || v.abs() > 1e15 {
            return Err(err(line, format!("stroke `{field}` is not a whole number")));
        }
        let id = v as i64;
        match self.0.last() {
            Some(&(last, _)) if last == id => {}
            _ => {
                if let Some(&(_, first)) = self.0.iter().find(|(s, _)| *s == id) {
                    return Err(err(
                        line,
                        format!(
                            "stroke {id} appears again after another stroke (it began on \
                             line {first}): the poses of one stroke must be consecutive"
                        ),
                    ));
                }
                self.0.push((id, line));
            }
        }
        Ok(self.0.len() - 1)
    }
}

/// A row's position in mm, within the absurd-coordinate bound.
fn row_position(
    idx: &[usize; 3],
    values: &[f64; 17],
    units: Units,
    line: usize,
) -> Result<Translation3<f64>, PathError> {
    let pos = idx.map(|k| values[k] * units.mm());
    if let Some(c) = pos.iter().find(|c| c.abs() > ABSURD_COORDINATE_MM) {
        return Err(err(
            line,
            format!(
                "coordinate {c} mm is more than {} km from the origin: wrong unit?",
                ABSURD_COORDINATE_MM / 1e6
            ),
        ));
    }
    Ok(Translation3::new(pos[0], pos[1], pos[2]))
}

/// The lines of a path file that hold a header or a row, trimmed, with their 1-based line
/// numbers: a UTF-8 BOM, blank lines and `#` comments are passed over.
pub(crate) fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    text_lines(text)
        .into_iter()
        .enumerate()
        .map(|(i, raw)| (i + 1, raw.trim()))
        .filter(|(_, c)| !c.is_empty() && !c.starts_with('#'))
}

fn parse_rows(text: &str, units: Units) -> Result<PathFile, PathError> {
    let mut largest_angle: Option<f64> = None;
    let mut found: Option<(Layout, usize)> = None;
    let mut points = Vec::new();
    let mut strokes = StrokeIds::default();
    for (line, content) in content_lines(text) {
        let fields: Vec<&str> = content.split(',').map(str::trim).collect();
        let Some((layout, width)) = &found else {
            found = Some((layout(&fields, line)?, fields.len()));
            continue;
        };
        if fields.len() != *width {
            return Err(err(
                line,
                format!(
                    "{} values, but the header has {width} columns",
                    fields.len()
                ),
            ));
        }
        let values = row_values(&fields, line)?;
        let rotation = row_rotation(&layout.orientation, &values, line, &mut largest_angle)?;
        let stroke = match layout.stroke {
            None => 0,
            Some(k) => strokes.number(values[k], fields[k], line)?,
        };
        let position = row_position(&layout.position, &values, units, line)?;
        if points.len() == MAX_POSES {
            return Err(err(
                line,
                format!("more than {MAX_POSES} poses: split the path (docs/limits.md)"),
            ));
        }
        points.push(SurfacePoint {
            frame: Pose::from_parts(position, rotation),
            line,
            stroke,
        });
    }
    let Some((layout, _)) = found else {
        return Err(err(0, "no header line"));
    };
    if points.is_empty() {
        return Err(err(0, "no path points after the header"));
    }
    Ok(PathFile {
        points,
        largest_angle_deg: largest_angle,
        has_axis: !matches!(layout.orientation, Orientation::Normal(_, None)),
        skipped: 0,
    })
}

/// The tightest median radius (mm) of a surface that a file's angles, read as radians, may
/// describe for the file to be suspected of radians (docs/path-format.md).
pub const RADIANS_PLAUSIBLE_RADIUS_MM: f64 = 300.0;

/// A path file as read: its points, and what a reader should know of it.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFile {
    /// The surface points in file order.
    pub points: Vec<SurfacePoint>,
    /// The largest |yaw|, |pitch| or |roll| in degrees, for files in the angle form.
    pub largest_angle_deg: Option<f64>,
    /// Whether the file gives the ellipse's long axis (every form but normals alone).
    pub has_axis: bool,
    /// Points skipped as invalid (a point cloud's NaN points).
    pub skipped: usize,
}

impl PathFile {
    /// Whether the angles look like radians: all within +-2 pi, not all zero, and, read as
    /// radians, the surface would still bend gently (its normal turning at a radius of at least
    /// [`RADIANS_PLAUSIBLE_RADIUS_MM`] between neighbouring points, on the median). A gently
    /// curved part written in degrees has small angles too, but as radians it would curl
    /// tighter than any painted surface.
    pub fn radians_suspected(&self) -> bool {
        let small = self
            .largest_angle_deg
            .is_some_and(|a| a > 0.0 && a <= std::f64::consts::TAU);
        small && self.radius_if_radians_mm() >= RADIANS_PLAUSIBLE_RADIUS_MM
    }

    /// The median radius at which the normal turns between neighbouring points of a stroke
    /// if the angles were radians: with angles this small, the turn scales by 180/pi.
    fn radius_if_radians_mm(&self) -> f64 {
        let mut radii: Vec<f64> = self
            .points
            .windows(2)
            .filter(|w| w[0].stroke == w[1].stroke)
            .filter_map(|w| {
                let (a, b) = (&w[0].frame, &w[1].frame);
                let d = (b.translation.vector - a.translation.vector).norm();
                let turn = (a.rotation * Vector3::z()).angle(&(b.rotation * Vector3::z()));
                (d > 0.0).then(|| d / (turn * 180.0 / std::f64::consts::PI))
            })
            .collect();
        if radii.is_empty() {
            return f64::INFINITY;
        }
        radii.sort_by(f64::total_cmp);
        radii[radii.len() / 2]
    }

    /// The number of strokes.
    pub fn strokes(&self) -> usize {
        self.points.last().map_or(0, |p| p.stroke + 1)
    }
}

/// Reads a path from CSV text (method section 2) in `units`, rejecting repeated consecutive
/// points and unit mistakes. Nothing half-read is returned: any error rejects the whole file.
pub fn read_path(text: &str, units: Units) -> Result<PathFile, PathError> {
    let file = parse_rows(text, units)?;
    check_path(&file.points)?;
    Ok(file)
}

/// Reads a path from CSV text in millimetres: the points of [`read_path`].
pub fn parse_path(text: &str) -> Result<Vec<SurfacePoint>, PathError> {
    read_path(text, Units::Millimetres).map(|f| f.points)
}

/// The path-level checks: no repeated consecutive point, no unit mistake.
fn check_path(points: &[SurfacePoint]) -> Result<(), PathError> {
    for w in points.windows(2) {
        if basepos_kinematics::pose::poses_match(&w[0].frame, &w[1].frame) {
            return Err(err(
                w[1].line,
                format!("repeats the point of line {}", w[0].line),
            ));
        }
    }
    if points.len() > 1 {
        let (mut lo, mut hi) = (
            points[0].frame.translation.vector,
            points[0].frame.translation.vector,
        );
        for p in points {
            lo = lo.inf(&p.frame.translation.vector);
            hi = hi.sup(&p.frame.translation.vector);
        }
        let span = (hi - lo).norm();
        if span < TINY_PATH_SPAN_MM {
            return Err(err(
                0,
                format!(
                    "the path spans only {span:.4} mm: coordinates must be millimetres, not \
                     metres (or give --units m)"
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_both_forms_and_skips_comments() {
        let ypr =
            "\u{feff}# comment\r\nx,y,z,yaw,pitch,roll\r\n\r\n0,0,0,0,0,0\r\n100,0,0,90,0,0\r\n";
        let p = parse_path(ypr).unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(p[1].line, 5);
        let quat = "qw,qx,qy,qz,x,y,z\n1,0,0,0,0,0,0\n0.7071068,0,0,0.7071068,100,0,0\n";
        let q = parse_path(quat).unwrap();
        assert!((q[1].frame.rotation.matrix() - p[1].frame.rotation.matrix()).amax() < 1e-6);
    }

    #[test]
    fn rejects_bad_input_with_line() {
        let cases = [
            ("x,y,z,yaw,pitch\n0,0,0,0,0\n", 1, "missing column `roll`"),
            ("x,y,z,yaw,pitch,roll,w\n", 1, "unknown column `w`"),
            ("x,y,z,yaw,pitch,roll\n0,0,0,0,0\n", 2, "5 values"),
            (
                "x,y,z,yaw,pitch,roll\n0,0,a,0,0,0\n",
                2,
                "`a` is not a number",
            ),
            (
                "x,y,z,yaw,pitch,roll\n0,0,NaN,0,0,0\n",
                2,
                "not a finite number",
            ),
            (
                "x,y,z,yaw,pitch,roll\n0,0,inf,0,0,0\n",
                2,
                "not a finite number",
            ),
            ("x,y,z,qw,qx,qy,qz\n0,0,0,2,0,0,0\n", 2, "quaternion norm"),
            ("x,y,z,yaw,pitch,roll\n", 0, "no path points"),
            ("", 0, "no header"),
            (
                "x,y,z,yaw,pitch,roll\n0,0,0,0,0,0\n0,0,0,0,0,0\n",
                3,
                "repeats the point of line 2",
            ),
            (
                "x,y,z,yaw,pitch,roll\n0,0,0,0,0,0\n1.2,0.5,0,0,0,0\n",
                0,
                "metres",
            ),
            ("x,y,z,yaw,pitch,roll\n0,0,5e9,0,0,0\n", 2, "wrong unit"),
        ];
        for (text, line, msg) in cases {
            let e = parse_path(text).unwrap_err();
            assert_eq!(e.line, line, "{text}: {e}");
            assert!(e.message.contains(msg), "{text}: {e}");
        }
    }

    #[test]
    fn reads_strokes_normals_and_metres() {
        let text = "x,y,z,nx,ny,nz,ax,ay,az,stroke\n0,0,0,0,0,2,1,0,0,7\n0.1,0,0,0,0,1,-1,0,0,7\n0.2,0,0,0,0,1,1,0,0,3\n";
        let f = read_path(text, Units::Metres).unwrap();
        assert_eq!(
            f.points.iter().map(|p| p.stroke).collect::<Vec<_>>(),
            [0, 0, 1]
        );
        assert_eq!(f.strokes(), 2);
        assert!(f.has_axis);
        assert!((f.points[1].frame.translation.vector.x - 100.0).abs() < 1e-12);
        let r = f.points[1].frame.rotation.matrix();
        assert!((r.column(2) - Vector3::z()).norm() < 1e-12);
        assert!((r.column(0) + Vector3::x()).norm() < 1e-12);
        let bare = read_path(
            "x,y,z,nx,ny,nz\n0,0,0,0,0,1\n100,0,0,0,1,0\n",
            Units::Millimetres,
        )
        .unwrap();
        assert!(!bare.has_axis);
        let cases = [
            (
                "x,y,z,nx,ny,nz,stroke\n0,0,0,0,0,1,1\n100,0,0,0,0,1,2\n200,0,0,0,0,1,1\n",
                4,
                "stroke 1 appears again",
            ),
            (
                "x,y,z,nx,ny,nz,stroke\n0,0,0,0,0,1,1.5\n",
                2,
                "not a whole number",
            ),
            ("x,y,z,nx,ny,nz\n0,0,0,0,0,0\n", 2, "no direction"),
            (
                "x,y,z,nx,ny,nz,ax,ay,az\n0,0,0,0,0,1,0,0,3\n",
                2,
                "parallel to the normal",
            ),
            (
                "x,y,z,nx,ny,nz,ax\n0,0,0,0,0,1,1\n",
                1,
                "missing column `ay`",
            ),
            (
                "x,y,z,nx,ny,nz,roll\n0,0,0,0,0,1,1\n",
                1,
                "one orientation form",
            ),
        ];
        for (text, line, msg) in cases {
            let e = read_path(text, Units::Millimetres).unwrap_err();
            assert_eq!(e.line, line, "{text}: {e}");
            assert!(e.message.contains(msg), "{text}: {e}");
        }
    }

    #[test]
    fn lone_cr_line_ends_read_as_lines_and_absurd_angles_are_refused() {
        let lf = "x,y,z,yaw,pitch,roll\n0,0,0,0,0,0\n100,0,0,0,0,0\n";
        let cr = lf.replace('\n', "\r");
        let crlf = lf.replace('\n', "\r\n");
        for text in [lf.to_string(), cr, crlf] {
            let p = read_path(&text, Units::Millimetres).unwrap();
            assert_eq!(p.points.len(), 2, "{text:?}");
            assert_eq!(p.points[1].line, 3);
        }
        let e = read_path(
            "x,y,z,yaw,pitch,roll\n0,0,0,1e308,0,0\n",
            Units::Millimetres,
        )
        .unwrap_err();
        assert!(e.to_string().contains("beyond"), "{e}");
        assert_eq!(text_lines("a\r\rb"), ["a", "", "b"]);
    }
}
