//! A capsule placed in the cell frame F0 (segment ends and radius, mm), and the one conversion
//! of a point from our nalgebra types to parry's: shared by the scene and the hulls.

use nalgebra::{Point3, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Vector as ParryVector;

use crate::proximity::segment_segment;

pub(crate) fn to_parry(p: &Point3<f64>) -> ParryVector {
    ParryVector::new(p.x, p.y, p.z)
}

/// A capsule in F0: segment ends and radius, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldCapsule {
    /// Segment ends, mm.
    pub ends: [Point3<f64>; 2],
    /// Radius, mm.
    pub radius_mm: f64,
}

impl WorldCapsule {
    pub(crate) fn aabb(&self, extra_mm: f64) -> Aabb {
        let r = Vector3::repeat(self.radius_mm + extra_mm);
        let lo = self.ends[0].coords.inf(&self.ends[1].coords) - r;
        let hi = self.ends[0].coords.sup(&self.ends[1].coords) + r;
        Aabb::new(
            ParryVector::new(lo.x, lo.y, lo.z),
            ParryVector::new(hi.x, hi.y, hi.z),
        )
    }

    /// Distance between the two capsules' surfaces (0 when they overlap), mm.
    pub fn distance_to(&self, other: &WorldCapsule) -> f64 {
        let d = segment_segment(&self.ends, &other.ends);
        (d - self.radius_mm - other.radius_mm).max(0.0)
    }
}
