//! The robot's collision solids from a URDF's `<collision>` geometry (docs/urdf.md): for each
//! link that rides on the arm, the smallest capsule along its vertices' principal axis that holds
//! every vertex of its meshes (and every corner of its boxes, cylinders and spheres). A capsule
//! holds the convex hull of what it holds, so the swept clearance check of docs/collision.md
//! stays conservative with these solids as with hand-made ones.

use std::path::{Path, PathBuf};

use basepos_collision::{ConvexHull, MeshFormat, MeshUnits, read_mesh};
use basepos_kinematics::after_side;
use basepos_kinematics::pose::{Pose, rotation_from_ypr};
use basepos_kinematics::{FRAME_NAMES, Joints, MAX_HULL_POINTS, Model, SideJoint, SixthRow};
use nalgebra::{Point3, SymmetricEigen, Translation3, Vector3};

use crate::ImportError;
use crate::chain::ArmChain;
use crate::dh::DhArm;
use crate::side_branch::side_branch;
use crate::tree::Tree;
use crate::xml::{self, Geometry};

/// Where `package://NAME/...` meshes are looked for besides the URDF's folder and its parents.
#[derive(Debug, Clone, Default)]
pub struct MeshSearch {
    /// The folder of the URDF file.
    pub urdf_dir: PathBuf,
    /// `--urdf-packages` folders.
    pub packages: Vec<PathBuf>,
    /// Hulls (the default) or capsules (`--robot-capsules`).
    pub shape: SolidShape,
}

/// What a link's collision geometry becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolidShape {
    /// Its convex hull, with the fitted capsule bounding it (the default).
    #[default]
    Hull,
    /// The fitted capsule alone: faster, fatter.
    Capsule,
}

/// One fitted capsule: the link's name, the frame it rides in (a [`FRAME_NAMES`] entry) and its
/// segment and radius in that frame, mm.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkCapsule {
    /// The URDF link.
    pub name: String,
    /// Its chain frame's name.
    pub frame: &'static str,
    /// The side joints from that frame to the link's own (none for a link on the chain).
    pub side: Vec<SideJoint>,
    /// Segment end, mm.
    pub a_mm: Point3<f64>,
    /// Segment end, mm.
    pub b_mm: Point3<f64>,
    /// Radius, mm.
    pub radius_mm: f64,
    /// The corners of the convex hull of the link's geometry, mm (empty: the capsule alone,
    /// for geometry that spans no volume or when capsules were asked for).
    pub hull_mm: Vec<Vector3<f64>>,
}

impl MeshSearch {
    /// The file a URDF mesh name refers to: `package://NAME/rest` in a folder NAME beside or
    /// above the URDF or under a packages folder, `file://` absolute, else relative to the URDF.
    fn resolve(&self, name: &str) -> Result<PathBuf, String> {
        if let Some(rest) = name.strip_prefix("package://") {
            let (package, inner) = rest
                .split_once('/')
                .ok_or(format!("{name}: no file after the package"))?;
            let leaves = Path::new(inner).components().any(|c| {
                !matches!(
                    c,
                    std::path::Component::Normal(_) | std::path::Component::CurDir
                )
            });
            if leaves || package.is_empty() || package == ".." || package == "." {
                return Err(format!(
                    "{name}: leaves its package (a `..` or an absolute path); a package:// name stays inside its package"
                ));
            }
            let mut tried = Vec::new();
            let roots = self
                .urdf_dir
                .ancestors()
                .map(Path::to_path_buf)
                .chain(self.packages.iter().cloned());
            for root in roots {
                for dir in [root.join(package), root.clone()] {
                    if dir.file_name().is_some_and(|n| n == package) && dir.join(inner).exists() {
                        return Ok(dir.join(inner));
                    }
                    tried.push(dir);
                }
            }
            return Err(format!(
                "{name}: no folder {package} holding {inner} beside or above the URDF; give its \
                 parent folder with --urdf-packages DIR, or plan without the meshes with \
                 --no-robot-meshes"
            ));
        }
        let path = name
            .strip_prefix("file://")
            .map_or_else(|| self.urdf_dir.join(name), PathBuf::from);
        // Anything there is read (and a FIFO or a folder refused as what it is).
        if path.exists() {
            Ok(path)
        } else {
            Err(format!(
                "{name}: {} does not exist (or --no-robot-meshes)",
                path.display()
            ))
        }
    }
}

