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
use parry3d_f64::query::details::distance_support_map_support_map;
use parry3d_f64::shape::{Capsule, SupportMap};

use crate::world_capsule::{WorldCapsule, to_parry};

/// One solid's hull, in the frame it moves with: its corners and which share an edge, so that
/// the support function (the corner farthest along a direction, which GJK asks for at every
/// iteration) climbs from corner to corner instead of scanning them all; on a convex hull's
/// edge graph a corner no neighbour beats is the farthest.
#[derive(Debug, Clone)]
pub(crate) struct Hull {
    corners: Vec<ParryVector>,
    neighbours: Vec<Vec<u32>>,
    /// Per cell of directions ([`start_cell`]), the corner farthest along its middle: where a
    /// climb starts.
    starts: Vec<u32>,
    /// How far its points lie from the capsule's segment at most, mm.
    pub(crate) offset_mm: f64,
}

/// The cell of a direction among the 26 of a cube's faces, edges and corners (0..27, 13 the
/// centre, never returned for a non-zero direction): each component that is at least
/// sin(22.5 degrees) of its length counts by its sign.
fn start_cell(dir: ParryVector) -> usize {
    let t = 0.382_683_432_365_09 * dir.length();
    let sign = |c: f64| {
        if c > t {
            2
        } else if c < -t {
            0
        } else {
            1
        }
    };
    9 * sign(dir.x) + 3 * sign(dir.y) + sign(dir.z)
}

/// The direction at the middle of cell `k` of [`start_cell`].
fn cell_direction(k: usize) -> ParryVector {
    let c = |v: usize| v as f64 - 1.0;
    ParryVector::new(c(k / 9), c(k / 3 % 3), c(k % 3))
}

impl SupportMap for Hull {
    fn local_support_point(&self, dir: ParryVector) -> ParryVector {
        self.corners[self.climb(self.starts[start_cell(dir)], dir) as usize]
    }
}

/// A hull for one GJK run: each climb starts from the corner the last one found (GJK's
/// directions turn little from one iteration to the next), so most climbs take a step or two.
struct Climber<'a> {
    hull: &'a Hull,
    last: std::cell::Cell<Option<u32>>,
}

impl<'a> Climber<'a> {
    fn new(hull: &'a Hull) -> Self {
        Climber {
            hull,
            last: std::cell::Cell::new(None),
        }
    }
}

impl SupportMap for Climber<'_> {
    fn local_support_point(&self, dir: ParryVector) -> ParryVector {
        let start = self
            .last
            .get()
            .unwrap_or_else(|| self.hull.starts[start_cell(dir)]);
        let at = self.hull.climb(start, dir);
        self.last.set(Some(at));
        self.hull.corners[at as usize]
    }
}

impl Hull {
    /// The corner farthest along `dir`: from corner `start` to the best neighbour while one
    /// is farther.
    fn climb(&self, start: u32, dir: ParryVector) -> u32 {
        let mut at = start;
        let mut best = self.corners[at as usize].dot(dir);
        loop {
            let next = self.neighbours[at as usize]
                .iter()
                .map(|&n| (n, self.corners[n as usize].dot(dir)))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            match next {
                Some((n, v)) if v > best => (at, best) = (n, v),
                _ => return at,
            }
        }
    }

