//! 3-vectors padded to two pairs of `f64` lanes ([`F64x2`]): the small vector types that
//! `sin_cos6` and FK run on. With the
//! padding a column never straddles registers, so the compiler needs no shuffles.

use std::ops::{Add, Mul, Neg, Sub};

use crate::f64x2::F64x2;

/// A 3-vector as the lane pairs `(x, y)` and `(z, 0)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct V3(F64x2, F64x2);

impl V3 {
    /// The vector `(x, y, z)`.
    #[inline(always)]
    pub(crate) fn new(x: f64, y: f64, z: f64) -> V3 {
        V3(F64x2::new(x, y), F64x2::new(z, 0.0))
    }

    /// The components `[x, y, z]`.
    #[inline(always)]
    pub(crate) fn components(self) -> [f64; 3] {
        let ([x, y], [z, _]) = (self.0.get(), self.1.get());
        [x, y, z]
    }
}

impl Add for V3 {
    type Output = V3;
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3(self.0 + o.0, self.1 + o.1)
    }
}

impl Sub for V3 {
    type Output = V3;
    #[inline(always)]
    fn sub(self, o: V3) -> V3 {
        V3(self.0 - o.0, self.1 - o.1)
    }
}

impl Neg for V3 {
    type Output = V3;
    #[inline(always)]
    fn neg(self) -> V3 {
        let zero = F64x2::splat(0.0);
        V3(zero - self.0, zero - self.1)
    }
}

/// Scaling by a factor held in both lanes.
impl Mul<F64x2> for V3 {
    type Output = V3;
    #[inline(always)]
    fn mul(self, k: F64x2) -> V3 {
        V3(self.0 * k, self.1 * k)
    }
}

/// What FK needs of a 3-vector type: [`V3`] (two SSE2 pairs, every x86-64 processor) or, on
/// processors with AVX2, `avx::V3x4` (one 256-bit register). Both do the same IEEE operations
/// lane by lane, so FK gives the same bits with either.
///
/// Soundness by type: a vector is only made from a [`Lanes3::Token`], and the AVX2 token
/// ([`Avx2`]) only exists on a processor that has AVX2, so no AVX2 instruction can run
/// elsewhere, whatever safe code in this crate does with the vectors.
pub(crate) trait Lanes3:
    Copy + Add<Output = Self> + Sub<Output = Self> + Neg<Output = Self>
{
    /// What proves that this processor runs this type's instructions.
    type Token: Copy;
    /// The vector `(x, y, z)`.
    fn new(token: Self::Token, x: f64, y: f64, z: f64) -> Self;
    /// `self * k`.
    fn scale(self, k: f64) -> Self;
    /// The components `[x, y, z]`.
    fn components(self) -> [f64; 3];
    /// `(sin, cos)` of six angles, as [`crate::trig::sin_cos6`] gives them.
    fn sin_cos6(token: Self::Token, x: &[f64; 6]) -> [(f64, f64); 6];
}

/// Proof that SSE2 is there: always, on x86-64 (part of its baseline) and for the plain pairs
/// elsewhere.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sse2;

impl Lanes3 for V3 {
    type Token = Sse2;

    #[inline(always)]
    fn new(_: Sse2, x: f64, y: f64, z: f64) -> V3 {
        V3::new(x, y, z)
    }

    #[inline(always)]
    fn scale(self, k: f64) -> V3 {
        self * F64x2::splat(k)
    }

    #[inline(always)]
    fn components(self) -> [f64; 3] {
        V3::components(self)
    }

    #[inline(always)]
    fn sin_cos6(_: Sse2, x: &[f64; 6]) -> [(f64, f64); 6] {
        crate::trig::sin_cos6(x)
    }
}

/// A computation written once for any lane type, which [`dispatch`] runs on the best lanes this
/// processor has. Implementations mark `run` `#[inline(always)]`, so that the AVX2 entry
/// compiles their whole body for AVX2.
pub(crate) trait LaneKernel {
    /// What the computation returns.
    type Output;
    /// Runs the computation on lanes `V`.
    fn run<V: Lanes3>(self, token: V::Token) -> Self::Output;
}

/// The instruction sets the kernels can run on.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Isa {
    /// Two SSE2 pairs per vector: every x86-64 processor.
    Sse2,
    /// One 256-bit register per vector.
    #[cfg(target_arch = "x86_64")]
    Avx2(Avx2),
}

impl Isa {
    /// The best this processor has (std caches the processor's answer).
    #[inline(always)]
    pub(crate) fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        if let Some(t) = Avx2::detect() {
            return Isa::Avx2(t);
        }
        Isa::Sse2
    }
}

