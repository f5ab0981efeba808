//! Rigid poses, yaw-pitch-roll angles and the pose tolerances of method section 1.
//!
//! Positions are in millimetres, angles in radians; `R = Rz(yaw) * Ry(pitch) * Rx(roll)`.

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// A rigid transform: rotation matrix and translation in millimetres.
pub type Pose = IsometryMatrix3<f64>;

/// Positions within this distance (mm) compare equal (method section 1).
pub const POSITION_TOLERANCE_MM: f64 = 1e-3;
/// Orientations within this angle (rad) compare equal (method section 1).
pub const ORIENTATION_TOLERANCE_RAD: f64 = 1e-6;

/// Rotation `Rz(yaw) * Ry(pitch) * Rx(roll)` from angles in radians.
pub fn rotation_from_ypr(yaw: f64, pitch: f64, roll: f64) -> Rotation3<f64> {
    Rotation3::from_euler_angles(roll, pitch, yaw)
}

/// Yaw, pitch, roll (radians) of a rotation, the inverse of [`rotation_from_ypr`].
pub fn ypr_of(rotation: &Rotation3<f64>) -> [f64; 3] {
    let (roll, pitch, yaw) = rotation.euler_angles();
    [yaw, pitch, roll]
}

/// Pose from a position (mm) and yaw, pitch, roll (radians).
pub fn pose_from_xyz_ypr(position_mm: [f64; 3], ypr_rad: [f64; 3]) -> Pose {
    Pose::from_parts(
        Translation3::new(position_mm[0], position_mm[1], position_mm[2]),
        rotation_from_ypr(ypr_rad[0], ypr_rad[1], ypr_rad[2]),
    )
}

/// Unit quaternion (w, x, y, z) of a rotation.
pub fn quaternion_wxyz(rotation: &Rotation3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(rotation);
    let q = if q.w < 0.0 {
        -q.into_inner()
    } else {
        q.into_inner()
    };
    [q.w, q.i, q.j, q.k]
}

/// Elementary rotation about x by `angle` radians.
pub fn rot_x(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Elementary rotation about z by `angle` radians.
pub fn rot_z(angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rotation vector `w` (axis times angle, radians) with `exp([w]x) * from = to`.
pub fn rotation_error(to: &Matrix3<f64>, from: &Matrix3<f64>) -> Vector3<f64> {
    let e = to * from.transpose();
    let skew = Vector3::new(
        e[(2, 1)] - e[(1, 2)],
        e[(0, 2)] - e[(2, 0)],
        e[(1, 0)] - e[(0, 1)],
    );
    let cos = ((e.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    if cos > 0.999_999 {
        // Small angle: sin(t)/t ~ 1 - t^2/6, with t^2 ~ 2 (1 - cos).
        skew * (0.5 * (1.0 + (1.0 - cos) / 3.0))
    } else if cos > -0.99 {
        let angle = cos.acos();
        skew * (0.5 * angle / angle.sin())
    } else {
        Rotation3::from_matrix_unchecked(e).scaled_axis()
    }
}

/// Position (mm) and orientation (rad) distance between two poses.
pub fn pose_distance(a: &Pose, b: &Pose) -> (f64, f64) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let dr = rotation_error(a.rotation.matrix(), b.rotation.matrix()).norm();
    (dp, dr)
}

/// Whether two poses are equal within the method section 1 tolerances.
pub fn poses_match(a: &Pose, b: &Pose) -> bool {
    let (dp, dr) = pose_distance(a, b);
    dp <= POSITION_TOLERANCE_MM && dr <= ORIENTATION_TOLERANCE_RAD
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ypr_is_intrinsic_zyx() {
        let (y, p, r) = (0.3, -0.7, 1.1);
        let expected = Rotation3::from_axis_angle(&Vector3::z_axis(), y)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), p)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), r);
        assert!((rotation_from_ypr(y, p, r).matrix() - expected.matrix()).norm() < 1e-14);
        let back = ypr_of(&expected);
        assert!(
            (back[0] - y).abs() < 1e-12
                && (back[1] - p).abs() < 1e-12
                && (back[2] - r).abs() < 1e-12
        );
    }

    #[test]
    fn rotation_error_recovers_axis_angle() {
        let from = rotation_from_ypr(0.2, 0.1, -0.4);
        for w in [
            Vector3::new(1e-9, -2e-9, 3e-9),
            Vector3::new(0.3, -0.2, 0.5),
            Vector3::new(0.0, 3.0, 0.0),
        ] {
            let to = Rotation3::new(w) * from;
            let got = rotation_error(to.matrix(), from.matrix());
            assert!((got - w).norm() < 1e-9 * (1.0 + w.norm()), "{got} vs {w}");
        }
    }
}
