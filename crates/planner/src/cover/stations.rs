//! The stations of a cover and how they are found: the path's patches or the target set's
//! chosen bases, a lower bound, and the least-travel visiting order.

use std::time::Instant;

use basepos_kinematics::Model;

use super::bound::pool_lower_bound;
use super::patches::cover_path;
use super::route::route;
use super::set_cover::cover_targets;
use crate::cone::Candidate;
use crate::path::SurfacePoint;
use crate::plan::{PlanSettings, Prefilter, Segment};
use crate::track::Order;

/// One station: a base and the poses it paints.
#[derive(Debug, Clone, PartialEq)]
pub struct Station {
    /// The poses it paints, 0-based indices into the input, in input order.
    pub poses: Vec<usize>,
    /// Its points as a path of their own (clipped, strokes renumbered), what `plan` reads.
    pub points: Vec<SurfacePoint>,
    /// The base: the best of the patch's own plan (paths) or the chosen pool base (targets).
    pub base: Candidate,
    /// Its xi* in that plan; NaN for a target-set station whose own plan finds no base (its
    /// base is then the pool base that reaches its targets).
    pub xi_star: f64,
}

/// The answer of `cover`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cover {
    /// Stations in visiting order.
    pub stations: Vec<Station>,
    /// Poses no station paints (reachable from no candidate of their own grid).
    pub uncovered: Vec<usize>,
    /// A lower bound on the number of stations (over the pool of candidate bases).
    pub lower_bound: usize,
    /// Platform travel through the stations in order, mm.
    pub travel_mm: f64,
    /// Wall time, milliseconds.
    pub timing_ms: f64,
}

/// Settings of `cover` beyond the plan's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverSettings {
    /// Poses within this distance of a cut (mm, in the segment's plane) belong to both sides.
    pub overlap_mm: f64,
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

/// Covers `points` with the fewest stations found (see the module).
pub fn cover(
    model: &Model,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    cover: &CoverSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Cover {
    let t0 = Instant::now();
    let segment = Segment::new(model, points, settings);
    let (stations, uncovered, pool) = match settings.track.order {
        Order::Path => cover_path(model, points, &segment, settings, cover, prefilter),
        Order::Targets => cover_targets(model, points, &segment, settings, prefilter),
    };
    let lower_bound = pool_lower_bound(&segment, &pool, prefilter).min(stations.len().max(1));
    let (order, travel_mm) = route(
        &stations
            .iter()
            .map(|s| s.base.position_mm)
            .collect::<Vec<_>>(),
    );
    let ordered: Vec<Station> = order.iter().map(|&i| stations[i].clone()).collect();
    Cover {
        stations: ordered,
        uncovered,
        lower_bound,
        travel_mm,
        timing_ms: t0.elapsed().as_secs_f64() * 1e3,
    }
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
