//! Gun poses (paper eq. 2, method section 4): `P_i = P'_i + d_gun z'_i`, `R_i = R'_i Rx(180 deg)`,
//! and the flange targets they give in F1 for a base position.

use basepos_kinematics::{Model, Pose};
use nalgebra::{Rotation3, Translation3, Vector3};

use crate::path::SurfacePoint;

/// The pose the spray gun (the TCP) must take over one path point, in F0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GunPose(pub Pose);

/// Gun poses for every path point with standoff `standoff_mm`.
pub fn gun_poses(points: &[SurfacePoint], standoff_mm: f64) -> Vec<GunPose> {
    let flip = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    points
        .iter()
        .map(|p| {
            let r = p.frame.rotation;
            let z = r.matrix().column(2).into_owned();
            let position = p.frame.translation.vector + z * standoff_mm;
            GunPose(Pose::from_parts(Translation3::from(position), r * flip))
        })
        .collect()
}

/// Flange targets in F1 for one base position: the rotation of each is fixed, so only a
/// translation `-M^T b` depends on the base (method section 4).
#[derive(Debug, Clone)]
pub struct FlangeTargets {
    rotations: Vec<Rotation3<f64>>,
    offsets: Vec<Vector3<f64>>,
    mount_t: Rotation3<f64>,
    rejection_order: Vec<usize>,
}

impl FlangeTargets {
    /// Precomputes `M^T R_i R_tool^-1` and `M^T P_i - (that) t_tool` for every gun pose.
    pub fn new(model: &Model, guns: &[GunPose]) -> FlangeTargets {
        let mount_t = model.mount().inverse();
        let tool_inv = model.tool().inverse();
        let mut rotations = Vec::with_capacity(guns.len());
        let mut offsets = Vec::with_capacity(guns.len());
        for g in guns {
            let in_f1 = Pose::from_parts(
                Translation3::from(mount_t * g.0.translation.vector),
                mount_t * g.0.rotation,
            );
            let flange = in_f1 * tool_inv;
            rotations.push(flange.rotation);
            offsets.push(flange.translation.vector);
        }
        // Poses far from the middle of the path are the first to fall out of reach.
        let mean = offsets.iter().sum::<Vector3<f64>>() / offsets.len().max(1) as f64;
        let mut rejection_order: Vec<usize> = (0..offsets.len()).collect();
        rejection_order.sort_by(|&a, &b| {
            let (da, db) = ((offsets[a] - mean).norm(), (offsets[b] - mean).norm());
            db.total_cmp(&da).then(a.cmp(&b))
        });
        FlangeTargets {
            rotations,
            offsets,
            mount_t,
            rejection_order,
        }
    }

    /// Pose indices, those farthest from the path's middle first: the order in which a
    /// prefilter is asked, so that most candidates are rejected after a few queries.
    pub fn rejection_order(&self) -> &[usize] {
        &self.rejection_order
    }

    /// Number of poses.
    pub fn len(&self) -> usize {
        self.rotations.len()
    }

    /// Whether there are no poses.
    pub fn is_empty(&self) -> bool {
        self.rotations.is_empty()
    }

    /// Flange target of pose `i` in F1 for base position `base_mm` (F0).
    #[inline]
    pub fn at(&self, i: usize, base_mm: &Vector3<f64>) -> Pose {
        Pose::from_parts(
            Translation3::from(self.offsets[i] - self.mount_t * base_mm),
            self.rotations[i],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use basepos_kinematics::pose::pose_from_xyz_ypr;

    #[test]
    fn gun_looks_at_the_surface_from_the_standoff() {
        let p = SurfacePoint {
            frame: pose_from_xyz_ypr([100.0, 200.0, 0.0], [0.3, 0.0, 0.0]),
            line: 2,
            stroke: 0,
        };
        let g = gun_poses(&[p], 250.0)[0].0;
        assert!((g.translation.vector - Vector3::new(100.0, 200.0, 250.0)).norm() < 1e-12);
        assert!((g.rotation.matrix().column(2) + Vector3::z()).norm() < 1e-12);
        assert!(
            (g.rotation.matrix().column(0) - p.frame.rotation.matrix().column(0)).norm() < 1e-12
        );
    }

    #[test]
    fn flange_targets_put_the_tcp_on_the_gun_pose() {
        let model = Model::irb5500().with_mount(Rotation3::from_euler_angles(
            std::f64::consts::PI,
            0.0,
            0.0,
        ));
        let gun = GunPose(pose_from_xyz_ypr([1500.0, 300.0, -200.0], [0.2, 0.4, -0.1]));
        let t = FlangeTargets::new(&model, &[gun]);
        let base = Vector3::new(10.0, -20.0, 30.0);
        let flange = t.at(0, &base);
        let base_pose = Pose::from_parts(Translation3::from(base), *model.mount());
        let tcp_f0 = base_pose * flange * model.tool();
        assert!(basepos_kinematics::pose::poses_match(&tcp_f0, &gun.0));
    }
}
