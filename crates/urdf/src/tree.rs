//! A URDF's kinematic tree, checked: every joint joins two declared links, every link but one
//! has exactly one parent joint, the tree has one root and no loop, every mimic names a joint,
//! and every number is finite. Lengths are millimetres here (the URDF's metres times 1000),
//! angles radians.

use std::collections::HashMap;

use basepos_kinematics::pose::{Pose, rotation_from_ypr};
use nalgebra::{Translation3, Unit, Vector3};

use crate::ImportError;
use crate::xml;

/// How a joint moves, after the overlay's `[types]` corrections.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Turns about its axis within limits.
    Revolute,
    /// Turns about its axis without limits.
    Continuous,
    /// Slides along its axis.
    Prismatic,
    /// Does not move.
    Fixed,
}

impl JointKind {
    /// Whether the joint moves.
    pub fn moves(self) -> bool {
        self != JointKind::Fixed
    }

    /// The kind named as in a URDF's `type` attribute.
    pub fn from_name(name: &str) -> Option<JointKind> {
        match name {
            "revolute" => Some(JointKind::Revolute),
            "continuous" => Some(JointKind::Continuous),
            "prismatic" => Some(JointKind::Prismatic),
            "fixed" => Some(JointKind::Fixed),
            _ => None,
        }
    }
}

/// `value = multiplier * leader + offset` (radians, or mm for a prismatic joint).
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    /// Index of the joint this one follows.
    pub leader: usize,
    /// Gear from the leader's value.
    pub multiplier: f64,
    /// Constant added, radians (mm for a prismatic joint).
    pub offset: f64,
}

/// One joint of the tree.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Its name in the URDF.
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Parent link frame to joint frame at value zero (mm).
    pub origin: Pose,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// `[lower, upper]` from `<limit>` (radians, or mm), when the URDF gives a usable one.
    pub limits: Option<[f64; 2]>,
    /// Largest speed from `<limit velocity>` (rad/s, or mm/s), when positive.
    pub velocity: Option<f64>,
    /// Whether it follows another joint.
    pub mimic: Option<Mimic>,
    /// Index of the parent link.
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
}

impl Joint {
    /// This joint's transform at `value` (radians, or mm): origin, then the motion.
    pub fn transform(&self, value: f64) -> Pose {
        let motion = match self.kind {
            JointKind::Fixed => Pose::identity(),
            JointKind::Prismatic => Pose::from_parts(
                Translation3::from(self.axis.into_inner() * value),
                Default::default(),
            ),
            JointKind::Revolute | JointKind::Continuous => Pose::from_parts(
                Translation3::identity(),
                nalgebra::Rotation3::from_axis_angle(&self.axis, value),
            ),
        };
        self.origin * motion
    }
}

/// A checked kinematic tree.
#[derive(Debug, Clone)]
pub struct Tree {
    /// The robot's name.
    pub name: String,
    /// Link names, by index.
    pub links: Vec<String>,
    /// Joints, in the URDF's order.
    pub joints: Vec<Joint>,
    /// Index of the root link (no parent joint).
    pub root: usize,
    /// For each link, the joint whose child it is (`None` for the root).
    pub parent_joint: Vec<Option<usize>>,
}

/// Largest length accepted in a URDF origin, metres (100 m).
const MAX_ORIGIN_M: f64 = 100.0;

fn finite(joint: &str, what: &str, values: &[f64]) -> Result<(), ImportError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(ImportError::Tree(format!(
            "joint {joint}: {what} has {v}, not a finite number"
        ))),
        None => Ok(()),
    }
}

fn kind_of(
    joint: &xml::Joint,
    types: &HashMap<String, JointKind>,
) -> Result<JointKind, ImportError> {
    if let Some(k) = types.get(&joint.name) {
        return Ok(*k);
    }
    JointKind::from_name(&joint.kind).ok_or_else(|| {
        ImportError::Tree(format!(
            "joint {}: type {:?} is not a serial arm's joint (revolute, continuous, prismatic or \
             fixed)",
            joint.name, joint.kind
        ))
    })
}

