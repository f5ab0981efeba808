//! Forward kinematics `T_flange(q) = T_1 T_2 T_3 T_4 T_5 T_5b F Rz(q6)` (SPEC section 3) and the
//! geometric Jacobian, in which the coupled joint 5 contributes both axis 5 and axis 5b (with
//! gear -1).

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::lanes::{F64x2, V3};
use crate::model::{CHAIN_ROWS, Joints, Link, LinkKind, Model, Turn};
use crate::pose::Pose;
use crate::trig::sin_cos6;

/// Reusable scratch space for FK and Jacobian evaluation: hot loops allocate nothing.
#[derive(Debug, Clone)]
pub struct Data {
    /// Frame of every chain row after its joint rotation, in F1.
    pub frames: [Pose; CHAIN_ROWS],
    /// Geometric Jacobian of the flange in F1: rows 0-2 linear (mm/rad), rows 3-5 angular.
    pub jacobian: Matrix6<f64>,
}

impl Default for Data {
    fn default() -> Self {
        Data {
            frames: [Pose::identity(); CHAIN_ROWS],
            jacobian: Matrix6::zeros(),
        }
    }
}

/// A chain frame in F1: its axes and origin as padded lane vectors (crate::lanes).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    x: V3,
    y: V3,
    z: V3,
    origin: V3,
}

impl Frame {
    /// The base frame.
    pub(crate) fn identity() -> Frame {
        Frame {
            x: V3::new(1.0, 0.0, 0.0),
            y: V3::new(0.0, 1.0, 0.0),
            z: V3::new(0.0, 0.0, 1.0),
            origin: V3::new(0.0, 0.0, 0.0),
        }
    }

    /// `self * link.fixed * RotZ(theta)` for `(sin, cos)` of theta.
    #[inline(always)]
    pub(crate) fn then(&self, link: &Link, sc: (f64, f64)) -> Frame {
        match link.kind {
            LinkKind::Dh { twist, a, d } => self.dh_step(twist, a, d, sc),
            LinkKind::General => {
                let f = self.times(&link.fixed);
                Frame {
                    origin: f.origin,
                    ..turned(f.x, f.y, f.z, sc)
                }
            }
        }
    }

    /// `self * pose` for a constant pose.
    #[inline(always)]
    fn times(&self, pose: &Pose) -> Frame {
        let (m, t) = (pose.rotation.matrix(), &pose.translation.vector);
        let col = |j: usize| V3::new(m[(0, j)], m[(1, j)], m[(2, j)]);
        self.compose(&Frame {
            x: col(0),
            y: col(1),
            z: col(2),
            origin: V3::new(t.x, t.y, t.z),
        })
    }

    /// `self * other`, with `other` given in this frame's coordinates.
    #[inline(always)]
    fn compose(&self, other: &Frame) -> Frame {
        Frame {
            x: self.rotate(other.x),
            y: self.rotate(other.y),
            z: self.rotate(other.z),
            origin: self.origin + self.rotate(other.origin),
        }
    }

    /// This frame moved by `v`, given in its own coordinates.
    #[inline(always)]
    fn translated(&self, v: &Vector3<f64>) -> Frame {
        Frame {
            origin: self.origin + self.rotate(V3::new(v.x, v.y, v.z)),
            ..*self
        }
    }

    /// A vector given in this frame's coordinates, in F1.
    #[inline(always)]
    fn rotate(&self, v: V3) -> V3 {
        let [v0, v1, v2] = v.components();
        self.x * F64x2::splat(v0) + self.y * F64x2::splat(v1) + self.z * F64x2::splat(v2)
    }

    /// `self * RotX(twist) Trans(a, 0, d) RotZ(theta)`: the twist acts on two axes only (a swap
    /// and a sign for quarter turns, which fold away when the twist is a constant) and the
    /// origin moves by `a x_prev + d z_new`.
    #[inline(always)]
    fn dh_step(&self, twist: Turn, a: f64, d: f64, sc: (f64, f64)) -> Frame {
        let (y, z) = (self.y, self.z);
        let (y1, z1) = match twist {
            Turn::Quarters(0) => (y, z),
            Turn::Quarters(1) => (z, -y),
            Turn::Quarters(2) => (-y, -z),
            Turn::Quarters(_) => (-z, y),
            Turn::Angle(sa, ca) => {
                let (sa, ca) = (F64x2::splat(sa), F64x2::splat(ca));
                (y * ca + z * sa, z * ca - y * sa)
            }
        };
        Frame {
            origin: self.origin + self.x * F64x2::splat(a) + z1 * F64x2::splat(d),
            ..turned(self.x, y1, z1, sc)
        }
    }

    /// Rotation matrix and origin in nalgebra's types.
    #[inline(always)]
    pub(crate) fn parts(&self) -> (Matrix3<f64>, Vector3<f64>) {
        (
            Matrix3::from_columns(&[self.x.to_vector(), self.y.to_vector(), self.z.to_vector()]),
            self.origin.to_vector(),
        )
    }

    #[inline(always)]
    fn pose(&self) -> Pose {
        let (r, t) = self.parts();
        Pose::from_parts(t.into(), nalgebra::Rotation3::from_matrix_unchecked(r))
    }
}

