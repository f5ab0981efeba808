//! Gun poses (paper eq. 2, method section 4): `P_i = P'_i + d_gun z'_i`, `R_i = R'_i Rx(180 deg)`,
//! and the flange targets they give in F1 for a base position.

use basepos_kinematics::{Branch, Data, Joints, Pose, Robot, Solution};
use nalgebra::{Rotation3, Translation3, Vector3};

use crate::path::SurfacePoint;
use crate::plan::Prefilter;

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
    pub fn new(model: &Robot, guns: &[GunPose]) -> FlangeTargets {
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

/// How the spray depends on the gun's roll about its own axis (`--spray`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Spray {
    /// An elliptic spray whose long axis is the path's x axis: the roll is fixed.
    #[default]
    Fixed,
    /// An ellipse without a direction: x and -x paint alike, so a half turn about the gun axis
    /// changes nothing.
    Symmetric,
    /// A round spray: any roll about the gun axis.
    Round,
}

/// Rolls at which the first pose of a track is solved for a round spray with a tool off the
/// flange axis (each solution then tracks with the roll free).
const ROUND_START_ROLLS: usize = 12;

/// The IK targets of a segment's poses with the freedom the spray leaves about the gun axis
/// (method section 4; docs/decisions.md): the flange targets at the given roll, a half turn
/// away (symmetric), or the TCP targets with the roll free (round).
#[derive(Debug, Clone)]
pub struct Aims {
    /// Flange targets at the roll the path gives.
    pub flange: FlangeTargets,
    /// Flange targets turned half a turn about the gun axis (symmetric spray).
    flipped: Option<FlangeTargets>,
    /// TCP targets (round spray), as flange targets of the model without a tool.
    tcp: Option<FlangeTargets>,
    spray: Spray,
    /// Whether turning about the gun axis is turning joint 6 alone.
    roll_is_q6: bool,
}

impl Aims {
    /// The targets of `guns` for `model` and `spray`.
    pub fn new(model: &Robot, guns: &[GunPose], spray: Spray) -> Aims {
        let flange = FlangeTargets::new(model, guns);
        let flipped = (spray == Spray::Symmetric).then(|| {
            let half = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
            let turned: Vec<GunPose> = guns
                .iter()
                .map(|g| GunPose(Pose::from_parts(g.0.translation, g.0.rotation * half)))
                .collect();
            FlangeTargets::new(model, &turned)
        });
        let tcp = (spray == Spray::Round)
            .then(|| FlangeTargets::new(&model.with_tool(Pose::identity()), guns));
        Aims {
            flange,
            flipped,
            tcp,
            spray,
            roll_is_q6: model.tool_along_flange_axis(),
        }
    }

    /// Number of poses.
    pub fn len(&self) -> usize {
        self.flange.len()
    }

    /// Whether there are no poses.
    pub fn is_empty(&self) -> bool {
        self.flange.is_empty()
    }

    /// Whether the roll about the gun axis is free and is joint 6 alone (round spray, tool on
    /// the flange axis): then q6 may be chosen freely pose by pose.
    pub fn q6_free(&self) -> bool {
        self.spray == Spray::Round && self.roll_is_q6
    }

    /// Whether `prefilter` rules out pose `i` from base `base_mm` for every roll the spray
    /// allows. The map is indexed by the flange's position and axis, which a roll about a gun
    /// axis on the flange axis leaves alone; for a round spray with a tool off that axis it
    /// cannot speak, and rules out nothing.
    pub fn rejected(&self, prefilter: &dyn Prefilter, i: usize, base_mm: &Vector3<f64>) -> bool {
        if !prefilter.allows(&self.flange.at(i, base_mm)) {
            return match (&self.flipped, self.spray) {
                (Some(f), _) => !prefilter.allows(&f.at(i, base_mm)),
                (None, Spray::Round) => self.roll_is_q6,
                (None, _) => true,
            };
        }
        false
    }

