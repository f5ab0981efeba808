//! The part and the cell as parry triangle meshes with their BVH: what the robot must keep
//! clear of. The one boundary between our nalgebra types and parry's glam ones is here.

use nalgebra::{Point3, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Pose as ParryPose, Vector as ParryVector};
use parry3d_f64::partitioning::BvhNode;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};

use crate::hull::PlacedHull;
use crate::mesh::{Mesh, MeshError};
use crate::proximity::{
    segment_box_gap, segment_near_box, segment_triangle, segment_triangle_bound,
};
pub use crate::world_capsule::WorldCapsule;
use crate::world_capsule::to_parry;

/// What an object is to the planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The part being painted (`--part`).
    Part,
    /// Anything else in the cell: floor, booth walls, the rail, fixtures (`--obstacle`).
    Obstacle,
}

impl Role {
    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Role::Part => "part",
            Role::Obstacle => "obstacle",
        }
    }
}

/// One mesh of the cell.
#[derive(Clone)]
pub struct Object {
    /// Its name (the file's, as the user gave it).
    pub name: String,
    /// Part or obstacle.
    pub role: Role,
    /// Whether it bounds a solid (closed and consistently oriented): then being inside it is a
    /// collision too; otherwise only its surface counts.
    pub closed: bool,
    /// Its triangle count.
    pub triangles: usize,
    shape: TriMesh,
    aabb: Aabb,
}

impl std::fmt::Debug for Object {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Object")
            .field("name", &self.name)
            .field("role", &self.role)
            .field("closed", &self.closed)
            .field("triangles", &self.triangles)
            .finish()
    }
}

impl Object {
    /// A cell object from a checked mesh. A closed mesh is oriented outwards first (its signed
    /// volume decides) so that inside and outside are told apart.
    pub fn new(name: String, role: Role, mesh: Mesh) -> Result<Object, MeshError> {
        let closed = mesh.is_closed();
        let mesh = if closed && mesh.signed_volume6() < 0.0 {
            mesh.flipped()
        } else {
            mesh
        };
        let triangles = mesh.triangles.len();
        let vertices: Vec<ParryVector> = mesh
            .vertices
            .iter()
            .map(|v| ParryVector::new(v[0], v[1], v[2]))
            .collect();
        let flags = if closed {
            TriMeshFlags::ORIENTED
        } else {
            TriMeshFlags::empty()
        };
        let shape = TriMesh::with_flags(vertices, mesh.triangles, flags).map_err(|e| {
            MeshError::Unreadable {
                format: "mesh",
                reason: e.to_string(),
            }
        })?;
        let aabb = shape.local_aabb();
        Ok(Object {
            name,
            role,
            closed,
            triangles,
            shape,
            aabb,
        })
    }

    /// Triangle `i` (below [`Object::triangles`]) in F0, mm.
    pub fn triangle(&self, i: u32) -> [Point3<f64>; 3] {
        let t = self.shape.triangle(i);
        [t.a, t.b, t.c].map(|v| Point3::new(v.x, v.y, v.z))
    }

    /// Whether `capsule`, grown by `extra_mm`, touches this object (its surface, or for a closed
    /// object its inside). The BVH skips every box the grown capsule cannot reach; the
    /// triangles left are tested exactly.
    pub fn touches(&self, capsule: &WorldCapsule, extra_mm: f64) -> bool {
        if !self.aabb.intersects(&capsule.aabb(extra_mm)) {
            return false;
        }
        let hit = self.any_triangle_near(capsule, extra_mm, |_| true, |_| true);
        // Clear of the surface: entirely inside or entirely outside; one point tells.
        hit || (self.closed && self.contains(&capsule.ends[0]))
    }

