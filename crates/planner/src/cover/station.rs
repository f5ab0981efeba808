//! One station of a cover: the poses it paints as a path of their own, their plan, and the
//! base they are painted from.

use crate::cone::Candidate;
use crate::path::SurfacePoint;
use crate::plan::Plan;
use crate::track::Track;

/// One station: a base and the poses it paints, with the plan of those poses.
#[derive(Debug, Clone)]
pub struct Station {
    /// The poses it paints, 0-based indices into the input, in input order.
    pub poses: Vec<usize>,
    /// Its points as a path of their own (clipped, strokes renumbered), what `plan` reads.
    pub points: Vec<SurfacePoint>,
    /// The plan of `points` on their own cone grid.
    pub plan: Plan,
    /// The base: the best of that plan or, for a target set whose plan finds none, the pool
    /// base that reaches its targets.
    pub base: Candidate,
    /// The base's track over `points` (`None` only for a pool base that collides there).
    pub track: Option<Track>,
    /// The base's xi* in the plan; `None` for a pool base.
    pub xi_star: Option<f64>,
}

impl Station {
    /// The station of `poses` painted from the best base of its own plan, if it has one.
    pub(super) fn planned(
        poses: Vec<usize>,
        points: Vec<SurfacePoint>,
        plan: Plan,
    ) -> Option<Station> {
        let (base, track, xi_star) = {
            let b = plan.best()?;
            (*b.candidate, b.feasible.track.clone(), b.feasible.xi_star)
        };
        Some(Station {
            poses,
            points,
            plan,
            base,
            track: Some(track),
            xi_star: Some(xi_star),
        })
    }
}

/// The poses `indices` of `points` as a path of their own: input order kept, a new stroke
/// wherever the input skips poses or changes stroke.
pub fn clip(points: &[SurfacePoint], indices: &[usize]) -> Vec<SurfacePoint> {
    let mut out: Vec<SurfacePoint> = Vec::with_capacity(indices.len());
    let mut stroke = 0;
    for (k, &i) in indices.iter().enumerate() {
        if k > 0 {
            let j = indices[k - 1];
            if i != j + 1 || points[i].stroke != points[j].stroke {
                stroke += 1;
            }
        }
        out.push(SurfacePoint {
            stroke,
            ..points[i]
        });
    }
    out
}

/// Stations, uncovered poses and the pool of candidate bases they were drawn from.
pub(super) type Found = (Vec<Station>, Vec<usize>, Vec<Candidate>);

/// Up to `k` of `n` items spread by farthest-point sampling from item 0 under the distance
/// `d`: each next item is the one farthest from those chosen (the first on a tie); stops when
/// every item coincides with a chosen one.
pub(super) fn farthest_points(n: usize, k: usize, d: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let mut chosen = vec![0];
    let mut dist: Vec<f64> = (0..n).map(|i| d(i, 0)).collect();
    while chosen.len() < k.min(n) {
        let Some((far, &dd)) = dist.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)) else {
            break;
        };
        if dd <= 0.0 {
            break;
        }
        chosen.push(far);
        for (i, di) in dist.iter_mut().enumerate() {
            *di = di.min(d(i, far));
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_order_and_makes_strokes_of_pieces() {
        let p = |stroke| SurfacePoint {
            frame: basepos_kinematics::Pose::identity(),
            line: 0,
            stroke,
        };
        let points = [p(0), p(0), p(0), p(1), p(1), p(1)];
        let c = clip(&points, &[0, 1, 3, 4, 5]);
        assert_eq!(
            c.iter().map(|s| s.stroke).collect::<Vec<_>>(),
            [0, 0, 1, 1, 1]
        );
        let c = clip(&points, &[0, 2, 3]);
        assert_eq!(c.iter().map(|s| s.stroke).collect::<Vec<_>>(), [0, 1, 2]);
    }
}
