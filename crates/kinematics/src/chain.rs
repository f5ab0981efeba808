//! The robot's chain as its file states it (method section 3), evaluated plainly: one pose
//! product per row, `T_i = Fixed_i * RotZ(theta_i)`. This is the one reference of the crate: the
//! fast FK (`fk.rs`), the IK seeds' wrist series (`ik/seed.rs`) and the reachability map's
//! decomposition are optimisations of it, and their tests compare them with it.
//!
//! It also holds what other crates ask of the chain's geometry, by name (shoulder height, arm
//! reach, joint 5's turn rate), and the topology check that picks the FK and IK kernels.

use std::ops::Range;

use nalgebra::Vector3;

use crate::links::{CHAIN_ROWS, Joints};
use crate::model::Model;
use crate::pose::Pose;
use crate::topology::Topology;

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
        self.general().map(|(because, _)| because)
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
    use crate::Robot;
    use crate::SixthRow;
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
            let model = Robot::irb5500().with_tool(crate::pose::pose_from_xyz_ypr(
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
        let model = Robot::irb5500();
        assert_eq!(model.topology(), Topology::CoupledWrist);
        assert!((model.shoulder_height_mm() - 436.0).abs() < 1e-9);
        assert!((model.arm_reach_mm() - 2810.5).abs() < 1e-9);
        let expected = (2.0 - 2.0 * 70f64.to_radians().cos()).sqrt();
        assert!((model.joint5_turn_rate() - expected).abs() < 1e-12);
    }

    #[test]
    fn another_arm_is_refused_with_the_reason() {
        let mut dh = *Robot::irb5500().dh_rows();
        dh[1].alpha = 0.0;
        assert!(
            Topology::of(&dh, SixthRow::CoupledRow5b)
                .unwrap_err()
                .0
                .contains("row 2 alpha_deg")
        );
    }
}
