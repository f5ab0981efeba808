//! A cover and how it is found: the path's patches or the target set's chosen bases, a lower
//! bound, and the least-travel visiting order.

use std::time::Instant;

use basepos_kinematics::Robot;

use super::bound::pool_lower_bound;
use super::patches::cover_path;
use super::route::route;
use super::set_cover::cover_targets;
use super::station::Station;
use crate::candidates::{CandidateSet, YawRule};
use crate::path::SurfacePoint;
use crate::plan::{PlanSettings, Prefilter, SearchSpace};
use crate::track::Order;

/// The answer of `cover`.
#[derive(Debug, Clone)]
pub struct Cover {
    /// Stations in visiting order.
    pub stations: Vec<Station>,
    /// Poses no station paints: reachable from none of [`Cover::searched`].
    pub uncovered: Vec<usize>,
    /// The candidate bases searched, which `uncovered` is said of.
    pub searched: SearchedBases,
    /// A lower bound on the number of stations (over the pool of candidate bases).
    pub lower_bound: usize,
    /// Platform travel through the stations in order, mm.
    pub travel_mm: f64,
    /// Wall time, milliseconds.
    pub timing_ms: f64,
}

/// The candidate bases a cover searched: a pose left uncovered is reachable from none of them
/// (not from no base at all).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchedBases {
    /// Each patch's own cone grid (`--grid`) about the surface normals.
    ConeGrids,
    /// The rail's positions, at each yaw of the rule (this many bases).
    Rail(usize),
    /// The lattice over the platform box (this many bases).
    Lattice(usize),
    /// The listed bases (this many).
    Listed(usize),
}

impl SearchedBases {
    /// The bases of `set` when the search space holds `count` of them.
    fn of(set: &CandidateSet, count: usize) -> SearchedBases {
        match set {
            CandidateSet::Cone => SearchedBases::ConeGrids,
            CandidateSet::Rail { .. } => SearchedBases::Rail(count),
            CandidateSet::Lattice { .. } => SearchedBases::Lattice(count),
            CandidateSet::Listed(_) => SearchedBases::Listed(count),
        }
    }
}

/// The order of `bases` along the rail from `from_mm` toward `to_mm`, and the travel.
fn along(
    bases: &[nalgebra::Vector3<f64>],
    from_mm: &nalgebra::Vector3<f64>,
    to_mm: &nalgebra::Vector3<f64>,
) -> (Vec<usize>, f64) {
    let dir = (to_mm - from_mm).try_normalize(1e-9).unwrap_or_default();
    let at = |i: usize| (bases[i] - from_mm).dot(&dir);
    let mut order: Vec<usize> = (0..bases.len()).collect();
    order.sort_by(|&a, &b| at(a).total_cmp(&at(b)).then(a.cmp(&b)));
    // A fold from +0: an empty `sum` of floats is -0.0, printed "-0".
    let travel = order
        .windows(2)
        .map(|w| (bases[w[1]] - bases[w[0]]).norm())
        .fold(0.0, |a, b| a + b);
    (order, travel)
}

/// Settings of `cover` beyond the plan's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverSettings {
    /// Poses within this distance of a cut (mm, in the segment's plane) belong to both sides.
    pub overlap_mm: f64,
}

/// Covers `points` with the fewest stations found (see the module). On a rail every station
/// shares one yaw (a carriage cannot turn its robot): `face` is the yaw that faces the whole
/// path from the rail; with several yaws, the rail is covered at each and the cover with the fewest stations wins (then the fewest unpainted poses, then the
/// least travel, then the first yaw); its lower bound is the smallest of theirs.
pub fn cover(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    cover: &CoverSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Cover {
    let yaws = match (&settings.candidates, &settings.yaw) {
        (CandidateSet::Rail { .. }, YawRule::Each(yaws)) if yaws.len() > 1 => yaws.clone(),
        // `face` on a rail: the one yaw that faces the whole path, not each patch's part of it.
        (CandidateSet::Rail { .. }, YawRule::Face) => {
            let Some(yaw) = SearchSpace::rail_facing_yaw(model, points, settings) else {
                return cover_at_yaws(model, points, settings, cover, prefilter);
            };
            let one = PlanSettings {
                yaw: YawRule::Each(vec![yaw]),
                ..settings.clone()
            };
            return cover_at_yaws(model, points, &one, cover, prefilter);
        }
        _ => return cover_at_yaws(model, points, settings, cover, prefilter),
    };
    let t0 = Instant::now();
    let mut best: Option<Cover> = None;
    let mut lower_bound = usize::MAX;
    for yaw in yaws {
        let one = PlanSettings {
            yaw: YawRule::Each(vec![yaw]),
            ..settings.clone()
        };
        let c = cover_at_yaws(model, points, &one, cover, prefilter);
        lower_bound = lower_bound.min(c.lower_bound);
        let key = |c: &Cover| (c.stations.len(), c.uncovered.len());
        let better = best
            .as_ref()
            .is_none_or(|b| key(&c) < key(b) || (key(&c) == key(b) && c.travel_mm < b.travel_mm));
        if better {
            best = Some(c);
        }
    }
    let best = best.expect("a rail's yaw rule has yaws");
    Cover {
        lower_bound,
        timing_ms: t0.elapsed().as_secs_f64() * 1e3,
        ..best
    }
}

/// [`cover`] with every yaw of the settings' rule open to every station.
fn cover_at_yaws(
    model: &Robot,
    points: &[SurfacePoint],
    settings: &PlanSettings,
    cover: &CoverSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Cover {
    let t0 = Instant::now();
    let mut segment = SearchSpace::new(model, points, settings);
    let searched = SearchedBases::of(&settings.candidates, segment.grid.candidates.len());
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
    let bases: Vec<_> = stations.iter().map(|s| s.base.position_mm).collect();
    let (order, travel_mm) = match &settings.candidates {
        // On a rail the stations follow it from its first end.
        CandidateSet::Rail { from_mm, to_mm, .. } => along(&bases, from_mm, to_mm),
        _ => route(&bases),
    };
    let ordered: Vec<Station> = order.iter().map(|&i| stations[i].clone()).collect();
    Cover {
        stations: ordered,
        uncovered,
        searched,
        lower_bound,
        travel_mm,
        timing_ms: t0.elapsed().as_secs_f64() * 1e3,
    }
}
