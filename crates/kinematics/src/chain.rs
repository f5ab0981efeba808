//! The robot's chain as its file states it (method section 3), evaluated plainly: one pose
//! product per row, `T_i = Fixed_i * RotZ(theta_i)`. This is the one reference of the crate: the
//! fast FK (`fk.rs`), the IK seeds' wrist series (`ik/seed.rs`) and the reachability map's
//! decomposition are optimisations of it, and their tests compare them with it.
//!
//! It also holds what other crates ask of the chain's geometry, by name (shoulder height, arm
//! reach, joint 5's turn rate), and the topology check that picks the FK and IK kernels.

use std::ops::Range;

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::model::{CHAIN_ROWS, DhRow, Joints, Link, Model, Turn};
use crate::pose::{Pose, rot_z};

/// The kinds of arm this crate has kernels for, found from the robot file's rows when a model
/// is assembled. Both kernels share the arm (rows 1 to 4); their wrists differ in row 5b (the
/// file's sixth row). Any other chain is [`Topology::General`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topology {
    /// The IRB 5500 family: twists 0, -90, 0, -90 degrees on rows 1 to 4 (axes 2 and 3
    /// parallel), then a coupled wrist whose rows 5 and 5b are both driven by joint 5, with
    /// gears 1 and -1, closed by the flange row on joint 6.
    CoupledWrist,
    /// The common industrial arm (IRB 2400 and most six-axis arms): the same arm, then a
    /// spherical wrist whose axes 4, 5 and 6 meet in one point. The file's sixth row (named
    /// "6") is fixed: it places axis 6, about which the flange row turns by joint 6.
    SphericalWrist,
    /// Any other chain of these rows (other twists, an offset wrist), or one whose robot file
    /// asks for it (`ik = "numeric"`): FK row by row, and every IK branch by numerical
    /// multi-start (the `ik` module's `numeric`). The sixth row is as the file names it.
    General(SixthRow),
}

/// What the robot file's sixth row is, by its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SixthRow {
    /// Row "5b": the coupled wrist's second row, turned by -q5.
    CoupledRow5b,
    /// Row "6": the fixed row to axis 6 of a spherical wrist.
    Axis6,
}

impl SixthRow {
    /// The row's name in the robot file.
    pub fn name(self) -> &'static str {
        match self {
            SixthRow::CoupledRow5b => "5b",
            SixthRow::Axis6 => "6",
        }
    }

    /// Its gear from q5: -1 for row 5b, 0 for the fixed row 6.
    pub fn gear(self) -> f64 {
        match self {
            SixthRow::CoupledRow5b => -1.0,
            SixthRow::Axis6 => 0.0,
        }
    }
}

impl Topology {
    /// What its sixth row is.
    pub fn sixth(self) -> SixthRow {
        match self {
            Topology::CoupledWrist => SixthRow::CoupledRow5b,
            Topology::SphericalWrist => SixthRow::Axis6,
            Topology::General(sixth) => sixth,
        }
    }

    /// Whether IK has a closed-form kernel (else numerical multi-start).
    pub fn has_kernel(self) -> bool {
        !matches!(self, Topology::General(_))
    }

    /// The topology of these DH rows, or why no kernel fits them.
    pub fn of(dh: &[DhRow; 6], sixth: SixthRow) -> Result<Topology, String> {
        let twists = [(0, 0.0), (3, -90.0), (0, 0.0), (3, -90.0)];
        for (i, (quarters, degrees)) in twists.into_iter().enumerate() {
            if Turn::of(dh[i].alpha) != Turn::Quarters(quarters) {
                return Err(format!(
                    "row {} alpha_deg must be {degrees}: the arm kernels are the IRB 5500's and \
                     the spherical wrist's (twists 0, -90, 0, -90 on rows 1 to 4)",
                    i + 1,
                ));
            }
        }
        if dh[2].a_mm.abs() < 1.0 || dh[3].d_mm.abs() < 1.0 {
            return Err(
                "rows 3 (a_mm) and 4 (d_mm) must give the arm links a length of at least 1 mm"
                    .into(),
            );
        }
        Ok(match sixth {
            SixthRow::CoupledRow5b => Topology::CoupledWrist,
            SixthRow::Axis6 => Topology::SphericalWrist,
        })
    }

    /// For each DH row (1, 2, 3, 4, 5, and 5b or 6): the joint (0-based) that drives it and
    /// its gear (0: a fixed row).
    pub fn row_joints(self) -> [(usize, f64); 6] {
        let sixth = self.sixth();
        [
            (0, 1.0),
            (1, 1.0),
            (2, 1.0),
            (3, 1.0),
            (4, 1.0),
            (4, sixth.gear()),
        ]
    }
}

/// Distance from the wrist centre within which axes 4, 5 and 6 count as meeting, mm.
const WRIST_CENTRE_MM: f64 = 1e-6;

