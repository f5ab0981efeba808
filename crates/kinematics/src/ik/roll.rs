//! IK with the roll about the tool's z axis left free: a round spray (method section 4, the
//! `--spray round` option) paints the same whatever the gun's roll, so only the TCP position
//! and the gun axis are targets. Each Newton iteration aims at the TCP target turned about its
//! z axis by the roll closest to the current TCP orientation, so the roll error is zero and the
//! iteration converges on position and axis alone, for any tool. For a tool along the flange
//! axis the roll is joint 6 itself ([`Model::tool_along_flange_axis`]).

use nalgebra::{Rotation3, Vector3};

use super::{NewtonTarget, TrackIk};
use crate::fk::Data;
use crate::links::Joints;
use crate::model::Model;
use crate::pose::Pose;

/// A TCP target whose roll about its own z axis is free, as a [`NewtonTarget`].
pub(super) struct FreeRoll<'a> {
    tcp: &'a Pose,
    tool: &'a Pose,
    tool_inv: Pose,
}

/// The rotation about z by `theta` radians.
fn rz(theta: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), theta)
}

/// The roll theta about the target's z axis that brings `target` closest to `current` (both
/// rotations): with `M = target^T current`, theta = atan2(M10 - M01, M00 + M11).
pub fn closest_roll(target: &Rotation3<f64>, current: &Rotation3<f64>) -> f64 {
    let m = (target.inverse() * current).into_inner();
    (m[(1, 0)] - m[(0, 1)]).atan2(m[(0, 0)] + m[(1, 1)])
}

impl NewtonTarget for FreeRoll<'_> {
    #[inline(always)]
    fn flange_for(&self, current: &Pose) -> Pose {
        let tcp_now = current * self.tool;
        let theta = closest_roll(&self.tcp.rotation, &tcp_now.rotation);
        let aim = Pose::from_parts(self.tcp.translation, self.tcp.rotation * rz(theta));
        aim * self.tool_inv
    }
}

impl Model {
    /// Tracking IK to a TCP target (F1) whose roll about the tool's z axis is free: Newton from
    /// `seed` to a nearby joint vector whose TCP has the target's position and z axis. `None`
    /// when it does not converge. Joint limits are not applied.
    pub fn ik_track_free_roll(
        &self,
        tcp_target: &Pose,
        seed: &Joints,
        data: &mut Data,
    ) -> Option<Joints> {
        let target = FreeRoll {
            tcp: tcp_target,
            tool: &self.tool,
            tool_inv: self.tool.inverse(),
        };
        crate::lanes::dispatch(TrackIk(self, &target, seed, data, super::TRACKING))
    }

    /// Whether turning the TCP about its z axis is turning joint 6 alone: the tool's offset lies
    /// on the flange axis and its rotation is about that axis. Then a free roll is a free q6.
    pub fn tool_along_flange_axis(&self) -> bool {
        let t = &self.tool.translation.vector;
        let z = self.tool.rotation * Vector3::z();
        t.x.abs() < 1e-9 && t.y.abs() < 1e-9 && (z - Vector3::z()).amax() < 1e-12
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Robot;
    use crate::pose::pose_from_xyz_ypr;
    use crate::sample::SplitMix64;

    #[test]
    fn free_roll_reaches_position_and_axis_for_any_tool() {
        let tool = pose_from_xyz_ypr([40.0, -25.0, 230.0], [0.3, 0.2, -0.1]);
        let model = Robot::irb5500().with_tool(tool);
        assert!(!model.tool_along_flange_axis());
        assert!(Robot::irb5500().tool_along_flange_axis());
        let mut rng = SplitMix64(5);
        let mut data = Data::default();
        let mut converged = 0;
        for _ in 0..500 {
            let q = model.random_admissible(&mut rng);
            let tcp = model.tcp(&q);
            // The same TCP turned about its z axis: reachable with a free roll from a seed
            // near q (joint 6 and the rest move), not with the roll fixed at the seed's.
            let spun = Pose::from_parts(tcp.translation, tcp.rotation * rz(0.4));
            let seed = q + Joints::from_fn(|_, _| 0.02);
            if let Some(s) = model.ik_track_free_roll(&spun, &seed, &mut data) {
                converged += 1;
                let got = model.tcp(&s);
                assert!((got.translation.vector - tcp.translation.vector).norm() < 1e-4);
                let (za, zb) = (got.rotation * Vector3::z(), tcp.rotation * Vector3::z());
                assert!((za - zb).norm() < 1e-7);
                // It stays near the seed: the roll taken is the seed's, not the target's.
                assert!((s - seed).amax() < 0.2, "{s:?} from {seed:?}");
            }
        }
        assert!(converged > 490, "{converged}");
    }

    #[test]
    fn closest_roll_recovers_a_turn() {
        let r = Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        for theta in [-3.0, -1.0, 0.0, 0.5, 2.9] {
            let c = closest_roll(&r, &(r * rz(theta)));
            assert!((c - theta).abs() < 1e-12, "{c} vs {theta}");
        }
    }
}
