//! The arm's chain in a URDF tree: the joints from the base link to the flange link, six of
//! them independent axes and the rest fixed or mimics of an axis; and its forward kinematics
//! written from the URDF's own joint origins (no DH rows), which the DH conversion is checked
//! against.

use basepos_kinematics::pose::Pose;
use nalgebra::{Point3, Unit, Vector3};

use crate::ImportError;
use crate::tree::{JointKind, Tree};

/// A mimic joint on the chain, in terms of the arm's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Follower {
    /// Index of the joint in the tree.
    pub joint: usize,
    /// Which of the six axes (0-based) it follows.
    pub axis: usize,
    /// `value = multiplier * axis value + offset`.
    pub multiplier: f64,
    /// Constant, radians (mm for a prismatic joint).
    pub offset: f64,
}

/// The chain from the base link to the flange link.
#[derive(Debug, Clone)]
pub struct ArmChain {
    /// The link whose frame is the robot's base frame.
    pub base_link: usize,
    /// The link whose frame is the flange.
    pub flange_link: usize,
    /// Every joint from the base link to the flange link, base first.
    pub steps: Vec<usize>,
    /// The six independent moving joints, in chain order.
    pub axes: [usize; 6],
    /// The mimic joints on the chain.
    pub followers: Vec<Follower>,
}

/// A joint axis as a line in the base frame: a point on it (mm) and its direction.
#[derive(Debug, Clone, Copy)]
pub struct AxisLine {
    /// The joint frame's origin.
    pub point: Point3<f64>,
    /// The axis direction.
    pub direction: Unit<Vector3<f64>>,
}

/// The links no joint leads away from.
fn leaves(tree: &Tree) -> Vec<usize> {
    let mut has_child = vec![false; tree.links.len()];
    for j in &tree.joints {
        has_child[j.parent] = true;
    }
    (0..tree.links.len()).filter(|&l| !has_child[l]).collect()
}

/// For each link, (moving joints, joints) on its path from the root: one pass down the tree.
fn depths(tree: &Tree) -> Vec<(usize, usize)> {
    let mut depth = vec![(0, 0); tree.links.len()];
    for l in tree.links_from_root() {
        if let Some(j) = tree.parent_joint[l] {
            let joint = &tree.joints[j];
            let (moving, all) = depth[joint.parent];
            depth[l] = (moving + usize::from(joint.kind.moves()), all + 1);
        }
    }
    depth
}

/// The flange link when none is named: the leaf with the most moving joints above it (then
/// the most joints); two different such leaves are an error that asks for `--flange-link`.
fn default_flange(tree: &Tree) -> Result<usize, ImportError> {
    let depth = depths(tree);
    let mut best: Vec<(usize, (usize, usize))> = Vec::new();
    for leaf in leaves(tree) {
        let key = depth[leaf];
        match best.first().map(|b| b.1) {
            Some(k) if k > key => {}
            Some(k) if k == key => best.push((leaf, key)),
            _ => best = vec![(leaf, key)],
        }
    }
    match best.as_slice() {
        [(leaf, _)] => Ok(*leaf),
        [(a, _), (b, _), ..] => Err(ImportError::Chain(format!(
            "links {:?} and {:?} are both ends of the longest chain: name the flange with \
             --flange-link",
            tree.links[*a], tree.links[*b]
        ))),
        [] => Err(ImportError::Chain("the tree has no leaf link".into())),
    }
}

impl ArmChain {
    /// The chain from `base` (default: the root) to `flange` (default: the end of the longest chain, `default_flange`).
    pub fn new(
        tree: &Tree,
        base: Option<&str>,
        flange: Option<&str>,
    ) -> Result<ArmChain, ImportError> {
        let flange_link = match flange {
            Some(name) => tree.link(name)?,
            None => default_flange(tree)?,
        };
        let base_link = match base {
            Some(name) => tree.link(name)?,
            None => tree.root,
        };
        let full = tree.path_to(flange_link)?;
        let start = if base_link == tree.root {
            0
        } else {
            full.iter()
                .position(|&j| tree.joints[j].parent == base_link)
                .ok_or_else(|| {
                    ImportError::Chain(format!(
                        "base link {:?} is not above flange link {:?}",
                        tree.links[base_link], tree.links[flange_link]
                    ))
                })?
        };
        let steps = full[start..].to_vec();
        let (axes, followers) = axes_of(tree, &steps, base_link, flange_link)?;
        Ok(ArmChain {
            base_link,
            flange_link,
            steps,
            axes,
            followers,
        })
    }