/// The points (mm, in the link's frame) whose hull holds one `<collision>` element.
fn element_points(c: &xml::Collision, search: &MeshSearch) -> Result<Vec<Point3<f64>>, String> {
    let [x, y, z] = c.origin.xyz.map(|m| m * 1000.0);
    let [roll, pitch, yaw] = c.origin.rpy;
    let origin = Pose::from_parts(
        Translation3::new(x, y, z),
        rotation_from_ypr(yaw, pitch, roll),
    );
    let corners = |h: [f64; 3]| -> Vec<Point3<f64>> {
        (0..8)
            .map(|k| {
                Point3::new(
                    if k & 1 == 0 { -h[0] } else { h[0] },
                    if k & 2 == 0 { -h[1] } else { h[1] },
                    if k & 4 == 0 { -h[2] } else { h[2] },
                )
            })
            .collect()
    };
    let local: Vec<Point3<f64>> = match &c.geometry {
        Geometry::Box { size } => corners(size.map(|m| m * 500.0)),
        Geometry::Sphere { radius } => corners([radius * 1000.0; 3]),
        Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length } => {
            // Squares about the circles hold them; a capsule's caps add its radius.
            let r = radius * 1000.0;
            let cap = if matches!(c.geometry, Geometry::Capsule { .. }) {
                r
            } else {
                0.0
            };
            corners([r, r, length * 500.0 + cap])
        }
        Geometry::Mesh { filename, scale } => {
            let lower = filename.to_ascii_lowercase();
            let format = if lower.ends_with(".stl") {
                MeshFormat::Stl
            } else if lower.ends_with(".obj") {
                MeshFormat::Obj
            } else {
                return Err(format!(
                    "{filename}: only STL and OBJ meshes are read (export COLLADA .dae as STL)"
                ));
            };
            let path = search.resolve(filename)?;
            let bytes = basepos_outfile::input::read_bounded(
                &path,
                basepos_collision::MAX_MESH_FILE_BYTES,
                "mesh file",
            )
            .map_err(|e| e.to_string())?;
            // A URDF's meshes are in metres after `scale`: a scale of 0.001 or less marks a
            // file in millimetres (CAD exports), which the mesh reader's size checks then see.
            let scale = scale.unwrap_or([1.0; 3]);
            let in_mm = scale.iter().all(|k| k.abs() <= 0.0011);
            let units = if in_mm {
                MeshUnits::Millimetres
            } else {
                MeshUnits::Metres
            };
            let mesh =
                read_mesh(&bytes, format, units).map_err(|e| format!("{}: {e}", path.display()))?;
            let s = scale.map(|k| if in_mm { k * 1000.0 } else { k });
            mesh.vertices
                .iter()
                .map(|v| Point3::new(v[0] * s[0], v[1] * s[1], v[2] * s[2]))
                .collect()
        }
    };
    Ok(local.into_iter().map(|p| origin * p).collect())
}

