//! URDF robots for the planner (docs/urdf.md): a URDF's tree ([`tree`]), the arm's chain in
//! it ([`chain`]), that chain as the coupled-wrist kernel's modified-DH rows (method section
//! 3, [`dh`]) and a robot file written from them ([`robot_toml`]). An [`overlay`] supplies
//! what the URDF lacks (limits of continuous joints, a geared joint declared as a plain one).
//!
//! Every import checks itself: the robot file's model and the URDF's own joint origins must
//! give the same flange at 1,000 random configurations.

pub mod chain;
pub mod dh;
pub mod overlay;
pub mod robot_toml;
pub mod tree;
mod wrist;

use basepos_kinematics::pose::{Pose, pose_distance, pose_from_xyz_ypr};
use basepos_kinematics::{Joints, Model};

use crate::chain::ArmChain;
use crate::dh::DhArm;
use crate::overlay::Overlay;
use crate::tree::{JointKind, Mimic, Tree};

/// Why a URDF cannot be imported.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The XML is not a URDF robot.
    #[error("not a URDF robot: {0}")]
    Xml(String),
    /// The tree is broken (a loop, two roots, a missing link, a NaN...).
    #[error("{0}")]
    Tree(String),
    /// No 6-axis chain can be found.
    #[error("{0}")]
    Chain(String),
    /// The overlay is wrong.
    #[error("overlay: {0}")]
    Overlay(String),
    /// The chain does not fit an arm kernel.
    #[error("{0}")]
    Kernel(String),
    /// Something the URDF must give, or the overlay supply, is missing.
    #[error("{0}")]
    Missing(String),
}

/// What an import needs besides the URDF's text.
#[derive(Debug, Default, Clone)]
pub struct ImportOptions {
    /// The overlay, when given.
    pub overlay: Overlay,
    /// The flange link (`--flange-link`), which wins over the overlay's.
    pub flange_link: Option<String>,
    /// How to name the source in the robot file's header (its path).
    pub source: String,
}

/// An imported robot: its robot file, the model read back from it, and the FK check.
#[derive(Debug, Clone)]
pub struct Imported {
    /// The robot file's text.
    pub toml: String,
    /// The model, as `Model::from_toml` reads the text.
    pub model: Model,
    /// Largest flange differences found against the URDF's own FK: mm and radians.
    pub fk_check: (f64, f64),
}

/// Configurations the import's FK check compares.
pub const FK_CHECKS: usize = 1000;

/// Imports a URDF's text as a robot file.
pub fn import(text: &str, options: &ImportOptions) -> Result<Imported, ImportError> {
    if text.contains("<xacro:") {
        return Err(ImportError::Xml(
            "this is a xacro file: expand it first (`xacro robot.urdf.xacro > robot.urdf`, ROS)"
                .into(),
        ));
    }
    let robot = urdf_rs::read_from_string(text).map_err(|e| ImportError::Xml(e.to_string()))?;
    let overlay = &options.overlay;
    let mut tree = Tree::new(&robot, &overlay.kinds()?)?;
    for (follower, m) in &overlay.mimic {
        let joint = |name: &str| {
            tree.joint(name).ok_or_else(|| {
                ImportError::Overlay(format!(
                    "[mimic] names joint {name:?}, which the URDF does not have"
                ))
            })
        };
        let (f, leader) = (joint(follower)?, joint(&m.joint)?);
        tree.set_mimic(
            f,
            Mimic {
                leader,
                multiplier: m.multiplier,
                offset: m.offset_deg.to_radians(),
            },
        );
    }
    let flange = options
        .flange_link
        .as_deref()
        .or(overlay.flange_link.as_deref());
    let chain = ArmChain::new(&tree, overlay.base_link.as_deref(), flange)?;
    let arm = DhArm::new(&tree, &chain)?;
    let sections = sections(&tree, &chain, &arm, options)?;
    let toml = robot_toml::write(&arm, &sections);
    let model = Model::from_toml(&toml)
        .map_err(|e| ImportError::Kernel(format!("the rows do not make a robot file: {e}")))?;
    let fk_check = fk_check(&tree, &chain, &arm, &model);
    if fk_check.0 > 1e-6 || fk_check.1 > 1e-9 {
        return Err(ImportError::Kernel(format!(
            "the DH rows miss the URDF's flange by {:.3e} mm and {:.3e} rad",
            fk_check.0, fk_check.1
        )));
    }
    Ok(Imported {
        toml,
        model,
        fk_check,
    })
}

