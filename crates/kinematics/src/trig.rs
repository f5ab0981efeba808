//! A fast `sin_cos` for joint angles: Cody-Waite reduction by pi/2 and the fdlibm minimax
//! kernels on [-pi/4, pi/4]; within a few units in the last place of the standard library's,
//! and free of calls into libm (FK calls it six times per evaluation).

// The kernel constants are fdlibm's, digit for digit.
#![allow(clippy::excessive_precision)]

use crate::f64x2::F64x2;

/// Beyond this magnitude (rad) the standard library's `sin_cos` is used.
const FAST_RANGE: f64 = 1.0e5;

const PIO2_HI: f64 = 1.570_796_326_734_125_614_17e0;
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;
const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // NaN goes to the standard library too.
    if x.abs() >= FAST_RANGE || x.is_nan() {
        return x.sin_cos();
    }
    kernel(x)
}

/// `(sin, cos)` of six angles at once; the same values, bit for bit, as [`sin_cos`]. The kernel
/// runs on pairs of lanes (SSE2 registers on x86-64).
#[inline]
pub fn sin_cos6(x: &[f64; 6]) -> [(f64, f64); 6] {
    if !in_fast_range(x) {
        return x.map(sin_cos);
    }
    let mut out = [(0.0, 0.0); 6];
    for pair in 0..3 {
        let (s, c) = kernel(F64x2::new(x[2 * pair], x[2 * pair + 1]));
        let ([s0, s1], [c0, c1]) = (s.get(), c.get());
        out[2 * pair] = (s0, c0);
        out[2 * pair + 1] = (s1, c1);
    }
    out
}

/// Whether every angle is within the range of [`kernel`].
#[inline(always)]
pub(crate) fn in_fast_range(x: &[f64; 6]) -> bool {
    let mut in_range = true;
    for v in x {
        in_range &= v.abs() < FAST_RANGE;
    }
    in_range
}

/// What the kernel needs of its number type: one `f64`, or several side by side.
pub(crate) trait Lanes:
    Copy + std::ops::Add<Output = Self> + std::ops::Sub<Output = Self> + std::ops::Mul<Output = Self>
{
    /// A value of this type with every lane set to `v` (`self` only proves that such values can
    /// be made on this processor: see `crate::lanes`).
    fn splat(self, v: f64) -> Self;
    /// `(sin, cos)` of `x = k pi/2 + r` from sin r, cos r and `shifted`, whose two lowest bits
    /// hold `k mod 4`: swap for odd quadrants, flip signs by quadrant, without branches (angles
    /// along a random path make them unpredictable).
    fn quadrant(shifted: Self, s: Self, c: Self) -> (Self, Self);
}

impl Lanes for f64 {
    #[inline(always)]
    fn splat(self, v: f64) -> f64 {
        v
    }

    #[inline(always)]
    fn quadrant(shifted: f64, s: f64, c: f64) -> (f64, f64) {
        let k = shifted.to_bits();
        let swap = (k & 1).wrapping_neg();
        let (sb, cb) = (s.to_bits(), c.to_bits());
        let sin = (sb & !swap) | (cb & swap);
        let cos = (cb & !swap) | (sb & swap);
        let sin_flip = (k & 2) << 62;
        let cos_flip = (k.wrapping_add(1) & 2) << 62;
        (
            f64::from_bits(sin ^ sin_flip),
            f64::from_bits(cos ^ cos_flip),
        )
    }
}

