//! Degree-2 Fourier series: the coupled wrist's rotation entries and offset are such series in
//! q5 (rows 5 and 5b are geared 1:-1), which the IK seeds evaluate with a few products.

use std::f64::consts::PI;

use crate::rot2::Rot2;

/// A degree-2 Fourier series in q: the coefficients of [1, cos q, sin q, cos 2q, sin 2q].
pub(crate) type Fourier2 = [f64; 5];

/// The series of each component of `f`, from 16 samples: exact when a component is such a
/// series (the coupled wrist's rotation entries and offsets are, in q5).
pub(crate) fn fourier_fit<const N: usize>(f: impl Fn(f64) -> [f64; N]) -> [Fourier2; N] {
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
pub(crate) fn harmonics(q: Rot2) -> [f64; 5] {
    [1.0, q.c, q.s, q.c * q.c - q.s * q.s, 2.0 * q.c * q.s]
}

/// The dot product of two coefficient vectors.
#[inline]
pub(crate) fn dot5(a: &[f64; 5], b: &[f64; 5]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4]
}

/// Value and derivative of a [`Fourier2`] series at `q`.
#[inline]
pub(crate) fn fourier(c: &Fourier2, q: f64) -> (f64, f64) {
    let (s, co) = q.sin_cos();
    let (s2, c2) = (2.0 * s * co, co * co - s * s);
    let v = c[0] + c[1] * co + c[2] * s + c[3] * c2 + c[4] * s2;
    let d = -c[1] * s + c[2] * co - 2.0 * c[3] * s2 + 2.0 * c[4] * c2;
    (v, d)
}
