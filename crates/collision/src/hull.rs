//! Convex hulls of robot links (method section 13; docs/collision.md, "Hulls"): a solid whose
//! robot file gives `hull_mm` is that hull, and its capsule only bounds it.
//!
//! The sweep's bounds and proofs stay the capsule's: the capsule holds the hull at every
//! configuration, so whatever keeps the capsule clear keeps the hull clear. Where the grown
//! capsule touches, the hull decides. A hull's points move further than the capsule's segment
//! when the solid's frame turns: a point `h` from the segment moves at most `h * phi` beyond
//! the segment's motion when the frame turns by `phi` (the sum of the chain rows' turns before
//! it), so a hull is grown by the capsule's growth plus that.

use basepos_kinematics::{Pose, Solid};
use nalgebra::{Matrix3, Point3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose as ParryPose, Rotation, Vector as ParryVector};
use parry3d_f64::query::distance;
use parry3d_f64::shape::{Capsule, ConvexPolyhedron, Shape};

use crate::scene::{WorldCapsule, to_parry};

/// One solid's hull, in the frame it moves with.
#[derive(Debug, Clone)]
pub(crate) struct Hull {
    shape: ConvexPolyhedron,
    /// How far its points lie from the capsule's segment at most, mm.
    pub(crate) offset_mm: f64,
}

/// Why a solid's hull cannot be made.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("solid \"{0}\": its hull_mm points make no hull (fewer than three, or all on one line)")]
pub struct NoHull(pub String);

impl Hull {
    /// The hull of `solid`'s points, or `None` for a capsule alone.
    pub(crate) fn of(solid: &Solid) -> Result<Option<Hull>, NoHull> {
        if solid.hull_mm.is_empty() {
            return Ok(None);
        }
        let points: Vec<ParryVector> = solid
            .hull_mm
            .iter()
            .map(|p| to_parry(&Point3::from(*p)))
            .collect();
        let shape = ConvexPolyhedron::from_convex_hull(&points)
            .ok_or_else(|| NoHull(solid.name.clone()))?;
        Ok(Some(Hull {
            shape,
            offset_mm: solid.hull_offset_mm(),
        }))
    }

    /// This hull placed at `frame` (its solid's frame in F0).
    pub(crate) fn at<'a>(&'a self, frame: &Pose) -> PlacedHull<'a> {
        PlacedHull {
            hull: self,
            pose: parry_pose(frame),
        }
    }
}

/// The corners of the convex hull of `points` (mm), or `None` when they make none (fewer
/// than three, or all on one line).
pub fn hull_corners(points: &[nalgebra::Vector3<f64>]) -> Option<Vec<nalgebra::Vector3<f64>>> {
    let points: Vec<ParryVector> = points.iter().map(|p| to_parry(&Point3::from(*p))).collect();
    let shape = ConvexPolyhedron::from_convex_hull(&points)?;
    Some(
        shape
            .points()
            .iter()
            .map(|v| nalgebra::Vector3::new(v.x, v.y, v.z))
            .collect(),
    )
}

/// A hull at a pose in F0.
pub(crate) struct PlacedHull<'a> {
    hull: &'a Hull,
    pose: ParryPose,
}

impl PlacedHull<'_> {
    /// Its bounding box in F0, grown by `extra_mm`.
    pub(crate) fn aabb(&self, extra_mm: f64) -> Aabb {
        let b = self.hull.shape.compute_aabb(&self.pose);
        let g = ParryVector::splat(extra_mm);
        Aabb::new(b.mins - g, b.maxs + g)
    }

    /// Distance to a shape at a pose in F0, mm (0 when they overlap).
    pub(crate) fn distance_to_shape(&self, pose: &ParryPose, shape: &dyn Shape) -> f64 {
        distance(&self.pose, &self.hull.shape, pose, shape).map_or(0.0, |d| d.distance.max(0.0))
    }

    /// One of its points in F0 (for the inside test of a closed object).
    pub(crate) fn a_point(&self) -> Point3<f64> {
        let v = self.pose * self.hull.shape.points()[0];
        Point3::new(v.x, v.y, v.z)
    }
}

