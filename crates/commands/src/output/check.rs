//! `basepos check`'s answer: the verdict, the coverage and the runs of a cut.

use basepos_collision::Cell;

use basepos_planner::check::{Coverage, Cut, Run, SegmentCheck, Verdict};
use serde::Serialize;

#[cfg(test)]
use schemars::JsonSchema;

use super::*;

/// How much of the segment one candidate reaches.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CoverageOut {
    /// Largest share of poses the map allows from one candidate (an upper bound).
    map_bound: f64,
    /// Share of poses that candidate reaches exactly, each on its own.
    exact: f64,
    #[serde(flatten)]
    base: Base,
}

impl From<&Coverage> for CoverageOut {
    fn from(c: &Coverage) -> CoverageOut {
        CoverageOut {
            map_bound: c.prefilter_bound,
            exact: c.exact,
            base: Base::from(&c.candidate),
        }
    }
}

/// One contiguous run of the path that one base can paint.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct RunOut {
    /// First pose, 0-based.
    first: usize,
    /// Last pose, 0-based, inclusive.
    last: usize,
    #[serde(flatten)]
    base: Base,
    /// Its xi* within the run's own plan.
    xi_star: f64,
    /// Why it cannot take the next pose (pose counted in the whole segment), from the base the
    /// search found for it; `null` for the last run.
    ends_because: Option<FailureOut>,
}

impl RunOut {
    fn new(r: &Run, cell: Option<&Cell>) -> RunOut {
        RunOut {
            first: r.first,
            last: r.last,
            base: Base::from(&r.best),
            xi_star: r.xi_star,
            ends_because: r.ends_because.as_ref().map(|f| FailureOut::new(f, cell)),
        }
    }
}

/// Wall time of `check`, milliseconds.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CheckTiming {
    /// The verdict.
    verdict: f64,
    /// The cut into runs.
    cut: f64,
}

/// `basepos check --format json` (method section 9).
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CheckOut {
    /// Whether one base paints the whole segment.
    feasible: bool,
    /// Whether the map alone proved "infeasible" (certain).
    certain_by_map: bool,
    /// A feasible base when there is one.
    witness: Option<Base>,
    /// When infeasible: how much one candidate reaches.
    coverage: Option<CoverageOut>,
    /// When infeasible: the fewest feasible runs in path order (empty when some pose is
    /// reachable from no candidate of its own grid; for a target set, always empty).
    runs: Vec<RunOut>,
    /// Whether `runs` covers the segment: false when the cut stopped after 64 runs.
    runs_complete: bool,
    /// Wall time, ms.
    timing_ms: CheckTiming,
}

impl CheckOut {
    /// The JSON answer of a check; `cell` names the solids and objects of collisions.
    pub fn new(c: &SegmentCheck, cell: Option<&Cell>) -> CheckOut {
        let (witness, certain_by_map, coverage, runs_complete) = match &c.verdict {
            Verdict::Feasible { witness, .. } => (Some(Base::from(witness)), false, None, true),
            Verdict::Infeasible {
                certain_by_prefilter,
                coverage,
                cut,
            } => (
                None,
                *certain_by_prefilter,
                coverage.as_ref().map(CoverageOut::from),
                !matches!(
                    cut,
                    Cut::Runs {
                        complete: false,
                        ..
                    }
                ),
            ),
        };
        CheckOut {
            feasible: c.feasible(),
            certain_by_map,
            witness,
            coverage,
            runs: c.runs().iter().map(|r| RunOut::new(r, cell)).collect(),
            runs_complete,
            timing_ms: CheckTiming {
                verdict: c.timing_ms.0,
                cut: c.timing_ms.1,
            },
        }
    }
}
