//! The closed-form IK kernel's constants, derived from the robot file once when a model is
//! assembled (method section 3): the arm's lengths and offsets, and the coupled wrist's rotation
//! `G(q5)` and offset as degree-2 Fourier series in q5, fitted to the reference chain
//! `T = T_5 T_5b` and checked against it at every table angle. The seeds (`ik/seed.rs`) use
//! them; the kernel a model uses is an [`IkKernel`].

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

use crate::fourier::{Fourier2, dot5, fourier, fourier_fit, harmonics};
use crate::links::{DhRow, Joints, Link, product_at_angles};
use crate::rot2::Rot2;

/// Entries of a q5 table of the wrist bend, less one.
pub(crate) const Q5_TABLE: usize = 128;

/// How far out of reach (in the cosine of the elbow angle) a fixed-point guess may stray.
const ARM_PROJECTION_LIMIT: f64 = 1.3;

/// The IK a model uses, chosen once when it is assembled.
#[derive(Debug, Clone)]
pub(crate) enum IkKernel {
    /// Closed-form seeds with their constants, then Newton.
    ClosedForm(Box<IkGeometry>),
    /// Newton from spread starts (a chain without a closed-form kernel).
    General {
        /// Why the chain has no closed-form kernel.
        because: String,
        /// The numerical IK's starts.
        starts: Vec<Joints>,
    },
}

/// Constants of the closed-form sub-problems, derived from the robot file once.
#[derive(Debug, Clone)]
pub(crate) struct IkGeometry {
    pub(crate) a0: f64,
    pub(crate) d1: f64,
    pub(crate) a1: f64,
    pub(crate) lateral: f64,
    pub(crate) a2: f64,
    pub(crate) a3: f64,
    pub(crate) d4: f64,
    pub(crate) rho3: f64,
    /// g33 sampled on [0, pi] (index 0) and on [-pi, 0] (index 1), both monotone.
    pub(crate) q5_tables: [[f64; Q5_TABLE + 1]; 2],
    /// Whether g33 is even in q5 (no sine terms), so that it is a quadratic in cos q5.
    pub(crate) g33_even: bool,
    /// G(q5) ([`chain_wrist`]) entry by entry, row-major, as series in q5; entry 8 is
    /// the wrist bend g33(q5) = z4 . z_flange.
    pub(crate) wrist_rotation_series: [Fourier2; 9],
    /// The wrist offset (`Model::wrist_offset`) at row angle 0 of the flange row, as series
    /// in q5.
    pub(crate) wrist_offset_series: [Fourier2; 3],
}

/// G(q5), the rotation from frame 4 to the flange before Rz(q6), and the wrist offset seen from
/// the flange at flange row angle 0, by the reference chain: what the series are fitted to.
fn chain_wrist(links: &[Link; 7], q5: f64) -> (Matrix3<f64>, Vector3<f64>) {
    let q = Joints::new(0.0, 0.0, 0.0, 0.0, q5, 0.0);
    let wrist = product_at_angles(&links[4..], &[links[4].angle(&q), links[5].angle(&q), 0.0]);
    let r = *wrist.rotation.matrix();
    (r, r.transpose() * wrist.translation.vector)
}

impl IkGeometry {
    /// The constants of a coupled-wrist arm (`Topology::CoupledWrist`), or why its wrist is not
    /// one the seeds can solve.
    pub(crate) fn new(dh: &[DhRow; 6], links: &[Link; 7]) -> Result<IkGeometry, String> {
        // The arm's twists and lengths were checked by `Topology::of` before this.
        // G(q5) and the wrist offset as series, so that the seed iteration evaluates them with
        // a few products (checked below against the chain at every table angle); the wrist
        // bend g33 is entry (2, 2) of G.
        let rotation = |q5: f64| -> [f64; 9] {
            let g = chain_wrist(links, q5).0;
            std::array::from_fn(|k| g[(k / 3, k % 3)])
        };
        let offset = |q5: f64| -> [f64; 3] { chain_wrist(links, q5).1.into() };
        let wrist_rotation_series = fourier_fit(rotation);
        let wrist_offset_series = fourier_fit(offset);
        let mut q5_tables = [[0.0; Q5_TABLE + 1]; 2];
        for (table, sign) in q5_tables.iter_mut().zip([1.0, -1.0]) {
            for (i, entry) in table.iter_mut().enumerate() {
                let q = sign * PI * i as f64 / Q5_TABLE as f64;
                let (g, v) = (rotation(q), offset(q));
                *entry = g[8];
                let h = harmonics(Rot2::from_sc(q.sin_cos()));
                let off = |series: &[Fourier2], values: &[f64], tolerance: f64| {
                    series
                        .iter()
                        .zip(values)
                        .any(|(c, v)| (dot5(c, &h) - v).abs() > tolerance)
                };
                if off(&wrist_rotation_series, &g, 1e-9) || off(&wrist_offset_series, &v, 1e-6) {
                    return Err("the wrist rows 5, 5b and the flange do not form the coupled wrist the IK solves".into());
                }
            }
            if !table.windows(2).all(|w| w[1] < w[0]) {
                return Err(
                    "the wrist bend must grow steadily with |q5| for the IK to solve it".into(),
                );
            }
        }
        Ok(IkGeometry {
            a0: dh[0].a_mm,
            d1: dh[0].d_mm,
            a1: dh[1].a_mm,
            lateral: dh[1].d_mm + dh[2].d_mm,
            a2: dh[2].a_mm,
            a3: dh[3].a_mm,
            d4: dh[3].d_mm,
            rho3: dh[3].a_mm.hypot(dh[3].d_mm),
            g33_even: wrist_rotation_series[8][2].abs() < 1e-12
                && wrist_rotation_series[8][4].abs() < 1e-12,
            q5_tables,
            wrist_rotation_series,
            wrist_offset_series,
        })
    }