    /// Every IK solution within the joint limits at pose `i` from base `base_mm`, for every
    /// roll the spray allows (a round spray with a tool off the flange axis: the branches found
    /// at `ROUND_START_ROLLS` rolls, the first solution of each).
    pub fn solutions(
        &self,
        model: &Robot,
        i: usize,
        base_mm: &Vector3<f64>,
        data: &mut Data,
    ) -> Vec<Solution> {
        let mut out: Vec<Solution> = model
            .ik_all(&self.flange.at(i, base_mm), data)
            .as_slice()
            .to_vec();
        if let Some(f) = &self.flipped {
            if self.roll_is_q6 {
                // Half a turn about the gun axis is half a turn of joint 6.
                let r6 = model.limits()[5];
                let turned: Vec<Solution> = out
                    .iter()
                    .filter_map(|s| {
                        let mut q = s.joints;
                        q[5] = r6.fit_turn(q[5] + std::f64::consts::PI)?;
                        Some(Solution { joints: q, ..*s })
                    })
                    .collect();
                out.extend(turned);
            } else {
                out.extend_from_slice(model.ik_all(&f.at(i, base_mm), data).as_slice());
            }
        }
        if let (Some(tcp), false) = (&self.tcp, self.roll_is_q6) {
            let tool_inv = model.tool().inverse();
            let target = tcp.at(i, base_mm);
            for k in 1..ROUND_START_ROLLS {
                let theta = std::f64::consts::TAU * k as f64 / ROUND_START_ROLLS as f64;
                let turned = Pose::from_parts(
                    target.translation,
                    target.rotation * Rotation3::from_axis_angle(&Vector3::z_axis(), theta),
                );
                for s in model.ik_all(&(turned * tool_inv), data).as_slice() {
                    if !out.iter().any(|o| o.branch == s.branch) {
                        out.push(*s);
                    }
                }
            }
        }
        out
    }

    /// Tracking IK of pose `i` from the previous pose's joints `prev`, for the spray's freedom:
    /// symmetric, the roll of the two nearer to the previous flange's (the other if that one
    /// does not converge); round, the roll left free.
    pub fn follow(
        &self,
        model: &Robot,
        i: usize,
        base_mm: &Vector3<f64>,
        prev: &Joints,
        data: &mut Data,
    ) -> Option<Joints> {
        if let Some(tcp) = &self.tcp {
            return model.ik_track_free_roll(&tcp.at(i, base_mm), prev, data);
        }
        let straight = self.flange.at(i, base_mm);
        let Some(flipped) = &self.flipped else {
            return model.ik_track(&straight, prev, data);
        };
        let turned = flipped.at(i, base_mm);
        // The x axes of the two targets are opposite: the one nearer the previous flange's x.
        let x_prev = model.flange(prev).rotation * Vector3::x();
        let (near, far) = if (straight.rotation * Vector3::x()).dot(&x_prev) >= 0.0 {
            (straight, turned)
        } else {
            (turned, straight)
        };
        model
            .ik_track(&near, prev, data)
            .or_else(|| model.ik_track(&far, prev, data))
    }
}

/// The solution of `solutions` in configuration `branch` nearest to `q` (joint angles compared
/// modulo whole turns), if any passes `ok`.
pub fn nearest_in_branch(
    solutions: &[Solution],
    branch: Branch,
    q: &Joints,
    ok: impl Fn(&Joints) -> bool,
) -> Option<Joints> {
    let distance = |s: &Solution| {
        (0..6)
            .map(|j| basepos_kinematics::wrap_angle(s.joints[j] - q[j]).abs())
            .fold(0.0, f64::max)
    };
    solutions
        .iter()
        .filter(|s| s.branch == branch && ok(&s.joints))
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .map(|s| s.joints)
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
        let model = Robot::irb5500().with_mount(Rotation3::from_euler_angles(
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
