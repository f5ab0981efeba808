//! Numerical inverse kinematics of the coupled-wrist chain (method section 3: no closed form).
//!
//! * [`Model::ik_track`]: Newton iteration on the 6x6 geometric Jacobian from a seed (the previous
//!   path pose's joints), converging to the nearest solution.
//! * [`Model::ik_all`]: every branch. The arm (q1, q2, q3) is solved in closed form for a guessed
//!   point p4 on axis 4, the wrist (q4, q5, q6) in closed form for the resulting arm rotation,
//!   and the guess is refined by a fixed-point iteration (the wrist offset seen from the flange
//!   depends only on q5 and q6); each branch is then polished by [`Model::ik_track`].
//!
//! Both return only converged solutions: positions within 1e-5 mm and orientations within
//! 1e-8 rad, a hundred times inside the tolerances of method section 1.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use nalgebra::{Matrix3, Vector3, Vector6};

use crate::fk::{Data, Frame, RowAxis};
use crate::model::{CHAIN_ROWS, DhRow, Joints, Link, Model, Turn};
use crate::pose::{Pose, rotation_error};

/// Newton stops when the position error is below this (mm).
pub const CONVERGED_POSITION_MM: f64 = 1e-5;
/// Newton stops when the orientation error is below this (rad).
pub const CONVERGED_ORIENTATION_RAD: f64 = 1e-8;
const MAX_NEWTON_ITERATIONS: usize = 60;
const MAX_NEWTON_STEP_RAD: f64 = 0.35;
const MAX_FIXED_POINT_ITERATIONS: usize = 40;
/// The fixed-point seed stops when the wrist offset moves less than this (mm).
const SEED_CONVERGED_MM: f64 = 10.0;
const Q5_TABLE: usize = 128;
/// Most solutions one pose can have here: eight branches, some doubled near axis 1.
const MAX_SOLUTIONS: usize = 16;
/// Within this distance of axis 1 (mm) a branch may hold more than one solution.
const NEAR_AXIS1_MM: f64 = 400.0;
/// Within this distance of axis 1 (mm) theta1 is scanned.
const ON_AXIS1_MM: f64 = 200.0;
/// Steps of the theta1 scan on axis 1.
const ON_AXIS1_THETA1_STEPS: usize = 12;
/// Extra wrist guesses (|q5|, q6) in radians tried near axis 1.
const NEAR_AXIS1_STARTS: [(f64, f64); 4] = [
    (FRAC_PI_4, 0.0),
    (FRAC_PI_4, PI),
    (3.0 * FRAC_PI_4, FRAC_PI_2),
    (3.0 * FRAC_PI_4, -FRAC_PI_2),
];
/// How far out of reach (in the cosine of the elbow angle) a fixed-point guess may stray.
const ARM_PROJECTION_LIMIT: f64 = 1.3;

/// Which configuration a solution of [`Model::ik_all`] belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Branch {
    /// Shoulder: point p4 in front of axis 1 (true) or behind it.
    pub shoulder_front: bool,
    /// Elbow: `q3 + offset + beta = +acos(..)` (true; the IRB 5500's in-limit elbow) or `-acos`.
    pub elbow_up: bool,
    /// Wrist: q5 > 0 (true) or q5 < 0.
    pub q5_positive: bool,
}

impl Branch {
    /// The eight branches in the fixed order of [`Model::ik_all`].
    pub const ALL: [Branch; 8] = {
        let mut all = [Branch {
            shoulder_front: true,
            elbow_up: true,
            q5_positive: true,
        }; 8];
        let mut i = 0;
        while i < 8 {
            all[i] = Branch {
                shoulder_front: i & 4 == 0,
                elbow_up: i & 2 == 0,
                q5_positive: i & 1 == 0,
            };
            i += 1;
        }
        all
    };
}

