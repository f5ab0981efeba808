//! The immutable robot model: the coupled-wrist chain of method section 3, joint limits,
//! wrist-singularity rule, tool and mount.
//!
//! The arm's kind ([`Topology`]) is found from the rows when the model is assembled; it says
//! which joint drives each row and picks the FK and IK kernels.
//!
//! Every row of the chain is written `Fixed * RotZ(offset + coefficient * q_joint)`: a modified
//! DH row `RotX(alpha) TransX(a) RotZ(theta) TransZ(d)` has `Fixed = RotX(alpha) Trans(a, 0, d)`
//! because `RotZ` and `TransZ` commute. Row 5b is driven by joint 5 with coefficient -1, and the
//! flange row (`F * Rz(q6)`) closes the chain. Angles are radians, lengths millimetres.

use nalgebra::Rotation3;

use crate::ik_geometry::{IkGeometry, IkKernel};
use crate::links::{CHAIN_ROWS, DhRow, JointRange, Joints, Link, WristRule, angle_map};
use crate::pose::Pose;
use crate::topology::{SixthRow, Topology, check_wrist_centre};

/// The robot: chain, limits, wrist rule, tool and mount. Immutable once built; see [`crate::Data`]
/// for the scratch space that hot loops reuse.
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) dh: [DhRow; 6],
    pub(crate) links: [Link; CHAIN_ROWS],
    pub(crate) limits: [JointRange; 6],
    pub(crate) wrist: WristRule,
    pub(crate) tool: Pose,
    /// Whether the tool only translates (its rotation is the identity): TCP is then one cheap
    /// offset from the flange.
    pub(crate) tool_translates_only: bool,
    pub(crate) mount: Rotation3<f64>,
    pub(crate) topology: Topology,
    /// The IK kernel: closed form for a chain with one, else the general one.
    pub(crate) kernel: IkKernel,
    /// Row 5b's angle from row 5's (both driven by joint 5; constant for a spherical wrist's
    /// fixed row 6), as an [`angle_map`].
    pub(crate) row5b_map: [f64; 6],
}

impl Model {
    /// Builds a model from its parts. The chain gets a closed-form IK kernel where it fits
    /// one ([`Topology::of`], the wrist centre, the seeds' constants) and `numeric` is false;
    /// else it is [`Topology::General`], with the reason kept.
    pub(crate) fn assemble(
        name: String,
        (dh, sixth): ([DhRow; 6], SixthRow),
        flange: Pose,
        limits: [JointRange; 6],
        (wrist, numeric): (WristRule, bool),
        tool: Pose,
        mount: Rotation3<f64>,
    ) -> Result<Model, String> {
        let mut links = [Link::general(Pose::identity(), 5, 1.0, 0.0); CHAIN_ROWS];
        for (i, (joint, gear)) in Topology::General(sixth)
            .row_joints()
            .into_iter()
            .enumerate()
        {
            links[i] = Link::from_dh(&dh[i], joint, gear);
        }
        links[6] = Link::general(flange, 5, 1.0, 0.0);
        // One seed kernel serves both wrists: the spherical wrist's offset seen from the flange
        // is constant, so its seeds are exact at the first fixed-point step.
        let kernel = |links: &[Link; CHAIN_ROWS]| -> Result<(Topology, IkGeometry), String> {
            if numeric {
                return Err("the robot file asks for numerical IK (ik = \"numeric\")".into());
            }
            let topology = Topology::of(&dh, sixth).map_err(|e| e.0)?;
            if topology == Topology::SphericalWrist {
                check_wrist_centre(links)?;
            }
            Ok((topology, IkGeometry::new(&dh, links)?))
        };
        let (topology, closed_form) = match kernel(&links) {
            Ok((t, g)) => (t, Ok(g)),
            Err(why) => (Topology::General(sixth), Err(why)),
        };
        // theta5b = o5b + k5b q5 with q5 = (theta5 - o5) / k5.
        let ratio = links[5].coefficient / links[4].coefficient;
        let row5b_map = angle_map(links[5].offset - ratio * links[4].offset, ratio);
        let general = |because| IkKernel::General {
            because,
            starts: Vec::new(),
        };
        let mut model = Model {
            row5b_map,
            name,
            dh,
            links,
            limits,
            wrist,
            tool_translates_only: translates_only(&tool),
            tool,
            mount,
            topology,
            kernel: closed_form.map_or_else(general, |g| IkKernel::ClosedForm(Box::new(g))),
        };
        if let IkKernel::General { because, .. } = &model.kernel {
            let because = because.clone();
            let starts = model.spread_starts(GENERAL_STARTS);
            model.kernel = IkKernel::General { because, starts };
        }
        Ok(model)
    }