    /// Whether some triangle within `extra_mm` of `capsule`, in BVH boxes that `in_reach`
    /// accepts, passes `exact` (given its index). The BVH skips every box the grown capsule
    /// cannot reach; the triangles left are measured against the segment exactly first.
    fn any_triangle_near(
        &self,
        capsule: &WorldCapsule,
        extra_mm: f64,
        in_reach: impl Fn(&Aabb) -> bool,
        mut exact: impl FnMut(u32) -> bool,
    ) -> bool {
        let (seg, r) = (&capsule.ends, capsule.radius_mm + extra_mm);
        let near = |n: &BvhNode| {
            let (lo, hi) = node_box(n);
            in_reach(&n.aabb())
                && segment_near_box(seg, &lo, &hi, r)
                && segment_box_gap(seg, &lo, &hi) <= r
        };
        self.shape.bvh().leaves(near).any(|i| {
            let t = self.triangle(i);
            segment_triangle_bound(seg, &t) <= r && segment_triangle(seg, &t) <= r && exact(i)
        })
    }

    /// [`Object::touches`] for a placed hull: the BVH's boxes and the triangles are first
    /// tested against the hull's capsule (which holds it) and box, and the triangles left
    /// measured exactly (GJK).
    pub(crate) fn touches_hull(&self, hull: &PlacedHull, extra_mm: f64) -> bool {
        let reach = hull.aabb(extra_mm);
        if !self.aabb.intersects(&reach) {
            return false;
        }
        let gjk =
            |i| hull.distance_to_shape(&ParryPose::IDENTITY, &self.shape.triangle(i)) <= extra_mm;
        let hit = self.any_triangle_near(hull.capsule, extra_mm, |b| b.intersects(&reach), gjk);
        hit || (self.closed && self.contains(&hull.a_point()))
    }

    /// [`Object::distance_below`] for a placed hull: the capsule's distances bound the hull's
    /// from below, and only triangles they cannot rule out are measured by GJK.
    pub(crate) fn hull_distance_below(&self, hull: &PlacedHull, cap_mm: f64) -> Option<f64> {
        if self.closed && self.contains(&hull.a_point()) {
            return Some(0.0);
        }
        let own = hull.aabb(0.0);
        let (seg, r) = (&hull.capsule.ends, hull.capsule.radius_mm);
        let best = self.shape.bvh().find_best(
            cap_mm,
            |n: &BvhNode, _| {
                let (lo, hi) = node_box(n);
                box_gap(&n.aabb(), &own).max(segment_box_gap(seg, &lo, &hi) - r)
            },
            |i, best| {
                let t = self.triangle(i);
                (segment_triangle_bound(seg, &t) - r < best && segment_triangle(seg, &t) - r < best)
                    .then(|| hull.distance_to_shape(&ParryPose::IDENTITY, &self.shape.triangle(i)))
            },
        );
        best.map(|(_, d)| d)
    }

    fn contains(&self, p: &Point3<f64>) -> bool {
        let (lo, hi) = (self.aabb.mins, self.aabb.maxs);
        let inside_box = (p.x >= lo.x && p.x <= hi.x)
            && (p.y >= lo.y && p.y <= hi.y)
            && (p.z >= lo.z && p.z <= hi.z);
        inside_box && self.shape.contains_point(&ParryPose::IDENTITY, to_parry(p))
    }

    /// Distance from `capsule` to this object's surface, mm (0 inside a closed object): a
    /// best-first search of the BVH.
    pub fn distance_to(&self, capsule: &WorldCapsule) -> f64 {
        self.distance_below(capsule, f64::INFINITY)
            .unwrap_or(f64::INFINITY)
    }

