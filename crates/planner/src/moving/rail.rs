//! What moves while the gun paints: the rail (a straight line, its limits and whether it may
//! reverse) and the conveyor (a constant velocity of the part in F0).

use nalgebra::Vector3;

/// The rail a moving pass drives (`plan --moving` with `--candidates rail:...`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailMotion {
    /// The rail's first end, F0 mm: rail position 0.
    pub from_mm: Vector3<f64>,
    /// Its other end, F0 mm.
    pub to_mm: Vector3<f64>,
    /// The grid of rail positions the profile is searched on, mm.
    pub step_mm: f64,
    /// Largest rail speed, mm/s.
    pub speed_mm_s: f64,
    /// Largest rail acceleration, mm/s^2.
    pub accel_mm_s2: f64,
    /// Whether the rail moves one way only during a pass (either way, chosen per pass).
    pub monotone: bool,
}

impl RailMotion {
    /// The rail's length, mm.
    pub fn length_mm(&self) -> f64 {
        (self.to_mm - self.from_mm).norm()
    }

    /// The rail's unit direction from its first end (x for a rail of no length).
    pub fn direction(&self) -> Vector3<f64> {
        (self.to_mm - self.from_mm)
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::x)
    }

    /// The base at rail position `r_mm`, F0 mm.
    pub fn at(&self, r_mm: f64) -> Vector3<f64> {
        self.from_mm + self.direction() * r_mm
    }

    /// The rail positions of a grid with `step_mm`, mm: every step from 0, and the far end.
    pub fn grid_mm(&self, step_mm: f64) -> Vec<f64> {
        let length = self.length_mm();
        let n = (length / step_mm).floor() as usize;
        let mut out: Vec<f64> = (0..=n).map(|k| k as f64 * step_mm).collect();
        if length - out[n] > 1e-6 {
            out.push(length);
        }
        out
    }
}

/// How the base moves relative to the part during a pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// The rail driven while painting; `None` for a base that stands still.
    pub rail: Option<RailMotion>,
    /// The part's velocity on its conveyor, F0 mm/s (zero without one).
    pub conveyor_mm_s: Vector3<f64>,
}

impl Motion {
    /// Whether a conveyor moves the part.
    pub fn has_conveyor(&self) -> bool {
        self.conveyor_mm_s != Vector3::zeros()
    }

    /// Where the base stands relative to the part at time `t_s`, seen from the part at its
    /// place at time 0: the base `base_mm` less the part's motion so far.
    pub fn relative_base(&self, base_mm: &Vector3<f64>, t_s: f64) -> Vector3<f64> {
        base_mm - self.conveyor_mm_s * t_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_spans_the_rail_and_ends_at_its_far_end() {
        let rail = RailMotion {
            from_mm: Vector3::new(-3000.0, -1500.0, 0.0),
            to_mm: Vector3::new(3000.0, -1500.0, 0.0),
            step_mm: 250.0,
            speed_mm_s: 1000.0,
            accel_mm_s2: 1000.0,
            monotone: false,
        };
        let g = rail.grid_mm(rail.step_mm);
        assert_eq!(g.len(), 25);
        assert_eq!(*g.last().unwrap(), 6000.0);
        assert!((rail.at(6000.0) - rail.to_mm).norm() < 1e-9);
        let short = RailMotion {
            to_mm: Vector3::new(-2900.0, -1500.0, 0.0),
            ..rail
        };
        assert_eq!(short.grid_mm(short.step_mm), vec![0.0, 100.0]);
    }
}
