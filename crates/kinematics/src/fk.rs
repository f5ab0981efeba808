//! Forward kinematics `T_flange(q) = T_1 T_2 T_3 T_4 T_5 T_5b F Rz(q6)` (method section 3) and the
//! geometric Jacobian, in which the coupled joint 5 contributes both axis 5 and axis 5b (with
//! gear -1).

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::lanes::{LaneKernel, Lanes3, V3, dispatch};
use crate::links::{CHAIN_ROWS, Joints, Link, LinkKind, Turn};
use crate::model::Model;
use crate::pose::Pose;

/// The joint axis of one chain row after its joint rotation, in F1: what the Jacobian needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowAxis {
    /// Unit direction of the row's z axis.
    pub z: Vector3<f64>,
    /// A point on it (the row frame's origin), mm.
    pub origin_mm: Vector3<f64>,
}

/// Reusable scratch space for FK and Jacobian evaluation: hot loops allocate nothing.
#[derive(Debug, Clone)]
pub struct Data {
    /// Joint axis of every chain row, from the latest [`Model::fk_axes`].
    pub axes: [RowAxis; CHAIN_ROWS],
    /// Geometric Jacobian of the flange in F1: rows 0-2 linear (mm/rad), rows 3-5 angular.
    pub jacobian: Matrix6<f64>,
}

impl Default for Data {
    fn default() -> Self {
        Data {
            axes: [RowAxis {
                z: Vector3::z(),
                origin_mm: Vector3::zeros(),
            }; CHAIN_ROWS],
            jacobian: Matrix6::zeros(),
        }
    }
}

/// A chain frame in F1: its axes and origin as lane vectors ([`Lanes3`]: SSE2 pairs, or one AVX2
/// register on processors that have it).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame<V = V3> {
    x: V,
    y: V,
    z: V,
    origin: V,
}

impl<V: Lanes3> Frame<V> {
    /// `self * link.fixed * RotZ(theta)` for `(sin, cos)` of theta.
    #[inline(always)]
    pub(crate) fn then(&self, link: &Link, sc: (f64, f64)) -> Frame<V> {
        match link.kind {
            LinkKind::Dh { twist, a, d } => self.dh_step(twist, a, d, sc),
            LinkKind::General => {
                let f = self.times(&link.fixed);
                let (x, y) = turned(f.x, f.y, sc);
                Frame { x, y, ..f }
            }
        }
    }

    /// `self * pose` for a constant pose.
    #[inline(always)]
    fn times(&self, pose: &Pose) -> Frame<V> {
        let (m, t) = (pose.rotation.matrix(), &pose.translation.vector);
        let col = |j: usize| self.rotate([m[(0, j)], m[(1, j)], m[(2, j)]]);
        Frame {
            x: col(0),
            y: col(1),
            z: col(2),
            origin: self.origin + self.rotate([t.x, t.y, t.z]),
        }
    }

    /// This frame moved by `v`, given in its own coordinates.
    #[inline(always)]
    fn translated(&self, v: &Vector3<f64>) -> Frame<V> {
        Frame {
            origin: self.origin + self.rotate([v.x, v.y, v.z]),
            ..*self
        }
    }

    /// A vector given in this frame's coordinates, in F1.
    #[inline(always)]
    fn rotate(&self, [v0, v1, v2]: [f64; 3]) -> V {
        self.x.scale(v0) + self.y.scale(v1) + self.z.scale(v2)
    }

    /// `self * RotX(twist) Trans(a, 0, d) RotZ(theta)`: the twist acts on two axes only (a swap
    /// and a sign for quarter turns, which fold away when the twist is a constant) and the
    /// origin moves by `a x_prev + d z_new`.
    #[inline(always)]
    fn dh_step(&self, twist: Turn, a: f64, d: f64, sc: (f64, f64)) -> Frame<V> {
        let (y, z) = (self.y, self.z);
        let (y1, z1) = match twist {
            Turn::Quarters(0) => (y, z),
            Turn::Quarters(1) => (z, -y),
            Turn::Quarters(2) => (-y, -z),
            Turn::Quarters(_) => (-z, y),
            Turn::Angle(sa, ca) => (y.scale(ca) + z.scale(sa), z.scale(ca) - y.scale(sa)),
        };
        let (x, y) = turned(self.x, y1, sc);
        Frame {
            x,
            y,
            z: z1,
            origin: self.origin + self.x.scale(a) + z1.scale(d),
        }
    }

    /// Rotation matrix and origin in nalgebra's types.
    #[inline(always)]
    pub(crate) fn parts(&self) -> (Matrix3<f64>, Vector3<f64>) {
        let v = |v: V| Vector3::from(v.components());
        (
            Matrix3::from_columns(&[v(self.x), v(self.y), v(self.z)]),
            v(self.origin),
        )
    }

    #[inline(always)]
    fn pose(&self) -> Pose {
        let (r, t) = self.parts();
        Pose::from_parts(t.into(), nalgebra::Rotation3::from_matrix_unchecked(r))
    }
}

