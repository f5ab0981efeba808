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

use nalgebra::{Matrix3, Rotation3, Translation3, Vector6};

use crate::chain::{SixthRow, Topology, check_wrist_centre};
use crate::ik::IkGeometry;
use crate::pose::{Pose, rot_x};
use crate::solids::Solids;

/// Joint values q1..q6 in radians, in this model's convention (see docs/robot-file.md).
pub type Joints = Vector6<f64>;

/// Number of rows in the chain: DH rows 1, 2, 3, 4, 5, 5b (or 6) and the flange row.
pub const CHAIN_ROWS: usize = 7;

/// One modified-DH row as read from the robot file (millimetres, radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhRow {
    /// Twist `alpha_{i-1}` about the previous x axis, radians.
    pub alpha: f64,
    /// Length `a_{i-1}` along the previous x axis, millimetres.
    pub a_mm: f64,
    /// Offset `d_i` along the new z axis, millimetres.
    pub d_mm: f64,
    /// Constant added to the joint angle, radians.
    pub offset: f64,
}

/// A chain row: a fixed transform, then a rotation about z by `offset + coefficient * q[joint]`.
#[derive(Debug, Clone, Copy)]
pub struct Link {
    /// Transform from the previous frame to this row's joint frame at zero angle.
    pub fixed: Pose,
    /// Index (0-based) of the joint that drives this row.
    pub joint: usize,
    /// Gear ratio from the joint value to the row angle (1 or -1 here).
    pub coefficient: f64,
    /// Constant angle offset, radians.
    pub offset: f64,
    /// `(sin, cos)` of the offset, exact for whole quarter turns.
    pub(crate) offset_sc: (f64, f64),
    /// How `fixed` is applied: the shape of a DH row allows a cheap product.
    pub(crate) kind: LinkKind,
}

/// The shape of a link's fixed transform, chosen once so that FK does only the work it needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LinkKind {
    /// DH row `RotX(alpha) TransX(a) .. TransZ(d)` with `twist` = alpha.
    Dh { twist: Turn, a: f64, d: f64 },
    /// Any other fixed transform (the flange).
    General,
}

/// A constant angle as it acts on `(sin, cos)` pairs and on frame columns: whole quarter turns
/// (the common DH twists and offsets) are exact swaps and sign flips, other angles a product.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Turn {
    /// `k` quarter turns, `k` in 0..4.
    Quarters(u8),
    /// Any other angle, as `(sin, cos)`.
    Angle(f64, f64),
}

impl Turn {
    /// The turn of `angle` (radians); within 1e-12 of a quarter multiple counts as one.
    pub(crate) fn of(angle: f64) -> Turn {
        let quarter = angle / std::f64::consts::FRAC_PI_2;
        if (quarter - quarter.round()).abs() < 1e-12 {
            Turn::Quarters((quarter.round() as i64).rem_euclid(4) as u8)
        } else {
            let (s, c) = angle.sin_cos();
            Turn::Angle(s, c)
        }
    }

    /// `(sin, cos)` of the angle, exact for quarter turns.
    pub(crate) fn sc(self) -> (f64, f64) {
        match self {
            Turn::Quarters(0) => (0.0, 1.0),
            Turn::Quarters(1) => (1.0, 0.0),
            Turn::Quarters(2) => (0.0, -1.0),
            Turn::Quarters(_) => (-1.0, 0.0),
            Turn::Angle(s, c) => (s, c),
        }
    }
}

/// The map from the `(sin, cos)` of an angle `x` to those of `offset + k x` (k is 1, -1 or 0):
/// `sin = m[0] sx + m[1] cx + m[4]`, `cos = m[2] sx + m[3] cx + m[5]`; exact for quarter-turn
/// offsets. With k = 0 (a fixed row) only the constants remain.
fn angle_map(offset: f64, k: f64) -> [f64; 6] {
    let (so, co) = Turn::of(offset).sc();
    if k == 0.0 {
        return [0.0, 0.0, 0.0, 0.0, so, co];
    }
    [co * k, so, -so * k, co, 0.0, 0.0]
}