/// Reduction `x = k pi/2 + r` and the fdlibm kernels, for `|x| < FAST_RANGE` in every lane.
/// Adding `1.5 * 2^52` rounds `x 2/pi` to the integer `k` and leaves `k mod 4` in the two
/// lowest bits.
#[inline(always)]
pub(crate) fn kernel<L: Lanes>(x: L) -> (L, L) {
    let k = |v: f64| x.splat(v);
    let shifted = x * k(std::f64::consts::FRAC_2_PI) + k(ROUNDER);
    let kf = shifted - k(ROUNDER);
    let r = (x - kf * k(PIO2_HI)) - kf * k(PIO2_LO);
    let z = r * r;
    // The polynomials in Estrin's form (pairs, then powers z^2 and z^4), whose dependency chain
    // is half as long as Horner's: FK waits on these six sines and cosines.
    let (z2, rz) = (z * z, r * z);
    let z4 = z2 * z2;
    let sin_poly = (k(S1) + z * k(S2)) + z2 * (k(S3) + z * k(S4)) + z4 * (k(S5) + z * k(S6));
    let cos_poly = (k(C1) + z * k(C2)) + z2 * (k(C3) + z * k(C4)) + z4 * (k(C5) + z * k(C6));
    let s = r + rz * sin_poly;
    let hz = k(0.5) * z;
    let w = k(1.0) - hz;
    let c = w + (((k(1.0) - w) - hz) + z2 * cos_poly);
    L::quadrant(shifted, s, c)
}

impl Lanes for F64x2 {
    #[inline(always)]
    fn splat(self, v: f64) -> F64x2 {
        F64x2::splat(v)
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn quadrant(shifted: F64x2, s: F64x2, c: F64x2) -> (F64x2, F64x2) {
        use std::arch::x86_64::{
            _mm_add_epi64, _mm_and_si128, _mm_andnot_si128, _mm_castpd_si128, _mm_castsi128_pd,
            _mm_or_si128, _mm_set1_epi64x, _mm_setzero_si128, _mm_slli_epi64, _mm_sub_epi64,
            _mm_xor_si128,
        };
        // SAFETY: SSE2 is part of the x86-64 baseline (see crate::lanes).
        unsafe {
            let k = _mm_castpd_si128(shifted.0);
            let one = _mm_set1_epi64x(1);
            let two = _mm_set1_epi64x(2);
            let swap = _mm_sub_epi64(_mm_setzero_si128(), _mm_and_si128(k, one));
            let (sb, cb) = (_mm_castpd_si128(s.0), _mm_castpd_si128(c.0));
            let sin = _mm_or_si128(_mm_andnot_si128(swap, sb), _mm_and_si128(swap, cb));
            let cos = _mm_or_si128(_mm_andnot_si128(swap, cb), _mm_and_si128(swap, sb));
            let sin_flip = _mm_slli_epi64::<62>(_mm_and_si128(k, two));
            let cos_flip = _mm_slli_epi64::<62>(_mm_and_si128(_mm_add_epi64(k, one), two));
            (
                F64x2(_mm_castsi128_pd(_mm_xor_si128(sin, sin_flip))),
                F64x2(_mm_castsi128_pd(_mm_xor_si128(cos, cos_flip))),
            )
        }
    }

    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn quadrant(shifted: F64x2, s: F64x2, c: F64x2) -> (F64x2, F64x2) {
        let (k, s, c) = (shifted.get(), s.get(), c.get());
        let lanes = [0, 1].map(|i| f64::quadrant(k[i], s[i], c[i]));
        (
            F64x2::new(lanes[0].0, lanes[1].0),
            F64x2::new(lanes[0].1, lanes[1].1),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_standard_library() {
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            let x = i as f64 * 1.0e-4 + 1e-7 * (i % 7) as f64;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        assert!(worst < 5e-16, "worst {worst:e}");
        for x in [0.0, -0.0, std::f64::consts::PI, 1e6, -3e7, f64::MAX] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!((s - s0).abs() < 1e-15 && (c - c0).abs() < 1e-15, "{x}");
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
        let six = [0.3, -2.0, 7.5, -11.0, 1.57, 3.0];
        assert_eq!(sin_cos6(&six), six.map(sin_cos));
        assert_eq!(
            sin_cos6(&[0.0, 1.0, 2.0, 3.0, 4.0, 1e9]),
            [0.0, 1.0, 2.0, 3.0, 4.0, 1e9].map(sin_cos)
        );
    }
}
