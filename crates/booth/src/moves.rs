//! How long the moves between runs take (docs/booth.md, "Moves"): each axis goes straight from
//! where it is to where it must be, starting and stopping at rest at its speed and
//! acceleration limits (a trapezoid, or a triangle when the move is short); the arm's axes and
//! the rail move together, and the move takes as long as its slowest axis.
//! `t = 2 sqrt(d / a)` when `d <= v^2 / a`, else `t = d / v + v / a`.

use basepos_kinematics::{AxisLimits, Joints};
use nalgebra::Vector3;

/// The time of a rest-to-rest move over `distance` at speed `v_max` and acceleration `a_max`.
pub fn trapezoid_s(distance: f64, v_max: f64, a_max: f64) -> f64 {
    let d = distance.abs();
    if d == 0.0 {
        return 0.0;
    }
    if d <= v_max * v_max / a_max {
        2.0 * (d / a_max).sqrt()
    } else {
        d / v_max + v_max / a_max
    }
}

/// The limits a robot's moves between runs keep.
#[derive(Debug, Clone)]
pub struct MoveModel {
    /// The arm's axes.
    pub axes: AxisLimits,
    /// The rail's speed, mm/s.
    pub rail_speed_mm_s: f64,
    /// The rail's acceleration, mm/s^2.
    pub rail_accel_mm_s2: f64,
}

impl MoveModel {
    /// The time to move the joints from `a` to `b` and the base from `from_mm` to `to_mm`.
    pub fn time_s(
        &self,
        a: &Joints,
        b: &Joints,
        from_mm: &Vector3<f64>,
        to_mm: &Vector3<f64>,
    ) -> f64 {
        let arm = (0..6)
            .map(|j| {
                trapezoid_s(
                    b[j] - a[j],
                    self.axes.speed_rad_s[j],
                    self.axes.accel_rad_s2[j],
                )
            })
            .fold(0.0, f64::max);
        let rail = trapezoid_s(
            (to_mm - from_mm).norm(),
            self.rail_speed_mm_s,
            self.rail_accel_mm_s2,
        );
        arm.max(rail)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_move_cruises_and_a_short_one_does_not() {
        // 1000 mm at 500 mm/s and 1000 mm/s^2: 0.5 s to speed (125 mm each way), 750 mm at 500.
        assert!((trapezoid_s(1000.0, 500.0, 1000.0) - 2.5).abs() < 1e-12);
        // 100 mm never reaches 500 mm/s: 2 sqrt(0.1).
        assert!((trapezoid_s(100.0, 500.0, 1000.0) - 2.0 * 0.1f64.sqrt()).abs() < 1e-12);
        assert_eq!(trapezoid_s(0.0, 500.0, 1000.0), 0.0);
        // The two forms meet where the triangle just touches the speed.
        let d = 500.0 * 500.0 / 1000.0;
        assert!((trapezoid_s(d, 500.0, 1000.0) - (d / 500.0 + 0.5)).abs() < 1e-12);
    }
}
