//! Covering a surface too large for one base with the fewest stations (our addition to the
//! method; docs/method.md section 11).
//!
//! * A **path** is cut into patches by guillotine cuts in the segment's own frame (u along the
//!   passes, v across): a region that one base can paint is a patch; otherwise each axis is
//!   tried (at the top two levels; below, the region's longer axis) with its largest feasible
//!   prefix from either end, found by bisection over the poses' coordinates, or a cut at the
//!   median when no prefix is feasible; the option with the fewest patches wins, then the one
//!   whose smallest patch is largest. A patch's path is the
//!   original path clipped to its region: the original order, each pass piece in its direction,
//!   the pieces joined as strokes. Feasibility is the segment check's (map first, IK to confirm).
//! * A **target set** is covered by set cover over a pool of candidate bases (the cone grids
//!   around up to 16 targets spread by farthest-point sampling): each greedy round orders the
//!   pool by map bounds, screens the best by IK on a spread sample of the uncovered targets,
//!   and confirms the best estimates by IK on every target; small instances are solved
//!   exactly by branch and bound over the exact sets.
//! * A **lower bound** on the count: poses that no base of the pool reaches together (by the
//!   map, which never rejects a reachable pose), taken pairwise, form a clique whose size bounds
//!   the count of stations drawn from that pool.
//! * The stations are visited in the order with the least platform travel: exact (Held-Karp)
//!   for up to 12 stations, nearest neighbour and 2-opt beyond.

mod bound;
mod exact;
mod patches;
mod route;
mod search;
mod set_cover;
mod station;

pub use patches::plane_coordinates;
pub use route::route;
pub use search::{Cover, CoverSettings, SearchedBases, cover};
pub use station::{Station, clip};
