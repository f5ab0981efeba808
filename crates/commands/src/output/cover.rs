//! `basepos cover`'s answer: the stations in visiting order, the bound, what was searched.

use std::path::PathBuf;

use basepos_planner::cover::{Cover, SearchedBases};
use serde::Serialize;

#[cfg(test)]
use schemars::JsonSchema;

use super::*;

/// A station's base.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct StationBase {
    #[serde(flatten)]
    base: Base,
    /// Its xi* in the station's own plan (`null` for a target-set station whose own plan finds
    /// no base: the base is then the pool base that reaches its targets).
    xi_star: Option<f64>,
}

/// One station of `cover`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct StationOut {
    /// The poses it paints: 0-based indices into the input, in input order.
    poses: Vec<usize>,
    /// Its base.
    base: StationBase,
    /// Its path file under `--out-dir` (`null` without).
    path_file: Option<String>,
}

/// Wall time of `cover`, milliseconds.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CoverTiming {
    /// Everything but writing the files.
    pub total: f64,
}

/// `basepos cover --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CoverOut {
    /// Stations in visiting order (the least platform travel).
    stations: Vec<StationOut>,
    /// Number of stations.
    count: usize,
    /// A lower bound on the number of stations: poses that no base of the candidate pool
    /// reaches together, by the map.
    lower_bound: usize,
    /// Whether `count` equals `lower_bound` (then it is minimal over the pool).
    minimal: bool,
    /// Poses no station paints (0-based): reachable from none of the bases `searched`.
    uncovered: Vec<usize>,
    /// The candidate bases searched, which `uncovered` is said of.
    searched: SearchedOut,
    /// Platform travel through the stations in order, mm.
    travel_mm: f64,
    /// Wall time, ms.
    timing_ms: CoverTiming,
}

impl CoverOut {
    /// The cover's JSON, with each station's path file under `--out-dir` (`None` without).
    pub fn new(found: &Cover, files: &[Option<PathBuf>]) -> CoverOut {
        CoverOut {
            stations: found
                .stations
                .iter()
                .zip(files)
                .map(|(s, f)| StationOut {
                    poses: s.poses.clone(),
                    base: StationBase {
                        base: Base::from(&s.base),
                        xi_star: s.xi_star,
                    },
                    path_file: f.as_ref().map(|p| p.display().to_string()),
                })
                .collect(),
            count: found.stations.len(),
            lower_bound: found.lower_bound,
            minimal: found.lower_bound == found.stations.len(),
            uncovered: found.uncovered.clone(),
            searched: SearchedOut::from(found.searched),
            travel_mm: found.travel_mm,
            timing_ms: CoverTiming {
                total: found.timing_ms,
            },
        }
    }
}

/// The candidate bases a cover searched.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct SearchedOut {
    /// `cone_grids` (each patch's own cone grid), `rail`, `lattice` or `listed`.
    set: &'static str,
    /// How many bases the set held (`None` for the cone grids, one per patch).
    bases: Option<usize>,
}

impl From<SearchedBases> for SearchedOut {
    fn from(s: SearchedBases) -> SearchedOut {
        let (set, bases) = match s {
            SearchedBases::ConeGrids => ("cone_grids", None),
            SearchedBases::Rail(n) => ("rail", Some(n)),
            SearchedBases::Lattice(n) => ("lattice", Some(n)),
            SearchedBases::Listed(n) => ("listed", Some(n)),
        };
        SearchedOut { set, bases }
    }
}

/// The bases a cover searched, as its text names them ("any of the rail's 71 positions at yaw
/// 90 deg"); `yaw_deg` is the stations' yaw, said for a rail.
pub fn searched_words(searched: SearchedBases, yaw_deg: Option<f64>) -> String {
    let yaw = yaw_deg.map_or(String::new(), |y| format!(" at yaw {y:.0} deg"));
    match searched {
        SearchedBases::ConeGrids => "any candidate of their patch's cone grid (--grid)".into(),
        SearchedBases::Rail(n) => format!("any of the rail's {n} positions{yaw}"),
        SearchedBases::Lattice(n) => format!("any of the box's {n} lattice bases"),
        SearchedBases::Listed(n) => format!("any of the {n} listed bases"),
    }
}

/// Sorted pose indices as ranges: `0-147, 150, 152-160`.
pub fn index_ranges(indices: &[usize]) -> String {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for &i in indices {
        match runs.last_mut() {
            Some((_, end)) if *end + 1 == i => *end = i,
            _ => runs.push((i, i)),
        }
    }
    let run = |&(a, b): &(usize, usize)| {
        if a == b {
            a.to_string()
        } else {
            format!("{a}-{b}")
        }
    };
    runs.iter().map(run).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod ranges_tests {
    use super::index_ranges;

    #[test]
    fn runs_of_consecutive_poses_are_ranges() {
        assert_eq!(index_ranges(&[]), "");
        assert_eq!(index_ranges(&[4]), "4");
        assert_eq!(index_ranges(&(0..148).collect::<Vec<_>>()), "0-147");
        assert_eq!(index_ranges(&[0, 1, 2, 5, 7, 8]), "0-2, 5, 7-8");
    }
}
