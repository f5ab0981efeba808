//! The robot file (TOML): schema, validation and conversion to a [`Model`].
//!
//! The format is documented in `docs/robot-file.md`. Every problem is reported with the key it
//! concerns; parse errors carry the line and column from the TOML reader.

use nalgebra::{Translation3, Vector3};
use serde::Deserialize;
use thiserror::Error;

mod solids;
pub use solids::MAX_HULL_POINTS;

use crate::links::MAX_LINK_MM;
use crate::links::{DhRow, JointRange, WristRule};
use crate::model::Model;
use crate::pose::{Pose, rotation_from_ypr};
use crate::robot::Robot;
use crate::robot::{AxisLimits, ToolLoad};
use crate::topology::SixthRow;

/// The bundled IRB 5500 robot file, the default when no `--robot` is given.
pub const IRB5500_TOML: &str = include_str!("../../../../data/robots/irb5500.toml");

/// What is wrong with a robot file.
#[derive(Debug, Error)]
pub enum RobotFileError {
    /// The text is not valid TOML or does not match the schema.
    #[error("{}{message}", line.map_or(String::new(), |l| format!("{l}: ")))]
    Syntax {
        /// 1-based line of the problem, when known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A value is present but unusable.
    #[error("key `{key}`: {problem}")]
    Invalid {
        /// The offending key, dotted.
        key: String,
        /// What is wrong with it.
        problem: String,
    },
}

impl RobotFileError {
    /// The 1-based line the problem is on, when known.
    pub fn line(&self) -> Option<usize> {
        match self {
            RobotFileError::Syntax { line, .. } => *line,
            RobotFileError::Invalid { .. } => None,
        }
    }
}

fn invalid(key: impl Into<String>, problem: impl Into<String>) -> RobotFileError {
    RobotFileError::Invalid {
        key: key.into(),
        problem: problem.into(),
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    name: String,
    dh: Vec<DhEntry>,
    flange: Transform,
    tool: Option<ToolEntry>,
    limits: Limits,
    wrist: Wrist,
    mount: Option<Mount>,
    axes: Option<Axes>,
    collision: Option<solids::Collision>,
    ik: Option<String>,
    #[serde(default)]
    solid: Vec<solids::SolidEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Axes {
    speed_deg_s: [f64; 6],
    accel_deg_s2: [f64; 6],
    source: String,
    rail_speed_mm_s: Option<f64>,
    rail_accel_mm_s2: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DhEntry {
    row: String,
    alpha_deg: f64,
    a_mm: f64,
    d_mm: f64,
    offset_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Transform {
    translation_mm: [f64; 3],
    ypr_deg: [f64; 3],
}

/// `[tool]`: the TCP, and the load that a robot program declares.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ToolEntry {
    translation_mm: [f64; 3],
    ypr_deg: [f64; 3],
    load_kg: Option<f64>,
    cog_mm: Option<[f64; 3]>,
}

impl ToolEntry {
    fn transform(&self) -> Transform {
        Transform {
            translation_mm: self.translation_mm,
            ypr_deg: self.ypr_deg,
        }
    }

    /// The declared load; a centre of gravity needs a mass.
    fn load(&self) -> Result<Option<ToolLoad>, RobotFileError> {
        match (self.load_kg, self.cog_mm) {
            (None, None) => Ok(None),
            (None, Some(_)) => Err(invalid("tool.cog_mm", "given without tool.load_kg")),
            (Some(kg), cog) => ToolLoad::new(kg, cog.unwrap_or_default())
                .map(Some)
                .map_err(|p| invalid("tool.load_kg", p.to_string())),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Limits {
    q1: [f64; 2],
    q2: [f64; 2],
    q3: [f64; 2],
    q4: [f64; 2],
    q5: [f64; 2],
    q6: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Wrist {
    singular_q5_deg: Vec<f64>,
    margin_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Mount {
    ypr_deg: [f64; 3],
}

const ROW_NAMES: [&str; 5] = ["1", "2", "3", "4", "5"];

/// Largest joint-limit magnitude and span accepted, degrees (ten turns).
pub const MAX_LIMIT_SPAN_DEG: f64 = 3600.0;

fn finite(key: &str, values: &[f64]) -> Result<(), RobotFileError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(invalid(key, format!("{v} is not a finite number"))),
        None => Ok(()),
    }
}

fn transform(key: &str, t: &Transform) -> Result<Pose, RobotFileError> {
    finite(&format!("{key}.translation_mm"), &t.translation_mm)?;
    finite(&format!("{key}.ypr_deg"), &t.ypr_deg)?;
    if let Some(v) = t.translation_mm.iter().find(|v| v.abs() > MAX_LINK_MM) {
        return Err(invalid(
            format!("{key}.translation_mm"),
            format!("{v:e} mm is beyond +-{MAX_LINK_MM} mm (100 m)"),
        ));
    }
    let [x, y, z] = t.translation_mm;
    let [yaw, pitch, roll] = t.ypr_deg.map(f64::to_radians);
    Ok(Pose::from_parts(
        Translation3::new(x, y, z),
        rotation_from_ypr(yaw, pitch, roll),
    ))
}

impl Robot {
    /// The bundled ABB IRB 5500.
    pub fn irb5500() -> Robot {
        Robot::from_toml(IRB5500_TOML).expect("the bundled robot file is valid")
    }

    /// Reads and validates a robot file's text.
    pub fn from_toml(text: &str) -> Result<Robot, RobotFileError> {
        let file: RobotFile = toml::from_str(text).map_err(|e| syntax_error(text, &e))?;
        let rows = dh_rows(&file)?;
        let flange = transform("flange", &file.flange)?;
        let tool = match &file.tool {
            Some(t) => transform("tool", &t.transform())?,
            None => Pose::from_parts(
                Translation3::from(Vector3::new(0.0, 0.0, 250.0)),
                Default::default(),
            ),
        };
        let limits = joint_limits(&file.limits)?;
        let wrist = wrist_rule(&file.wrist)?;
        let mount = match &file.mount {
            Some(m) => {
                finite("mount.ypr_deg", &m.ypr_deg)?;
                let [y, p, r] = m.ypr_deg.map(f64::to_radians);
                rotation_from_ypr(y, p, r)
            }
            None => Default::default(),
        };
        let axes = file.axes.as_ref().map(axis_limits).transpose()?;
        let solids = solids::solids(&file)?;
        let tool_load = file
            .tool
            .as_ref()
            .map(ToolEntry::load)
            .transpose()?
            .flatten();
        let numeric = match file.ik.as_deref() {
            None | Some("auto") => false,
            Some("numeric") => true,
            Some(other) => {
                return Err(invalid(
                    "ik",
                    format!(
                        "\"{other}\" is not \"auto\" (a closed form where the chain fits one) or \"numeric\""
                    ),
                ));
            }
        };
        let model = Model::assemble(
            file.name,
            rows,
            flange,
            limits,
            (wrist, numeric),
            tool,
            mount,
        )
        .map_err(|p| invalid("dh", p))?;
        Ok(Robot::new(model)
            .with_axes(axes)
            .with_solids(solids)
            .with_tool_load(tool_load))
    }
}

/// A TOML syntax error with its line and the line's text.
fn syntax_error(text: &str, e: &toml::de::Error) -> RobotFileError {
    let line = e
        .span()
        .map(|sp| text[..sp.start.min(text.len())].matches('\n').count() + 1);
    let mut message = e.message().trim().replace('\n', " ");
    if let Some(src) = line
        .and_then(|l| text.lines().nth(l - 1))
        .map(str::trim)
        .filter(|t| !t.is_empty())
    {
        message.push_str(&format!(" (in `{src}`)"));
    }
    RobotFileError::Syntax { line, message }
}

/// The six DH rows, in order and finite, with lengths within [`MAX_LINK_MM`], and what the
/// sixth row is (its name: "5b" for a coupled wrist, "6" for a spherical one).
fn dh_rows(file: &RobotFile) -> Result<([DhRow; 6], SixthRow), RobotFileError> {
    if file.dh.len() != 6 {
        return Err(invalid(
            "dh",
            format!(
                "needs the 6 rows 1, 2, 3, 4, 5 and 5b (a coupled wrist) or 6 (a spherical \
                 wrist) in order; found {}",
                file.dh.len()
            ),
        ));
    }
    let sixth = match file.dh[5].row.as_str() {
        "5b" => SixthRow::CoupledRow5b,
        "6" => SixthRow::Axis6,
        other => {
            return Err(invalid(
                "dh[5].row",
                format!(
                    "expected row \"5b\" (a coupled wrist) or \"6\" (a spherical wrist), found \"{other}\""
                ),
            ));
        }
    };
    let mut dh = [DhRow {
        alpha: 0.0,
        a_mm: 0.0,
        d_mm: 0.0,
        offset: 0.0,
    }; 6];
    for (i, entry) in file.dh.iter().enumerate() {
        let key = format!("dh[{i}]");
        let name = ROW_NAMES.get(i).copied().unwrap_or(entry.row.as_str());
        if entry.row != name {
            return Err(invalid(
                format!("{key}.row"),
                format!("expected row \"{name}\", found \"{}\"", entry.row),
            ));
        }
        finite(
            &key,
            &[entry.alpha_deg, entry.a_mm, entry.d_mm, entry.offset_deg],
        )?;
        for (field, v) in [("a_mm", entry.a_mm), ("d_mm", entry.d_mm)] {
            if v.abs() > MAX_LINK_MM {
                return Err(invalid(
                    format!("{key}.{field}"),
                    format!("{v:e} mm is beyond +-{MAX_LINK_MM} mm (100 m)"),
                ));
            }
        }
        dh[i] = DhRow {
            alpha: entry.alpha_deg.to_radians(),
            a_mm: entry.a_mm,
            d_mm: entry.d_mm,
            offset: entry.offset_deg.to_radians(),
        };
    }
    Ok((dh, sixth))
}

/// The joint limits, each finite, ordered and within the supported span.
fn joint_limits(l: &Limits) -> Result<[JointRange; 6], RobotFileError> {
    let mut limits = [JointRange { min: 0.0, max: 0.0 }; 6];
    for (j, pair) in [l.q1, l.q2, l.q3, l.q4, l.q5, l.q6].iter().enumerate() {
        let key = format!("limits.q{}", j + 1);
        finite(&key, pair)?;
        if pair[0] > pair[1] {
            return Err(invalid(
                key,
                format!("min {} is greater than max {}", pair[0], pair[1]),
            ));
        }
        if pair[0].abs().max(pair[1].abs()) > MAX_LIMIT_SPAN_DEG {
            return Err(invalid(
                key,
                format!("limits beyond +-{MAX_LIMIT_SPAN_DEG} degrees are not supported"),
            ));
        }
        limits[j] = JointRange {
            min: pair[0].to_radians(),
            max: pair[1].to_radians(),
        };
    }
    Ok(limits)
}

/// The wrist rule: singular q5 values and the margin.
fn wrist_rule(w: &Wrist) -> Result<WristRule, RobotFileError> {
    finite("wrist.singular_q5_deg", &w.singular_q5_deg)?;
    finite("wrist.margin_deg", &[w.margin_deg])?;
    if w.singular_q5_deg.is_empty() {
        return Err(invalid("wrist.singular_q5_deg", "lists no singular value"));
    }
    if !(0.0..90.0).contains(&w.margin_deg) {
        return Err(invalid(
            "wrist.margin_deg",
            format!("{} is outside [0, 90)", w.margin_deg),
        ));
    }
    Ok(WristRule {
        singular_q5: w.singular_q5_deg.iter().map(|v| v.to_radians()).collect(),
        margin: w.margin_deg.to_radians(),
    })
}

/// The axes' speed and acceleration limits, each in (0, 1e6).
fn axis_limits(a: &Axes) -> Result<AxisLimits, RobotFileError> {
    for (key, v) in [
        ("axes.speed_deg_s", &a.speed_deg_s),
        ("axes.accel_deg_s2", &a.accel_deg_s2),
    ] {
        finite(key, v)?;
        if let Some(x) = v.iter().find(|x| !(**x > 0.0 && **x < 1e6)) {
            return Err(invalid(key, format!("{x} is not in (0, 1e6)")));
        }
    }
    for (key, v) in [
        ("axes.rail_speed_mm_s", a.rail_speed_mm_s),
        ("axes.rail_accel_mm_s2", a.rail_accel_mm_s2),
    ] {
        if let Some(x) = v.filter(|x| !(*x > 0.0 && *x < 1e6)) {
            return Err(invalid(key, format!("{x} is not in (0, 1e6)")));
        }
    }
    Ok(AxisLimits {
        speed_rad_s: a.speed_deg_s.map(f64::to_radians),
        accel_rad_s2: a.accel_deg_s2.map(f64::to_radians),
        source: a.source.clone(),
        rail_speed_mm_s: a.rail_speed_mm_s,
        rail_accel_mm_s2: a.rail_accel_mm_s2,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::Topology;

    fn broken(from: &str, to: &str) -> String {
        assert!(IRB5500_TOML.contains(from), "{from}");
        let text = IRB5500_TOML.replacen(from, to, 1);
        Robot::from_toml(&text).unwrap_err().to_string()
    }

    #[test]
    fn bundled_file_loads() {
        let m = Robot::irb5500();
        assert_eq!(m.name(), "ABB IRB 5500 (coupled wrist)");
        assert!((m.limits()[1].max.to_degrees() - 150.0).abs() < 1e-12);
    }

    #[test]
    fn errors_name_the_key() {
        assert!(broken("q2 = [-65.0, 150.0]", "q2 = [150.0, -65.0]").contains("limits.q2"));
        assert!(broken("q6 = [-720.0, 720.0]", "q6 = [-1e300, 1e300]").contains("not supported"));
        assert!(broken("d_mm = 436.0", "d_mm = nan").contains("dh[0]"));
        assert!(broken("margin_deg = 10.0", "margin_deg = 10.0\nbogus = 1").contains("bogus"));
        assert!(broken("row = \"5b\"", "row = \"7\"").contains("dh[5].row"));
        // The IRB 5500's rows are no spherical wrist: as row "6" they make a general chain.
        let text = IRB5500_TOML.replacen("row = \"5b\"", "row = \"6\"", 1);
        let general = Robot::from_toml(&text).unwrap();
        assert_eq!(general.topology(), Topology::General(SixthRow::Axis6));
        assert!(
            general
                .general_because()
                .unwrap()
                .contains("axes 4, 5 and 6 meet")
        );
        let ik = broken("name = ", "ik = \"fast\"\nname = ");
        assert!(
            ik.contains("key `ik`") && ik.contains("\"numeric\""),
            "{ik}"
        );
        assert!(broken("d_mm = 436.0\n", "").contains("d_mm"));
        assert!(broken("q6 = [-720.0, 720.0]", "q6 = [-720.0]").contains("q6"));
        assert!(broken("frame = \"flange\"", "frame = \"6\"").contains("solid[7].frame"));
        assert!(broken("radius_mm = 45.0", "radius_mm = -1.0").contains("radius_mm"));
        assert!(
            broken("[\"gun\", \"lower_arm\"]", "[\"gun\", \"arm\"]")
                .contains("collision.self_pairs[0]")
        );
        let wrong_type = broken("a_mm = 1300.0", "a_mm = \"long\"");
        assert!(
            wrong_type.starts_with("28: ") && wrong_type.contains("a_mm"),
            "{wrong_type}"
        );
    }

    #[test]
    fn side_joints_are_read_and_checked() {
        let capsule = "b_mm = [0.0, 0.0, -60.0]\nradius_mm = 110.0";
        let with =
            |side: &str| IRB5500_TOML.replacen(capsule, &format!("{capsule}\nside = [{side}]"), 1);
        let joint = "{ translation_mm = [10.0, 0.0, 5.0], ypr_deg = [0.0, 90.0, 0.0], axis = 2, \
                     multiplier = -0.25, offset_deg = 30.0 }";
        let m = Robot::from_toml(&with(joint)).unwrap();
        let forearm = &m.solids().unwrap().solids[4];
        assert_eq!(forearm.side.len(), 1);
        let j = &forearm.side[0];
        assert_eq!((j.axis, j.multiplier), (1, -0.25));
        assert!((j.offset_rad - 30f64.to_radians()).abs() < 1e-15);
        assert!(!forearm.is_static());
        let bad = |side: &str| Robot::from_toml(&with(side)).unwrap_err().to_string();
        let e = bad(&joint.replace("axis = 2", "axis = 7"));
        assert!(e.contains("solid[4].side[0].axis"), "{e}");
        let e = bad(&joint.replace("-0.25", "nan"));
        assert!(e.contains("solid[4].side[0].multiplier"), "{e}");
        let e = bad(&joint.replace("[10.0, 0.0, 5.0]", "[1e9, 0.0, 5.0]"));
        assert!(e.contains("solid[4].side[0].translation_mm"), "{e}");
        let e = bad(&joint.replace("offset_deg", "offset"));
        assert!(e.contains("offset"), "{e}");
        let e = bad(&[joint; 9].join(", "));
        assert!(e.contains("9 side joints in all, more than 8"), "{e}");
    }

    #[test]
    fn a_hull_is_read_and_must_lie_within_its_capsule() {
        let capsule = "b_mm = [0.0, 0.0, -60.0]\nradius_mm = 110.0";
        let with =
            |hull: &str| IRB5500_TOML.replacen(capsule, &format!("{capsule}\nhull_mm = {hull}"), 1);
        let m = Robot::from_toml(&with(
            "[[100.0, 0.0, -900.0], [0.0, 50.0, -60.0], [0.0, 0.0, -1760.0]]",
        ))
        .unwrap();
        let forearm = &m.solids().unwrap().solids[4];
        assert_eq!(
            (forearm.name.as_str(), forearm.hull_mm.len()),
            ("forearm", 3)
        );
        assert!((forearm.hull_offset_mm() - 100.0).abs() < 1e-12);
        let outside = Robot::from_toml(&with("[[0.0, 0.0, -900.0], [110.1, 0.0, -900.0]]"));
        let e = outside.unwrap_err().to_string();
        assert!(
            e.contains("solid[4].hull_mm[1]") && e.contains("110.100 mm"),
            "{e}"
        );
        let e = Robot::from_toml(&with("[[nan, 0.0, 0.0]]"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("solid[4].hull_mm[0]"), "{e}");
        let many = format!("[{}]", vec!["[0.0, 0.0, -900.0]"; 4097].join(", "));
        let e = Robot::from_toml(&with(&many)).unwrap_err().to_string();
        assert!(e.contains("4097 points"), "{e}");
    }

    #[test]
    fn tool_load_is_read_and_checked() {
        let tcp = "translation_mm = [0.0, 0.0, 250.0]";
        assert!(Robot::irb5500().tool_load().is_none());
        let text = IRB5500_TOML.replacen(
            tcp,
            &format!("{tcp}\nload_kg = 7.5\ncog_mm = [0.0, 0.0, 120.0]"),
            1,
        );
        let load = *Robot::from_toml(&text).unwrap().tool_load().unwrap();
        assert_eq!(load, ToolLoad::new(7.5, [0.0, 0.0, 120.0]).unwrap());
        let no_cog = IRB5500_TOML.replacen(tcp, &format!("{tcp}\nload_kg = 3"), 1);
        assert_eq!(
            Robot::from_toml(&no_cog)
                .unwrap()
                .tool_load()
                .unwrap()
                .cog_mm,
            [0.0; 3]
        );
        assert!(broken(tcp, &format!("{tcp}\nload_kg = 0.0")).contains("tool.load_kg"));
        assert!(broken(tcp, &format!("{tcp}\nload_kg = nan")).contains("tool.load_kg"));
        assert!(broken(tcp, &format!("{tcp}\ncog_mm = [0.0, 0.0, 1.0]")).contains("tool.cog_mm"));
    }
}
