//! URDF robots for the planner (docs/urdf.md): a URDF's XML, its tree, the arm's chain in it,
//! that chain as the coupled-wrist kernel's modified-DH rows (method section 3) and a robot file
//! written from them ([`import`]). An [`Overlay`] supplies what the URDF lacks (limits of
//! continuous joints, a geared joint declared as a plain one).
//!
//! Every import checks itself: the robot file's model and the URDF's own joint origins must
//! give the same flange at 1,000 random configurations.

mod chain;
mod dh;
mod link_solids;
mod overlay;
mod robot_toml;
mod side_branch;
mod tree;
mod wrist;
mod xml;

pub use link_solids::{MeshSearch, SolidShape};
pub use overlay::Overlay;

use basepos_kinematics::pose::{Pose, pose_distance, pose_from_xyz_ypr};
use basepos_kinematics::sample::SplitMix64;
use basepos_kinematics::{Joints, Model};

use crate::chain::ArmChain;
use crate::dh::DhArm;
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
    /// Where the link meshes are looked for; `None` reads no collision geometry
    /// (`--no-robot-meshes`).
    pub meshes: Option<link_solids::MeshSearch>,
}

/// An imported robot: its robot file, the model read back from it, and the FK check.
#[derive(Debug, Clone)]
pub struct Imported {
    /// The robot file's text.
    pub toml: String,
    /// The robot, as `Robot::from_toml` reads the text.
    pub robot: basepos_kinematics::Robot,
    /// Largest flange differences found against the URDF's own FK: mm and radians.
    pub fk_check: (f64, f64),
}

/// Two consecutive joint axes of a URDF's chain and the modified-DH lengths between them.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisPair {
    /// The first joint's name.
    pub from: String,
    /// The second joint's name.
    pub to: String,
    /// The angle between the axes, radians (unsigned).
    pub twist_rad: f64,
    /// The length of their common normal, mm.
    pub normal_mm: f64,
    /// The distance along the second axis from that normal's foot to the next normal's, mm
    /// (0 for the last pair).
    pub offset_mm: f64,
}

/// The lengths between consecutive joint axes of the chain from link `base` to link `tip` at
/// zero: what the DH rows of an import are made of, for a user comparing a URDF with a data
/// sheet.
pub fn axis_pairs(text: &str, base: &str, tip: &str) -> Result<Vec<AxisPair>, ImportError> {
    let robot = xml::parse(text)?;
    let tree = Tree::new(&robot, &Default::default())?;
    let chain = ArmChain::new(&tree, Some(base), Some(tip))?;
    let (joints, lines): (Vec<usize>, Vec<_>) =
        chain.axis_lines(&tree, &[0.0; 6]).into_iter().unzip();
    let name = |k: usize| tree.joints[joints[k]].name.clone();
    let pairs = dh::line_lengths(&lines).into_iter().enumerate();
    Ok(pairs
        .map(|(i, (twist_rad, normal_mm, offset_mm))| AxisPair {
            from: name(i),
            to: name(i + 1),
            twist_rad,
            normal_mm,
            offset_mm,
        })
        .collect())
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
    let robot = xml::parse(text)?;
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
    let mut sections = sections(&tree, &chain, &arm, options)?;
    let read = |toml: &str| {
        basepos_kinematics::Robot::from_toml(toml)
            .map_err(|e| ImportError::Kernel(format!("the rows do not make a robot file: {e}")))
    };
    let mut toml = robot_toml::write(&arm, &sections);
    let mut model = read(&toml)?;
    if let Some(search) = &options.meshes {
        let (capsules, skipped) =
            link_solids::link_capsules(&robot, &tree, &chain, &arm, &model, search)?;
        if !capsules.is_empty() {
            sections.self_pairs = link_solids::self_pairs(&capsules, &model);
            sections.solids = capsules;
            sections.skipped_links = skipped;
            toml = robot_toml::write(&arm, &sections);
            model = read(&toml)?;
        }
    }
    let fk_check = fk_check(&tree, &chain, &arm, &model);
    if fk_check.0 > 1e-6 || fk_check.1 > 1e-9 {
        return Err(ImportError::Kernel(format!(
            "the DH rows miss the URDF's flange by {:.3e} mm and {:.3e} rad",
            fk_check.0, fk_check.1
        )));
    }
    Ok(Imported {
        toml,
        robot: model,
        fk_check,
    })
}

