//! The path file (method section 2): surface points with frames, read from CSV.
//!
//! Columns `x,y,z,yaw,pitch,roll` (mm, degrees, `R = Rz Ry Rx`) or `x,y,z,qw,qx,qy,qz`, in any
//! order. `#` lines and blank lines are skipped; a UTF-8 BOM and CRLF line ends are accepted.

use basepos_kinematics::Pose;
use basepos_kinematics::pose::rotation_from_ypr;
use nalgebra::{Quaternion, Rotation3, Translation3, UnitQuaternion};
use thiserror::Error;

/// A surface path point: frame F'_i in F0, z along the outward normal, x along the spray
/// ellipse's long axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// The frame in F0 (mm).
    pub frame: Pose,
    /// 1-based line of the file it came from.
    pub line: usize,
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

fn err(line: usize, message: impl Into<String>) -> PathError {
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

enum Layout {
    Ypr([usize; 6]),
    Quat([usize; 7]),
}

fn layout(header: &[&str], line: usize) -> Result<Layout, PathError> {
    let find = |name: &str| header.iter().position(|h| h.eq_ignore_ascii_case(name));
    for h in header {
        if ![
            "x", "y", "z", "yaw", "pitch", "roll", "qw", "qx", "qy", "qz",
        ]
        .iter()
        .any(|k| h.eq_ignore_ascii_case(k))
        {
            return Err(err(
                line,
                format!(
                    "unknown column `{h}` (expected x,y,z,yaw,pitch,roll or x,y,z,qw,qx,qy,qz)"
                ),
            ));
        }
    }
    for (i, h) in header.iter().enumerate() {
        if header[..i].iter().any(|g| g.eq_ignore_ascii_case(h)) {
            return Err(err(line, format!("column `{h}` appears twice")));
        }
    }
    let need = |names: &[&str]| -> Result<Vec<usize>, PathError> {
        names
            .iter()
            .map(|n| find(n).ok_or_else(|| err(line, format!("missing column `{n}`"))))
            .collect()
    };
    let has_quat = ["qw", "qx", "qy", "qz"].iter().any(|n| find(n).is_some());
    let has_ypr = ["yaw", "pitch", "roll"].iter().any(|n| find(n).is_some());
    if has_quat && has_ypr {
        return Err(err(
            line,
            "give either yaw,pitch,roll or qw,qx,qy,qz, not both",
        ));
    }
    if has_quat {
        let v = need(&["x", "y", "z", "qw", "qx", "qy", "qz"])?;
        Ok(Layout::Quat(v.try_into().expect("seven")))
    } else {
        let v = need(&["x", "y", "z", "yaw", "pitch", "roll"])?;
        Ok(Layout::Ypr(v.try_into().expect("six")))
    }
}

/// Reads pose rows (either column form) from CSV text, with no path-level checks; used for
/// path files and for `basepos map query`. Any error rejects the whole text.
pub fn parse_poses(text: &str) -> Result<Vec<SurfacePoint>, PathError> {
    parse_rows(text).map(|(points, _)| points)
}

/// The rows of [`parse_poses`] and the largest |angle| in degrees (angle form only).
fn parse_rows(text: &str) -> Result<(Vec<SurfacePoint>, Option<f64>), PathError> {
    let mut largest_angle: Option<f64> = None;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut layout_found: Option<(Layout, usize)> = None;
    let mut points = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = content.split(',').map(str::trim).collect();
        let Some((layout, width)) = &layout_found else {
            layout_found = Some((layout(&fields, line)?, fields.len()));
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
        let mut values = [0.0f64; 7];
        for (k, f) in fields.iter().enumerate().take(7) {
            let v: f64 = f
                .parse()
                .map_err(|_| err(line, format!("`{f}` is not a number")))?;
            if !v.is_finite() {
                return Err(err(line, format!("`{f}` is not a finite number")));
            }
            values[k] = v;
        }
        let pick = |idx: &[usize]| idx.iter().map(|&k| values[k]).collect::<Vec<f64>>();
        let (pos, rotation) = match layout {
            Layout::Ypr(idx) => {
                let v = pick(idx);
                let most = v[3].abs().max(v[4].abs()).max(v[5].abs());
                largest_angle = Some(largest_angle.map_or(most, |m| m.max(most)));
                let r = rotation_from_ypr(v[3].to_radians(), v[4].to_radians(), v[5].to_radians());
                ([v[0], v[1], v[2]], r)
            }
            Layout::Quat(idx) => {
                let v = pick(idx);
                let q = Quaternion::new(v[3], v[4], v[5], v[6]);
                let n = q.norm();
                if (n - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
                    return Err(err(line, format!("quaternion norm is {n:.6}, not 1")));
                }
                let r: Rotation3<f64> = UnitQuaternion::from_quaternion(q).to_rotation_matrix();
                ([v[0], v[1], v[2]], r)
            }
        };
        if let Some(c) = pos.iter().find(|c| c.abs() > ABSURD_COORDINATE_MM) {
            return Err(err(
                line,
                format!(
                    "coordinate {c} mm is more than {} km from the origin: wrong unit?",
                    ABSURD_COORDINATE_MM / 1e6
                ),
            ));
        }
        let frame = Pose::from_parts(Translation3::new(pos[0], pos[1], pos[2]), rotation);
        points.push(SurfacePoint { frame, line });
    }
    if layout_found.is_none() {
        return Err(err(0, "no header line"));
    }
    if points.is_empty() {
        return Err(err(0, "no path points after the header"));
    }
    Ok((points, largest_angle))
}

/// A path file as read: its points, and what a reader should be warned of.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFile {
    /// The surface points in path order.
    pub points: Vec<SurfacePoint>,
    /// The largest |yaw|, |pitch| or |roll| in degrees, for files in the angle form.
    pub largest_angle_deg: Option<f64>,
}

impl PathFile {
    /// Whether the angles look like radians: all within +-2 pi and not all zero.
    pub fn radians_suspected(&self) -> bool {
        self.largest_angle_deg
            .is_some_and(|a| a > 0.0 && a <= std::f64::consts::TAU)
    }
}

/// Reads a path from CSV text (method section 2) as [`parse_path`] does, with the figures a
/// reader should be warned of.
pub fn read_path(text: &str) -> Result<PathFile, PathError> {
    let (points, largest_angle_deg) = parse_rows(text)?;
    check_path(&points)?;
    Ok(PathFile {
        points,
        largest_angle_deg,
    })
}

/// Reads a path from CSV text (method section 2), rejecting repeated consecutive points and unit
/// mistakes. Nothing half-read is returned: any error rejects the whole file.
pub fn parse_path(text: &str) -> Result<Vec<SurfacePoint>, PathError> {
    read_path(text).map(|f| f.points)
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
                    "the path spans only {span:.4} mm: coordinates must be millimetres, not metres"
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
}