/// The x and y axes of a frame turned about its z axis by theta (`(sin, cos)`).
#[inline(always)]
fn turned<V: Lanes3>(x: V, y: V, (s, c): (f64, f64)) -> (V, V) {
    (x.scale(c) + y.scale(s), y.scale(c) - x.scale(s))
}

/// Flange pose: [`Model::flange`] on any lanes.
struct FlangeFk<'a>(&'a Model, &'a Joints);

impl LaneKernel for FlangeFk<'_> {
    type Output = Pose;
    #[inline(always)]
    fn run<V: Lanes3>(self, t: V::Token) -> Pose {
        self.0.chain::<V>(t, self.1, |_, _| {}).pose()
    }
}

/// TCP pose: [`Model::tcp`] on any lanes.
struct TcpFk<'a>(&'a Model, &'a Joints);

impl LaneKernel for TcpFk<'_> {
    type Output = Pose;
    #[inline(always)]
    fn run<V: Lanes3>(self, t: V::Token) -> Pose {
        let (model, q) = (self.0, self.1);
        let flange = model.chain::<V>(t, q, |_, _| {});
        if model.tool_translates_only {
            flange.translated(&model.tool.translation.vector).pose()
        } else {
            flange.times(&model.tool).pose()
        }
    }
}

/// Flange pose and every row's joint axis: [`Model::fk_axes`] on any lanes.
pub(crate) struct AxesFk<'a>(
    pub(crate) &'a Model,
    pub(crate) &'a Joints,
    pub(crate) &'a mut Data,
);

impl LaneKernel for AxesFk<'_> {
    type Output = Pose;
    #[inline(always)]
    fn run<V: Lanes3>(self, t: V::Token) -> Pose {
        self.0.fk_axes_in::<V>(t, self.1, self.2)
    }
}

impl Model {
    /// `(sin, cos)` of every row angle: rows 1 to 5 and the flange row each have their own
    /// joint (as [`Model::assemble`] builds them); row 5b's angle follows from row 5's.
    #[inline(always)]
    fn row_sincos<V: Lanes3>(&self, t: V::Token, q: &Joints) -> [(f64, f64); CHAIN_ROWS] {
        let l = &self.links;
        let angle = |i: usize, j: usize| l[i].offset + l[i].coefficient * q[j];
        let [r1, r2, r3, r4, r5, r6] = V::sin_cos6(
            t,
            &[
                angle(0, 0),
                angle(1, 1),
                angle(2, 2),
                angle(3, 3),
                angle(4, 4),
                angle(6, 5),
            ],
        );
        let m = &self.row5b_map;
        let r5b = (
            m[0] * r5.0 + m[1] * r5.1 + m[4],
            m[2] * r5.0 + m[3] * r5.1 + m[5],
        );
        [r1, r2, r3, r4, r5, r5b, r6]
    }

    /// Frames 1 to 3 in closed form, for the arm the model requires (twists 0, -90, 0, -90 on
    /// rows 1 to 4, checked when it was built): with axes 2 and 3 parallel, frame 3 needs only
    /// theta1 and theta2 + theta3, and every frame's z axis after row 1 is the same.
    #[inline(always)]
    fn arm_frames<V: Lanes3>(&self, t: V::Token, sc: &[(f64, f64); CHAIN_ROWS]) -> [Frame<V>; 3] {
        let dh = &self.dh;
        let [(s1, c1), (s2, c2), (s3, c3), ..] = *sc;
        let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
        let x1 = V::new(t, c1, s1, 0.0);
        let z2 = V::new(t, -s1, c1, 0.0);
        let arm = |s: f64, c: f64, origin: V| Frame {
            x: V::new(t, c1 * c, s1 * c, -s),
            y: V::new(t, c1 * -s, s1 * -s, -c),
            z: z2,
            origin,
        };
        let f1 = Frame {
            x: x1,
            y: V::new(t, -s1, c1, 0.0),
            z: V::new(t, 0.0, 0.0, 1.0),
            origin: V::new(t, dh[0].a_mm, 0.0, dh[0].d_mm),
        };
        let f2 = arm(
            s2,
            c2,
            f1.origin + x1.scale(dh[1].a_mm) + z2.scale(dh[1].d_mm),
        );
        let f3 = arm(
            s23,
            c23,
            f2.origin + f2.x.scale(dh[2].a_mm) + z2.scale(dh[2].d_mm),
        );
        [f1, f2, f3]
    }