/// The smallest capsule along the points' principal axis that holds them all.
fn fit_capsule(points: &[Point3<f64>]) -> (Point3<f64>, Point3<f64>, f64) {
    let n = points.len() as f64;
    let centre = Point3::from(points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n);
    let cov = points.iter().fold(nalgebra::Matrix3::zeros(), |m, p| {
        let d = p - centre;
        m + d * d.transpose()
    });
    let eig = SymmetricEigen::new(cov);
    let axis = eig
        .eigenvectors
        .column(eig.eigenvalues.imax())
        .into_owned()
        .normalize();
    let along: Vec<(f64, f64)> = points
        .iter()
        .map(|p| {
            let d = p - centre;
            let t = d.dot(&axis);
            (t, (d - axis * t).norm())
        })
        .collect();
    let r = along.iter().fold(0.0_f64, |m, &(_, perp)| m.max(perp));
    // Each point needs a segment end within sqrt(r^2 - perp^2) of its own position along the axis.
    let reach = |perp: f64| (r * r - perp * perp).max(0.0).sqrt();
    let t0 = along
        .iter()
        .map(|&(t, p)| t + reach(p))
        .fold(f64::INFINITY, f64::min);
    let t1 = along
        .iter()
        .map(|&(t, p)| t - reach(p))
        .fold(f64::NEG_INFINITY, f64::max);
    if t0 <= t1 {
        return (centre + axis * t0, centre + axis * t1, r);
    }
    // Shorter than its width: a ball about the middle.
    let mid = centre + axis * (0.5 * (t0 + t1));
    let r = points.iter().fold(0.0_f64, |m, p| m.max((p - mid).norm()));
    (mid, mid, r)
}

/// The frame (a [`FRAME_NAMES`] index) that link `link` rides in: the frame after the row of
/// the nearest moving chain joint above it through fixed joints, "base" for the base link and
/// what is fixed to it; `None` for a link on a side branch of its own moving joint, or above the
/// base link.
fn frame_of(tree: &Tree, chain: &ArmChain, sixth: SixthRow, link: usize) -> Option<usize> {
    let moving = chain.moving(tree);
    // Coupled: 1, 2, 3, 4, 5, 5b, 6 -> frames 1..7; spherical: 1..5, 6 -> frames 1..5, 7.
    let frames: &[usize] = if sixth == SixthRow::Axis6 {
        &[1, 2, 3, 4, 5, 7]
    } else {
        &[1, 2, 3, 4, 5, 6, 7]
    };
    let mut at = link;
    loop {
        if at == chain.base_link {
            return Some(0);
        }
        let j = tree.parent_joint[at]?;
        if tree.joints[j].kind.moves() {
            return moving.iter().position(|&m| m == j).map(|k| frames[k]);
        }
        at = tree.joints[j].parent;
    }
}

/// Link `link`'s frame in the base link's frame at the zero configuration (mm).
fn link_at_zero(tree: &Tree, chain: &ArmChain, link: usize) -> Option<Pose> {
    let values = chain.joint_values(tree, &[0.0; 6]);
    let path = tree.path_to(link).ok()?;
    let start = path
        .iter()
        .position(|&j| tree.joints[j].parent == chain.base_link);
    let from = if link == chain.base_link {
        path.len()
    } else {
        start?
    };
    Some(path[from..].iter().fold(Pose::identity(), |t, &j| {
        t * tree.joints[j].transform(values[j])
    }))
}

/// Where link `i` rides: its chain frame (a [`FRAME_NAMES`] index), the side joints from that
/// frame to it (none on the chain), and the link's frame in the last of them; or why it rides
/// nowhere (a side branch of a joint of its own, or above the base link).
fn placement(
    tree: &Tree,
    chain: &ArmChain,
    arm: &DhArm,
    rest: &[Pose],
    i: usize,
) -> Result<(usize, Vec<SideJoint>, Pose), String> {
    let frame_of = |l| frame_of(tree, chain, arm.sixth, l);
    // The link's (or the attach link's) frame in the robot's chain frame.
    let in_frame = |l, frame: usize| {
        link_at_zero(tree, chain, l)
            .map(|at_zero| rest[frame].inverse() * arm.base_in_link.inverse() * at_zero)
            .ok_or("it hangs above the arm's base link")
    };
    if let Some(frame) = frame_of(i) {
        return Ok((frame, Vec::new(), in_frame(i, frame)?));
    }
    let branch = side_branch(tree, chain, arm, i, |l| frame_of(l).is_some())?;
    let frame = frame_of(branch.attach).ok_or("it hangs above the arm's base link")?;
    let mut joints = branch.joints;
    if let Some(first) = joints.first_mut() {
        first.origin = in_frame(branch.attach, frame)? * first.origin;
    }
    Ok((frame, joints, branch.link_in_last))
}