/// One URDF joint, checked and in millimetres; `links` maps link names to indices.
fn joint_of(
    j: &xml::Joint,
    links: &HashMap<&str, usize>,
    types: &HashMap<String, JointKind>,
) -> Result<Joint, ImportError> {
    let name = &j.name;
    finite(name, "origin xyz", &j.origin.xyz)?;
    finite(name, "origin rpy", &j.origin.rpy)?;
    finite(name, "axis", &j.axis)?;
    if let Some(v) = j.origin.xyz.iter().find(|v| v.abs() > MAX_ORIGIN_M) {
        return Err(ImportError::Tree(format!(
            "joint {name}: origin xyz {v} m is beyond +-{MAX_ORIGIN_M} m"
        )));
    }
    let kind = kind_of(j, types)?;
    let axis = Unit::try_new(Vector3::from(j.axis), 1e-9)
        .ok_or_else(|| ImportError::Tree(format!("joint {name}: its axis is the zero vector")))?;
    let link = |l: &str, role: &str| {
        links.get(l).copied().ok_or_else(|| {
            ImportError::Tree(format!(
                "joint {name}: its {role} link {l:?} is not declared"
            ))
        })
    };
    let scale = if kind == JointKind::Prismatic {
        1000.0
    } else {
        1.0
    };
    let lim = j.limit.unwrap_or(xml::Limit {
        lower: 0.0,
        upper: 0.0,
        velocity: None,
    });
    finite(
        name,
        "limit",
        &[lim.lower, lim.upper, lim.velocity.unwrap_or(0.0)],
    )?;
    if lim.lower > lim.upper {
        return Err(ImportError::Tree(format!(
            "joint {name}: <limit lower=\"{}\" upper=\"{}\">: the lower limit is above the upper",
            lim.lower, lim.upper
        )));
    }
    let [x, y, z] = j.origin.xyz.map(|m| m * 1000.0);
    let [roll, pitch, yaw] = j.origin.rpy;
    Ok(Joint {
        name: name.clone(),
        kind,
        origin: Pose::from_parts(
            Translation3::new(x, y, z),
            rotation_from_ypr(yaw, pitch, roll),
        ),
        axis,
        // A URDF without <limit> reads as 0..0: no usable limits.
        limits: (lim.upper > lim.lower).then_some([lim.lower * scale, lim.upper * scale]),
        velocity: lim.velocity.filter(|v| *v > 0.0).map(|v| v * scale),
        mimic: None,
        parent: link(&j.parent, "parent")?,
        child: link(&j.child, "child")?,
    })
}

impl Tree {
    /// The checked tree of a parsed URDF; `types` overrides joint types by name (the overlay).
    pub fn new(
        robot: &xml::Robot,
        types: &HashMap<String, JointKind>,
    ) -> Result<Tree, ImportError> {
        let mut links = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if links.insert(l.name.as_str(), i).is_some() {
                return Err(ImportError::Tree(format!(
                    "link {:?} is declared twice",
                    l.name
                )));
            }
        }
        if links.is_empty() {
            return Err(ImportError::Tree("the robot has no link".into()));
        }
        let mut joints = Vec::with_capacity(robot.joints.len());
        let mut by_name = HashMap::new();
        for j in &robot.joints {
            if by_name.insert(j.name.clone(), joints.len()).is_some() {
                return Err(ImportError::Tree(format!(
                    "joint {:?} is declared twice",
                    j.name
                )));
            }
            joints.push(joint_of(j, &links, types)?);
        }
        for (i, j) in robot.joints.iter().enumerate() {
            if let Some(m) = &j.mimic {
                joints[i].mimic = Some(mimic_of(&j.name, m, &by_name)?);
            }
        }
        if let Some(unknown) = types.keys().find(|k| !by_name.contains_key(*k)) {
            return Err(ImportError::Overlay(format!(
                "[types] names joint {unknown:?}, which the URDF does not have"
            )));
        }
        let names = robot.links.iter().map(|l| l.name.clone()).collect();
        Tree::linked(robot.name.clone(), names, joints)
    }

    /// Checks parents, the root and loops, and indexes each link's parent joint.
    fn linked(name: String, links: Vec<String>, joints: Vec<Joint>) -> Result<Tree, ImportError> {
        let mut parent_joint = vec![None; links.len()];
        for (i, j) in joints.iter().enumerate() {
            if let Some(first) = parent_joint[j.child].replace(i) {
                return Err(ImportError::Tree(format!(
                    "link {:?} is the child of two joints, {:?} and {:?}: a loop, which a serial \
                     chain cannot have",
                    links[j.child], joints[first].name, j.name
                )));
            }
        }
        let roots: Vec<usize> = (0..links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        let root = match roots.as_slice() {
            [root] => *root,
            [] => {
                return Err(ImportError::Tree(
                    "every link has a parent: the joints form a loop".into(),
                ));
            }
            [a, b, ..] => {
                return Err(ImportError::Tree(format!(
                    "two roots, links {:?} and {:?}: a robot is one tree",
                    links[*a], links[*b]
                )));
            }
        };
        let tree = Tree {
            name,
            links,
            joints,
            root,
            parent_joint,
        };
        // One root and one parent each: a loop would leave its links unreachable from the root.
        let order = tree.links_from_root();
        if order.len() < tree.links.len() {
            let mut reached = vec![false; tree.links.len()];
            order.iter().for_each(|&l| reached[l] = true);
            let lost = reached.iter().position(|r| !r).unwrap_or(0);
            return Err(ImportError::Tree(format!(
                "link {:?} lies on a loop of joints",
                tree.links[lost]
            )));
        }
        Ok(tree)
    }

    /// The links reachable from the root, each after its parent (breadth first), in time
    /// linear in the tree's size.
    pub fn links_from_root(&self) -> Vec<usize> {
        let mut children = vec![Vec::new(); self.links.len()];
        for j in &self.joints {
            children[j.parent].push(j.child);
        }
        let mut order = vec![self.root];
        let mut next = 0;
        while next < order.len() {
            let at = order[next];
            next += 1;
            order.extend(children[at].iter().copied());
        }
        order
    }

    /// The joints from the root to link `link`, root first.
    pub fn path_to(&self, link: usize) -> Result<Vec<usize>, ImportError> {
        let mut path = Vec::new();
        let mut at = link;
        while let Some(j) = self.parent_joint[at] {
            if path.len() > self.joints.len() {
                return Err(ImportError::Tree(format!(
                    "link {:?} lies on a loop of joints",
                    self.links[link]
                )));
            }
            path.push(j);
            at = self.joints[j].parent;
        }
        path.reverse();
        Ok(path)
    }

    /// The index of the link named `name`.
    pub fn link(&self, name: &str) -> Result<usize, ImportError> {
        self.links
            .iter()
            .position(|l| l == name)
            .ok_or_else(|| ImportError::Chain(format!("the URDF has no link {name:?}")))
    }

    /// The index of the joint named `name`.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Makes joint `follower` follow `mimic` (the overlay's `[mimic]`).
    pub fn set_mimic(&mut self, follower: usize, mimic: Mimic) {
        self.joints[follower].mimic = Some(mimic);
    }
}