/// The frame with axes `x, y, z` turned about its z axis by theta (`(sin, cos)`); the origin is
/// left at zero for the caller to set.
#[inline(always)]
fn turned(x: V3, y: V3, z: V3, (s, c): (f64, f64)) -> Frame {
    let (s, c) = (F64x2::splat(s), F64x2::splat(c));
    Frame {
        x: x * c + y * s,
        y: y * c - x * s,
        z,
        origin: V3::new(0.0, 0.0, 0.0),
    }
}

impl Model {
    /// `(sin, cos)` of every row angle: rows 1 to 5 and the flange row each have their own
    /// joint (as [`Model::assemble`] builds them); row 5b's angle follows from row 5's.
    #[inline(always)]
    fn row_sincos(&self, q: &Joints) -> [(f64, f64); CHAIN_ROWS] {
        let l = &self.links;
        let angle = |i: usize, j: usize| l[i].offset + l[i].coefficient * q[j];
        let [r1, r2, r3, r4, r5, r6] = sin_cos6(&[
            angle(0, 0),
            angle(1, 1),
            angle(2, 2),
            angle(3, 3),
            angle(4, 4),
            angle(6, 5),
        ]);
        let m = &self.row5b_map;
        let r5b = (m[0] * r5.0 + m[1] * r5.1, m[2] * r5.0 + m[3] * r5.1);
        [r1, r2, r3, r4, r5, r5b, r6]
    }

    /// Frames 1 to 3 in closed form, for the arm the model requires (twists 0, -90, 0, -90 on
    /// rows 1 to 4, checked when it was built): with axes 2 and 3 parallel, frame 3 needs only
    /// theta1 and theta2 + theta3, and every frame's z axis after row 1 is the same.
    #[inline(always)]
    fn arm_frames(&self, sc: &[(f64, f64); CHAIN_ROWS]) -> [Frame; 3] {
        let dh = &self.dh;
        let [(s1, c1), (s2, c2), (s3, c3), ..] = *sc;
        let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
        let cs1 = F64x2::new(c1, s1);
        let x1 = V3::from_xy(cs1, 0.0);
        let z2 = V3::new(-s1, c1, 0.0);
        let arm = |s: f64, c: f64, origin: V3| Frame {
            x: V3::from_xy(cs1 * F64x2::splat(c), -s),
            y: V3::from_xy(cs1 * F64x2::splat(-s), -c),
            z: z2,
            origin,
        };
        let f1 = Frame {
            x: x1,
            y: V3::new(-s1, c1, 0.0),
            z: V3::new(0.0, 0.0, 1.0),
            origin: V3::new(dh[0].a_mm, 0.0, dh[0].d_mm),
        };
        let at = |v: V3, k: f64| v * F64x2::splat(k);
        let f2 = arm(s2, c2, f1.origin + at(x1, dh[1].a_mm) + at(z2, dh[1].d_mm));
        let f3 = arm(
            s23,
            c23,
            f2.origin + at(f2.x, dh[2].a_mm) + at(z2, dh[2].d_mm),
        );
        [f1, f2, f3]
    }

    /// Row 4 as a frame in frame 3's coordinates.
    #[inline(always)]
    fn row4(&self, base: &Frame, sc: (f64, f64)) -> Frame {
        base.dh_step(Turn::Quarters(3), self.dh[3].a_mm, self.dh[3].d_mm, sc)
    }

    /// The chain from base to flange, row by row; `visit` sees every row frame.
    #[inline(always)]
    fn chain(&self, q: &Joints, mut visit: impl FnMut(usize, &Frame)) -> Frame {
        let sc = self.row_sincos(q);
        let arm = self.arm_frames(&sc);
        for (i, f) in arm.iter().enumerate() {
            visit(i, f);
        }
        let mut frame = self.row4(&arm[2], sc[3]);
        visit(3, &frame);
        // Rows 5, 5b and the flange, written out (a loop here is slower).
        let l = &self.links;
        frame = frame.then(&l[4], sc[4]);
        visit(4, &frame);
        frame = frame.then(&l[5], sc[5]);
        visit(5, &frame);
        frame = frame.then(&l[6], sc[6]);
        visit(6, &frame);
        frame
    }

    /// Flange pose in F1 for joint values `q` (radians).
    pub fn flange(&self, q: &Joints) -> Pose {
        self.chain(q, |_, _| {}).pose()
    }

    /// TCP pose in F1 for joint values `q`.
    pub fn tcp(&self, q: &Joints) -> Pose {
        let flange = self.chain(q, |_, _| {});
        if self.tool_translates_only {
            flange.translated(&self.tool.translation.vector).pose()
        } else {
            flange.times(&self.tool).pose()
        }
    }

    /// Flange pose for `q`, storing every row frame in `data`.
    pub fn fk_frames(&self, q: &Joints, data: &mut Data) -> Pose {
        self.chain(q, |i, f| data.frames[i] = f.pose()).pose()
    }