/// Runs `kernel` on the best lanes this processor has: the one dispatch of the crate.
#[inline(always)]
pub(crate) fn dispatch<K: LaneKernel>(kernel: K) -> K::Output {
    dispatch_on(Isa::detect(), kernel)
}

/// Runs `kernel` on the lanes of `isa`; tests force SSE2 through it.
#[inline(always)]
pub(crate) fn dispatch_on<K: LaneKernel>(isa: Isa, kernel: K) -> K::Output {
    match isa {
        Isa::Sse2 => kernel.run::<V3>(Sse2),
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2(token) => token.run(kernel),
    }
}

/// Proof that this processor has AVX2: only [`Avx2::detect`] makes one. The lane kernels
/// here and the map build's auto-vectorised loops dispatch on it, so that one detection
/// decides every AVX2 path.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub struct Avx2(());

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// The token, if this processor has AVX2.
    #[inline(always)]
    pub fn detect() -> Option<Avx2> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Avx2(()))
    }

    /// Runs `kernel` on AVX2 lanes.
    #[inline(always)]
    fn run<K: LaneKernel>(self, kernel: K) -> K::Output {
        // SAFETY: `self` exists, so this processor has AVX2 (see `Avx2::detect`).
        unsafe { run_avx2(self, kernel) }
    }
}

/// `kernel` compiled for AVX2 (its `#[inline(always)]` body is inlined here).
///
/// # Safety
///
/// The processor must have AVX2; holding an [`Avx2`] token proves it.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_avx2<K: LaneKernel>(token: Avx2, kernel: K) -> K::Output {
    kernel.run::<avx::V3x4>(token)
}