    /// Row angles (theta1, theta2, theta3) that put axis-4 point `p4` where asked. A point a
    /// little out of reach is projected onto the reach boundary, since the fixed-point guess of
    /// p4 may stray there; far out of reach gives `None`.
    pub(crate) fn arm(&self, p4: &Vector3<f64>, front: bool, elbow_up: bool) -> Option<[Rot2; 3]> {
        let qx = p4.x - self.a0;
        let qy = p4.y;
        let xx2 = (qx * qx + qy * qy - self.lateral * self.lateral).max(0.0);
        let big_x = if front { xx2.sqrt() } else { -xx2.sqrt() };
        // theta1 = atan2(qy, qx) - atan2(lateral, X).
        let t1 = Rot2::of(qx, qy).then(Rot2::of(big_x, self.lateral).inv());
        self.arm_in_plane(p4, t1, big_x, elbow_up)
    }

    /// Row angles for a given theta1, where p4 lies at `big_x` along the arm plane's x axis.
    pub(crate) fn arm_in_plane(
        &self,
        p4: &Vector3<f64>,
        t1: Rot2,
        big_x: f64,
        elbow_up: bool,
    ) -> Option<[Rot2; 3]> {
        let u = big_x - self.a1;
        let v = self.d1 - p4.z;
        let k = (u * u + v * v - self.a2 * self.a2 - self.rho3 * self.rho3)
            / (2.0 * self.a2 * self.rho3);
        if k.abs() > ARM_PROJECTION_LIMIT {
            return None;
        }
        let k = k.clamp(-1.0, 1.0);
        let sin_phi = (1.0 - k * k).sqrt();
        // theta3 = +-acos(k) - beta.
        let phi = Rot2 {
            c: k,
            s: if elbow_up { sin_phi } else { -sin_phi },
        };
        let t3 = phi.then(Rot2::of(self.a3, self.d4).inv());
        let x = self.a2 + self.a3 * t3.c - self.d4 * t3.s;
        let y = self.a3 * t3.s + self.d4 * t3.c;
        // theta2 = atan2(v, u) - atan2(y, x).
        let t2 = Rot2::of(u, v).then(Rot2::of(x, y).inv());
        Some([t1, t2, t3])
    }

    /// [`Model::wrist_offset`] for joint q5 and row angle `theta6` of the flange row, from the
    /// series in q5: theta6 turns the flange about z, so it turns the offset at theta6 = 0
    /// the other way.
    #[inline]
    pub(crate) fn wrist_offset_at(&self, q5: Rot2, theta6: Rot2) -> Vector3<f64> {
        let h = harmonics(q5);
        let u = self.wrist_offset_series.map(|c| dot5(&c, &h));
        let (c, s) = (theta6.c, theta6.s);
        Vector3::new(c * u[0] + s * u[1], c * u[1] - s * u[0], u[2])
    }

    /// The series of the wrist bend g33(q5) = z4 . z_flange.
    #[inline]
    fn g33(&self) -> &Fourier2 {
        &self.wrist_rotation_series[8]
    }

    /// G(q5) ([`chain_wrist`]) from its series.
    #[inline]
    pub(crate) fn wrist_rotation_at(&self, q5: Rot2) -> Matrix3<f64> {
        let h = harmonics(q5);
        Matrix3::from_fn(|r, c| dot5(&self.wrist_rotation_series[3 * r + c], &h))
    }

