//! Inputs that do not fit each other: a mesh whose size or place cannot be the path's part.
//! Both are warnings (the plan goes on), naming the file and the numbers.
//!
//! With `B_path` the path's bounding box (diagonal `d_path`) and `B_mesh` a mesh's (`d_mesh`):
//! - scale: `d_mesh < d_path / SCALE_RATIO` or `d_mesh > d_path * SCALE_RATIO` (a mesh in
//!   metres read as mm is 1000 times too small);
//! - place (parts only): `dist(B_path, B_mesh) > FAR_FRACTION * d_path + FAR_MARGIN_MM`, the
//!   gap between the two boxes (0 when they overlap).

use basepos_collision::{Object, Role};
use basepos_planner::SurfacePoint;
use nalgebra::Vector3;

/// A mesh this many times smaller or larger than the path is said not to fit.
pub const SCALE_RATIO: f64 = 100.0;
/// A part whose box lies farther from the path's than this fraction of the path's diagonal
/// (plus [`FAR_MARGIN_MM`]) is said to be far from it.
pub const FAR_FRACTION: f64 = 0.25;
/// See [`FAR_FRACTION`], mm.
pub const FAR_MARGIN_MM: f64 = 100.0;

/// A box as (min, max) corners, mm.
type Bounds = (Vector3<f64>, Vector3<f64>);

/// The bounding box of the path's points.
fn path_bounds(points: &[SurfacePoint]) -> Option<Bounds> {
    let first = points.first()?.frame.translation.vector;
    Some(points.iter().fold((first, first), |(lo, hi), p| {
        let v = p.frame.translation.vector;
        (lo.inf(&v), hi.sup(&v))
    }))
}

/// The distance between two boxes (0 when they overlap), mm.
fn box_gap_mm(a: &Bounds, b: &Bounds) -> f64 {
    let gap = (b.0 - a.1).sup(&(a.0 - b.1)).sup(&Vector3::zeros());
    gap.norm()
}

/// The warnings for `objects` against the path `points` of the file `path_name`.
pub fn misfit_warnings(
    objects: &[Object],
    points: &[SurfacePoint],
    path_name: &str,
) -> Vec<String> {
    let Some(path) = path_bounds(points) else {
        return Vec::new();
    };
    let d_path = (path.1 - path.0).norm();
    let mut out = Vec::new();
    for o in objects {
        let [lo, hi] = o.bounds_mm();
        let mesh: Bounds = (Vector3::from(lo), Vector3::from(hi));
        let d_mesh = (mesh.1 - mesh.0).norm();
        let kind = o.role.name();
        if d_mesh * SCALE_RATIO < d_path || d_mesh > d_path * SCALE_RATIO {
            let ratio = if d_mesh < d_path {
                format!("{:.0} times smaller", d_path / d_mesh.max(1e-12))
            } else {
                format!("{:.0} times larger", d_mesh / d_path.max(1e-12))
            };
            out.push(format!(
                "warning: {kind} {}: {d_mesh:.1} mm across, {ratio} than the path {path_name} ({d_path:.0} mm across): a mesh in metres read as mm? (--mesh-units m)",
                o.name
            ));
            continue;
        }
        let gap = box_gap_mm(&path, &mesh);
        if o.role == Role::Part && gap > FAR_FRACTION * d_path + FAR_MARGIN_MM {
            out.push(format!(
                "warning: part {}: its bounding box is {gap:.0} mm from the path {path_name}'s (the path is {d_path:.0} mm across): is it the part this path paints, in the path's frame?",
                o.name
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use basepos_collision::Mesh;
    use basepos_kinematics::Pose;
    use nalgebra::{Rotation3, Translation3};

    fn points(corners: &[[f64; 3]]) -> Vec<SurfacePoint> {
        corners
            .iter()
            .enumerate()
            .map(|(i, c)| SurfacePoint {
                frame: Pose::from_parts(Translation3::new(c[0], c[1], c[2]), Rotation3::identity()),
                line: i + 2,
                stroke: 0,
            })
            .collect()
    }

    fn part(min: [f64; 3], max: [f64; 3]) -> Object {
        Object::new("p.stl".into(), Role::Part, Mesh::cuboid(min, max)).unwrap()
    }

    #[test]
    fn a_part_under_its_path_fits_and_one_in_metres_or_far_away_does_not() {
        let path = points(&[[-700.0, -500.0, 800.0], [700.0, 500.0, 1100.0]]);
        let fits = part([-700.0, -500.0, 750.0], [700.0, 500.0, 1100.0]);
        assert!(misfit_warnings(&[fits], &path, "hood.csv").is_empty());
        let metres = part([-0.7, -0.5, 0.75], [0.7, 0.5, 1.1]);
        let w = misfit_warnings(&[metres], &path, "hood.csv");
        assert!(
            w.len() == 1 && w[0].contains("times smaller") && w[0].contains("--mesh-units m"),
            "{w:?}"
        );
        let far = part([3000.0, -500.0, 750.0], [4400.0, 500.0, 1100.0]);
        let w = misfit_warnings(&[far], &path, "hood.csv");
        assert!(
            w.len() == 1 && w[0].contains("2300 mm from the path"),
            "{w:?}"
        );
    }
}