    /// The chain's moving joints (tree indices), base first.
    pub fn moving(&self, tree: &Tree) -> Vec<usize> {
        self.steps
            .iter()
            .copied()
            .filter(|&j| tree.joints[j].kind.moves())
            .collect()
    }

    /// The value of every joint on the chain (by tree index) for axis values `q`.
    pub fn joint_values(&self, tree: &Tree, q: &[f64; 6]) -> Vec<f64> {
        let mut values = vec![0.0; tree.joints.len()];
        for (i, &j) in self.axes.iter().enumerate() {
            values[j] = q[i];
        }
        for f in &self.followers {
            values[f.joint] = f.multiplier * q[f.axis] + f.offset;
        }
        values
    }

    /// Forward kinematics: the flange link's frame in the base link's frame (mm) at axis
    /// values `q` (radians, mm for prismatic axes), as the URDF's origins give it.
    pub fn flange(&self, tree: &Tree, q: &[f64; 6]) -> Pose {
        let values = self.joint_values(tree, q);
        self.steps.iter().fold(Pose::identity(), |t, &j| {
            t * tree.joints[j].transform(values[j])
        })
    }

    /// Each moving joint's axis line in the base frame at axis values `q`, in chain order.
    pub fn axis_lines(&self, tree: &Tree, q: &[f64; 6]) -> Vec<(usize, AxisLine)> {
        let values = self.joint_values(tree, q);
        let mut t = Pose::identity();
        let mut lines = Vec::new();
        for &j in &self.steps {
            let joint = &tree.joints[j];
            let before = t * joint.origin;
            if joint.kind.moves() {
                lines.push((
                    j,
                    AxisLine {
                        point: Point3::from(before.translation.vector),
                        direction: Unit::new_normalize(before.rotation * joint.axis.into_inner()),
                    },
                ));
            }
            t *= joint.transform(values[j]);
        }
        lines
    }
}

/// The moving joints among `steps`, in order.
fn moving_of(tree: &Tree, steps: &[usize]) -> Vec<usize> {
    steps
        .iter()
        .copied()
        .filter(|&j| tree.joints[j].kind.moves())
        .collect()
}

/// The six independent axes on `steps`, and the mimics of them.
fn axes_of(
    tree: &Tree,
    steps: &[usize],
    base: usize,
    flange: usize,
) -> Result<([usize; 6], Vec<Follower>), ImportError> {
    let moving = moving_of(tree, steps);
    let independent: Vec<usize> = moving
        .iter()
        .copied()
        .filter(|&j| tree.joints[j].mimic.is_none())
        .collect();
    let axes: [usize; 6] = independent.as_slice().try_into().map_err(|_| {
        // The first dozen named: a URDF of thousands of joints gets a message of one line.
        let mut names: Vec<String> = independent
            .iter()
            .take(12)
            .map(|&j| tree.joints[j].name.clone())
            .collect();
        if independent.len() > names.len() {
            names.push(format!("and {} more", independent.len() - names.len()));
        }
        let hint = if independent.len() == 7 {
            ": if one of them is geared to another (a coupled wrist's 5b), declare it in a \
             --robot-overlay file, e.g. [mimic] joint5b = { joint = \"joint5\", multiplier = -1 }"
        } else {
            ""
        };
        ImportError::Chain(format!(
            "the chain from {:?} to {:?} has {} independent moving joints ({}); a 6-axis arm has 6{hint}",
            tree.links[base],
            tree.links[flange],
            independent.len(),
            names.join(", ")
        ))
    })?;
    let mut followers = Vec::new();
    for &j in &moving {
        let Some(m) = &tree.joints[j].mimic else {
            continue;
        };
        let axis = axes.iter().position(|&a| a == m.leader).ok_or_else(|| {
            ImportError::Chain(format!(
                "joint {} mimics joint {}, which is not one of the chain's six axes",
                tree.joints[j].name, tree.joints[m.leader].name
            ))
        })?;
        followers.push(Follower {
            joint: j,
            axis,
            multiplier: m.multiplier,
            offset: m.offset,
        });
    }
    if let Some(&j) = moving
        .iter()
        .find(|&&j| tree.joints[j].kind == JointKind::Prismatic)
    {
        return Err(ImportError::Kernel(format!(
            "joint {} is prismatic: the planner's arm kernels are revolute arms (a linear axis \
             belongs to the platform, docs/method.md section 14)",
            tree.joints[j].name
        )));
    }
    Ok((axes, followers))
}