/// Checks that axes 4, 5 and 6 of `links` (at zero) meet in one point: frame 4's origin lies
/// on axis 5 and on axis 6.
pub(crate) fn check_wrist_centre(links: &[Link; CHAIN_ROWS]) -> Result<(), String> {
    let at = |n: usize| {
        let angles: Vec<f64> = links[..n].iter().map(|l| l.offset).collect();
        product_at_angles(&links[..n], &angles)
    };
    let centre = at(4).translation.vector;
    for (name, frame) in [("5", at(5)), ("6", at(6) * links[6].fixed)] {
        let z = frame.rotation * Vector3::z();
        let off = centre - frame.translation.vector;
        let miss = (off - z * z.dot(&off)).norm();
        if miss > WRIST_CENTRE_MM {
            return Err(format!(
                "axis {name} passes {miss:.3} mm from where axes 4 and 5 meet: a spherical \
                 wrist's axes 4, 5 and 6 meet in one point"
            ));
        }
    }
    Ok(())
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

impl Model {
    /// The product of chain rows `rows` (0-based; 0..7 is base to flange) at joint values `q`,
    /// by the reference chain.
    pub fn chain_product(&self, rows: Range<usize>, q: &Joints) -> Pose {
        self.links[rows]
            .iter()
            .fold(Pose::identity(), |t, link| t * link.transform(q))
    }

    /// Flange pose in F1 by the reference chain: slow and plain, what [`Model::flange`] is
    /// checked against.
    pub fn flange_reference(&self, q: &Joints) -> Pose {
        self.chain_product(0..CHAIN_ROWS, q)
    }

    /// The arm kind the kernels were chosen for.
    pub fn topology(&self) -> Topology {
        self.topology
    }

    /// Why the chain has no closed-form IK kernel (for [`Topology::General`]; `None` with one).
    pub fn general_because(&self) -> Option<&str> {
        self.general_because.as_deref()
    }

    /// Height of the shoulder (the origin of row 2, on axis 2) above the base frame, mm.
    pub fn shoulder_height_mm(&self) -> f64 {
        self.chain_product(0..2, &Joints::zeros())
            .translation
            .vector
            .z
    }

    /// Length of the arm from axis 2 to the wrist (upper arm plus forearm: rows 3 and 4), mm.
    pub fn arm_reach_mm(&self) -> f64 {
        self.links[2..4]
            .iter()
            .map(|l| l.fixed.translation.vector.norm())
            .sum()
    }

    /// How fast the flange turns per radian of joint 5 (rad/rad): rows 5 and 5b turn by
    /// `k5 q5` and `k5b q5` about axes inclined to each other, so the rate is `|k5 z5 + k5b z5b|`.
    pub fn joint5_turn_rate(&self) -> f64 {
        let (r5, r5b) = (&self.links[4], &self.links[5]);
        let z5b = r5b.fixed.rotation * Vector3::z();
        (Vector3::z() * r5.coefficient + z5b * r5b.coefficient).norm()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Data;
    use crate::sample::SplitMix64;
    use proptest::prelude::*;

    fn close(a: &Pose, b: &Pose, mm: f64, rad: f64) -> bool {
        (a.translation.vector - b.translation.vector).amax() <= mm
            && (a.rotation.matrix() - b.rotation.matrix()).amax() <= rad
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        /// Every optimised evaluation of the chain agrees with the reference chain: the fast FK
        /// (flange, TCP, row axes), the IK seeds' wrist series, and rows taken in parts.
        #[test]
        fn optimisations_agree_with_the_reference_chain(seed in any::<u64>()) {
            let model = Model::irb5500().with_tool(crate::pose::pose_from_xyz_ypr(
                [10.0, -20.0, 250.0],
                [0.3, -0.2, 0.1],
            ));
            let mut rng = SplitMix64(seed);
            let q = Joints::from_fn(|_, _| 14.0 * (rng.next_f64() - 0.5));
            let reference = model.flange_reference(&q);
            prop_assert!(close(&model.flange(&q), &reference, 1e-9, 1e-12));
            let base = crate::pose::pose_from_xyz_ypr([900.0, -50.0, 1200.0], [1.0, 0.2, -0.4]);
            let frames = model.frames_from(&base, &q);
            prop_assert!(close(&frames[CHAIN_ROWS], &(base * reference), 1e-9, 1e-12));
            prop_assert!(close(&model.tcp(&q), &(reference * model.tool), 1e-9, 1e-12));
            let mut data = Data::default();
            let _ = model.fk_axes(&q, &mut data);
            for i in 0..CHAIN_ROWS {
                let frame = model.chain_product(0..i + 1, &q);
                prop_assert!((data.axes[i].origin_mm - frame.translation.vector).amax() < 1e-9);
                prop_assert!((data.axes[i].z - frame.rotation * Vector3::z()).amax() < 1e-12);
            }
            let split = model.chain_product(0..3, &q) * model.chain_product(3..CHAIN_ROWS, &q);
            prop_assert!(close(&split, &reference, 1e-9, 1e-12));
            let (g, offset) = model.wrist_series_at(q[4], q[5]);
            let wrist = model.chain_product(4..CHAIN_ROWS, &q);
            prop_assert!((g - wrist.rotation.matrix()).amax() < 1e-9);
            let seen_from_flange = wrist.rotation.inverse() * wrist.translation.vector;
            prop_assert!((offset - seen_from_flange).amax() < 1e-6);
        }
    }

    #[test]
    fn named_geometry_of_the_irb5500() {
        let model = Model::irb5500();
        assert_eq!(model.topology(), Topology::CoupledWrist);
        assert!((model.shoulder_height_mm() - 436.0).abs() < 1e-9);
        assert!((model.arm_reach_mm() - 2810.5).abs() < 1e-9);
        let expected = (2.0 - 2.0 * 70f64.to_radians().cos()).sqrt();
        assert!((model.joint5_turn_rate() - expected).abs() < 1e-12);
    }

    #[test]
    fn another_arm_is_refused_with_the_reason() {
        let mut dh = *Model::irb5500().dh_rows();
        dh[1].alpha = 0.0;
        assert!(
            Topology::of(&dh, SixthRow::CoupledRow5b)
                .unwrap_err()
                .contains("row 2 alpha_deg")
        );
    }
}