/// Four `f64` lanes in a 256-bit register, for processors with AVX2.
///
/// Every method here executes AVX2 instructions. Soundness: a value of these types is only made
/// by a constructor that takes an [`Avx2`] token (`F64x4::new`, `V3x4::new`), and every other
/// method takes an existing value, so these instructions only run where `Avx2::detect` found
/// AVX2. That is the argument of the `unsafe` blocks below.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx {
    use std::arch::x86_64::{
        __m256d, _mm256_add_epi64, _mm256_add_pd, _mm256_and_si256, _mm256_andnot_si256,
        _mm256_castpd_si256, _mm256_castsi256_pd, _mm256_mul_pd, _mm256_or_si256, _mm256_set_pd,
        _mm256_set1_epi64x, _mm256_set1_pd, _mm256_setzero_pd, _mm256_setzero_si256,
        _mm256_slli_epi64, _mm256_storeu_pd, _mm256_sub_epi64, _mm256_sub_pd, _mm256_xor_si256,
    };
    use std::ops::{Add, Mul, Neg, Sub};

    use super::{Avx2, Lanes3};
    use crate::trig::{self, Lanes};

    /// Four `f64` lanes.
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct F64x4(__m256d);

    impl F64x4 {
        /// The lanes as an array.
        #[inline(always)]
        pub(crate) fn get(self) -> [f64; 4] {
            let mut out = [0.0; 4];
            // SAFETY: see the module; `out` holds four f64, the unaligned store writes those.
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }

        /// The lanes `(a, b, c, d)`.
        #[inline(always)]
        pub(crate) fn new(_: Avx2, a: f64, b: f64, c: f64, d: f64) -> F64x4 {
            // SAFETY: see the module.
            F64x4(unsafe { _mm256_set_pd(d, c, b, a) })
        }
    }

    impl Add for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn add(self, o: F64x4) -> F64x4 {
            // SAFETY: see the module.
            F64x4(unsafe { _mm256_add_pd(self.0, o.0) })
        }
    }

    impl Sub for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn sub(self, o: F64x4) -> F64x4 {
            // SAFETY: see the module.
            F64x4(unsafe { _mm256_sub_pd(self.0, o.0) })
        }
    }

    impl Mul for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn mul(self, o: F64x4) -> F64x4 {
            // SAFETY: see the module.
            F64x4(unsafe { _mm256_mul_pd(self.0, o.0) })
        }
    }

    impl Lanes for F64x4 {
        #[inline(always)]
        fn splat(self, v: f64) -> F64x4 {
            // SAFETY: see the module.
            F64x4(unsafe { _mm256_set1_pd(v) })
        }

        /// As the SSE2 version in `trig`, four lanes wide.
        #[inline(always)]
        fn quadrant(shifted: F64x4, s: F64x4, c: F64x4) -> (F64x4, F64x4) {
            // SAFETY: see the module.
            unsafe {
                let k = _mm256_castpd_si256(shifted.0);
                let one = _mm256_set1_epi64x(1);
                let two = _mm256_set1_epi64x(2);
                let swap = _mm256_sub_epi64(_mm256_setzero_si256(), _mm256_and_si256(k, one));
                let (sb, cb) = (_mm256_castpd_si256(s.0), _mm256_castpd_si256(c.0));
                let sin =
                    _mm256_or_si256(_mm256_andnot_si256(swap, sb), _mm256_and_si256(swap, cb));
                let cos =
                    _mm256_or_si256(_mm256_andnot_si256(swap, cb), _mm256_and_si256(swap, sb));
                let sin_flip = _mm256_slli_epi64::<62>(_mm256_and_si256(k, two));
                let cos_flip =
                    _mm256_slli_epi64::<62>(_mm256_and_si256(_mm256_add_epi64(k, one), two));
                (
                    F64x4(_mm256_castsi256_pd(_mm256_xor_si256(sin, sin_flip))),
                    F64x4(_mm256_castsi256_pd(_mm256_xor_si256(cos, cos_flip))),
                )
            }
        }
    }

    /// A 3-vector as the lanes `(x, y, z, 0)`.
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct V3x4(F64x4);

    impl Add for V3x4 {
        type Output = V3x4;
        #[inline(always)]
        fn add(self, o: V3x4) -> V3x4 {
            V3x4(self.0 + o.0)
        }
    }

    impl Sub for V3x4 {
        type Output = V3x4;
        #[inline(always)]
        fn sub(self, o: V3x4) -> V3x4 {
            V3x4(self.0 - o.0)
        }
    }

    impl Neg for V3x4 {
        type Output = V3x4;
        #[inline(always)]
        fn neg(self) -> V3x4 {
            // SAFETY: see the module.
            V3x4(F64x4(unsafe { _mm256_setzero_pd() }) - self.0)
        }
    }

    impl Lanes3 for V3x4 {
        type Token = Avx2;

        #[inline(always)]
        fn new(t: Avx2, x: f64, y: f64, z: f64) -> V3x4 {
            V3x4(F64x4::new(t, x, y, z, 0.0))
        }

        #[inline(always)]
        fn scale(self, k: f64) -> V3x4 {
            V3x4(self.0 * self.0.splat(k))
        }

        #[inline(always)]
        fn components(self) -> [f64; 3] {
            let [x, y, z, _] = self.0.get();
            [x, y, z]
        }

        #[inline(always)]
        fn sin_cos6(t: Avx2, x: &[f64; 6]) -> [(f64, f64); 6] {
            if !trig::in_fast_range(x) {
                return x.map(trig::sin_cos);
            }
            let (s0, c0) = trig::kernel(F64x4::new(t, x[0], x[1], x[2], x[3]));
            let (s1, c1) = trig::kernel(F64x4::new(t, x[4], x[5], 0.0, 0.0));
            let (s0, c0, s1, c1) = (s0.get(), c0.get(), s1.get(), c1.get());
            [
                (s0[0], c0[0]),
                (s0[1], c0[1]),
                (s0[2], c0[2]),
                (s0[3], c0[3]),
                (s1[0], c1[0]),
                (s1[1], c1[1]),
            ]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn arithmetic_matches_nalgebra<V: Lanes3>(t: V::Token) {
        let (a, b) = (Vector3::new(1.5, -2.0, 3.25), Vector3::new(-0.5, 4.0, 8.0));
        let (va, vb) = (V::new(t, 1.5, -2.0, 3.25), V::new(t, -0.5, 4.0, 8.0));
        let v = |v: V| Vector3::from(v.components());
        assert_eq!(v(va + vb), a + b);
        assert_eq!(v(va - vb), a - b);
        assert_eq!(v(-va), -a);
        assert_eq!(v(va.scale(0.3)), a * 0.3);
        let x = [0.3, -2.0, 7.5, -11.0, 1.57, 3.0];
        assert_eq!(V::sin_cos6(t, &x), x.map(crate::trig::sin_cos));
        let far = [0.0, 1.0, 2.0, 3.0, 4.0, 1e9];
        assert_eq!(V::sin_cos6(t, &far), far.map(crate::trig::sin_cos));
    }

    #[test]
    fn vector_arithmetic_matches_nalgebra() {
        arithmetic_matches_nalgebra::<V3>(Sse2);
        #[cfg(target_arch = "x86_64")]
        if let Some(t) = Avx2::detect() {
            arithmetic_matches_nalgebra::<avx::V3x4>(t);
        }
    }
}
