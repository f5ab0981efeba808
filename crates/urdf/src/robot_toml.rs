//! The robot file (docs/robot-file.md) of an imported URDF: the DH rows, the flange, limits,
//! axis speeds, the wrist rule and the tool, with where each came from in comments.

use std::fmt::Write;

use basepos_kinematics::SideJoint;
use basepos_kinematics::pose::{Pose, ypr_of};

use basepos_outfile::escape::{one_line, toml_string};

use crate::dh::DhArm;
use crate::link_solids::LinkCapsule;

/// What goes into the file besides the rows.
pub struct Sections {
    /// The robot's name.
    pub name: String,
    /// Provenance lines (without the leading `# `).
    pub header: Vec<String>,
    /// Limits `[min, max]` per axis, degrees, in our sign convention.
    pub limits_deg: [[f64; 2]; 6],
    /// Axis speeds and accelerations (deg/s, deg/s^2) and their source, when known.
    pub axes: Option<([f64; 6], [f64; 6], String)>,
    /// Singular q5 values and the margin, degrees, and where they came from.
    pub wrist: (Vec<f64>, f64, String),
    /// The tool (TCP) in the flange frame.
    pub tool: Pose,
    /// Where the tool came from.
    pub tool_source: &'static str,
    /// F1 relative to the cell frame: the base link's upright orientation.
    pub mount: Pose,
    /// Collision capsules fitted to the links' meshes (none: no `[collision]`).
    pub solids: Vec<LinkCapsule>,
    /// Pairs of them checked against each other.
    pub self_pairs: Vec<[String; 2]>,
    /// Links with collision geometry left out, each with why (`name: why`).
    pub skipped_links: Vec<String>,
}

/// A solid's side joints, when it has any, with what drives each.
fn side_joints(out: &mut String, side: &[SideJoint]) {
    if side.is_empty() {
        return;
    }
    let joints: Vec<String> = side
        .iter()
        .map(|j| {
            let t = j.origin.translation.vector;
            let ypr = ypr_of(&j.origin.rotation).map(f64::to_degrees);
            format!(
                "{{ translation_mm = {}, ypr_deg = {}, axis = {}, multiplier = {}, offset_deg = {} }}",
                list(t.as_slice()),
                list(&ypr),
                j.axis + 1,
                num(j.multiplier),
                num(j.offset_rad.to_degrees())
            )
        })
        .collect();
    let _ = writeln!(
        out,
        "# Side joints (the link's <mimic> joints), each turning about its z by multiplier * q[axis] + offset.\n\
         side = [\n  {},\n]",
        joints.join(",\n  ")
    );
}

/// A number rounded to 1e-9, written as TOML reads it back.
fn num(v: f64) -> String {
    let r = (v * 1e9).round() / 1e9;
    let r = if r == 0.0 { 0.0 } else { r };
    if r.fract() == 0.0 {
        format!("{r:.1}")
    } else {
        format!("{r}")
    }
}

fn list(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|&v| num(v)).collect();
    format!("[{}]", items.join(", "))
}

fn transform(out: &mut String, section: &str, pose: &Pose) {
    let t = pose.translation.vector;
    let ypr = ypr_of(&pose.rotation).map(f64::to_degrees);
    let _ = writeln!(
        out,
        "[{section}]\ntranslation_mm = {}\nypr_deg = {}\n",
        list(t.as_slice()),
        list(&ypr)
    );
}

/// The robot file's text.
pub fn write(arm: &DhArm, s: &Sections) -> String {
    let mut out = String::new();
    for line in &s.header {
        let _ = writeln!(out, "# {}", one_line(line));
    }
    let _ = writeln!(out, "\nname = {}\n", toml_string(&s.name));
    for (row, name) in arm
        .rows
        .iter()
        .zip(["1", "2", "3", "4", "5", arm.sixth.name()])
    {
        let _ = writeln!(
            out,
            "[[dh]]\nrow = \"{name}\"\nalpha_deg = {}\na_mm = {}\nd_mm = {}\noffset_deg = {}\n",
            num(row.alpha.to_degrees()),
            num(row.a_mm),
            num(row.d_mm),
            num(row.offset.to_degrees())
        );
    }
    transform(&mut out, "flange", &arm.flange);
    let _ = writeln!(out, "# {}", s.tool_source);
    transform(&mut out, "tool", &s.tool);
    out.push_str("[limits]\n");
    for (i, l) in s.limits_deg.iter().enumerate() {
        let _ = writeln!(out, "q{} = {}", i + 1, list(l));
    }
    let (singular, margin, source) = &s.wrist;
    let _ = writeln!(
        out,
        "\n# {}\n[wrist]\nsingular_q5_deg = {}\nmargin_deg = {}\n",
        one_line(source),
        list(singular),
        num(*margin)
    );
    let ypr = ypr_of(&s.mount.rotation).map(f64::to_degrees);
    let _ = writeln!(out, "[mount]\nypr_deg = {}\n", list(&ypr));
    if let Some((speed, accel, source)) = &s.axes {
        let _ = writeln!(
            out,
            "[axes]\nspeed_deg_s = {}\naccel_deg_s2 = {}\nsource = {}\n",
            list(speed),
            list(accel),
            toml_string(source)
        );
    }
    solids(&mut out, s);
    out
}

/// `[collision]` and one `[[solid]]` per fitted capsule, when there are any.
fn solids(out: &mut String, s: &Sections) {
    if s.solids.is_empty() {
        let _ = writeln!(
            out,
            "# No collision solids: --no-robot-meshes, or no link has <collision> geometry."
        );
        return;
    }
    let pairs: Vec<String> = s
        .self_pairs
        .iter()
        .map(|[a, b]| format!("[{}, {}]", toml_string(a), toml_string(b)))
        .collect();
    let mut source =
        "bounding capsules of the URDF's <collision> geometry, fitted by basepos robot import"
            .to_string();
    if s.solids.iter().any(|c| !c.side.is_empty()) {
        source += "; side branches turned by their <mimic> joints";
    }
    if !s.skipped_links.is_empty() {
        source += &format!(
            " (left out, or kept as capsules: {})",
            s.skipped_links.join("; ")
        );
    }
    let _ = writeln!(
        out,
        "# Self pairs: links neither in one frame nor in neighbouring ones that keep apart at q = 0.\n\
         [collision]\nself_pairs = [{}]\nsource = {}\n",
        pairs.join(", "),
        toml_string(&source)
    );
    for c in &s.solids {
        let _ = writeln!(
            out,
            "[[solid]]\nname = {}\nframe = {}\na_mm = {}\nb_mm = {}\nradius_mm = {}",
            toml_string(&c.name),
            toml_string(c.frame),
            list(c.a_mm.coords.as_slice()),
            list(c.b_mm.coords.as_slice()),
            num(c.radius_mm.max(1e-3))
        );
        side_joints(out, &c.side);
        if !c.hull_mm.is_empty() {
            let corners: Vec<String> = c.hull_mm.iter().map(|p| list(p.as_slice())).collect();
            let _ = writeln!(
                out,
                "# The convex hull of the link's geometry ({} corners); the capsule bounds it.\n\
                 hull_mm = [\n  {},\n]",
                corners.len(),
                corners.join(",\n  ")
            );
        }
        out.push('\n');
    }
}