    /// Flange pose for `q` and its geometric Jacobian in `data.jacobian` (F1, mm and rad).
    pub fn fk_jacobian(&self, q: &Joints, data: &mut Data) -> Pose {
        let flange = self.fk_frames(q, data);
        self.fill_jacobian(data);
        flange
    }

    /// The geometric Jacobian from the frames that [`Model::fk_frames`] left in `data`.
    pub fn fill_jacobian(&self, data: &mut Data) {
        let pe = data.frames[CHAIN_ROWS - 1].translation.vector;
        let mut written = [false; 6];
        for (frame, link) in data.frames.iter().zip(&self.links) {
            let z = frame.rotation.matrix().column(2).into_owned() * link.coefficient;
            let lin = z.cross(&(pe - frame.translation.vector));
            let column = [lin.x, lin.y, lin.z, z.x, z.y, z.z];
            let mut col = data.jacobian.column_mut(link.joint);
            // A joint that drives two rows (5 and 5b) adds both; the others are written once.
            if std::mem::replace(&mut written[link.joint], true) {
                for k in 0..6 {
                    col[k] += column[k];
                }
            } else {
                for k in 0..6 {
                    col[k] = column[k];
                }
            }
        }
        for (j, w) in written.iter().enumerate() {
            if !w {
                data.jacobian.column_mut(j).fill(0.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::matrix_from_rows;

    fn reference_rows() -> Vec<(Joints, Pose)> {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/reference/irb5500_fk.csv"
        );
        let text = std::fs::read_to_string(path)
            .expect("shared/reference/irb5500_fk.csv beside the repository");
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        reader
            .records()
            .map(|rec| {
                let v: Vec<f64> = rec.unwrap().iter().map(|s| s.parse().unwrap()).collect();
                let q = Joints::from_iterator(v[0..6].iter().map(|d| d.to_radians()));
                let r = matrix_from_rows([
                    [v[9], v[10], v[11]],
                    [v[12], v[13], v[14]],
                    [v[15], v[16], v[17]],
                ]);
                let pose = Pose::from_parts(
                    Vector3::new(v[6], v[7], v[8]).into(),
                    nalgebra::Rotation3::from_matrix_unchecked(r),
                );
                (q, pose)
            })
            .collect()
    }

    #[test]
    fn reproduces_every_reference_row() {
        let model = Model::irb5500();
        let rows = reference_rows();
        assert_eq!(rows.len(), 50);
        for (q, expected) in rows {
            let got = model.flange(&q);
            let dp = (got.translation.vector - expected.translation.vector).amax();
            let dr = (got.rotation.matrix() - expected.rotation.matrix()).amax();
            assert!(dp <= 1e-6, "position off by {dp} mm at {q:?}");
            assert!(dr <= 1e-9, "rotation off by {dr} at {q:?}");
        }
    }

    #[test]
    fn tcp_is_flange_times_tool() {
        let model = Model::irb5500().with_tool(crate::pose::pose_from_xyz_ypr(
            [10.0, -20.0, 250.0],
            [0.3, -0.2, 0.1],
        ));
        for (q, _) in reference_rows() {
            let expected = model.flange(&q) * model.tool;
            let got = model.tcp(&q);
            assert!((got.translation.vector - expected.translation.vector).amax() < 1e-9);
            assert!((got.rotation.matrix() - expected.rotation.matrix()).amax() < 1e-12);
        }
    }

    #[test]
    fn zero_pose_matches_spec() {
        let model = Model::irb5500();
        let f = model.flange(&Joints::zeros());
        assert!((f.translation.vector - Vector3::new(1722.101, 5.0, 1736.0)).amax() < 1e-3);
        assert!((f.rotation.matrix().column(2) - Vector3::x()).amax() < 1e-12);
        let tcp = model.tcp(&Joints::zeros());
        assert!((tcp.translation.vector - Vector3::new(1972.101, 5.0, 1736.0)).amax() < 1e-3);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let model = Model::irb5500();
        let mut data = Data::default();
        for q in [
            Joints::new(0.1, 0.2, -0.3, 0.4, 0.9, -0.2),
            Joints::new(-1.2, 1.1, 0.7, -2.5, -2.0, 3.0),
            Joints::new(0.5, -0.9, -1.0, 6.0, 0.3, -7.0),
        ] {
            let f0 = model.fk_jacobian(&q, &mut data);
            let h = 1e-6;
            for j in 0..6 {
                let mut qp = q;
                qp[j] += h;
                let mut qm = q;
                qm[j] -= h;
                let fp = model.flange(&qp);
                let fm = model.flange(&qm);
                let lin = (fp.translation.vector - fm.translation.vector) / (2.0 * h);
                let ang = crate::pose::rotation_error(fp.rotation.matrix(), fm.rotation.matrix())
                    / (2.0 * h);
                let col = data.jacobian.column(j);
                for k in 0..3 {
                    assert!(
                        (col[k] - lin[k]).abs() < 1e-4 * (1.0 + lin[k].abs()),
                        "J[{k},{j}]"
                    );
                    assert!((col[k + 3] - ang[k]).abs() < 1e-6, "J[{},{j}]", k + 3);
                }
            }
            assert!(f0.translation.vector.norm() > 0.0);
        }
    }
}