    /// The chain from base to flange, row by row; `visit` sees every row frame.
    #[inline(always)]
    fn chain<V: Lanes3>(
        &self,
        t: V::Token,
        q: &Joints,
        mut visit: impl FnMut(usize, &Frame<V>),
    ) -> Frame<V> {
        let sc = self.row_sincos::<V>(t, q);
        if !self.topology.has_kernel() {
            return self.chain_by_rows(t, &sc, visit);
        }
        let arm = self.arm_frames(t, &sc);
        for (i, f) in arm.iter().enumerate() {
            visit(i, f);
        }
        // Row 4 (twist -90, checked with the arm).
        let mut frame = arm[2].dh_step(Turn::Quarters(3), self.dh[3].a_mm, self.dh[3].d_mm, sc[3]);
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

    /// The chain of any rows ([`Topology::General`]), one row after another from F1.
    #[inline(always)]
    fn chain_by_rows<V: Lanes3>(
        &self,
        t: V::Token,
        sc: &[(f64, f64); CHAIN_ROWS],
        mut visit: impl FnMut(usize, &Frame<V>),
    ) -> Frame<V> {
        let mut frame = Frame {
            x: V::new(t, 1.0, 0.0, 0.0),
            y: V::new(t, 0.0, 1.0, 0.0),
            z: V::new(t, 0.0, 0.0, 1.0),
            origin: V::new(t, 0.0, 0.0, 0.0),
        };
        for (i, link) in self.links.iter().enumerate() {
            frame = frame.then(link, sc[i]);
            visit(i, &frame);
        }
        frame
    }

    /// Flange pose in F1 for joint values `q` (radians).
    pub fn flange(&self, q: &Joints) -> Pose {
        dispatch(FlangeFk(self, q))
    }

    /// TCP pose in F1 for joint values `q`.
    pub fn tcp(&self, q: &Joints) -> Pose {
        dispatch(TcpFk(self, q))
    }

    /// Flange pose for `q`, storing every row's joint axis in `data.axes`.
    pub fn fk_axes(&self, q: &Joints, data: &mut Data) -> Pose {
        dispatch(AxesFk(self, q, data))
    }

    #[inline(always)]
    pub(crate) fn fk_axes_in<V: Lanes3>(&self, t: V::Token, q: &Joints, data: &mut Data) -> Pose {
        self.chain::<V>(t, q, |i, f| {
            data.axes[i] = RowAxis {
                z: Vector3::from(f.z.components()),
                origin_mm: Vector3::from(f.origin.components()),
            }
        })
        .pose()
    }

    /// Flange pose for `q` and its geometric Jacobian in `data.jacobian` (F1, mm and rad).
    pub fn fk_jacobian(&self, q: &Joints, data: &mut Data) -> Pose {
        let flange = self.fk_axes(q, data);
        self.fill_jacobian(data);
        flange
    }

    /// The geometric Jacobian from the axes that [`Model::fk_axes`] left in `data`.
    #[inline(always)]
    pub fn fill_jacobian(&self, data: &mut Data) {
        let pe = data.axes[CHAIN_ROWS - 1].origin_mm;
        let mut written = [false; 6];
        for (axis, link) in data.axes.iter().zip(&self.links) {
            let z = axis.z * link.coefficient;
            let lin = z.cross(&(pe - axis.origin_mm));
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
    use crate::Robot;
    use crate::links::matrix_from_rows;

    fn reference_rows() -> Vec<(Joints, Pose)> {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/reference/irb5500_fk.csv"
        );
        let text = std::fs::read_to_string(path).expect("data/reference/irb5500_fk.csv");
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
        let model = Robot::irb5500();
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
        let model = Robot::irb5500().with_tool(crate::pose::pose_from_xyz_ypr(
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
    fn both_lane_builds_give_the_same_bits() {
        use crate::lanes::{Isa, dispatch_on};
        let model = Robot::irb5500().with_tool(crate::pose::pose_from_xyz_ypr(
            [10.0, -20.0, 250.0],
            [0.3, -0.2, 0.1],
        ));
        let mut rng = crate::sample::SplitMix64(3);
        let (mut a, mut b) = (Data::default(), Data::default());
        for _ in 0..2000 {
            let q = Joints::from_fn(|_, _| 20.0 * (rng.next_f64() - 0.5));
            let best = Isa::detect();
            assert_eq!(
                dispatch_on(Isa::Sse2, FlangeFk(&model, &q)),
                model.flange(&q)
            );
            assert_eq!(dispatch_on(best, FlangeFk(&model, &q)), model.flange(&q));
            assert_eq!(dispatch_on(Isa::Sse2, TcpFk(&model, &q)), model.tcp(&q));
            assert_eq!(
                dispatch_on(Isa::Sse2, AxesFk(&model, &q, &mut a)),
                dispatch_on(best, AxesFk(&model, &q, &mut b))
            );
            assert_eq!(a.axes, b.axes);
        }
    }

    #[test]
    fn zero_pose_matches_spec() {
        let model = Robot::irb5500();
        let f = model.flange(&Joints::zeros());
        assert!((f.translation.vector - Vector3::new(1722.101, 5.0, 1736.0)).amax() < 1e-3);
        assert!((f.rotation.matrix().column(2) - Vector3::x()).amax() < 1e-12);
        let tcp = model.tcp(&Joints::zeros());
        assert!((tcp.translation.vector - Vector3::new(1972.101, 5.0, 1736.0)).amax() < 1e-3);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let model = Robot::irb5500();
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
