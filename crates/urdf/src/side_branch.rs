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
        let align = Pose::from_parts(Translation3::identity(), z_onto(&joint.axis));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link_solids::{MeshSearch, SolidShape};
    use crate::{ImportOptions, import, xml};
    use basepos_collision::{MeshUnits, read_mesh};
    use basepos_kinematics::Joints;
    use basepos_kinematics::sample::SplitMix64;
    use nalgebra::Point3;

    const DIR: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/robots/urdf/abb_irb6640_support"
    );

    /// The URDF value of joint `j` for our axis values `q`, through its `<mimic>`s, written
    /// here from the tree alone.
    fn value(tree: &Tree, chain: &ArmChain, arm: &DhArm, q: &Joints, j: usize) -> f64 {
        if let Some(i) = chain.axes.iter().position(|&a| a == j) {
            return arm.signs[i] * q[i];
        }
        let m = tree.joints[j].mimic.as_ref().expect("a mimic");
        m.multiplier * value(tree, chain, arm, q, m.leader) + m.offset
    }

    #[test]
    fn the_irb6640s_cylinder_and_piston_ride_where_the_urdf_puts_their_meshes() {
        let path = format!("{DIR}/urdf/irb6640_185_280.urdf");
        let text = std::fs::read_to_string(&path).unwrap();
        let options = ImportOptions {
            meshes: Some(MeshSearch {
                urdf_dir: format!("{DIR}/urdf").into(),
                packages: Vec::new(),
                shape: SolidShape::Hull,
            }),
            ..ImportOptions::default()
        };
        let imported = import(&text, &options).unwrap();
        let robot = xml::parse(&text).unwrap();
        let tree = Tree::new(&robot, &Default::default()).unwrap();
        let chain = ArmChain::new(&tree, None, None).unwrap();
        let arm = DhArm::new(&tree, &chain).unwrap();
        let solids = imported.robot.solids().unwrap();
        let mut rng = SplitMix64(17);
        let configurations: Vec<Joints> = (0..200)
            .map(|_| Joints::from_fn(|_, _| rng.next_f64() * 4.0 - 2.0))
            .collect();
        for (name, mesh) in [
            ("link_cylinder", "cylinder_link"),
            ("link_piston", "piston_link"),
        ] {
            let s = solids.solids.iter().find(|s| s.name == name).unwrap();
            assert_eq!(s.side.len(), 1, "{name}");
            let link = tree.link(name).unwrap();
            // The link's frame in F1 by the URDF's joints from the root.
            let urdf_link = |q: &Joints| {
                let path = tree.path_to(link).unwrap();
                let at = path.iter().fold(Pose::identity(), |t, &j| {
                    t * tree.joints[j].transform(value(&tree, &chain, &arm, q, j))
                });
                arm.base_in_link.inverse() * at
            };
            let file = format!("{DIR}/meshes/irb6640_185_280/collision/{mesh}.stl");
            let vertices: Vec<Point3<f64>> = read_mesh(
                &std::fs::read(file).unwrap(),
                basepos_collision::MeshFormat::Stl,
                MeshUnits::Metres,
            )
            .unwrap()
            .vertices
            .iter()
            .map(|v| Point3::from(*v))
            .collect();
            let ours = |q: &Joints, c: &Vector3<f64>| {
                imported.robot.solid_frames(&Pose::identity(), q).of(s) * Point3::from(*c)
            };
            assert!(s.hull_mm.len() > 8, "{name}");
            for c in &s.hull_mm {
                // Each hull corner is a vertex of the link's mesh at rest...
                let zero = Joints::zeros();
                let in_link = urdf_link(&zero).inverse() * ours(&zero, c);
                let v = vertices
                    .iter()
                    .min_by(|a, b| (*a - in_link).norm().total_cmp(&(*b - in_link).norm()))
                    .unwrap();
                assert!(
                    (v - in_link).norm() < 1e-6,
                    "{name}: {}",
                    (v - in_link).norm()
                );
                // ...and goes where the URDF's joints take that vertex.
                for q in &configurations {
                    let d = (urdf_link(q) * v - ours(q, c)).norm();
                    assert!(d < 1e-6, "{name} at {q:?}: {d} mm");
                }
            }
        }
        assert!(
            imported
                .toml
                .contains("side branches turned by their <mimic> joints")
        );
    }
}