    /// The wrist's row angles (theta4, q5, theta6) that turn the arm's frame 3 (row angles
    /// theta1 and theta2 + theta3 `t23`) to the target rotation `rt`, on the q5 branch asked.
    /// R03 = Rz(t1) RotX(-90) Rz(t2 + t3) and w = RotX(-90)^T R03^T R_target (frame 4's
    /// rotation to the target, up to Rz(theta4)) in closed form: the twists of rows 1 to 4 are
    /// 0, -90, 0 and -90 (checked when the model was built).
    #[inline]
    pub(crate) fn wrist(
        &self,
        t1: Rot2,
        t23: Rot2,
        rt: &Matrix3<f64>,
        q5_positive: bool,
    ) -> Option<(Rot2, Rot2, Rot2)> {
        let (c1, s1, c, s) = (t1.c, t1.s, t23.c, t23.s);
        let r03 = Matrix3::new(c1 * c, -c1 * s, -s1, s1 * c, -s1 * s, c1, -s, -c, 0.0);
        let m = r03.transpose() * rt;
        let w = Matrix3::from_rows(&[m.row(0).into_owned(), -m.row(2), m.row(1).into_owned()]);
        let q5 = self.q5_rot(w[(2, 2)], q5_positive)?;
        let gm = self.wrist_rotation_at(q5);
        // At the singular bend (axes 4 and 6 collinear) only theta4 + theta6 matters.
        let off_axis = |x: f64, y: f64| x * x + y * y > 1e-18;
        let bent = off_axis(gm[(0, 2)], gm[(1, 2)]) && off_axis(w[(0, 2)], w[(1, 2)]);
        let t4 = if bent {
            Rot2::of(w[(0, 2)], w[(1, 2)]).then(Rot2::of(gm[(0, 2)], gm[(1, 2)]).inv())
        } else {
            Rot2::ZERO
        };
        // theta6 from the first column of (Rz(theta4) G)^T w.
        let x = [
            t4.c * w[(0, 0)] + t4.s * w[(1, 0)],
            t4.c * w[(1, 0)] - t4.s * w[(0, 0)],
            w[(2, 0)],
        ];
        let m6 = |i: usize| gm[(0, i)] * x[0] + gm[(1, i)] * x[1] + gm[(2, i)] * x[2];
        Some((t4, q5, Rot2::of(m6(0), m6(1))))
    }

    /// q5 on the asked side with g33(q5) = `bend_cos`: in closed form when g33 is a quadratic
    /// in cos q5, else by [`IkGeometry::q5`].
    fn q5_rot(&self, bend_cos: f64, positive: bool) -> Option<Rot2> {
        if !self.g33_even {
            return self
                .q5(bend_cos, positive)
                .map(|q| Rot2::from_sc(q.sin_cos()));
        }
        let t = &self.q5_tables[0];
        let c = bend_cos.clamp(t[Q5_TABLE], t[0]);
        // g33 = c0 + c1 C + c2 (2 C^2 - 1), C = cos q5, monotone in C on [-1, 1].
        let g33 = self.g33();
        let (a, b, c0) = (2.0 * g33[3], g33[1], g33[0] - g33[3] - c);
        let cos = if a.abs() < 1e-12 {
            -c0 / b
        } else {
            let disc = (b * b - 4.0 * a * c0).max(0.0).sqrt();
            let (r1, r2) = ((-b + disc) / (2.0 * a), (-b - disc) / (2.0 * a));
            if (r1 - r1.clamp(-1.0, 1.0)).abs() <= (r2 - r2.clamp(-1.0, 1.0)).abs() {
                r1
            } else {
                r2
            }
        }
        .clamp(-1.0, 1.0);
        let sin = (1.0 - cos * cos).sqrt();
        Some(Rot2 {
            c: cos,
            s: if positive { sin } else { -sin },
        })
    }

    /// q5 on the asked side with g33(q5) = `bend_cos`, by table bracket and safeguarded Newton.
    fn q5(&self, bend_cos: f64, positive: bool) -> Option<f64> {
        let t = &self.q5_tables[usize::from(!positive)];
        let (hi_v, lo_v) = (t[0], t[Q5_TABLE]);
        let c = bend_cos.clamp(lo_v, hi_v);
        // First index whose value is below c.
        let i = t.partition_point(|&v| v >= c).clamp(1, Q5_TABLE);
        let sign = if positive { 1.0 } else { -1.0 };
        let step = PI / Q5_TABLE as f64;
        let (mut lo, mut hi) = ((i - 1) as f64 * step, i as f64 * step);
        let f = |q: f64| {
            let (v, d) = fourier(self.g33(), sign * q);
            (v - c, sign * d)
        };
        let (fl, fh) = (t[i - 1] - c, t[i] - c);
        let mut q = if fl == fh {
            lo
        } else {
            lo + (hi - lo) * fl / (fl - fh)
        };
        // Newton converges only linearly at the double root q5 = 0: allow for it.
        for _ in 0..64 {
            let (fq, dq) = f(q);
            if fq.abs() < 1e-15 || hi - lo < 1e-11 {
                break;
            }
            // g33 decreases in |q5|: fq > 0 means q is too small.
            if fq > 0.0 {
                lo = q
            } else {
                hi = q
            }
            let newton = q - fq / dq;
            let next = if dq.abs() > 1e-300 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let step = (next - q).abs();
            q = next;
            // The seed only needs to land in Newton's basin: 1e-11 rad is ample.
            if step < 1e-11 {
                break;
            }
        }
        Some(sign * q)
    }
}
