//! What `--format json` prints: one `#[derive(Serialize)]` type per object, built from the
//! libraries' answers in one place each, a module per command's answer (`plan`, `check`,
//! `cover`, `robot`, `map`) and the types they share here. `docs/json.md` is generated from
//! these types (their doc comments are the field descriptions; see the test at the end).

use basepos_collision::Cell;

use basepos_planner::speed::SpeedProfile;
use basepos_planner::track::Rule;
use basepos_planner::{Candidate, Failure, Reason};
use basepos_report::names;
use nalgebra::Vector3;
use serde::Serialize;

#[cfg(test)]
use schemars::JsonSchema;

mod booth;
mod check;
mod cover;
mod map;
mod moving;
mod plan;
mod robot;

pub use booth::*;
pub use check::*;
pub use cover::*;
pub use map::*;
pub use moving::*;
pub use plan::*;
pub use robot::*;

/// Joint values in degrees.
fn degrees(q: &basepos_kinematics::Joints) -> [f64; 6] {
    std::array::from_fn(|j| q[j].to_degrees())
}

fn xyz(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A candidate base: F1's origin in F0 and its yaw.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct Base {
    /// Base position in F0, mm: the robot frame F1's origin.
    pub position_mm: [f64; 3],
    /// Base yaw about F0's z axis, degrees (the base frame is Trans(p) Rz(yaw) M).
    pub yaw_deg: f64,
    /// Index within the candidate set (method section 14): cone [k, l, q], box [i, j, k],
    /// rail [i, 0, 0], a file's 0-based row [row, 0, 0]; every yaw of a position shares it.
    pub index: [usize; 3],
}

impl From<&Candidate> for Base {
    fn from(c: &Candidate) -> Base {
        Base {
            position_mm: xyz(&c.position_mm),
            yaw_deg: c.yaw_deg,
            index: c.index,
        }
    }
}

/// The gun's speed along a track (method section 12); the axis limits behind it may be a
/// stand-in (see `axis_limits` of the object). The first four figures describe the painted
/// length at speed: the painted length less the strokes' start and stop ramps, which are
/// given apart.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct SpeedOut {
    /// The programmed speed, mm/s.
    programmed_mm_s: f64,
    /// Painted length at speed over its time, mm/s.
    mean_mm_s: f64,
    /// Time-weighted standard deviation of the speed at speed, mm/s.
    std_mm_s: f64,
    /// Smallest speed at speed, mm/s.
    min_mm_s: f64,
    /// Share of the painted length at speed below 95 % of the programmed speed.
    slow_share: f64,
    /// Painted length in the start and stop ramps (from rest until the speed first reaches
    /// what the limits allow, and after it last does), mm; a `--run-up` moves them off the
    /// painted length.
    ramp_mm: f64,
    /// Time in those ramps, s.
    ramp_s: f64,
    /// Painting time (the painted length, ramps included), s.
    time_s: f64,
    /// Time of the run-ups before and after the strokes (gun off), s.
    run_up_s: f64,
    /// Time of the transitions between strokes, s.
    transition_s: f64,
    /// The axis (1-based) that slows the gun most; `null` when the programmed speed is kept.
    limiting_axis: Option<usize>,
}

impl From<&SpeedProfile> for SpeedOut {
    fn from(s: &SpeedProfile) -> SpeedOut {
        SpeedOut {
            programmed_mm_s: s.programmed_mm_s,
            mean_mm_s: s.mean_mm_s,
            std_mm_s: s.std_mm_s,
            min_mm_s: s.min_mm_s,
            slow_share: s.slow_share,
            ramp_mm: s.ramp_mm,
            ramp_s: s.ramp_s,
            time_s: s.time_s,
            run_up_s: s.run_up_s,
            transition_s: s.transition_s,
            limiting_axis: s.limiting_axis,
        }
    }
}

/// Why a candidate is not feasible.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct FailureOut {
    /// The pose (0-based) at which its furthest-reaching track failed; `null` for a collision
    /// of the pedestal, which does not depend on any pose.
    pub pose: Option<usize>,
    /// The rule: `reach`, `joint_limit`, `wrist_margin`, `joint_step`, `configuration` (none in
    /// the track's configuration at a stroke's first pose), `map` or `collision`.
    #[cfg_attr(test, schemars(with = "String"))]
    pub reason: Rule,
    /// The joint (1-based) for `joint_limit` and `joint_step`.
    pub joint: Option<usize>,
    /// For `collision`: the robot solid (its name in the robot file).
    pub solid: Option<String>,
    /// For `collision`: what it came too close to, `part NAME`, `obstacle NAME` or `robot
    /// SOLID`.
    pub object: Option<String>,
}

