//! A cover and how it is found: the path's patches or the target set's chosen bases, a lower
//! bound, and the least-travel visiting order.

use std::time::Instant;

use basepos_kinematics::Model;

use super::bound::pool_lower_bound;
use super::patches::cover_path;
use super::route::route;
use super::set_cover::cover_targets;
use super::station::Station;
use crate::path::SurfacePoint;
use crate::plan::{PlanSettings, Prefilter, SearchSpace};
use crate::track::Order;

/// The answer of `cover`.
#[derive(Debug, Clone)]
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

/// Covers `points` with the fewest stations found (see the module).
pub fn cover(
    model: &Model,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    cover: &CoverSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Cover {
    let t0 = Instant::now();
    let mut segment = SearchSpace::new(model, points, settings);
    let (stations, uncovered, pool) = match settings.track.order {
        Order::Path => cover_path(
            model,
            points,
            &segment,
            settings,
            cover.overlap_mm,
            prefilter,
        ),
        Order::Targets => cover_targets(model, points, &segment, settings, prefilter),
    };
    segment.ensure_yaws(model, pool.iter().map(|c| c.yaw_deg));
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