    /// [`Object::distance_to`] when it is below `cap_mm`, else `None`: boxes no nearer than the
    /// cap are not searched.
    pub fn distance_below(&self, capsule: &WorldCapsule, cap_mm: f64) -> Option<f64> {
        if self.closed && self.contains(&capsule.ends[0]) {
            return Some(0.0);
        }
        let seg = &capsule.ends;
        let r = capsule.radius_mm;
        let best = self.shape.bvh().find_best(
            cap_mm + r,
            |n: &BvhNode, _| {
                let (lo, hi) = node_box(n);
                segment_box_gap(seg, &lo, &hi)
            },
            |i, best| {
                let t = self.triangle(i);
                (segment_triangle_bound(seg, &t) < best).then(|| segment_triangle(seg, &t))
            },
        );
        best.map(|(_, d)| (d - r).max(0.0))
    }

    /// The object's bounding box in F0, mm: `[min, max]`.
    pub fn bounds_mm(&self) -> [[f64; 3]; 2] {
        let (a, b) = (self.aabb.mins, self.aabb.maxs);
        [[a.x, a.y, a.z], [b.x, b.y, b.z]]
    }
}

/// The distance between two boxes (0 when they overlap).
fn box_gap(a: &Aabb, b: &Aabb) -> f64 {
    let gap = (b.mins - a.maxs)
        .max(a.mins - b.maxs)
        .max(ParryVector::ZERO);
    gap.length()
}

fn node_box(n: &BvhNode) -> (Vector3<f64>, Vector3<f64>) {
    let b = n.aabb();
    (
        Vector3::new(b.mins.x, b.mins.y, b.mins.z),
        Vector3::new(b.maxs.x, b.maxs.y, b.maxs.z),
    )
}

/// The cell's objects.
#[derive(Debug, Default)]
pub struct Scene {
    /// Parts and obstacles, in the order given.
    pub objects: Vec<Object>,
}

/// A capsule from its ends and radius, for the tests.
#[cfg(test)]
pub(crate) fn capsule(a: [f64; 3], b: [f64; 3], r: f64) -> WorldCapsule {
    WorldCapsule {
        ends: [Point3::from(a), Point3::from(b)],
        radius_mm: r,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closed_box_holds_what_is_inside_an_open_one_does_not() {
        let m = Mesh::cuboid([0.0; 3], [1000.0; 3]);
        let closed = Object::new("box".into(), Role::Part, m.clone()).unwrap();
        assert!(closed.closed);
        let inside = capsule([400.0; 3], [600.0; 3], 10.0);
        assert!(closed.touches(&inside, 0.0));
        assert_eq!(closed.distance_to(&inside), 0.0);
        // An inward-facing copy is turned round.
        let flipped = Object::new("box".into(), Role::Part, m.clone().flipped()).unwrap();
        assert!(flipped.touches(&inside, 0.0));
        let mut open = m;
        open.triangles.truncate(10);
        let open = Object::new("shell".into(), Role::Part, open).unwrap();
        assert!(!open.closed && !open.touches(&inside, 0.0));
        let outside = capsule([1100.0, 500.0, 500.0], [1300.0, 500.0, 500.0], 50.0);
        assert!(!closed.touches(&outside, 0.0));
        assert!(!closed.touches(&outside, 49.0));
        assert!(closed.touches(&outside, 51.0));
        let d = closed.distance_to(&outside);
        assert!((d - 50.0).abs() < 1e-6, "{d}");
    }

    #[test]
    fn segment_distance_cases() {
        let c = |a, b| capsule(a, b, 0.0);
        let x = c([0.0, 0.0, 0.0], [10.0, 0.0, 0.0]);
        assert!((x.distance_to(&c([5.0, 3.0, -1.0], [5.0, 3.0, 1.0])) - 3.0).abs() < 1e-12);
        assert!((x.distance_to(&c([12.0, 0.0, 0.0], [20.0, 0.0, 0.0])) - 2.0).abs() < 1e-12);
        assert!((x.distance_to(&c([3.0, 4.0, 0.0], [3.0, 4.0, 0.0])) - 4.0).abs() < 1e-12);
        assert!((x.distance_to(&c([0.0, 1.0, 0.0], [10.0, 1.0, 0.0])) - 1.0).abs() < 1e-12);
    }
}
