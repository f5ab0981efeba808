//! Angles held as their cosine and sine (2-D rotations), so that the IK seed iteration needs no
//! trigonometric calls: sums of angles are products, differences products with the conjugate.

use crate::links::Link;

/// An angle as its cosine and sine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rot2 {
    /// Cosine.
    pub(crate) c: f64,
    /// Sine.
    pub(crate) s: f64,
}

impl Rot2 {
    pub(crate) const ZERO: Rot2 = Rot2 { c: 1.0, s: 0.0 };

    /// The direction of (x, y); angle zero for the null vector.
    #[inline]
    pub(crate) fn of(x: f64, y: f64) -> Rot2 {
        let n = (x * x + y * y).sqrt();
        if n > 1e-300 {
            Rot2 { c: x / n, s: y / n }
        } else {
            Rot2::ZERO
        }
    }

    /// From a `(sin, cos)` pair.
    #[inline]
    pub(crate) fn from_sc((s, c): (f64, f64)) -> Rot2 {
        Rot2 { c, s }
    }

    #[inline]
    pub(crate) fn then(self, o: Rot2) -> Rot2 {
        Rot2 {
            c: self.c * o.c - self.s * o.s,
            s: self.s * o.c + self.c * o.s,
        }
    }

    #[inline]
    pub(crate) fn inv(self) -> Rot2 {
        Rot2 {
            c: self.c,
            s: -self.s,
        }
    }

    #[inline]
    pub(crate) fn angle(self) -> f64 {
        self.s.atan2(self.c)
    }
}

/// Row angle `offset + coefficient * q` of a link for a joint angle `q`.
#[inline]
pub(crate) fn row_angle(link: &Link, q: Rot2) -> Rot2 {
    let q = if link.coefficient < 0.0 { q.inv() } else { q };
    Rot2::from_sc(link.offset_sc).then(q)
}