    /// The hull of `points` (mm), or `None` when they make none.
    fn from_points(points: &[nalgebra::Vector3<f64>], offset_mm: f64) -> Option<Hull> {
        let points: Vec<ParryVector> = points.iter().map(|p| to_parry(&Point3::from(*p))).collect();
        let (corners, faces) = parry3d_f64::transformation::try_convex_hull(&points).ok()?;
        if corners.len() < 3 || faces.is_empty() {
            return None;
        }
        let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); corners.len()];
        for f in &faces {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                for (x, y) in [(a, b), (b, a)] {
                    if !neighbours[x as usize].contains(&y) {
                        neighbours[x as usize].push(y);
                    }
                }
            }
        }
        let mut hull = Hull {
            corners,
            neighbours,
            starts: Vec::new(),
            offset_mm,
        };
        // Each cell's start found by a full scan once.
        hull.starts = (0..27)
            .map(|k| {
                let d = cell_direction(k);
                (0..hull.corners.len() as u32)
                    .max_by(|&a, &b| {
                        let along = |i: u32| hull.corners[i as usize].dot(d);
                        along(a).total_cmp(&along(b))
                    })
                    .unwrap_or(0)
            })
            .collect();
        Some(hull)
    }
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
        let hull = Hull::from_points(&solid.hull_mm, solid.hull_offset_mm())
            .ok_or_else(|| NoHull(solid.name.clone()))?;
        Ok(Some(hull))
    }

    /// This hull placed at `frame` (its solid's frame in F0), inside `capsule` there.
    pub(crate) fn at<'a>(&'a self, frame: &Pose, capsule: &'a WorldCapsule) -> PlacedHull<'a> {
        PlacedHull {
            hull: self,
            pose: parry_pose(frame),
            capsule,
        }
    }
}

/// The convex hull of a set of points in one frame (mm), for what is measured once, outside the
/// sweep: the importer's corners and self pairs.
pub struct ConvexHull(Hull);

impl ConvexHull {
    /// The hull of `points`, or `None` when they make none (fewer than three, or all on one
    /// line).
    pub fn new(points: &[nalgebra::Vector3<f64>]) -> Option<ConvexHull> {
        Hull::from_points(points, 0.0).map(ConvexHull)
    }

    /// Its corners, mm.
    pub fn corners(&self) -> Vec<nalgebra::Vector3<f64>> {
        let c = &self.0.corners;
        c.iter()
            .map(|v| nalgebra::Vector3::new(v.x, v.y, v.z))
            .collect()
    }

    /// The distance to `other` (0 when they overlap), mm.
    pub fn distance_mm(&self, other: &ConvexHull) -> f64 {
        let (a, b) = (Climber::new(&self.0), Climber::new(&other.0));
        distance_support_map_support_map(&ParryPose::IDENTITY, &a, &b).max(0.0)
    }
}

/// A hull at a pose in F0, with the capsule that holds it there (whose cheaper distances
/// bound the hull's from below).
pub(crate) struct PlacedHull<'a> {
    hull: &'a Hull,
    pose: ParryPose,
    pub(crate) capsule: &'a WorldCapsule,
}