/// One inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// Joint values, radians; q4, q5 and q6 in their canonical turn (closest to zero in limits).
    pub joints: Joints,
    /// The configuration it belongs to.
    pub branch: Branch,
}

/// The solutions of one pose, without allocation.
#[derive(Debug, Clone, Copy)]
pub struct Solutions {
    items: [Solution; MAX_SOLUTIONS],
    len: usize,
}

impl Solutions {
    /// The solutions in branch order.
    pub fn as_slice(&self) -> &[Solution] {
        &self.items[..self.len]
    }

    fn push(&mut self, s: Solution) {
        self.items[self.len] = s;
        self.len += 1;
    }
}

/// An angle held as its cosine and sine, so that the seed iteration needs no trigonometric
/// calls: sums are products, differences products with the conjugate.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rot2 {
    c: f64,
    s: f64,
}

impl Rot2 {
    const ZERO: Rot2 = Rot2 { c: 1.0, s: 0.0 };

    /// The direction of (x, y); angle zero for the null vector.
    #[inline]
    fn of(x: f64, y: f64) -> Rot2 {
        let n = (x * x + y * y).sqrt();
        if n > 1e-300 {
            Rot2 { c: x / n, s: y / n }
        } else {
            Rot2::ZERO
        }
    }

    /// From a `(sin, cos)` pair.
    #[inline]
    fn from_sc((s, c): (f64, f64)) -> Rot2 {
        Rot2 { c, s }
    }

    #[inline]
    fn then(self, o: Rot2) -> Rot2 {
        Rot2 {
            c: self.c * o.c - self.s * o.s,
            s: self.s * o.c + self.c * o.s,
        }
    }

    #[inline]
    fn inv(self) -> Rot2 {
        Rot2 {
            c: self.c,
            s: -self.s,
        }
    }

    #[inline]
    fn angle(self) -> f64 {
        self.s.atan2(self.c)
    }

    #[inline]
    fn sc(self) -> (f64, f64) {
        (self.s, self.c)
    }

    /// The rotation about z by this angle.
    #[inline]
    fn rot_z(self) -> Matrix3<f64> {
        Matrix3::new(self.c, -self.s, 0.0, self.s, self.c, 0.0, 0.0, 0.0, 1.0)
    }
}

/// Row angle `offset + coefficient * q` of a link for a joint angle `q`.
#[inline]
fn row_angle(link: &Link, q: Rot2) -> Rot2 {
    let q = if link.coefficient < 0.0 { q.inv() } else { q };
    Rot2::from_sc(link.offset_sc).then(q)
}

/// Constants of the closed-form sub-problems, derived from the robot file once.
#[derive(Debug, Clone)]
pub(crate) struct IkGeometry {
    a0: f64,
    d1: f64,
    a1: f64,
    lateral: f64,
    a2: f64,
    a3: f64,
    d4: f64,
    rho3: f64,
    /// g33 sampled on [0, pi] (index 0) and on [-pi, 0] (index 1), both monotone.
    q5_tables: [[f64; Q5_TABLE + 1]; 2],
    /// Whether g33 is even in q5 (no sine terms), so that it is a quadratic in cos q5.
    g33_even: bool,
    /// G(q5) ([`wrist_rotation_of`]) entry by entry, row-major, as series in q5; entry 8 is
    /// the wrist bend g33(q5) = z4 . z_flange.
    wrist_rotation_series: [Fourier2; 9],
    /// The wrist offset ([`Model::wrist_offset`]) at row angle 0 of the flange row, as series
    /// in q5.
    wrist_offset_series: [Fourier2; 3],
}

fn wrist_rotation(links: &[Link; 7], q5: f64) -> Matrix3<f64> {
    wrist_rotation_of(links, Rot2::from_sc(q5.sin_cos()))
}