fn mimic_of(
    joint: &str,
    m: &xml::Mimic,
    by_name: &HashMap<String, usize>,
) -> Result<Mimic, ImportError> {
    let leader = *by_name.get(&m.joint).ok_or_else(|| {
        ImportError::Tree(format!(
            "joint {joint}: it mimics joint {:?}, which the URDF does not have",
            m.joint
        ))
    })?;
    let (multiplier, offset) = (m.multiplier, m.offset);
    finite(joint, "mimic", &[multiplier, offset])?;
    Ok(Mimic {
        leader,
        multiplier,
        offset,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A URDF with links `l0..l{n}` and the given joints, each `(name, type, parent, child,
    /// extra XML)`.
    pub(crate) fn urdf(links: usize, joints: &[(&str, &str, &str, &str, &str)]) -> String {
        let mut s = String::from("<robot name=\"t\">\n");
        for l in 0..links {
            s += &format!("<link name=\"l{l}\"/>\n");
        }
        for (name, kind, parent, child, extra) in joints {
            s += &format!(
                "<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/>\
                 <child link=\"{child}\"/>{extra}</joint>\n"
            );
        }
        s + "</robot>\n"
    }

    fn tree_error(text: &str) -> String {
        let robot = xml::parse(text).expect("valid XML");
        Tree::new(&robot, &HashMap::new())
            .expect_err("a broken tree")
            .to_string()
    }

    #[test]
    fn broken_trees_name_what_is_wrong() {
        let one = |kind: &str, extra: &str| urdf(2, &[("a", kind, "l0", "l1", extra)]);
        let cases = [
            (
                urdf(
                    3,
                    &[
                        ("a", "revolute", "l0", "l1", ""),
                        ("b", "revolute", "l0", "l1", ""),
                    ],
                ),
                "child of two joints",
            ),
            (
                urdf(
                    2,
                    &[
                        ("a", "revolute", "l0", "l1", ""),
                        ("b", "revolute", "l1", "l0", ""),
                    ],
                ),
                "loop",
            ),
            (urdf(3, &[("a", "revolute", "l0", "l1", "")]), "two roots"),
            (
                urdf(2, &[("a", "revolute", "l0", "l9", "")]),
                "\"l9\" is not declared",
            ),
            (
                one("revolute", "<mimic joint=\"zz\"/>"),
                "mimics joint \"zz\"",
            ),
            (
                one("revolute", "<origin xyz=\"0 NaN 0\"/>"),
                "not a finite number",
            ),
            (one("revolute", "<axis xyz=\"0 0 0\"/>"), "zero vector"),
            (one("floating", ""), "not a serial arm's joint"),
            (one("revolute", "<origin xyz=\"1e9 0 0\"/>"), "beyond"),
            (
                one("revolute", "<limit lower=\"1\" upper=\"-1\"/>"),
                "joint a: <limit lower=\"1\" upper=\"-1\">: the lower limit is above the upper",
            ),
        ];
        for (text, want) in cases {
            let e = tree_error(&text);
            assert!(e.contains(want), "{e:?} lacks {want:?}");
        }
    }

    #[test]
    fn a_chain_reads_in_millimetres_with_its_limits() {
        let text = urdf(
            2,
            &[(
                "a",
                "revolute",
                "l0",
                "l1",
                "<origin xyz=\"0.1 0 0.5\" rpy=\"0 0 1.5\"/>\
               <axis xyz=\"0 0 2\"/><limit lower=\"-1\" upper=\"2\" velocity=\"3\"/>",
            )],
        );
        let tree = Tree::new(&xml::parse(&text).unwrap(), &HashMap::new()).unwrap();
        let j = &tree.joints[0];
        assert_eq!(j.origin.translation.vector, Vector3::new(100.0, 0.0, 500.0));
        assert_eq!(j.axis.into_inner(), Vector3::z());
        assert_eq!((j.limits, j.velocity), (Some([-1.0, 2.0]), Some(3.0)));
        assert_eq!((tree.root, tree.path_to(1).unwrap()), (0, vec![0]));
    }
}
