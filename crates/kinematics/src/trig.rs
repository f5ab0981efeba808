//! A fast `sin_cos` for joint angles: Cody-Waite reduction by pi/2 and the fdlibm minimax
//! kernels on [-pi/4, pi/4]; within a few units in the last place of the standard library's,
//! and free of calls into libm (FK calls it six times per evaluation).

// The kernel constants are fdlibm's, digit for digit.
#![allow(clippy::excessive_precision)]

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
    if !(x.abs() < FAST_RANGE) {
        return x.sin_cos();
    }
    let kf = (x * std::f64::consts::FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = (x - kf * PIO2_HI) - kf * PIO2_LO;
    let z = r * r;
    let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c =
        w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
    quadrant(kf as i64, s, c)
}

/// `(sin, cos)` of six angles at once, written lane by lane so that the compiler can evaluate
/// the polynomials side by side (SIMD); the same values as [`sin_cos`].
#[inline]
pub fn sin_cos6(x: &[f64; 6]) -> [(f64, f64); 6] {
    if x.iter().any(|v| !(v.abs() < FAST_RANGE)) {
        return x.map(sin_cos);
    }
    let kf = x.map(|v| (v * std::f64::consts::FRAC_2_PI + ROUNDER) - ROUNDER);
    let mut r = [0.0; 6];
    let mut z = [0.0; 6];
    let mut s = [0.0; 6];
    let mut c = [0.0; 6];
    for i in 0..6 {
        r[i] = (x[i] - kf[i] * PIO2_HI) - kf[i] * PIO2_LO;
        z[i] = r[i] * r[i];
    }
    for i in 0..6 {
        let zi = z[i];
        s[i] = r[i] + r[i] * zi * (S1 + zi * (S2 + zi * (S3 + zi * (S4 + zi * (S5 + zi * S6)))));
        let hz = 0.5 * zi;
        let w = 1.0 - hz;
        c[i] = w
            + (((1.0 - w) - hz)
                + zi * zi * (C1 + zi * (C2 + zi * (C3 + zi * (C4 + zi * (C5 + zi * C6))))));
    }
    let mut out = [(0.0, 0.0); 6];
    for i in 0..6 {
        out[i] = quadrant(kf[i] as i64, s[i], c[i]);
    }
    out
}

/// `(sin, cos)` of `x = q pi/2 + r` from sin r and cos r, without branches (angles along a
/// random path make them unpredictable): swap for odd quadrants, flip signs by quadrant.
#[inline(always)]
fn quadrant(q: i64, s: f64, c: f64) -> (f64, f64) {
    let swap = (q & 1).wrapping_neg() as u64;
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin = (sb & !swap) | (cb & swap);
    let cos = (cb & !swap) | (sb & swap);
    let sin_flip = ((q & 2) as u64) << 62;
    let cos_flip = (((q + 1) & 2) as u64) << 62;
    (
        f64::from_bits(sin ^ sin_flip),
        f64::from_bits(cos ^ cos_flip),
    )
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
