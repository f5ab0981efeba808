//! Two `f64` lanes in one SIMD register (SSE2 on x86-64, a plain pair elsewhere) and 3-vectors
//! padded to two such pairs: the small vector types that `sin_cos6` and FK run on. With the
//! padding a column never straddles registers, so the compiler needs no shuffles.

use std::ops::{Add, Mul, Neg, Sub};

use nalgebra::Vector3;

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

/// A 3-vector as the lane pairs `(x, y)` and `(z, 0)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct V3(F64x2, F64x2);

impl V3 {
    /// The vector `(x, y, z)`.
    #[inline(always)]
    pub(crate) fn new(x: f64, y: f64, z: f64) -> V3 {
        V3(F64x2::new(x, y), F64x2::new(z, 0.0))
    }

    /// The vector `(x, y, z)` from the pair `(x, y)`.
    #[inline(always)]
    pub(crate) fn from_xy(xy: F64x2, z: f64) -> V3 {
        V3(xy, F64x2::new(z, 0.0))
    }

    /// The components `[x, y, z]`.
    #[inline(always)]
    pub(crate) fn components(self) -> [f64; 3] {
        let ([x, y], [z, _]) = (self.0.get(), self.1.get());
        [x, y, z]
    }

    /// The same vector in nalgebra's type.
    #[inline(always)]
    pub(crate) fn to_vector(self) -> Vector3<f64> {
        Vector3::from(self.components())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_arithmetic_matches_nalgebra() {
        let (a, b) = (Vector3::new(1.5, -2.0, 3.25), Vector3::new(-0.5, 4.0, 8.0));
        let (va, vb) = (V3::new(1.5, -2.0, 3.25), V3::new(-0.5, 4.0, 8.0));
        assert_eq!((va + vb).to_vector(), a + b);
        assert_eq!((va - vb).to_vector(), a - b);
        assert_eq!((-va).to_vector(), -a);
        assert_eq!((va * F64x2::splat(0.3)).to_vector(), a * 0.3);
        assert_eq!(
            V3::from_xy(F64x2::new(1.0, 2.0), 3.0).to_vector(),
            Vector3::new(1.0, 2.0, 3.0)
        );
    }
}
