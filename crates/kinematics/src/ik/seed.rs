//! Seeds of the all-branches IK: the arm (q1, q2, q3) in closed form for a guessed point p4 on
//! axis 4, the wrist (q4, q5, q6) in closed form for the resulting arm rotation, and a
//! fixed-point iteration on the wrist offset (seen from the flange it depends only on q5 and
//! q6). The coupled wrist's rotation G(q5) and offset are degree-2 Fourier series in q5, fitted
//! to the reference chain (`crate::chain`) when the model is assembled.

use nalgebra::Vector3;

use super::Branch;
use crate::ik_geometry::IkGeometry;
use crate::links::Joints;
use crate::model::Model;
use crate::pose::Pose;
use crate::rot2::{Rot2, row_angle};

const MAX_FIXED_POINT_ITERATIONS: usize = 40;
/// The fixed-point seed stops when the wrist offset moves less than this (mm).
const SEED_CONVERGED_MM: f64 = 10.0;
/// Within this distance of axis 1 (mm) a branch may hold more than one solution.
pub(super) const NEAR_AXIS1_MM: f64 = 400.0;

impl Model {
    /// Vector from the flange to p4 (on axis 4), in flange coordinates, for wrist angles q5, q6.
    fn wrist_offset(&self, g: &IkGeometry, q5: f64, q6: f64) -> Vector3<f64> {
        let t6 = row_angle(&self.links[6], Rot2::from_sc(q6.sin_cos()));
        g.wrist_offset_at(Rot2::from_sc(q5.sin_cos()), t6)
    }

    /// Closed-form seed of one branch, refined by fixed-point iteration on the wrist offset from
    /// the wrist guess (q5, q6); also returns the distance of p4 from axis 1 (mm).
    /// `relax` < 1 damps the iteration, which oscillates where p4 is close to axis 1.
    /// With `theta1` given, the arm is solved in that plane only (for poses where p4 lies so
    /// close to axis 1 that theta1 cannot be found from p4).
    pub(super) fn branch_seed(
        &self,
        target: &Pose,
        branch: Branch,
        start: (f64, f64),
        relax: f64,
        theta1: Option<f64>,
    ) -> Option<(Joints, f64)> {
        let g = self.closed_form()?;
        let l = &self.links;
        let rt = target.rotation.matrix();
        let pt = target.translation.vector;
        let mut v = self.wrist_offset(g, start.0, start.1);
        let mut p4 = pt;
        let theta1 = theta1.map(|t| Rot2::from_sc(t.sin_cos()));
        let mut angles = [Rot2::ZERO; 5];
        // Joints 1-3 from their row angles (what the early limit check needs), then 4 and 5.
        let arm_joints = |a: &[Rot2; 5]| {
            Joints::new(
                a[0].angle() - l[0].offset,
                a[1].angle() - l[1].offset,
                a[2].angle() - l[2].offset,
                0.0,
                0.0,
                0.0,
            )
        };
        let joints = |a: &[Rot2; 5]| {
            let mut q = arm_joints(a);
            q[3] = a[3].angle() - l[3].offset;
            q[4] = a[4].angle();
            q
        };
        // Distance of p4 from axis 1, mm.
        let radius = |p4: &Vector3<f64>| {
            let x = p4.x - g.a0;
            (x * x + p4.y * p4.y).sqrt()
        };
        let mut t6 = Rot2::ZERO;
        for iteration in 0..MAX_FIXED_POINT_ITERATIONS {
            p4 = pt - rt * v;
            let [t1, t2, t3] = match theta1 {
                None => g.arm(&p4, branch.shoulder_front, branch.elbow_up)?,
                Some(t1) => {
                    let big_x = (p4.x - g.a0) * t1.c + p4.y * t1.s;
                    g.arm_in_plane(&p4, t1, big_x, branch.elbow_up)?
                }
            };
            let (t4, q5, t6_now) = g.wrist(t1, t2.then(t3), rt, branch.q5_positive)?;
            t6 = t6_now;
            angles = [t1, t2, t3, t4, q5];
            // Far from axis 1 the iteration contracts fast: a branch that is still far out of
            // the arm's limits after three steps stays there.
            if iteration == 2
                && radius(&p4) > 2.0 * NEAR_AXIS1_MM
                && !self.arm_roughly_within_limits(&arm_joints(&angles), 0.5)
            {
                return None;
            }
            let v_new = g.wrist_offset_at(q5, t6);
            let moved = (v_new - v).norm_squared();
            v += (v_new - v) * relax;
            // Newton polishes the rest (quadratically): the seed only has to be in its basin.
            if moved < SEED_CONVERGED_MM * SEED_CONVERGED_MM {
                break;
            }
        }
        let mut q = joints(&angles);
        q[5] = t6.angle() - l[6].offset;
        Some((q, radius(&p4)))
    }
}

impl Model {
    /// The wrist rotation (rows 5, 5b and the flange) and the wrist offset seen from the flange
    /// for joints q5, q6, from the seeds' series: what `crate::chain`'s property test compares
    /// with the reference chain.
    #[cfg(test)]
    pub(crate) fn wrist_series_at(
        &self,
        q5: f64,
        q6: f64,
    ) -> (nalgebra::Matrix3<f64>, Vector3<f64>) {
        let t6 = row_angle(&self.links[6], Rot2::from_sc(q6.sin_cos()));
        let ik = self.closed_form().expect("a closed-form kernel");
        let g = ik.wrist_rotation_at(Rot2::from_sc(q5.sin_cos()));
        let rz = crate::pose::rot_z(t6.angle());
        (g * rz, self.wrist_offset(ik, q5, q6))
    }
}