/// Largest flange differences (mm, rad) between `model` and the URDF over [`FK_CHECKS`]
/// configurations spread over +-180 degrees per axis.
fn fk_check(tree: &Tree, chain: &ArmChain, arm: &DhArm, model: &Model) -> (f64, f64) {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * std::f64::consts::TAU - std::f64::consts::PI
    };
    let link_to_base = arm.base_in_link.inverse();
    let (mut mm, mut rad) = (0.0_f64, 0.0_f64);
    for _ in 0..FK_CHECKS {
        let q: [f64; 6] = std::array::from_fn(|_| next());
        let urdf_q: [f64; 6] = std::array::from_fn(|i| arm.signs[i] * q[i]);
        let want = link_to_base * chain.flange(tree, &urdf_q);
        let got = model.flange(&Joints::from(q)) * arm.flange_link;
        let (d_mm, d_rad) = pose_distance(&got, &want);
        mm = mm.max(d_mm);
        rad = rad.max(d_rad);
    }
    (mm, rad)
}

/// Limits of axis `i` in degrees and our sign convention, or the joint's name if none.
fn limits_of(
    tree: &Tree,
    chain: &ArmChain,
    arm: &DhArm,
    o: &Overlay,
    i: usize,
) -> Result<[f64; 2], String> {
    let joint = &tree.joints[chain.axes[i]];
    let urdf = match (o.limits.get(&joint.name), joint.kind, joint.limits) {
        (Some(l), _, _) => *l,
        (None, JointKind::Revolute, Some([lo, hi])) => [lo.to_degrees(), hi.to_degrees()],
        _ => return Err(joint.name.clone()),
    };
    Ok(if arm.signs[i] < 0.0 {
        [-urdf[1], -urdf[0]]
    } else {
        urdf
    })
}

/// Everything of the robot file but its rows.
fn sections(
    tree: &Tree,
    chain: &ArmChain,
    arm: &DhArm,
    options: &ImportOptions,
) -> Result<robot_toml::Sections, ImportError> {
    let o = &options.overlay;
    let mut limits_deg = [[0.0; 2]; 6];
    let mut missing = Vec::new();
    for (i, l) in limits_deg.iter_mut().enumerate() {
        match limits_of(tree, chain, arm, o, i) {
            Ok(v) => *l = v,
            Err(name) => missing.push(name),
        }
    }
    if !missing.is_empty() {
        return Err(ImportError::Missing(format!(
            "no joint limits for {} (continuous, or a <limit> that does not move): give them in \
             a --robot-overlay file, e.g. [limits] {} = [-180.0, 180.0] (degrees)",
            missing.join(", "),
            missing[0]
        )));
    }
    Ok(robot_toml::Sections {
        name: o
            .name
            .clone()
            .unwrap_or_else(|| format!("{} (from URDF)", tree.name)),
        header: header(tree, chain, arm, options),
        limits_deg,
        axes: axes(tree, chain, o),
        wrist: wrist::rule(arm, o),
        tool: tool(arm, o),
        mount: Pose::from_parts(Default::default(), arm.base_in_link.rotation),
    })
}