impl PlacedHull<'_> {
    /// Its bounding box in F0, grown by `extra_mm`: its farthest corners along the axes.
    pub(crate) fn aabb(&self, extra_mm: f64) -> Aabb {
        let far = |d: ParryVector| {
            let local = self.pose.rotation.inverse() * d;
            (self.pose * self.hull.local_support_point(local)).dot(d)
        };
        let g = extra_mm;
        let mins = ParryVector::new(
            -far(-ParryVector::X),
            -far(-ParryVector::Y),
            -far(-ParryVector::Z),
        );
        let maxs = ParryVector::new(
            far(ParryVector::X),
            far(ParryVector::Y),
            far(ParryVector::Z),
        );
        Aabb::new(mins - ParryVector::splat(g), maxs + ParryVector::splat(g))
    }

    /// Distance to a support-mapped shape at a pose in F0, mm (0 when they overlap).
    pub(crate) fn distance_to_shape<S: SupportMap>(&self, pose: &ParryPose, shape: &S) -> f64 {
        let pos12 = self.pose.inv_mul(pose);
        distance_support_map_support_map(&pos12, &Climber::new(self.hull), shape).max(0.0)
    }

    /// One of its points in F0 (for the inside test of a closed object).
    pub(crate) fn a_point(&self) -> Point3<f64> {
        let v = self.pose * self.hull.corners[0];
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
            (Placed::Hull(a), Placed::Hull(b)) => {
                a.distance_to_shape(&b.pose, &Climber::new(b.hull))
            }
        }
    }

    /// The capsule that holds it.
    fn capsule(&self) -> &WorldCapsule {
        match self {
            Placed::Capsule(c) => c,
            Placed::Hull(h) => h.capsule,
        }
    }

    /// Whether two placed solids come within `gap_mm` of each other: their capsules first
    /// (never nearer than what they hold), then the solids.
    pub(crate) fn within(&self, other: &Placed, gap_mm: f64) -> bool {
        self.capsule().distance_to(other.capsule()) <= gap_mm && self.distance_to(other) <= gap_mm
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
            side: Vec::new(),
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
        let capsule = WorldCapsule {
            ends: [
                Point3::new(1000.0, 0.0, -50.0),
                Point3::new(1000.0, 0.0, 50.0),
            ],
            radius_mm: 50.0 * 2f64.sqrt(),
        };
        let placed = hull.at(&frame, &capsule);
        let ball = parry3d_f64::shape::Ball::new(0.0);
        let at = ParryPose::from_translation(ParryVector::new(1200.0, 0.0, 0.0));
        assert!((placed.distance_to_shape(&at, &ball) - 150.0).abs() < 1e-6);
        let b = placed.aabb(1.0);
        assert!((b.mins.x - 949.0).abs() < 1e-6 && (b.maxs.z - 51.0).abs() < 1e-6);
    }

    #[test]
    fn the_climb_finds_the_farthest_corner() {
        let mut rng = basepos_kinematics::sample::SplitMix64(5);
        let mut r = || 2.0 * rng.next_f64() - 1.0;
        let points: Vec<nalgebra::Vector3<f64>> = (0..2000)
            .map(|_| nalgebra::Vector3::new(300.0 * r(), 100.0 * r(), 50.0 * r()))
            .collect();
        let hull = Hull::from_points(&points, 0.0).unwrap();
        assert!(hull.corners.len() > 50, "{}", hull.corners.len());
        for _ in 0..2000 {
            let d = ParryVector::new(r(), r(), r());
            let climbed = hull.local_support_point(d).dot(d);
            let scanned = points
                .iter()
                .map(|p| to_parry(&Point3::from(*p)).dot(d))
                .fold(f64::MIN, f64::max);
            assert!((climbed - scanned).abs() < 1e-9, "{climbed} {scanned}");
        }
    }

    #[test]
    fn two_cubes_are_their_gap_apart() {
        let cube = |x: f64| {
            cube_solid(50.0)
                .hull_mm
                .iter()
                .map(|p| p + nalgebra::Vector3::new(x, 0.0, 0.0))
                .collect::<Vec<_>>()
        };
        let hull = |x: f64| ConvexHull::new(&cube(x)).unwrap();
        let d = hull(0.0).distance_mm(&hull(130.0));
        assert!((d - 30.0).abs() < 1e-6, "{d}");
        assert_eq!(hull(0.0).distance_mm(&hull(60.0)), 0.0);
        assert_eq!(hull(0.0).corners().len(), 8);
    }

    #[test]
    fn a_flat_hull_is_a_plate_and_a_line_makes_none() {
        let mut s = cube_solid(50.0);
        s.hull_mm.retain(|p| p.z > 0.0);
        let plate = Hull::of(&s).unwrap().unwrap();
        let ball = parry3d_f64::shape::Ball::new(0.0);
        let above = ParryPose::from_translation(ParryVector::new(0.0, 0.0, 150.0));
        let capsule = WorldCapsule {
            ends: [Point3::new(0.0, 0.0, -50.0), Point3::new(0.0, 0.0, 50.0)],
            radius_mm: 50.0 * 2f64.sqrt(),
        };
        let d = plate
            .at(&Pose::identity(), &capsule)
            .distance_to_shape(&above, &ball);
        assert!((d - 100.0).abs() < 1e-6, "{d}");
        s.hull_mm.retain(|p| p.y > 0.0);
        assert_eq!(Hull::of(&s).unwrap_err(), NoHull("cube".into()));
        s.hull_mm.clear();
        assert!(Hull::of(&s).unwrap().is_none());
    }
}
