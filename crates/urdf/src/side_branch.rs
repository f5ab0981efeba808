//! Links on side branches of the arm (docs/urdf.md, "Side branches"): a balancing cylinder or
//! its piston, hanging from a link of the arm by joints that mimic the arm's axes. Each such
//! link becomes a solid on the arm's frame with side joints ([`SideJoint`]), which turn it as its
//! mimics do.

use basepos_kinematics::SideJoint;
use basepos_kinematics::pose::Pose;
use nalgebra::{Rotation3, Translation3, Unit, Vector3};

use crate::chain::ArmChain;
use crate::dh::DhArm;
use crate::tree::{JointKind, Tree};

/// How a link off the chain hangs from the arm.
#[derive(Debug, Clone)]
pub struct SideBranch {
    /// The link of the arm it hangs from.
    pub attach: usize,
    /// The side joints from that link's frame down to the link, in order (the first one's
    /// origin is in the attach link's frame).
    pub joints: Vec<SideJoint>,
    /// The link's frame in the frame after the last side joint.
    pub link_in_last: Pose,
}

/// The rotation that takes z onto `axis`.
fn z_onto(axis: &Unit<Vector3<f64>>) -> Rotation3<f64> {
    Rotation3::rotation_between(&Vector3::z(), axis).unwrap_or_else(|| {
        // `axis` is -z.
        Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    })
}

/// What drives side joint `j`: the axis (0-based, our sign) and `multiplier`, `offset` (rad)
/// such that the URDF value of `j` is `multiplier * q[axis] + offset`, through chains of
/// `<mimic>`s; or why none does.
fn driver(
    tree: &Tree,
    chain: &ArmChain,
    arm: &DhArm,
    j: usize,
) -> Result<(usize, f64, f64), String> {
    let (mut at, mut m, mut o) = (j, 1.0, 0.0);
    for _ in 0..=tree.joints.len() {
        if let Some(i) = chain.axes.iter().position(|&a| a == at) {
            return Ok((i, m * arm.signs[i], o));
        }
        if let Some(f) = chain.followers.iter().find(|f| f.joint == at) {
            return Ok((
                f.axis,
                m * f.multiplier * arm.signs[f.axis],
                o + m * f.offset,
            ));
        }
        let Some(mimic) = &tree.joints[at].mimic else {
            return Err(format!(
                "joint {:?} moves on its own (it is no <mimic> of the arm's axes)",
                tree.joints[at].name
            ));
        };
        o += m * mimic.offset;
        m *= mimic.multiplier;
        at = mimic.leader;
    }
    Err(format!(
        "the <mimic>s from joint {:?} go round in a loop",
        tree.joints[j].name
    ))
}

/// How `link` hangs from the arm: up through its joints to the first link for which `on_arm`
/// holds, every moving joint on the way a revolute mimic of the arm's axes; or why it cannot.
pub fn side_branch(
    tree: &Tree,
    chain: &ArmChain,
    arm: &DhArm,
    link: usize,
    on_arm: impl Fn(usize) -> bool,
) -> Result<SideBranch, String> {
    let mut path = Vec::new();
    let mut at = link;
    while !on_arm(at) {
        let j = tree.parent_joint[at].ok_or("it hangs above the arm's base link")?;
        if path.len() > tree.joints.len() {
            return Err("it lies on a loop of joints".into());
        }
        path.push(j);
        at = tree.joints[j].parent;
    }
    path.reverse();
    let mut joints = Vec::new();
    let mut after = Pose::identity();
    for &j in &path {
        let joint = &tree.joints[j];
        after *= joint.origin;
        match joint.kind {
            JointKind::Fixed => continue,
            JointKind::Prismatic => {
                return Err(format!(
                    "joint {:?} slides: sliding side joints are not modelled",
                    joint.name
                ));
            }
            JointKind::Revolute | JointKind::Continuous => {}
        }
        let (axis, multiplier, offset_rad) = driver(tree, chain, arm, j)?;
        let align = Pose::from_parts(Translation3::identity(), z_onto(&joint.axis).into());
        joints.push(SideJoint {
            origin: after * align,
            axis,
            multiplier,
            offset_rad,
        });
        after = align.inverse();
    }
    Ok(SideBranch {
        attach: at,
        joints,
        link_in_last: after,
    })
}