/// The TCP in our flange frame: the overlay's tool on the URDF's flange link.
fn tool(arm: &DhArm, o: &Overlay) -> Option<Pose> {
    let given = o.tool.as_ref().map(|t| {
        let [y, p, r] = t.ypr_deg.map(f64::to_radians);
        pose_from_xyz_ypr(t.translation_mm, [y, p, r])
    });
    match (given, flange_link_offset(arm)) {
        (None, None) => None,
        (tool, _) => Some(arm.flange_link * tool.unwrap_or_else(Pose::identity)),
    }
}

/// How far the URDF's flange link lies from axis 6 (mm, degrees), when it is off it.
fn flange_link_offset(arm: &DhArm) -> Option<(f64, f64)> {
    let (mm, rad) = pose_distance(&arm.flange_link, &Pose::identity());
    (mm > 1e-9 || rad > 1e-12).then(|| (mm, rad.to_degrees()))
}

/// Axis speeds (URDF `velocity` or the overlay) and accelerations (the overlay, else assumed
/// to reach full speed in 0.25 s), when every axis has a speed.
fn axes(tree: &Tree, chain: &ArmChain, o: &Overlay) -> Option<([f64; 6], [f64; 6], String)> {
    let mut speed = [0.0; 6];
    let mut accel = [0.0; 6];
    let mut assumed = false;
    for i in 0..6 {
        let joint = &tree.joints[chain.axes[i]];
        speed[i] = match o.speed_deg_s.get(&joint.name) {
            Some(v) => *v,
            None => joint.velocity?.to_degrees(),
        };
        accel[i] = o.accel_deg_s2.get(&joint.name).copied().unwrap_or_else(|| {
            assumed = true;
            speed[i] * 4.0
        });
    }
    let source = if assumed {
        "speeds from the URDF's <limit velocity> (or the overlay); accelerations assumed (full speed in 0.25 s)"
    } else {
        "speeds from the URDF's <limit velocity> (or the overlay); accelerations from the overlay"
    };
    Some((speed, accel, source.into()))
}

/// The provenance comments: source, chain, and how each axis maps to a URDF joint.
fn header(tree: &Tree, chain: &ArmChain, arm: &DhArm, options: &ImportOptions) -> Vec<String> {
    let mut lines = vec![
        format!("Imported by `basepos robot import` from {}", options.source),
        format!(
            "(robot {:?}); the chain runs from link {:?} to link {:?}.",
            tree.name, tree.links[chain.base_link], tree.links[chain.flange_link]
        ),
        "Units: millimetres and degrees. The format is documented in docs/robot-file.md.".into(),
        "Axes and the URDF's joints (a minus sign: the axis turns the other way):".into(),
    ];
    for i in 0..6 {
        let name = &tree.joints[chain.axes[i]].name;
        let sign = if arm.signs[i] < 0.0 { "-" } else { "" };
        lines.push(format!("  q{} = {sign}{name}", i + 1));
    }
    for f in &chain.followers {
        lines.push(format!(
            "  row 5b = {} (mimic of {}, multiplier {}), turning by -q5",
            tree.joints[f.joint].name, tree.joints[chain.axes[f.axis]].name, f.multiplier
        ));
    }
    if let Some((mm, deg)) = flange_link_offset(arm) {
        lines.push(format!(
            "The URDF's flange link lies {mm:.3} mm and {deg:.4} degrees off axis 6: the flange \
             here is on the axis, and [tool] holds the difference (the TCP is the link's)."
        ));
    }
    if arm.base_in_link != Pose::identity() {
        let t = arm.base_in_link.translation.vector;
        lines.push(format!(
            "Axis 1 is not the base link's z axis: F1 lies on axis 1, at ({:.3}, {:.3}, {:.3}) mm \
             in the base link's frame, and [mount] turns it as the base link stands.",
            t.x, t.y, t.z
        ));
    }
    lines.push(format!(
        "Checked: this file's flange equals the URDF's at {FK_CHECKS} random configurations."
    ));
    lines.push(
        "No collision solids: the link meshes are not read yet (capsules can be added by hand)."
            .into(),
    );
    lines
}
