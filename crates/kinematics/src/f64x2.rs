//! Two `f64` lanes in one SIMD register (SSE2 on x86-64, a plain pair elsewhere), with `+`,
//! `-` and `*` lane by lane.

use std::ops::{Add, Mul, Sub};

#[cfg(target_arch = "x86_64")]
mod imp {
    // SSE2 is part of the x86-64 baseline, so every intrinsic below is sound on every processor
    // this target runs on (the `unsafe` blocks).
    use std::arch::x86_64::{
        __m128d, _mm_add_pd, _mm_mul_pd, _mm_set_pd, _mm_set1_pd, _mm_storeu_pd, _mm_sub_pd,
    };

    /// Two `f64` lanes in an SSE2 register.
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct F64x2(pub(crate) __m128d);

    impl F64x2 {
        /// The lanes `(a, b)`.
        #[inline(always)]
        pub(crate) fn new(a: f64, b: f64) -> F64x2 {
            F64x2(unsafe { _mm_set_pd(b, a) })
        }

        /// Both lanes `v`.
        #[inline(always)]
        pub(crate) fn splat(v: f64) -> F64x2 {
            F64x2(unsafe { _mm_set1_pd(v) })
        }

        /// The lanes as an array.
        #[inline(always)]
        pub(crate) fn get(self) -> [f64; 2] {
            let mut out = [0.0; 2];
            // SAFETY (also): `out` holds two f64, the unaligned store writes exactly those.
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }

        #[inline(always)]
        pub(super) fn add(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_add_pd(self.0, o.0) })
        }

        #[inline(always)]
        pub(super) fn sub(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_sub_pd(self.0, o.0) })
        }

        #[inline(always)]
        pub(super) fn mul(self, o: F64x2) -> F64x2 {
            F64x2(unsafe { _mm_mul_pd(self.0, o.0) })
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod imp {
    /// Two `f64` lanes.
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct F64x2(pub(crate) [f64; 2]);

    impl F64x2 {
        /// The lanes `(a, b)`.
        #[inline(always)]
        pub(crate) fn new(a: f64, b: f64) -> F64x2 {
            F64x2([a, b])
        }

        /// Both lanes `v`.
        #[inline(always)]
        pub(crate) fn splat(v: f64) -> F64x2 {
            F64x2([v, v])
        }

        /// The lanes as an array.
        #[inline(always)]
        pub(crate) fn get(self) -> [f64; 2] {
            self.0
        }

        #[inline(always)]
        pub(super) fn add(self, o: F64x2) -> F64x2 {
            F64x2([self.0[0] + o.0[0], self.0[1] + o.0[1]])
        }

        #[inline(always)]
        pub(super) fn sub(self, o: F64x2) -> F64x2 {
            F64x2([self.0[0] - o.0[0], self.0[1] - o.0[1]])
        }

        #[inline(always)]
        pub(super) fn mul(self, o: F64x2) -> F64x2 {
            F64x2([self.0[0] * o.0[0], self.0[1] * o.0[1]])
        }
    }
}

pub(crate) use imp::F64x2;

impl Add for F64x2 {
    type Output = F64x2;
    #[inline(always)]
    fn add(self, o: F64x2) -> F64x2 {
        F64x2::add(self, o)
    }
}

impl Sub for F64x2 {
    type Output = F64x2;
    #[inline(always)]
    fn sub(self, o: F64x2) -> F64x2 {
        F64x2::sub(self, o)
    }
}

impl Mul for F64x2 {
    type Output = F64x2;
    #[inline(always)]
    fn mul(self, o: F64x2) -> F64x2 {
        F64x2::mul(self, o)
    }
}
