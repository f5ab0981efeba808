//! Candidate base positions on a cone grid (paper eq. 3-6, method section 5).

use nalgebra::Vector3;

use crate::path::SurfacePoint;

/// Size of the cone grid: `theta_k = k 90deg/K`, `phi_l = l 360deg/L`, radius step `q/Q`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeGridSpec {
    /// Polar steps K.
    pub k: usize,
    /// Azimuth steps L.
    pub l: usize,
    /// Radius steps Q.
    pub q: usize,
    /// Smallest radius from the apex, mm.
    pub r_min_mm: f64,
    /// Largest radius from the apex, mm.
    pub r_max_mm: f64,
}

impl ConeGridSpec {
    /// Distinct candidates: K L (Q+1) + Q+1 (the k = 0 ring is one point per radius).
    pub fn distinct(&self) -> usize {
        (self.k * self.l + 1) * (self.q + 1)
    }
}

impl Default for ConeGridSpec {
    fn default() -> Self {
        ConeGridSpec {
            k: 10,
            l: 20,
            q: 20,
            r_min_mm: 600.0,
            r_max_mm: 3000.0,
        }
    }
}

/// The platform's motion range, a box in F0 (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformBox {
    /// Lower corner.
    pub min_mm: Vector3<f64>,
    /// Upper corner.
    pub max_mm: Vector3<f64>,
}

impl PlatformBox {
    /// Whether a base position lies inside (boundary included).
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        (0..3).all(|i| p[i] >= self.min_mm[i] && p[i] <= self.max_mm[i])
    }
}

/// One candidate base position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Index (k, l, q); it orders candidates and breaks ties.
    pub index: [usize; 3],
    /// Base position in F0, mm.
    pub position_mm: Vector3<f64>,
    /// Base yaw about F0's z axis, degrees: the base frame is `Trans(p) Rz(yaw) M`.
    pub yaw_deg: f64,
}

/// The cone grid of one path: apex, axes and its distinct candidates.
#[derive(Debug, Clone)]
pub struct ConeGrid {
    /// The grid's size.
    pub spec: ConeGridSpec,
    /// Index of P'_c, the path point nearest the centroid.
    pub center_point: usize,
    /// Surface normal n at P'_c.
    pub normal: Vector3<f64>,
    /// Apex A = P'_c + d_gun n, mm.
    pub apex_mm: Vector3<f64>,
    /// The distinct candidates in index order (k = 0 only with l = 0).
    pub candidates: Vec<Candidate>,
}

impl ConeGrid {
    /// Builds the grid for a path with standoff `standoff_mm`.
    pub fn new(points: &[SurfacePoint], standoff_mm: f64, spec: ConeGridSpec) -> ConeGrid {
        let n_pts = points.len() as f64;
        let centroid = points
            .iter()
            .map(|p| p.frame.translation.vector)
            .sum::<Vector3<f64>>()
            / n_pts;
        let mut center_point = 0;
        let mut best = f64::INFINITY;
        for (i, p) in points.iter().enumerate() {
            let d = (p.frame.translation.vector - centroid).norm_squared();
            if d < best {
                best = d;
                center_point = i;
            }
        }
        let pc = points[center_point].frame;
        let n = pc.rotation.matrix().column(2).into_owned();
        let apex = pc.translation.vector + n * standoff_mm;
        let axis = if n.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = (axis - n * axis.dot(&n)).normalize();
        let e2 = n.cross(&e1);
        let mut candidates = Vec::new();
        for k in 0..=spec.k {
            let theta = k as f64 * std::f64::consts::FRAC_PI_2 / spec.k.max(1) as f64;
            for l in 0..spec.l {
                if k == 0 && l > 0 {
                    continue;
                }
                let phi = l as f64 * std::f64::consts::TAU / spec.l as f64;
                let u = n * theta.cos() + (e1 * phi.cos() + e2 * phi.sin()) * theta.sin();
                for q in 0..=spec.q {
                    let r = spec.r_min_mm
                        + q as f64 / spec.q.max(1) as f64 * (spec.r_max_mm - spec.r_min_mm);
                    candidates.push(Candidate {
                        index: [k, l, q],
                        position_mm: apex + u * r,
                        yaw_deg: 0.0,
                    });
                }
            }
        }
        ConeGrid {
            spec,
            center_point,
            normal: n,
            apex_mm: apex,
            candidates,
        }
    }

    /// The paper's count, `(K+1) L (Q+1)`, duplicates at k = 0 included.
    pub fn paper_count(&self) -> usize {
        (self.spec.k + 1) * self.spec.l * (self.spec.q + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use basepos_kinematics::pose::pose_from_xyz_ypr;

    fn flat_patch() -> Vec<SurfacePoint> {
        (0..9)
            .map(|i| SurfacePoint {
                frame: pose_from_xyz_ypr(
                    [(i % 3) as f64 * 100.0, (i / 3) as f64 * 100.0, 0.0],
                    [0.0, 0.0, 0.0],
                ),
                line: i + 2,
                stroke: 0,
            })
            .collect()
    }

    #[test]
    fn default_grid_has_the_papers_count() {
        let g = ConeGrid::new(&flat_patch(), 250.0, ConeGridSpec::default());
        assert_eq!(g.paper_count(), 4620);
        assert_eq!(g.candidates.len(), 4221);
        assert_eq!(g.center_point, 4);
        assert!((g.apex_mm - Vector3::new(100.0, 100.0, 250.0)).norm() < 1e-12);
        // k = 0: straight above the apex.
        assert!((g.candidates[0].position_mm - Vector3::new(100.0, 100.0, 850.0)).norm() < 1e-9);
        // Every candidate is r from the apex, in the half-space above the surface.
        for c in &g.candidates {
            let d = c.position_mm - g.apex_mm;
            let r = 600.0 + c.index[2] as f64 * 120.0;
            assert!((d.norm() - r).abs() < 1e-9);
            assert!(d.dot(&g.normal) >= -1e-9);
        }
    }
}