/// Largest flange differences (mm, rad) between `model` and the URDF over [`FK_CHECKS`]
/// configurations spread over +-180 degrees per axis.
fn fk_check(tree: &Tree, chain: &ArmChain, arm: &DhArm, model: &Model) -> (f64, f64) {
    let mut rng = SplitMix64(0x9e37_79b9_7f4a_7c15);
    let mut next = || rng.next_f64() * std::f64::consts::TAU - std::f64::consts::PI;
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
        solids: Vec::new(),
        self_pairs: Vec::new(),
        skipped_links: Vec::new(),
        tool: tool(arm, o),
        tool_source: match &o.tool {
            Some(_) => "Tool from the overlay, on the URDF's flange link.",
            None => "No tool in the overlay: the default gun, 250 mm along the flange's z axis.",
        },
        mount: Pose::from_parts(Default::default(), arm.base_in_link.rotation),
    })
}

/// The gun a robot file without `[tool]` carries (docs/robot-file.md): 250 mm along the
/// flange's z axis.
const DEFAULT_GUN_MM: f64 = 250.0;

/// The TCP in our flange frame: the overlay's tool (else the default gun) on the URDF's
/// flange link.
fn tool(arm: &DhArm, o: &Overlay) -> Pose {
    let given = match &o.tool {
        Some(t) => pose_from_xyz_ypr(t.translation_mm, t.ypr_deg.map(f64::to_radians)),
        None => pose_from_xyz_ypr([0.0, 0.0, DEFAULT_GUN_MM], [0.0; 3]),
    };
    arm.flange_link * given
}