impl Link {
    /// A link from a modified-DH row driven by `joint` with gear `coefficient`.
    pub fn from_dh(row: &DhRow, joint: usize, coefficient: f64) -> Link {
        let r = Rotation3::from_matrix_unchecked(rot_x(row.alpha));
        let t = r * nalgebra::Vector3::new(row.a_mm, 0.0, row.d_mm);
        Link {
            fixed: Pose::from_parts(Translation3::from(t), r),
            joint,
            coefficient,
            offset: row.offset,
            offset_sc: Turn::of(row.offset).sc(),
            kind: LinkKind::Dh {
                twist: Turn::of(row.alpha),
                a: row.a_mm,
                d: row.d_mm,
            },
        }
    }

    /// A link with a general fixed transform (the flange row).
    pub fn general(fixed: Pose, joint: usize, coefficient: f64, offset: f64) -> Link {
        Link {
            fixed,
            joint,
            coefficient,
            offset,
            offset_sc: Turn::of(offset).sc(),
            kind: LinkKind::General,
        }
    }

    /// The row angle for joint values `q`, radians.
    #[inline]
    pub fn angle(&self, q: &Joints) -> f64 {
        self.offset + self.coefficient * q[self.joint]
    }
}

/// Closed joint range `[min, max]` in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRange {
    /// Lowest allowed value, radians.
    pub min: f64,
    /// Highest allowed value, radians.
    pub max: f64,
}

impl JointRange {
    /// Whether `value` lies in the range (with a 1e-9 rad allowance for rounding).
    #[inline]
    pub fn contains(&self, value: f64) -> bool {
        value >= self.min - 1e-9 && value <= self.max + 1e-9
    }

    /// Width of the range, radians.
    pub fn span(&self) -> f64 {
        self.max - self.min
    }

    /// `value + k * 2 pi` inside the range with the smallest magnitude, if any `k` fits.
    pub fn fit_turn(&self, value: f64) -> Option<f64> {
        let tau = std::f64::consts::TAU;
        let (lo, hi) = (self.min - 1e-9, self.max + 1e-9);
        // The turn closest to zero, else the in-range turn nearest to it.
        let nearest = value - (value / tau).round() * tau;
        let v = if nearest < lo {
            value + ((lo - value) / tau).ceil() * tau
        } else if nearest > hi {
            value + ((hi - value) / tau).floor() * tau
        } else {
            nearest
        };
        (v >= lo && v <= hi).then_some(v)
    }
}

/// The wrist-singularity rule: q5 stays `margin` away from every singular value (periodic).
#[derive(Debug, Clone, PartialEq)]
pub struct WristRule {
    /// Singular values of q5, radians.
    pub singular_q5: Vec<f64>,
    /// Smallest allowed distance from a singular value, radians.
    pub margin: f64,
}

impl WristRule {
    /// Angular distance (radians, in [0, pi]) from q5 to the nearest singular value.
    pub fn distance(&self, q5: f64) -> f64 {
        self.singular_q5
            .iter()
            .map(|s| wrap_angle(q5 - s).abs())
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether q5 keeps the margin from every singular value.
    #[inline]
    pub fn ok(&self, q5: f64) -> bool {
        self.distance(q5) >= self.margin - 1e-12
    }
}

/// The angle wrapped into (-pi, pi].
#[inline]
pub fn wrap_angle(angle: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let mut a = angle % tau;
    if a <= -std::f64::consts::PI {
        a += tau;
    } else if a > std::f64::consts::PI {
        a -= tau;
    }
    a
}

/// Speed and acceleration limits of the six axes, with where the figures come from.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisLimits {
    /// Largest speed per axis, rad/s.
    pub speed_rad_s: [f64; 6],
    /// Largest acceleration per axis, rad/s^2.
    pub accel_rad_s2: [f64; 6],
    /// Where the figures come from (shown with every output that uses them).
    pub source: String,
}

/// The tool's load as a controller wants it (ABB `loaddata`): its mass and centre of gravity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolLoad {
    /// Mass of the tool (gun, hoses carried by the flange), kg; positive.
    pub mass_kg: f64,
    /// Centre of gravity in the flange frame, mm.
    pub cog_mm: [f64; 3],
}

impl ToolLoad {
    /// Largest mass accepted, kg (a sanity bound, far above any painting robot's payload).
    pub const MAX_MASS_KG: f64 = 1000.0;