/// G(q5): rotation from frame 4 to the flange before Rz(q6).
fn wrist_rotation_of(links: &[Link; 7], q5: Rot2) -> Matrix3<f64> {
    links[4].fixed.rotation.matrix()
        * row_angle(&links[4], q5).rot_z()
        * links[5].fixed.rotation.matrix()
        * row_angle(&links[5], q5).rot_z()
        * links[6].fixed.rotation.matrix()
}

impl IkGeometry {
    pub(crate) fn new(dh: &[DhRow; 6], links: &[Link; 7]) -> Result<IkGeometry, String> {
        // FK relies on these exact twists too (crate::fk, `Model::chain`).
        let twists = [(0, 0.0), (3, -90.0), (0, 0.0), (3, -90.0)];
        for (i, (quarters, degrees)) in twists.into_iter().enumerate() {
            if Turn::of(dh[i].alpha) != Turn::Quarters(quarters) {
                return Err(format!(
                    "row {} alpha_deg must be {degrees} for the IRB 5500 arm that the IK solves",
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
        // G(q5) and the wrist offset as series, so that the seed iteration evaluates them with
        // a few products (checked below against the chain at every table angle); the wrist
        // bend g33 is entry (2, 2) of G.
        let rotation = |q5: f64| -> [f64; 9] {
            let g = wrist_rotation(links, q5);
            std::array::from_fn(|k| g[(k / 3, k % 3)])
        };
        let offset = |q5: f64| -> [f64; 3] { chain_wrist_offset(links, q5, 0.0).into() };
        let wrist_rotation_series = fourier_fit(rotation);
        let wrist_offset_series = fourier_fit(offset);
        let mut q5_tables = [[0.0; Q5_TABLE + 1]; 2];
        for (side, sign) in [1.0, -1.0].iter().enumerate() {
            for i in 0..=Q5_TABLE {
                let q = sign * PI * i as f64 / Q5_TABLE as f64;
                let (g, v) = (rotation(q), offset(q));
                q5_tables[side][i] = g[8];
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
            let t = &q5_tables[side];
            if !t.windows(2).all(|w| w[1] < w[0]) {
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
    fn arm(&self, p4: &Vector3<f64>, front: bool, elbow_up: bool) -> Option<[Rot2; 3]> {
        let qx = p4.x - self.a0;
        let qy = p4.y;
        let xx2 = (qx * qx + qy * qy - self.lateral * self.lateral).max(0.0);
        let big_x = if front { xx2.sqrt() } else { -xx2.sqrt() };
        // theta1 = atan2(qy, qx) - atan2(lateral, X).
        let t1 = Rot2::of(qx, qy).then(Rot2::of(big_x, self.lateral).inv());
        self.arm_in_plane(p4, t1, big_x, elbow_up)
    }

    /// Row angles for a given theta1, where p4 lies at `big_x` along the arm plane's x axis.
    fn arm_in_plane(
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
    fn wrist_offset_at(&self, q5: Rot2, theta6: Rot2) -> Vector3<f64> {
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

    /// G(q5) ([`wrist_rotation_of`]) from its series.
    #[inline]
    fn wrist_rotation_at(&self, q5: Rot2) -> Matrix3<f64> {
        let h = harmonics(q5);
        Matrix3::from_fn(|r, c| dot5(&self.wrist_rotation_series[3 * r + c], &h))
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

/// Solves `J x = e` by Gaussian elimination with partial pivoting, free of allocation; `None`
/// when a pivot vanishes. The rows of `[J | e]` are padded to eight lanes and updated whole, so
/// that the row operations run as a few vector instructions (the entries left of the pivot
/// column are never read again).
#[inline(always)]
fn solve6(j: &nalgebra::Matrix6<f64>, e: &Vector6<f64>) -> Option<Joints> {
    let mut a = [[0.0f64; 8]; 6];
    for (r, row) in a.iter_mut().enumerate() {
        for c in 0..6 {
            row[c] = j[(r, c)];
        }
        row[6] = e[r];
    }
    for col in 0..6 {
        let mut p = col;
        for r in col + 1..6 {
            if a[r][col].abs() > a[p][col].abs() {
                p = r;
            }
        }
        if a[p][col].abs() < 1e-14 {
            return None;
        }
        a.swap(col, p);
        let pivot = a[col];
        let inv = 1.0 / pivot[col];
        for row in &mut a[col + 1..] {
            let f = row[col] * inv;
            for (v, p) in row.iter_mut().zip(&pivot) {
                *v -= f * p;
            }
        }
    }
    let mut x = Joints::zeros();
    for r in (0..6).rev() {
        let mut v = a[r][6];
        for c in r + 1..6 {
            v -= a[r][c] * x[c];
        }
        x[r] = v / a[r][r];
    }
    Some(x)
}

/// Damped least-squares step `J^T (J J^T + l^2 I)^-1 e`, linear rows scaled mm -> m.
fn damped_step(j: &nalgebra::Matrix6<f64>, e: &Vector6<f64>) -> Option<Joints> {
    let scale = Vector6::new(1e-3, 1e-3, 1e-3, 1.0, 1.0, 1.0);
    let js = nalgebra::Matrix6::from_fn(|r, c| j[(r, c)] * scale[r]);
    let es = e.component_mul(&scale);
    let jjt = js * js.transpose() + nalgebra::Matrix6::identity() * 1e-4;
    Some(js.transpose() * jjt.cholesky()?.solve(&es))
}

/// A degree-2 Fourier series in q: the coefficients of [1, cos q, sin q, cos 2q, sin 2q].
type Fourier2 = [f64; 5];

/// The series of each component of `f`, from 16 samples: exact when a component is such a
/// series (the coupled wrist's rotation entries and offsets are, in q5).
fn fourier_fit<const N: usize>(f: impl Fn(f64) -> [f64; N]) -> [Fourier2; N] {
    let mut coeffs = [[0.0; 5]; N];
    let n = 16;
    for k in 0..n {
        let q = 2.0 * PI * k as f64 / n as f64;
        let basis = [
            1.0,
            2.0 * q.cos(),
            2.0 * q.sin(),
            2.0 * (2.0 * q).cos(),
            2.0 * (2.0 * q).sin(),
        ];
        for (c, v) in coeffs.iter_mut().zip(f(q)) {
            let v = v / n as f64;
            for (ci, b) in c.iter_mut().zip(basis) {
                *ci += b * v;
            }
        }
    }
    coeffs
}

/// The basis [1, cos q, sin q, cos 2q, sin 2q] of [`Fourier2`] at `q`.
#[inline]
fn harmonics(q: Rot2) -> [f64; 5] {
    [1.0, q.c, q.s, q.c * q.c - q.s * q.s, 2.0 * q.c * q.s]
}

#[inline]
fn dot5(a: &[f64; 5], b: &[f64; 5]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4]
}

/// The wrist offset of [`Model::wrist_offset`] through the chain rows, for joint q5 and row
/// angle `theta6` of the flange row: what the series are fitted to and checked against.
fn chain_wrist_offset(links: &[Link; 7], q5: f64, theta6: f64) -> Vector3<f64> {
    let q5 = Rot2::from_sc(q5.sin_cos());
    let mut frame: Frame = Frame::identity();
    for (link, row) in [
        (&links[4], row_angle(&links[4], q5)),
        (&links[5], row_angle(&links[5], q5)),
        (&links[6], Rot2::from_sc(theta6.sin_cos())),
    ] {
        frame = frame.then(link, row.sc());
    }
    let (r, t) = frame.parts();
    r.transpose() * t
}

/// Value and derivative of a [`Fourier2`] series at `q`.
#[inline]
fn fourier(c: &Fourier2, q: f64) -> (f64, f64) {
    let (s, co) = q.sin_cos();
    let (s2, c2) = (2.0 * s * co, co * co - s * s);
    let v = c[0] + c[1] * co + c[2] * s + c[3] * c2 + c[4] * s2;
    let d = -c[1] * s + c[2] * co - 2.0 * c[3] * s2 + 2.0 * c[4] * c2;
    (v, d)
}

impl Model {
    /// Flange target for a TCP target: `tcp * tool^-1`.
    pub fn flange_target(&self, tcp: &Pose) -> Pose {
        tcp * self.tool.inverse()
    }

    /// Tracking IK: Newton from `seed` to the nearest joint vector whose flange pose is
    /// `target` (F1). `None` when it does not converge. Joint limits are not applied.
    pub fn ik_track(&self, target: &Pose, seed: &Joints, data: &mut Data) -> Option<Joints> {
        #[cfg(target_arch = "x86_64")]
        if crate::lanes::has_avx2() {
            // SAFETY: the processor has AVX2.
            return unsafe { self.ik_track_avx2(target, seed, data) };
        }
        self.ik_track_in::<crate::lanes::V3>(target, seed, data)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn ik_track_avx2(&self, target: &Pose, seed: &Joints, data: &mut Data) -> Option<Joints> {
        self.ik_track_in::<crate::lanes::avx::V3x4>(target, seed, data)
    }

    /// [`Model::ik_track`] with FK on lanes `V` (and the rest compiled alike, when inlined into
    /// the AVX2 build).
    #[inline(always)]
    fn ik_track_in<V: crate::lanes::Lanes3>(
        &self,
        target: &Pose,
        seed: &Joints,
        data: &mut Data,
    ) -> Option<Joints> {
        let mut q = *seed;
        let rt = target.rotation.matrix();
        let pt = target.translation.vector;
        for _ in 0..MAX_NEWTON_ITERATIONS {
            let f = self.fk_axes_in::<V>(&q, data);
            let ep = pt - f.translation.vector;
            let er = rotation_error(rt, f.rotation.matrix());
            if ep.norm_squared() < CONVERGED_POSITION_MM * CONVERGED_POSITION_MM
                && er.norm_squared() < CONVERGED_ORIENTATION_RAD * CONVERGED_ORIENTATION_RAD
            {
                return Some(q);
            }
            self.fill_jacobian(data);
            let e = Vector6::new(ep.x, ep.y, ep.z, er.x, er.y, er.z);
            let mut dq = match solve6(&data.jacobian, &e) {
                Some(dq)
                    if dq.iter().all(|v| v.is_finite()) && dq.amax() <= MAX_NEWTON_STEP_RAD =>
                {
                    if self.newton_step_settles(&dq, &data.axes) {
                        return Some(q + dq);
                    }
                    dq
                }
                // Near a singularity the Newton step blows up: damped least squares instead,
                // with the linear rows in metres so that both halves weigh alike.
                _ => damped_step(&data.jacobian, &e)?,
            };
            let largest = dq.amax();
            if largest > MAX_NEWTON_STEP_RAD {
                dq *= MAX_NEWTON_STEP_RAD / largest;
            }
            q += dq;
        }
        None
    }

    /// Whether the full Newton step `dq` (which solves `J dq = e` for the current error `e`) is
    /// so small that `q + dq` meets the convergence tolerances without another FK to confirm
    /// it. By Taylor's bound for a chain of revolute rows, the step moves the flange by `J dq`
    /// plus at most `R s^2 / 2` (mm) and, with the rotation-vector error, turns it by `J dq` plus
    /// at most `s^2` (rad), where `s` sums the rows' angle steps and `R` is the largest distance
    /// of the flange from a row origin. The step must leave each bound below a tenth of its
    /// tolerance (the rest covers rounding and the solve).
    #[inline(always)]
    fn newton_step_settles(&self, dq: &Joints, axes: &[RowAxis; CHAIN_ROWS]) -> bool {
        let s: f64 = self
            .links
            .iter()
            .map(|l| (l.coefficient * dq[l.joint]).abs())
            .sum();
        if s * s > 0.1 * CONVERGED_ORIENTATION_RAD {
            return false;
        }
        let pe = axes[CHAIN_ROWS - 1].origin_mm;
        let reach = axes
            .iter()
            .map(|a| (pe - a.origin_mm).norm_squared())
            .fold(0.0, f64::max)
            .sqrt()
            + 1.0;
        0.5 * reach * s * s <= 0.1 * CONVERGED_POSITION_MM
    }

    /// Every distinct solution for a flange `target` (F1) within the joint limits, in the branch
    /// order of [`Branch::ALL`], q4/q5/q6 in their canonical turn. The wrist margin is not
    /// applied (see [`Model::admissible`]).
    pub fn ik_all(&self, target: &Pose, data: &mut Data) -> Solutions {
        let mut out = Solutions {
            items: [Solution {
                joints: Joints::zeros(),
                branch: Branch::ALL[0],
            }; MAX_SOLUTIONS],
            len: 0,
        };
        for branch in Branch::ALL {
            let side = if branch.q5_positive { 1.0 } else { -1.0 };
            let Some((seed, p4_radius)) =
                self.branch_seed(target, branch, (side * FRAC_PI_2, 0.0), 1.0, None)
            else {
                continue;
            };
            self.polish_into(&mut out, target, &seed, branch, data);
            if p4_radius < NEAR_AXIS1_MM {
                // Near axis 1 the fixed point is neither unique nor always stable: start from
                // more wrist guesses, with a damped iteration.
                for (q5, q6) in NEAR_AXIS1_STARTS {
                    if let Some((seed, _)) =
                        self.branch_seed(target, branch, (side * q5, q6), 0.5, None)
                    {
                        self.polish_into(&mut out, target, &seed, branch, data);
                    }
                }
            }
            if p4_radius < ON_AXIS1_MM && branch.shoulder_front {
                // On axis 1, theta1 follows from the wrist alone: scan it.
                for k in 0..ON_AXIS1_THETA1_STEPS {
                    let t1 = 2.0 * PI * k as f64 / ON_AXIS1_THETA1_STEPS as f64;
                    if let Some((seed, _)) =
                        self.branch_seed(target, branch, (side * FRAC_PI_2, 0.0), 0.5, Some(t1))
                    {
                        self.polish_into(&mut out, target, &seed, branch, data);
                    }
                }
            }
        }
        out
    }

    fn polish_into(
        &self,
        out: &mut Solutions,
        target: &Pose,
        seed: &Joints,
        branch: Branch,
        data: &mut Data,
    ) {
        if out.len == MAX_SOLUTIONS || !self.arm_roughly_within_limits(seed, 0.05) {
            return;
        }
        let Some(q) = self.ik_track(target, seed, data) else {
            return;
        };
        let Some(q) = self.canonical_turns(&q) else {
            return;
        };
        if !out.as_slice().iter().any(|s| (s.joints - q).amax() < 1e-6) {
            out.push(Solution { joints: q, branch });
        }
    }

    /// `q` with every joint moved by whole turns into its limits, closest to zero; `None` when
    /// some joint fits no turn.
    pub fn canonical_turns(&self, q: &Joints) -> Option<Joints> {
        let mut out = *q;
        for j in 0..6 {
            out[j] = self.limits[j].fit_turn(q[j])?;
        }
        Some(out)
    }

    /// Whether q1..q3, moved by whole turns, come within `slack` radians of their limits.
    fn arm_roughly_within_limits(&self, q: &Joints, slack: f64) -> bool {
        (0..3).all(|j| {
            let r = &self.limits[j];
            let v = r.min + (q[j] - r.min + slack).rem_euclid(2.0 * PI) - slack;
            (v >= r.min - slack && v <= r.max + slack) || r.span() >= 2.0 * PI - 2.0 * slack
        })
    }

    /// Vector from the flange to p4 (on axis 4), in flange coordinates, for wrist angles q5, q6.
    fn wrist_offset(&self, q5: f64, q6: f64) -> Vector3<f64> {
        let t6 = row_angle(&self.links[6], Rot2::from_sc(q6.sin_cos()));
        self.ik.wrist_offset_at(Rot2::from_sc(q5.sin_cos()), t6)
    }

    /// Closed-form seed of one branch, refined by fixed-point iteration on the wrist offset from
    /// the wrist guess (q5, q6); also returns the distance of p4 from axis 1 (mm).
    /// `relax` < 1 damps the iteration, which oscillates where p4 is close to axis 1.
    /// With `theta1` given, the arm is solved in that plane only (for poses where p4 lies so
    /// close to axis 1 that theta1 cannot be found from p4).
    fn branch_seed(
        &self,
        target: &Pose,
        branch: Branch,
        start: (f64, f64),
        relax: f64,
        theta1: Option<f64>,
    ) -> Option<(Joints, f64)> {
        let g = &self.ik;
        let l = &self.links;
        let rt = target.rotation.matrix();
        let pt = target.translation.vector;
        let mut v = self.wrist_offset(start.0, start.1);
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
            // R03 = Rz(t1) RotX(-90) Rz(t2 + t3) and w = RotX(-90)^T R03^T R_target (frame 4's
            // rotation to the target, up to Rz(theta4)) in closed form: the twists of rows 1 to
            // 4 are 0, -90, 0 and -90 (checked when the model was built).
            let t23 = t2.then(t3);
            let (c1, s1, c, s) = (t1.c, t1.s, t23.c, t23.s);
            let r03 = Matrix3::new(c1 * c, -c1 * s, -s1, s1 * c, -s1 * s, c1, -s, -c, 0.0);
            let m = r03.transpose() * rt;
            let w = Matrix3::from_rows(&[m.row(0).into_owned(), -m.row(2), m.row(1).into_owned()]);
            let q5 = g.q5_rot(w[(2, 2)], branch.q5_positive)?;
            let gm = g.wrist_rotation_at(q5);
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
            t6 = Rot2::of(m6(0), m6(1));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::wrap_angle;
    use crate::pose::poses_match;
    use proptest::prelude::*;

    use crate::sample::SplitMix64;

    fn same_up_to_turns(a: &Joints, b: &Joints) -> bool {
        (0..6).all(|j| wrap_angle(a[j] - b[j]).abs() < 1e-6)
    }

    #[test]
    fn all_branches_recover_the_generating_configuration() {
        let model = Model::irb5500();
        let mut data = Data::default();
        let mut rng = SplitMix64(7);
        let n = 10_000;
        let mut found = 0;
        for _ in 0..n {
            let q = model.random_admissible(&mut rng);
            let target = model.flange(&q);
            let sols = model.ik_all(&target, &mut data);
            for s in sols.as_slice() {
                assert!(poses_match(&model.flange(&s.joints), &target));
                assert!(model.within_limits(&s.joints));
            }
            if sols
                .as_slice()
                .iter()
                .any(|s| same_up_to_turns(&s.joints, &q))
            {
                found += 1;
            }
        }
        let share = found as f64 / n as f64;
        eprintln!("all-branches IK recovered {found} of {n} generating configurations");
        assert!(share >= 0.999, "recovered {found} of {n}");
    }

    #[test]
    fn tracking_converges_from_nearby_seed() {
        let model = Model::irb5500();
        let mut data = Data::default();
        let mut rng = SplitMix64(11);
        for _ in 0..2000 {
            let q = model.random_admissible(&mut rng);
            let seed = q + Joints::from_fn(|_, _| (rng.next_f64() * 2.0 - 1.0) * 2f64.to_radians());
            let target = model.flange(&q);
            let got = model
                .ik_track(&target, &seed, &mut data)
                .expect("converges");
            assert!(poses_match(&model.flange(&got), &target));
        }
    }

    #[test]
    fn tracking_answers_meet_the_convergence_tolerances() {
        // Also the answers that a small last Newton step settles without another FK.
        let model = Model::irb5500();
        let mut data = Data::default();
        let mut rng = SplitMix64(12);
        let mut converged = 0;
        for i in 0..20_000 {
            let q = model.random_admissible(&mut rng);
            let spread: f64 = [1e-4, 0.01, 0.5, 2.0, 20.0][i % 5];
            let seed =
                q + Joints::from_fn(|_, _| (rng.next_f64() * 2.0 - 1.0) * spread.to_radians());
            let target = model.flange(&q);
            if let Some(got) = model.ik_track(&target, &seed, &mut data) {
                let (dp, dr) = crate::pose::pose_distance(&model.flange(&got), &target);
                assert!(
                    dp < CONVERGED_POSITION_MM && dr < CONVERGED_ORIENTATION_RAD,
                    "{dp:e} mm {dr:e} rad"
                );
                converged += 1;
            }
        }
        assert!(converged > 19_000, "{converged}");
    }

    #[test]
    fn both_lane_builds_track_alike() {
        // The SSE2 build runs on processors without AVX2; here it must agree bit for bit.
        #[cfg(target_arch = "x86_64")]
        if crate::lanes::has_avx2() {
            let model = Model::irb5500();
            let (mut a, mut b) = (Data::default(), Data::default());
            let mut rng = SplitMix64(13);
            for _ in 0..2000 {
                let q = model.random_admissible(&mut rng);
                let seed =
                    q + Joints::from_fn(|_, _| (rng.next_f64() * 2.0 - 1.0) * 5f64.to_radians());
                let target = model.flange(&q);
                let sse2 = model.ik_track_in::<crate::lanes::V3>(&target, &seed, &mut a);
                // SAFETY: the processor has AVX2.
                let avx2 = unsafe { model.ik_track_avx2(&target, &seed, &mut b) };
                assert_eq!(sse2, avx2);
            }
        }
    }

    #[test]
    fn unreachable_pose_has_no_solution() {
        let model = Model::irb5500();
        let mut data = Data::default();
        let far = crate::pose::pose_from_xyz_ypr([9000.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
        assert!(model.ik_all(&far, &mut data).as_slice().is_empty());
        assert!(model.ik_track(&far, &Joints::zeros(), &mut data).is_none());
    }

    #[test]
    fn zero_configuration_is_among_the_branches() {
        let model = Model::irb5500();
        let mut data = Data::default();
        let q = Joints::new(0.0, 0.0, 0.0, 0.0, 1.2, 0.0);
        let sols = model.ik_all(&model.flange(&q), &mut data);
        assert!(
            sols.as_slice()
                .iter()
                .any(|s| same_up_to_turns(&s.joints, &q))
        );
        // Deterministic branch order.
        let branches: Vec<_> = sols.as_slice().iter().map(|s| s.branch).collect();
        let mut sorted = branches.clone();
        sorted.sort_by_key(|b| Branch::ALL.iter().position(|a| a == b));
        assert_eq!(branches, sorted);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn fk_ik_round_trip(
            q1 in -1.8f64..1.8, q2 in -1.1f64..2.6, q3 in -1.2f64..1.2,
            q4 in -12.0f64..12.0, q5 in 0.18f64..2.96, neg in any::<bool>(), q6 in -12.0f64..12.0,
        ) {
            let model = Model::irb5500();
            let mut data = Data::default();
            let q = Joints::new(q1, q2, q3, q4, if neg { -q5 } else { q5 }, q6);
            let target = model.flange(&q);
            let sols = model.ik_all(&target, &mut data);
            prop_assert!(!sols.as_slice().is_empty());
            for s in sols.as_slice() {
                prop_assert!(poses_match(&model.flange(&s.joints), &target));
            }
        }
    }
}