    /// The closed-form kernel's constants, for a chain with one.
    pub(crate) fn closed_form(&self) -> Option<&IkGeometry> {
        match &self.kernel {
            IkKernel::ClosedForm(g) => Some(g),
            IkKernel::General { .. } => None,
        }
    }

    /// The general kernel's reason and starts, for a chain without a closed form.
    pub(crate) fn general(&self) -> Option<(&str, &[Joints])> {
        match &self.kernel {
            IkKernel::ClosedForm(_) => None,
            IkKernel::General { because, starts } => Some((because, starts)),
        }
    }

    /// The robot's name from its file.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The chain rows, base to flange.
    pub fn links(&self) -> &[Link; CHAIN_ROWS] {
        &self.links
    }

    /// The modified-DH rows 1, 2, 3, 4, 5, 5b.
    pub fn dh_rows(&self) -> &[DhRow; 6] {
        &self.dh
    }

    /// Joint limits, radians.
    pub fn limits(&self) -> &[JointRange; 6] {
        &self.limits
    }

    /// The wrist-singularity rule.
    pub fn wrist(&self) -> &WristRule {
        &self.wrist
    }

    /// TCP in the flange frame.
    pub fn tool(&self) -> &Pose {
        &self.tool
    }

    /// Rotation M of F1 relative to F0.
    pub fn mount(&self) -> &Rotation3<f64> {
        &self.mount
    }

    /// A copy of this model with another tool.
    pub fn with_tool(&self, tool: Pose) -> Model {
        Model {
            tool_translates_only: translates_only(&tool),
            tool,
            ..self.clone()
        }
    }

    /// A copy of this model standing turned by `yaw_deg` about F0's z axis: its mount becomes
    /// `Rz(yaw) M`, so that the base frame is `Trans(b) Rz(yaw) M`.
    pub fn with_base_yaw(&self, yaw_deg: f64) -> Model {
        if yaw_deg == 0.0 {
            return self.clone();
        }
        let turn = Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), yaw_deg.to_radians());
        self.with_mount(turn * self.mount)
    }

    /// A copy of this model with another mount rotation.
    pub fn with_mount(&self, mount: Rotation3<f64>) -> Model {
        Model {
            mount,
            ..self.clone()
        }
    }

    /// Whether every joint lies within its limits.
    pub fn within_limits(&self, q: &Joints) -> bool {
        (0..6).all(|j| self.limits[j].contains(q[j]))
    }

    /// Whether `q` is admissible: within limits and keeping the wrist margin.
    pub fn admissible(&self, q: &Joints) -> bool {
        self.within_limits(q) && self.wrist.ok(q[4])
    }

    /// A 64-bit hash of what reachability depends on: chain, flange, limits and wrist rule
    /// (not the tool or the mount). Stable across runs and platforms.
    pub fn kinematic_hash(&self) -> u64 {
        let mut h = Fnv64::new();
        for row in &self.dh {
            for v in [row.alpha, row.a_mm, row.d_mm, row.offset] {
                h.write_f64(v);
            }
        }
        let f = &self.links[6].fixed;
        for v in f
            .rotation
            .matrix()
            .iter()
            .chain(f.translation.vector.iter())
        {
            h.write_f64(*v);
        }
        for r in &self.limits {
            h.write_f64(r.min);
            h.write_f64(r.max);
        }
        for s in &self.wrist.singular_q5 {
            h.write_f64(*s);
        }
        h.write_f64(self.wrist.margin);
        // The coupled wrist's hash is what it was before the spherical wrist existed, so that
        // cached maps stay valid.
        if self.topology.sixth() == SixthRow::Axis6 {
            h.write_f64(6.0);
        }
        h.finish()
    }
}

/// Starts of the numerical IK of a chain without a closed-form kernel ([`Topology::General`]).
pub(crate) const GENERAL_STARTS: usize = 36;

/// FNV-1a, 64 bit: a small stable hash for model identity.
struct Fnv64(u64);

impl Fnv64 {
    fn new() -> Fnv64 {
        Fnv64(0xcbf2_9ce4_8422_2325)
    }

    fn write_f64(&mut self, v: f64) {
        // Normalise -0.0 so that equal models hash equally.
        let v = if v == 0.0 { 0.0 } else { v };
        for b in v.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

fn translates_only(pose: &Pose) -> bool {
    *pose.rotation.matrix() == nalgebra::Matrix3::identity()
}