/// A robot solid at one configuration as a collision shape: its hull, or its capsule.
pub(crate) enum Placed<'a> {
    /// A solid without a hull.
    Capsule(&'a WorldCapsule),
    /// A solid with one.
    Hull(PlacedHull<'a>),
}

impl Placed<'_> {
    /// Distance between two placed solids, mm (0 when they overlap).
    pub(crate) fn distance_to(&self, other: &Placed) -> f64 {
        match (self, other) {
            (Placed::Capsule(a), Placed::Capsule(b)) => a.distance_to(b),
            (Placed::Hull(h), Placed::Capsule(c)) | (Placed::Capsule(c), Placed::Hull(h)) => {
                let capsule = Capsule::new(to_parry(&c.ends[0]), to_parry(&c.ends[1]), c.radius_mm);
                h.distance_to_shape(&ParryPose::IDENTITY, &capsule)
            }
            (Placed::Hull(a), Placed::Hull(b)) => a.distance_to_shape(&b.pose, &b.hull.shape),
        }
    }
}

/// Our pose as parry's.
pub(crate) fn parry_pose(p: &Pose) -> ParryPose {
    let m: &Matrix3<f64> = p.rotation.matrix();
    let col = |j: usize| ParryVector::new(m[(0, j)], m[(1, j)], m[(2, j)]);
    let rotation = Rotation::from_mat3(&parry3d_f64::math::Matrix::from_cols(
        col(0),
        col(1),
        col(2),
    ));
    let t = p.translation.vector;
    ParryPose::from_parts(ParryVector::new(t.x, t.y, t.z), rotation)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn cube_solid(half: f64) -> Solid {
        let mut hull = Vec::new();
        for x in [-half, half] {
            for y in [-half, half] {
                for z in [-half, half] {
                    hull.push(Vector3::new(x, y, z));
                }
            }
        }
        Solid {
            name: "cube".into(),
            frame: 1,
            a_mm: Vector3::new(0.0, 0.0, -half),
            b_mm: Vector3::new(0.0, 0.0, half),
            radius_mm: half * 2f64.sqrt(),
            hull_mm: hull,
        }
    }

    #[test]
    fn a_hull_sits_where_its_frame_puts_it() {
        let hull = Hull::of(&cube_solid(50.0)).unwrap().unwrap();
        assert!((hull.offset_mm - 50.0 * 2f64.sqrt()).abs() < 1e-9);
        // Turned a quarter about z and moved 1 m along x: a ball 200 mm further on is 150 mm
        // from the cube's face.
        let frame = Pose::from_parts(
            nalgebra::Translation3::new(1000.0, 0.0, 0.0),
            nalgebra::UnitQuaternion::from_axis_angle(
                &Vector3::z_axis(),
                0.5 * std::f64::consts::PI,
            )
            .to_rotation_matrix(),
        );
        let placed = hull.at(&frame);
        let ball = parry3d_f64::shape::Ball::new(0.0);
        let at = ParryPose::from_translation(ParryVector::new(1200.0, 0.0, 0.0));
        assert!((placed.distance_to_shape(&at, &ball) - 150.0).abs() < 1e-6);
        let b = placed.aabb(1.0);
        assert!((b.mins.x - 949.0).abs() < 1e-6 && (b.maxs.z - 51.0).abs() < 1e-6);
    }

    #[test]
    fn a_flat_hull_is_a_plate_and_a_line_makes_none() {
        let mut s = cube_solid(50.0);
        s.hull_mm.retain(|p| p.z > 0.0);
        let plate = Hull::of(&s).unwrap().unwrap();
        let ball = parry3d_f64::shape::Ball::new(0.0);
        let above = ParryPose::from_translation(ParryVector::new(0.0, 0.0, 150.0));
        let d = plate.at(&Pose::identity()).distance_to_shape(&above, &ball);
        assert!((d - 100.0).abs() < 1e-6, "{d}");
        s.hull_mm.retain(|p| p.y > 0.0);
        assert_eq!(Hull::of(&s).unwrap_err(), NoHull("cube".into()));
        s.hull_mm.clear();
        assert!(Hull::of(&s).unwrap().is_none());
    }
}