/// How far the URDF's flange link lies from axis 6 (mm, degrees), when it is off it.
fn flange_link_offset(arm: &DhArm) -> Option<(f64, f64)> {
    let (mm, rad) = pose_distance(&arm.flange_link, &Pose::identity());
    (mm > 1e-6 || rad > 1e-9).then(|| (mm, rad.to_degrees()))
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
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use basepos_kinematics::Robot;
    use basepos_kinematics::pose::{rotation_from_ypr, ypr_of};
    use nalgebra::{Rotation3, Vector3};
    use proptest::prelude::*;

    const IRB5400: &str =
        include_str!("../../../data/robots/urdf/abb_irb5400_support/urdf/irb5400.urdf");
    const IRB2400: &str =
        include_str!("../../../data/robots/urdf/abb_irb2400_support/urdf/irb2400.urdf");

    fn error(text: &str, overlay: &str) -> String {
        let options = ImportOptions {
            overlay: Overlay::from_toml(overlay).unwrap(),
            ..ImportOptions::default()
        };
        import(text, &options).expect_err("refused").to_string()
    }

    fn origin(p: &Pose) -> String {
        let t = p.translation.vector / 1000.0;
        let [yaw, pitch, roll] = ypr_of(&p.rotation);
        format!(
            "<origin xyz=\"{} {} {}\" rpy=\"{roll} {pitch} {yaw}\"/>",
            t.x, t.y, t.z
        )
    }

    /// The bundled IRB 5500 written as a URDF whose joint frames are its DH frames turned by
    /// `turns` (yaw, pitch, roll each), with axis `i` flipped where `flips[i]` is -1; the
    /// flange link is the DH flange. Returns the text.
    fn bundled_as_urdf(turns: &[[f64; 3]; 7], flips: &[f64; 7]) -> String {
        let model = Robot::irb5500();
        let links = model.links();
        let names = ["j1", "j2", "j3", "j4", "j5", "j5b", "j6"];
        let mut s = String::from("<robot name=\"irb5500\"><link name=\"base\"/>");
        let mut previous_turn = Rotation3::identity();
        for (i, link) in links.iter().enumerate() {
            let turn = rotation_from_ypr(turns[i][0], turns[i][1], turns[i][2]);
            let at_zero = link.fixed
                * Pose::from_parts(
                    Default::default(),
                    Rotation3::from_matrix_unchecked(basepos_kinematics::pose::rot_z(link.offset)),
                );
            let joint_origin = Pose::from_parts(Default::default(), previous_turn.inverse())
                * at_zero
                * Pose::from_parts(Default::default(), turn);
            let axis = turn.inverse() * (Vector3::z() * flips[i]);
            let mimic = if i == 5 {
                format!(
                    "<mimic joint=\"j5\" multiplier=\"{}\"/>",
                    -flips[4] * flips[5]
                )
            } else {
                String::new()
            };
            s += &format!(
                "<link name=\"l{i}\"/><joint name=\"{}\" type=\"revolute\"><parent link=\"{}\"/>\
                 <child link=\"l{i}\"/>{}<axis xyz=\"{} {} {}\"/>\
                 <limit lower=\"-3\" upper=\"3\" velocity=\"2\"/>{mimic}</joint>",
                names[i],
                if i == 0 {
                    "base".to_string()
                } else {
                    format!("l{}", i - 1)
                },
                origin(&joint_origin),
                axis.x,
                axis.y,
                axis.z
            );
            previous_turn = turn;
        }
        s += &format!(
            "<link name=\"tool0\"/><joint name=\"f\" type=\"fixed\"><parent link=\"l6\"/>\
             <child link=\"tool0\"/>{}</joint></robot>",
            origin(&Pose::from_parts(
                Default::default(),
                previous_turn.inverse()
            ))
        );
        s
    }

    #[test]
    fn the_ros_industrial_irb2400_imports_as_a_spherical_wrist() {
        let imported = import(IRB2400, &ImportOptions::default()).unwrap();
        assert!(imported.toml.contains("row = \"6\""));
        assert_eq!(
            imported.robot.topology(),
            basepos_kinematics::Topology::SphericalWrist
        );
        let rows = imported.robot.dh_rows();
        let lengths: Vec<(f64, f64)> = rows.iter().map(|r| (r.a_mm, r.d_mm)).collect();
        assert_eq!(
            &lengths[..4],
            &[(0.0, 615.0), (100.0, 0.0), (705.0, 0.0), (135.0, 755.0)]
        );
        assert_eq!(
            imported.robot.wrist().singular_q5,
            vec![0.0, 180f64.to_radians()]
        );
    }

    #[test]
    fn the_irb5500_22_cad_export_imports_with_the_bundled_robots_lengths() {
        let urdf = include_str!("../../../data/robots/urdf/IRB5500-22_v1/IRB5500-22.urdf");
        let overlay =
            include_str!("../../../data/robots/urdf/IRB5500-22_v1/irb5500-22_overlay.toml");
        let options = ImportOptions {
            overlay: Overlay::from_toml(overlay).unwrap(),
            ..ImportOptions::default()
        };
        let imported = import(urdf, &options).unwrap();
        // The lower arm, the forearm to where axis 5 crosses axis 4, and the wrist rows are
        // the bundled file's (1300, 1510.5, 79.169 mm, twists 35 and 70 degrees); the flange
        // link is 0.046 degrees off axis 6 (its rpy 1.57 for a quarter turn).
        let rows = imported.robot.dh_rows();
        let bundled = Robot::irb5500();
        let ours = bundled.dh_rows();
        for (got, want) in [
            (rows[2].a_mm, ours[2].a_mm),
            (rows[3].d_mm, ours[3].d_mm),
            (rows[4].d_mm, ours[4].d_mm),
            (rows[5].d_mm, ours[5].d_mm),
            (rows[4].alpha.abs(), ours[4].alpha.abs()),
            (rows[5].alpha.abs(), ours[5].alpha.abs()),
        ] {
            assert!((got - want).abs() < 0.01, "{got} {want}");
        }
        assert!(imported.toml.contains("0.0456 degrees off axis 6"));
        assert!(imported.toml.contains("#   q1 = -joint_1"));
    }

    #[test]
    fn the_ros_industrial_irb5400_imports_with_its_own_lengths() {
        let imported = import(IRB5400, &ImportOptions::default()).unwrap();
        let rows = imported.robot.dh_rows();
        let lengths: Vec<(f64, f64)> = rows.iter().map(|r| (r.a_mm, r.d_mm)).collect();
        let want = [(0.0, 660.0), (300.0, 0.0), (1200.0, 0.0), (186.0, 1408.3)];
        for (got, want) in lengths.iter().zip(want) {
            assert!(
                (got.0 - want.0).abs() < 1e-6 && (got.1 - want.1).abs() < 1e-6,
                "{got:?} {want:?}"
            );
        }
        assert!(imported.fk_check.0 < 1e-6);
        assert!(
            imported
                .toml
                .contains("row 5b = joint5b (mimic of joint5, multiplier -1)")
        );
        // Aligned axes 4 and 6, and the coupled wrist's largest bend.
        assert_eq!(
            imported.robot.wrist().singular_q5,
            vec![0.0, 180f64.to_radians()]
        );
    }

    #[test]
    fn arms_without_a_kernel_or_limits_say_what_to_do() {
        // The IRB 2400 with its axis 5 moved off the wrist centre, and with axis 3 turned
        // across axis 2: no kernel fits, so they import as general chains, saying why, and
        // their flanges still match the URDF's.
        let general = |text: &str| {
            let imported = import(text, &ImportOptions::default()).unwrap();
            assert!(imported.fk_check.0 < 1e-6 && imported.fk_check.1 < 1e-9);
            assert!(!imported.robot.topology().has_kernel());
            imported.robot.general_because().unwrap().to_string()
        };
        let offset = IRB2400.replace("xyz=\"0.497 0 0\"", "xyz=\"0.497 0.02 0\"");
        assert!(general(&offset).contains("axes 4, 5 and 6 meet"));
        let crossed = IRB2400.replace(
            "<axis xyz=\"0 1 0\"/>\n    <limit effort=\"0\" lower=\"-1.0472\"",
            "<axis xyz=\"0 0 1\"/>\n    <limit effort=\"0\" lower=\"-1.0472\"",
        );
        let why = general(&crossed);
        assert!(why.contains("row 3 alpha_deg must be 0"), "{why}");
        let seven = IRB5400.replace(
            "<mimic joint=\"joint5\" multiplier=\"-1.0\" offset=\"0\"/>",
            "",
        );
        assert!(error(&seven, "").contains("7 independent moving joints"));
        assert!(error(&seven, "").contains("[mimic] joint5b"));
        let five = IRB5400.replace(
            "name=\"joint4\" type=\"revolute\"",
            "name=\"joint4\" type=\"fixed\"",
        );
        assert!(error(&five, "").contains("has 5 independent moving joints"));
        let continuous = IRB5400.replace(
            "name=\"joint2\" type=\"revolute\"",
            "name=\"joint2\" type=\"continuous\"",
        );
        let e = error(&continuous, "");
        assert!(
            e.contains("no joint limits for joint2") && e.contains("[limits] joint2"),
            "{e}"
        );
        let bad = Overlay::from_toml("[limits]\njoint2 = [-1, 2]\nbogus = 3").unwrap_err();
        assert!(bad.to_string().contains("line 3"), "{bad}");
        assert!(error("<robot name=\"x\"><xacro:macro/></robot>", "").contains("expand it first"));
        assert!(error("<robot", "").starts_with("not a URDF robot"));
        let e = error(IRB5400, "[mimic]\njoint5b = { joint = \"nope\" }");
        assert!(e.contains("\"nope\""), "{e}");
    }

    #[test]
    fn an_overlay_fixes_a_plain_seventh_joint_and_the_limits() {
        let seven = IRB5400.replace(
            "<mimic joint=\"joint5\" multiplier=\"-1.0\" offset=\"0\"/>",
            "",
        );
        let overlay = "[mimic]\njoint5b = { joint = \"joint5\", multiplier = -1 }\n[limits]\njoint1 = [-100, 100]";
        let options = ImportOptions {
            overlay: Overlay::from_toml(overlay).unwrap(),
            ..Default::default()
        };
        let a = import(&seven, &options).unwrap();
        let b = import(IRB5400, &ImportOptions::default()).unwrap();
        assert_eq!(a.robot.dh_rows(), b.robot.dh_rows());
        assert_eq!(a.robot.limits()[0].max, 100f64.to_radians());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Whatever frames and axis directions a URDF uses for the IRB 5500, the import finds
        /// rows whose flange is the bundled robot's.
        #[test]
        fn any_frame_convention_imports_to_the_same_arm(
            turns in proptest::array::uniform7(proptest::array::uniform3(-3.0..3.0f64)),
            flips in proptest::array::uniform7(prop_oneof![Just(1.0), Just(-1.0)]),
            q in proptest::array::uniform6(-3.0..3.0f64),
        ) {
            let text = bundled_as_urdf(&turns, &flips);
            let imported = import(&text, &ImportOptions::default()).unwrap();
            let bundled = Robot::irb5500();
            let axis_flips = [flips[0], flips[1], flips[2], flips[3], flips[4], flips[6]];
            let q_imported: [f64; 6] = std::array::from_fn(|i| imported_sign(&imported, i) * axis_flips[i] * q[i]);
            let got = imported.robot.flange(&Joints::from(q_imported));
            let want = bundled.flange(&Joints::from(q));
            let (mm, rad) = pose_distance(&got, &want);
            prop_assert!(mm < 1e-6 && rad < 1e-9, "{mm} mm {rad} rad");
        }
    }

    /// +1 or -1: the imported axis turns as the URDF joint, or the other way (from the header).
    fn imported_sign(imported: &Imported, axis: usize) -> f64 {
        let line = format!("#   q{} = -", axis + 1);
        if imported.toml.contains(&line) {
            -1.0
        } else {
            1.0
        }
    }
}
