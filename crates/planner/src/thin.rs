//! Merging near-duplicate targets of a target set (`--target-spacing MM`): explicit and
//! reported by the caller, never silent. A dense point cloud holds many targets a few
//! millimetres apart whose reachability is the same for any base; keeping one of each such
//! group makes a cover's work scale with the part, not with the scan's density.

use std::collections::HashMap;

use nalgebra::Vector3;

use crate::path::SurfacePoint;

/// Largest angle between the normals of two targets merged, degrees.
pub const MERGE_ANGLE_DEG: f64 = 10.0;

/// The indices of the targets kept, in input order: a target is kept unless a kept one lies
/// within `spacing_mm` of it with a normal within [`MERGE_ANGLE_DEG`]. `spacing_mm` must be
/// positive and finite.
pub fn merge_targets(points: &[SurfacePoint], spacing_mm: f64) -> Vec<usize> {
    let cos_max = MERGE_ANGLE_DEG.to_radians().cos();
    let cell = |p: &Vector3<f64>| (p / spacing_mm).map(|v| v.floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    let mut kept = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let (at, normal) = (p.frame.translation.vector, p.frame.rotation * Vector3::z());
        let c = cell(&at);
        let near = (-1..=1).flat_map(|dx| {
            (-1..=1).flat_map(move |dy| (-1..=1).map(move |dz| [c.x + dx, c.y + dy, c.z + dz]))
        });
        let merged = near.into_iter().any(|key| {
            grid.get(&key).is_some_and(|ks| {
                ks.iter().any(|&k| {
                    let q = &points[k].frame;
                    (q.translation.vector - at).norm() <= spacing_mm
                        && (q.rotation * Vector3::z()).dot(&normal) >= cos_max
                })
            })
        });
        if !merged {
            grid.entry([c.x, c.y, c.z]).or_default().push(i);
            kept.push(i);
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use basepos_kinematics::pose::pose_from_xyz_ypr;

    fn target(x: f64, pitch_deg: f64) -> SurfacePoint {
        SurfacePoint {
            frame: pose_from_xyz_ypr([x, 0.0, 0.0], [0.0, pitch_deg.to_radians(), 0.0]),
            line: 1,
            stroke: 0,
        }
    }

    #[test]
    fn near_twins_merge_and_others_stay() {
        let pts = [
            target(0.0, 0.0),
            target(3.0, 2.0),
            target(3.0, 45.0),
            target(60.0, 0.0),
            target(9.0, 0.0),
        ];
        // 3 mm away and 2 deg: merged; 45 deg: kept; 60 mm: kept; 9 mm: merged into the first.
        assert_eq!(merge_targets(&pts, 10.0), vec![0, 2, 3]);
        assert_eq!(merge_targets(&pts, 1.0), vec![0, 1, 2, 3, 4]);
    }
}
