//! The chain's rows and the joints' ranges (method section 3): a modified-DH row
//! `RotX(alpha) TransX(a) RotZ(theta) TransZ(d)` is written `Fixed * RotZ(offset + k q_joint)`
//! with `Fixed = RotX(alpha) Trans(a, 0, d)` (`RotZ` and `TransZ` commute); the plain product
//! `T = T_1 T_2 ... T_7` of such rows; joint ranges and the wrist-singularity rule. Angles are
//! radians, lengths millimetres.

use nalgebra::{Matrix3, Rotation3, Translation3, Vector6};

use crate::pose::{Pose, rot_x, rot_z};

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
pub(crate) fn angle_map(offset: f64, k: f64) -> [f64; 6] {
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

impl Link {
    /// `fixed * RotZ(theta)`: this row's transform at row angle `theta` (radians).
    pub fn at_angle(&self, theta: f64) -> Pose {
        self.fixed
            * Pose::from_parts(
                Default::default(),
                Rotation3::from_matrix_unchecked(rot_z(theta)),
            )
    }

    /// `parent * self.at_angle(theta)`, with the turn about z applied to the product's first
    /// two columns only (a third of the multiplications of two pose products).
    pub fn after(&self, parent: &Pose, theta: f64) -> Pose {
        let m = parent * self.fixed;
        let r = m.rotation.matrix();
        let (s, c) = theta.sin_cos();
        let (x, y) = (r.column(0), r.column(1));
        let turned = Matrix3::from_columns(&[x * c + y * s, y * c - x * s, r.column(2).into()]);
        Pose::from_parts(m.translation, Rotation3::from_matrix_unchecked(turned))
    }

    /// This row's transform at joint values `q`.
    pub fn transform(&self, q: &Joints) -> Pose {
        self.at_angle(self.angle(q))
    }
}

/// The product of `links` at the given row angles (radians), one plain pose product per row.
pub fn product_at_angles(links: &[Link], angles: &[f64]) -> Pose {
    links
        .iter()
        .zip(angles)
        .fold(Pose::identity(), |t, (link, &theta)| {
            t * link.at_angle(theta)
        })
}

/// Longest link length or offset a robot file may give, mm (100 m: no painting robot is
/// larger, and the map's grid grows with the reach).
pub const MAX_LINK_MM: f64 = 1e5;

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