impl FailureOut {
    /// The JSON form of `f`; `cell` names the solids and objects of a collision.
    pub fn new(f: &Failure, cell: Option<&Cell>) -> FailureOut {
        let names = match (f.reason, cell) {
            (Reason::Collision(c), Some(cell)) => Some(names::contact(cell, &c)),
            _ => None,
        };
        FailureOut {
            pose: (!names.as_ref().is_some_and(|n| n.solid_is_static)).then_some(f.pose),
            reason: f.reason.rule(),
            joint: f.reason.joint(),
            solid: names.as_ref().map(|n| n.solid.clone()),
            object: names.map(|n| n.other),
        }
    }
}

/// The JSON name of a unit enum's value (a status, a rule), for text output.
pub fn name_of<T: Serialize>(value: &T) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        _ => String::new(),
    }
}

/// One JSON line of any of these types (for `say!`).
pub fn to_json<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value).expect("output types serialise")
}

#[cfg(test)]
mod tests {
    //! `docs/json.md` is generated from the types above: this test writes it afresh when
    //! `BASEPOS_BLESS=1` and otherwise fails when the file differs from the types.
    use super::*;
    use serde_json::Value;

    fn type_name(schema: &Value) -> String {
        if let Some(r) = schema.get("$ref").and_then(Value::as_str) {
            return format!("object ({})", r.rsplit('/').next().unwrap_or(r));
        }
        if let Some(any) = schema.get("anyOf").and_then(Value::as_array) {
            let parts: Vec<String> = any.iter().map(type_name).collect();
            return parts.join(" or ");
        }
        let kind = |t: &Value| match t.as_str() {
            Some("array") => {
                let item = schema.get("items").map_or("?".to_string(), type_name);
                match (schema.get("minItems"), schema.get("maxItems")) {
                    (Some(a), Some(b)) if a == b => format!("array of {a} {item}"),
                    _ => format!("array of {item}"),
                }
            }
            Some(other) => other.to_string(),
            None => "?".into(),
        };
        match schema.get("type") {
            Some(Value::Array(types)) => types.iter().map(kind).collect::<Vec<_>>().join(" or "),
            Some(t) => kind(t),
            None => "any".into(),
        }
        .replace("integer", "whole number")
    }

    fn table(title: &str, schema: &Value, out: &mut String) {
        out.push_str(&format!("\n### {title}\n\n"));
        if let Some(d) = schema.get("description").and_then(Value::as_str) {
            out.push_str(&format!("{}\n\n", d.replace('\n', " ")));
        }
        out.push_str("| field | type | meaning |\n| --- | --- | --- |\n");
        let props = schema["properties"].as_object().expect("an object");
        for (name, p) in props {
            let desc = p
                .get("description")
                .and_then(Value::as_str)
                .unwrap_or("")
                .replace('\n', " ");
            out.push_str(&format!("| `{name}` | {} | {desc} |\n", type_name(p)));
        }
    }

    fn document<T: JsonSchema>(command: &str, out: &mut String) {
        let schema = schemars::schema_for!(T);
        let v = schema.as_value();
        let empty = Value::Object(Default::default());
        let defs = v.get("$defs").unwrap_or(&empty);
        out.push_str(&format!("\n## `{command}`\n"));
        table("the object", v, out);
        if let Some(d) = defs.as_object() {
            for (name, s) in d {
                table(name, s, out);
            }
        }
    }

    #[test]
    fn json_docs_are_generated_from_the_types() {
        let mut text = String::from(
            "# JSON output\n\n\
             Generated from the output types in `crates/commands/src/output/` (their doc comments) by\n\
             `BASEPOS_BLESS=1 cargo test --release -p basepos-commands json_docs`; do not edit by hand.\n\
             Every command prints one JSON object on one line with `--format json`. Lengths are\n\
             millimetres, angles degrees, positions in F0 unless a field says otherwise; `null`\n\
             stands for \"none\". Objects are listed with their fields in alphabetical order.\n",
        );
        document::<PlanOut>("basepos plan", &mut text);
        document::<GivenBaseOut>("basepos plan --base", &mut text);
        document::<CheckOut>("basepos check", &mut text);
        document::<CoverOut>("basepos cover", &mut text);
        document::<MovingCoverOut>("basepos cover --moving", &mut text);
        document::<BoothOut>("basepos booth", &mut text);
        document::<FkOut>("basepos robot fk", &mut text);
        document::<IkOut>("basepos robot ik", &mut text);
        document::<MapInfoOut>("basepos map info", &mut text);
        document::<ValidateOut>("basepos map validate", &mut text);
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/json.md");
        if std::env::var_os("BASEPOS_BLESS").is_some() {
            std::fs::write(path, &text).unwrap();
        }
        let current = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            current == text,
            "docs/json.md is out of date: run BASEPOS_BLESS=1 cargo test --release -p basepos-commands json_docs"
        );
    }
}
