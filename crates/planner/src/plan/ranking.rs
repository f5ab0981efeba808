//! Ranking the feasible bases (paper eq. 10-13, method section 7): the feasible set's
//! normalisation and CRITIC weights, and a ranking policy, xi* (the paper's) or the gun speed.

use crate::criteria::{Xi, applicable};
use crate::critic::{critic_weights, maxima, normalise, weighted};
use crate::track::Order;

use super::outcome::{CandidateResult, Outcome};

/// How the feasible bases are ranked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RankBy {
    /// By xi*, then by index (the paper's).
    #[default]
    Xi,
    /// By the time-weighted deviation of the gun speed (bases without a profile last), then by
    /// xi*, then by index.
    Speed,
}

/// What xi* is measured against: the feasible set's largest criteria and its CRITIC weights.
#[derive(Debug, Clone, PartialEq)]
pub struct Normalisation {
    /// The largest value of each criterion over the feasible set.
    pub maxima: Vec<f64>,
    /// CRITIC weights, one per criterion (0 for a criterion that does not apply).
    pub weights: Vec<f64>,
}

impl Normalisation {
    /// The normalisation of the feasible set with criteria `xis`, for poses of `order` (a
    /// criterion that does not apply to it gets no weight). For an empty set: zero maxima and
    /// equal weights among the criteria that apply.
    pub fn of(xis: &[&Xi], order: Order) -> Normalisation {
        let maxima = maxima(xis);
        let normalised: Vec<Vec<f64>> = xis.iter().map(|x| normalise(x, &maxima)).collect();
        let weights = critic_weights(&normalised, &applicable(order));
        Normalisation { maxima, weights }
    }

    /// xi* of criteria `xi`: `sum_t w_t xi_t / max_t`.
    pub fn xi_star(&self, xi: &Xi) -> f64 {
        weighted(&normalise(xi, &self.maxima), &self.weights)
    }
}

/// The feasible candidates of a plan, best first, as indices into its results; only the
/// planner makes one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ranking(Vec<usize>);

impl Ranking {
    /// The feasible results by `policy` (see [`RankBy`]); `std_mm_s` of a result's gun speed
    /// is read from its profile.
    pub(crate) fn of(results: &[CandidateResult], policy: RankBy) -> Ranking {
        let mut ranked: Vec<usize> = (0..results.len())
            .filter(|&i| results[i].outcome.feasible().is_some())
            .collect();
        let key = |i: usize| {
            let f = results[i].outcome.feasible();
            let xi_star = f.map_or(f64::INFINITY, |f| f.xi_star);
            let speed = match policy {
                RankBy::Xi => 0.0,
                RankBy::Speed => f
                    .and_then(|f| f.speed.as_ref())
                    .map_or(f64::INFINITY, |s| s.std_mm_s),
            };
            (speed, xi_star, results[i].candidate.index)
        };
        ranked.sort_by(|&a, &b| {
            let ((sa, xa, ia), (sb, xb, ib)) = (key(a), key(b));
            sa.total_cmp(&sb).then(xa.total_cmp(&xb)).then(ia.cmp(&ib))
        });
        Ranking(ranked)
    }

    /// The result indices, best first.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = usize> + '_ {
        self.0.iter().copied()
    }

    /// The best result's index.
    pub fn first(&self) -> Option<usize> {
        self.0.first().copied()
    }

    /// Number of feasible candidates.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether nothing is feasible.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// How many of the ranked results have a smaller xi* than `x`.
pub(crate) fn better_than(results: &[CandidateResult], ranking: &Ranking, x: f64) -> usize {
    ranking
        .iter()
        .filter(|&i| matches!(&results[i].outcome, Outcome::Feasible(f) if f.xi_star < x))
        .count()
}