    /// A load from its mass and centre of gravity, or what is wrong with them.
    pub fn new(mass_kg: f64, cog_mm: [f64; 3]) -> Result<ToolLoad, String> {
        if !(mass_kg > 0.0 && mass_kg <= Self::MAX_MASS_KG) {
            return Err(format!(
                "tool mass {mass_kg} kg is not in (0, {}] kg",
                Self::MAX_MASS_KG
            ));
        }
        if let Some(v) = cog_mm
            .iter()
            .find(|v| !v.is_finite() || v.abs() > crate::robot_file::MAX_LINK_MM)
        {
            return Err(format!(
                "centre of gravity coordinate {v} mm is not within +-{} mm",
                crate::robot_file::MAX_LINK_MM
            ));
        }
        Ok(ToolLoad { mass_kg, cog_mm })
    }
}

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
    /// The closed-form seeds' constants (`None` for [`Topology::General`]).
    pub(crate) ik: Option<IkGeometry>,
    /// Why the chain has no closed-form kernel, for [`Topology::General`].
    pub(crate) general_because: Option<String>,
    /// The numerical IK's starts, for [`Topology::General`] (empty otherwise).
    pub(crate) general_starts: Vec<Joints>,
    /// Axis speed and acceleration limits, when the robot file gives them (not part of the
    /// kinematic hash: the map does not depend on them).
    pub(crate) axes: Option<AxisLimits>,
    /// The tool's load, when the robot file gives it (not part of the kinematic hash).
    pub(crate) tool_load: Option<ToolLoad>,
    /// Collision solids, when the robot file gives them (not part of the kinematic hash).
    pub(crate) solids: Option<Solids>,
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
            let topology = Topology::of(&dh, sixth)?;
            if topology == Topology::SphericalWrist {
                check_wrist_centre(links)?;
            }
            Ok((topology, IkGeometry::new(&dh, links)?))
        };
        let (topology, ik, general_because) = match kernel(&links) {
            Ok((t, g)) => (t, Some(g), None),
            Err(why) => (Topology::General(sixth), None, Some(why)),
        };
        // theta5b = o5b + k5b q5 with q5 = (theta5 - o5) / k5.
        let ratio = links[5].coefficient / links[4].coefficient;
        let row5b_map = angle_map(links[5].offset - ratio * links[4].offset, ratio);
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
            ik,
            general_because,
            general_starts: Vec::new(),
            axes: None,
            tool_load: None,
            solids: None,
        };
        if !topology.has_kernel() {
            model.general_starts = model.spread_starts(GENERAL_STARTS);
        }
        Ok(model)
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

    /// A copy of this model with these axis limits.
    pub fn with_axes(&self, axes: Option<AxisLimits>) -> Model {
        Model {
            axes,
            ..self.clone()
        }
    }

    /// A copy of this model with this tool load.
    pub fn with_tool_load(&self, tool_load: Option<ToolLoad>) -> Model {
        Model {
            tool_load,
            ..self.clone()
        }
    }

    /// The tool's load, if the robot file gives it.
    pub fn tool_load(&self) -> Option<&ToolLoad> {
        self.tool_load.as_ref()
    }

    /// The axis speed and acceleration limits, if the robot file gives them.
    pub fn axes(&self) -> Option<&AxisLimits> {
        self.axes.as_ref()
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

/// A rotation matrix from its rows, for tests and tools.
pub fn matrix_from_rows(rows: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_row_slice(&[
        rows[0][0], rows[0][1], rows[0][2], rows[1][0], rows[1][1], rows[1][2], rows[2][0],
        rows[2][1], rows[2][2],
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn fit_turn_picks_smallest_turn_in_range() {
        let r = JointRange {
            min: -4.0 * PI,
            max: 4.0 * PI,
        };
        assert!((r.fit_turn(3.0 * PI + 0.1).unwrap() - (-PI + 0.1)).abs() < 1e-12);
        let narrow = JointRange { min: 1.0, max: 2.0 };
        assert!((narrow.fit_turn(1.5 - 2.0 * PI).unwrap() - 1.5).abs() < 1e-12);
        assert!(narrow.fit_turn(0.5).is_none());
    }

    #[test]
    fn wrist_rule_is_periodic() {
        let w = WristRule {
            singular_q5: vec![0.0, PI],
            margin: 10f64.to_radians(),
        };
        assert!(w.ok(90f64.to_radians()));
        assert!(!w.ok(5f64.to_radians()));
        assert!(!w.ok(-175f64.to_radians()));
        assert!(w.ok(-170f64.to_radians()));
        assert!(!w.ok(365f64.to_radians()));
    }
}
