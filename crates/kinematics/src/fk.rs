//! Forward kinematics `T_flange(q) = T_1 T_2 T_3 T_4 T_5 T_5b F Rz(q6)` (SPEC section 3) and the
//! geometric Jacobian, in which the coupled joint 5 contributes both axis 5 and axis 5b (with
//! gear -1).

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::model::{CHAIN_ROWS, Joints, Link, LinkKind, Model};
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

/// `(sin, cos)` of every joint value: each is computed once and shared by the rows it drives.
#[inline(always)]
pub(crate) fn joint_sincos(q: &Joints) -> [(f64, f64); 6] {
    sin_cos6(&[q[0], q[1], q[2], q[3], q[4], q[5]])
}

/// `(sin, cos)` of a row angle `offset + coefficient * q` from the joint's sine and cosine.
#[inline(always)]
fn row_sincos(link: &Link, joint: (f64, f64)) -> (f64, f64) {
    let (so, co) = link.offset_sc;
    let (sj, cj) = (joint.0 * link.coefficient.signum(), joint.1);
    (so * cj + co * sj, co * cj - so * sj)
}

/// `prev * link.fixed * RotZ(theta)` for `(sin, cos)` of theta. On a DH row the twist acts on
/// two columns only (a sign swap for +-90 degrees, nothing for 0) and the translation is
/// `a x_prev + d z_new`.
#[inline(always)]
pub(crate) fn compose_link(
    prev_r: &Matrix3<f64>,
    prev_t: &Vector3<f64>,
    link: &Link,
    (s, c): (f64, f64),
) -> (Matrix3<f64>, Vector3<f64>) {
    let r0 = prev_r.column(0).into_owned();
    let (a0, a1, a2, t) = match link.kind {
        LinkKind::Dh {
            twist: (sa, ca),
            a,
            d,
        } => {
            let (r1, r2) = (prev_r.column(1).into_owned(), prev_r.column(2).into_owned());
            let (a1, a2) = if sa == 0.0 {
                (r1 * ca, r2 * ca)
            } else if ca == 0.0 {
                (r2 * sa, -r1 * sa)
            } else {
                (r1 * ca + r2 * sa, r2 * ca - r1 * sa)
            };
            let t = prev_t + r0 * a + a2 * d;
            (r0, a1, a2, t)
        }
        LinkKind::General => {
            let m = prev_r * link.fixed.rotation.matrix();
            let t = prev_r * link.fixed.translation.vector + prev_t;
            (
                m.column(0).into_owned(),
                m.column(1).into_owned(),
                m.column(2).into_owned(),
                t,
            )
        }
    };
    (
        Matrix3::from_columns(&[a0 * c + a1 * s, a1 * c - a0 * s, a2]),
        t,
    )
}

/// The first row from the base frame: `link.fixed * RotZ(theta)` without the products with an
/// identity.
#[inline(always)]
fn first_link(link: &Link, sc: (f64, f64)) -> (Matrix3<f64>, Vector3<f64>) {
    match link.kind {
        LinkKind::Dh {
            twist: (sa, ca),
            a,
            d,
        } => {
            let (s, c) = sc;
            let r = Matrix3::new(c, -s, 0.0, ca * s, ca * c, -sa, sa * s, sa * c, ca);
            (r, Vector3::new(a, -sa * d, ca * d))
        }
        LinkKind::General => compose_link(&Matrix3::identity(), &Vector3::zeros(), link, sc),
    }
}

impl Model {
    /// Flange pose in F1 for joint values `q` (radians).
    pub fn flange(&self, q: &Joints) -> Pose {
        let js = joint_sincos(q);
        let (mut r, mut t) = first_link(
            &self.links[0],
            row_sincos(&self.links[0], js[self.links[0].joint]),
        );
        for link in &self.links[1..] {
            (r, t) = compose_link(&r, &t, link, row_sincos(link, js[link.joint]));
        }
        pose_of(r, t)
    }

    /// TCP pose in F1 for joint values `q`.
    pub fn tcp(&self, q: &Joints) -> Pose {
        self.flange(q) * self.tool
    }

    /// Flange pose for `q`, storing every row frame in `data`.
    pub fn fk_frames(&self, q: &Joints, data: &mut Data) -> Pose {
        let js = joint_sincos(q);
        let (mut r, mut t) = first_link(
            &self.links[0],
            row_sincos(&self.links[0], js[self.links[0].joint]),
        );
        data.frames[0] = pose_of(r, t);
        for (i, link) in self.links.iter().enumerate().skip(1) {
            (r, t) = compose_link(&r, &t, link, row_sincos(link, js[link.joint]));
            data.frames[i] = pose_of(r, t);
        }
        data.frames[CHAIN_ROWS - 1]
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

#[inline(always)]
fn pose_of(r: Matrix3<f64>, t: Vector3<f64>) -> Pose {
    Pose::from_parts(t.into(), nalgebra::Rotation3::from_matrix_unchecked(r))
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