/// The fitted capsule of every link on the arm that has collision geometry, in the frames of
/// `model` (the robot file the import writes), links on side branches with the side joints
/// that turn them; and the links left out, each with why.
pub fn link_capsules(
    robot: &xml::Robot,
    tree: &Tree,
    chain: &ArmChain,
    arm: &DhArm,
    model: &Model,
    search: &MeshSearch,
) -> Result<(Vec<LinkCapsule>, Vec<String>), ImportError> {
    let rest = model.frames(&Joints::zeros());
    let (mut out, mut skipped) = (Vec::new(), Vec::new());
    for (i, link) in robot.links.iter().enumerate() {
        if link.collision.is_empty() {
            continue;
        }
        let (frame, side, to_frame) = match placement(tree, chain, arm, &rest, i) {
            Ok(p) => p,
            Err(why) => {
                skipped.push(format!("{}: {why}", link.name));
                continue;
            }
        };
        let mut points = Vec::new();
        for c in &link.collision {
            let local = element_points(c, search)
                .map_err(|e| ImportError::Missing(format!("link {}: {e}", link.name)))?;
            points.extend(local.into_iter().map(|p| to_frame * p));
        }
        if points.is_empty()
            || points
                .iter()
                .any(|p| !p.coords.iter().all(|v| v.is_finite() && v.abs() < 1e6))
        {
            return Err(ImportError::Tree(format!(
                "link {}: its collision geometry is empty or not finite (or beyond 1 km)",
                link.name
            )));
        }
        let (a_mm, b_mm, radius_mm) = fit_capsule(&points);
        let hull_mm = match search.shape {
            SolidShape::Hull => link_hull(&link.name, &points, &mut skipped)?,
            SolidShape::Capsule => Vec::new(),
        };
        out.push(LinkCapsule {
            name: link.name.clone(),
            frame: FRAME_NAMES[frame],
            side,
            a_mm,
            b_mm,
            radius_mm,
            hull_mm,
        });
    }
    Ok((out, skipped))
}

/// The most vertices a link's meshes may have for a hull to be fitted to them (the links of
/// the bundled URDFs have at most 12,500; the hull of 100,000 takes about a second).
pub const MAX_HULL_VERTICES: usize = 100_000;

/// The hull corners of a link's `points`, or none (the capsule alone) when the hull has more
/// corners than a robot file holds, said in `notes`. Too many vertices are refused before the
/// hull is fitted, naming the link and the way out.
fn link_hull(
    link: &str,
    points: &[Point3<f64>],
    notes: &mut Vec<String>,
) -> Result<Vec<Vector3<f64>>, ImportError> {
    if points.len() > MAX_HULL_VERTICES {
        return Err(ImportError::Tree(format!(
            "link {link}: its collision meshes hold {} vertices, more than the {MAX_HULL_VERTICES} a hull is fitted to (docs/limits.md): decimate them, or import with --robot-capsules",
            points.len()
        )));
    }
    let coords: Vec<Vector3<f64>> = points.iter().map(|p| p.coords).collect();
    let corners = ConvexHull::new(&coords).map_or_else(Vec::new, |h| h.corners());
    if corners.len() > MAX_HULL_POINTS {
        notes.push(format!(
            "{link}: its hull has {} corners, more than the {MAX_HULL_POINTS} a robot file holds, so the capsule alone",
            corners.len()
        ));
        return Ok(Vec::new());
    }
    Ok(corners)
}

/// The self-collision pairs: solids in frames neither the same nor next to each other along
/// the chain, that keep apart at the zero configuration (links that touch at rest are neighbours
/// in all but the chain's order, like a wrist's housings). Two hulls keep apart by their own
/// distance, else by their capsules'.
pub fn self_pairs(capsules: &[LinkCapsule], model: &Model) -> Vec<[String; 2]> {
    let zeros = Joints::zeros();
    let rest = model.frames(&zeros);
    let index = |c: &LinkCapsule| FRAME_NAMES.iter().position(|f| *f == c.frame).unwrap_or(0);
    let at_rest = |c: &LinkCapsule| after_side(&rest[index(c)], &c.side, &zeros);
    let world = |c: &LinkCapsule| [at_rest(c) * c.a_mm, at_rest(c) * c.b_mm];
    let corners = |c: &LinkCapsule| -> Vec<Vector3<f64>> {
        let f = at_rest(c);
        c.hull_mm
            .iter()
            .map(|p| (f * Point3::from(*p)).coords)
            .collect()
    };
    let hulls: Vec<Option<ConvexHull>> = capsules
        .iter()
        .map(|c| ConvexHull::new(&corners(c)))
        .collect();
    let mut pairs = Vec::new();
    for (i, a) in capsules.iter().enumerate() {
        for (j, b) in capsules.iter().enumerate().skip(i + 1) {
            if index(a).abs_diff(index(b)) < 2 {
                continue;
            }
            let gap = match (&hulls[i], &hulls[j]) {
                (Some(x), Some(y)) => x.distance_mm(y),
                _ => {
                    basepos_collision::proximity::segment_segment(&world(a), &world(b))
                        - a.radius_mm
                        - b.radius_mm
                }
            };
            if gap > 0.0 {
                pairs.push([a.name.clone(), b.name.clone()]);
            }
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a sphere of radius 100 mm (a golden-angle spiral): every one a hull corner.
    fn sphere(n: usize) -> Vec<Point3<f64>> {
        (0..n)
            .map(|k| {
                let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let a = k as f64 * 2.399_963_229_728_653;
                Point3::new(100.0 * r * a.cos(), 100.0 * r * a.sin(), 100.0 * z)
            })
            .collect()
    }

    #[test]
    fn a_link_too_fine_for_a_hull_is_refused_or_kept_as_its_capsule() {
        let mut notes = Vec::new();
        let e = link_hull("link_3", &sphere(MAX_HULL_VERTICES + 1), &mut notes).unwrap_err();
        assert!(
            e.to_string()
                .contains("link link_3: its collision meshes hold 100001 vertices"),
            "{e}"
        );
        assert!(e.to_string().contains("--robot-capsules"), "{e}");
        let hull = link_hull("link_3", &sphere(5000), &mut notes).unwrap();
        assert!(
            hull.is_empty(),
            "more corners than a robot file holds: the capsule alone"
        );
        assert!(
            notes[0].starts_with("link_3: its hull has 5000 corners"),
            "{notes:?}"
        );
        assert_eq!(link_hull("l", &sphere(200), &mut notes).unwrap().len(), 200);
    }

    #[test]
    fn a_fitted_capsule_holds_every_point_and_is_tight_on_a_rod() {
        let mut points = Vec::new();
        for k in 0..=20 {
            for a in 0..8 {
                let t = f64::from(a) * std::f64::consts::FRAC_PI_4;
                points.push(Point3::new(
                    10.0 * t.cos(),
                    10.0 * t.sin(),
                    5.0 * f64::from(k),
                ));
            }
        }
        let (a, b, r) = fit_capsule(&points);
        assert!((r - 10.0).abs() < 1e-9, "{r}");
        assert!(((b - a).norm() - 100.0).abs() < 1e-6, "{a} {b}");
        let inside = |p: &Point3<f64>| {
            let d = b - a;
            let t = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
            (p - (a + d * t)).norm() <= r + 1e-9
        };
        assert!(points.iter().all(inside));
        // A lumpy cloud, and three points: each held.
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let cloud: Vec<Point3<f64>> = (0..500)
            .map(|_| Point3::new(300.0 * next(), 80.0 * next(), 120.0 * next()))
            .collect();
        let three = [
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(-1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        for points in [&cloud[..], &three[..]] {
            let (a, b, r) = fit_capsule(points);
            let d = b - a;
            for p in points {
                let t = if d.norm() > 0.0 {
                    ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                assert!((p - (a + d * t)).norm() <= r + 1e-9);
            }
        }
    }
}
