//! The rail's profile over a pass, before any tracking: a dynamic programme over nodes (pose
//! `i`, rail position `r_k` of the rail's grid). A node is open in configuration `b` when pose
//! `i` has an admissible IK solution in `b` from the base at `r_k` (seen from the part: less the
//! conveyor's motion by `t_i`), which the reachability map may rule out first; its cost is that
//! solution's share of the criteria's means. The profile minimises
//!
//! `sum_i cost(i, k_i) + LAMBDA sum_i |r_{k_i} - r_{k_{i-1}}|`
//!
//! over profiles whose rail step keeps the rail's speed at the poses' times,
//! `|r_{k_i} - r_{k_{i-1}}| <= v_rail (t_i - t_{i-1})` (and only one way with a monotone rail),
//! in one configuration for the whole pass (a track keeps its configuration). The grid is the
//! rail set's step, made finer (down to [`MIN_GRID_MM`]) where the rail at full speed moves
//! less than a step between two poses, so that the rail can move at every pose. The minimising
//! profile is then smoothed (a moving mean over half a second, kept inside each pose's open
//! interval) so that the rail does not jerk between equally good positions.

use std::ops::Range;

use basepos_collision::Cell;
use basepos_kinematics::{Branch, Data, Robot, Solution};
use nalgebra::Vector3;
use rayon::prelude::*;

use super::rail::{Motion, RailMotion};
use crate::criteria::{Scales, pose_cost};
use crate::gun::Aims;
use crate::plan::Prefilter;
use crate::track::admissible_target;

/// Cost of a millimetre of rail travel against the criteria's pose cost (which is of order 1
/// over a pass): 100 mm of travel weigh as much as 1 % of a pose's share.
const LAMBDA_PER_MM: f64 = 1e-4;

/// Poses either side of a broken track's pose whose nodes near its rail position are closed
/// for the next profile.
pub const CLOSED_POSES: usize = 3;

/// Grid steps either side of that rail position closed.
pub const CLOSED_STEPS: f64 = 2.0;

/// The finest grid of rail positions, mm.
pub const MIN_GRID_MM: f64 = 10.0;

/// The grid step of the profile: the rail set's, or the rail's travel at full speed over the
/// median time between two poses of a stroke when that is shorter (not below [`MIN_GRID_MM`]).
fn grid_step_mm(input: &ProfileInput, strokes: &[Range<usize>]) -> f64 {
    let t = input.times_s;
    let mut dt: Vec<f64> = strokes
        .iter()
        .flat_map(|s| s.start + 1..s.end)
        .map(|i| t[i] - t[i - 1])
        .filter(|d| *d > 0.0)
        .collect();
    dt.sort_by(f64::total_cmp);
    let Some(median) = dt.get(dt.len() / 2) else {
        return input.rail.step_mm;
    };
    input
        .rail
        .step_mm
        .min((input.rail.speed_mm_s * median).max(MIN_GRID_MM))
}

/// Half the width of the smoothing's moving mean, s.
const SMOOTH_HALF_WIDTH_S: f64 = 0.5;

/// Passes of the moving mean: three make its kernel nearly a Gaussian, so that a profile on the
/// grid (a staircase) leaves no ripple a step wide.
const SMOOTH_PASSES: usize = 3;

/// What a profile is searched with.
#[derive(Clone, Copy)]
pub struct ProfileInput<'a> {
    /// The robot turned to the pass's yaw.
    pub model: &'a Robot,
    /// Its IK targets.
    pub aims: &'a Aims,
    /// The rail.
    pub rail: &'a RailMotion,
    /// The rail and the conveyor.
    pub motion: &'a Motion,
    /// The time of each pose, s (the part's place and the rail's step depend on it).
    pub times_s: &'a [f64],
    /// The reachability map's test, if any.
    pub prefilter: Option<&'a dyn Prefilter>,
    /// The cell whose objects the pedestal must keep clear of, if any.
    pub cell: Option<&'a Cell>,
}

/// Why no profile paints the pass, at the first pose where every configuration stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProfileBreak {
    /// No rail position reaches the pose (`map`: the reachability map ruled out all of them
    /// before any IK).
    Unreachable {
        /// The pose, 0-based.
        pose: usize,
        /// Whether the map ruled every position out.
        map: bool,
    },
    /// Some rail positions reach the pose, but not any the rail can get to from the previous
    /// poses' at its speed (in the configuration that got furthest).
    RailSpeed {
        /// The pose, 0-based.
        pose: usize,
        /// The rail positions that reach the pose, mm (lowest, highest).
        reachable_mm: (f64, f64),
        /// The rail positions the rail can be at by then, mm (lowest, highest).
        attainable_mm: (f64, f64),
    },
}

impl ProfileBreak {
    /// The pose where it breaks.
    pub fn pose(&self) -> usize {
        match self {
            ProfileBreak::Unreachable { pose, .. } | ProfileBreak::RailSpeed { pose, .. } => *pose,
        }
    }
}

/// A rail profile: the position at each pose, mm.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The smoothed profile, mm.
    pub rail_mm: Vec<f64>,
    /// The programme's own profile (on the grid), mm.
    pub raw_mm: Vec<f64>,
}

/// The open nodes: per pose and grid position, the cost in each configuration (infinite when
/// closed). Built once per set of times; profiles searched again after a broken track close
/// some of them ([`Nodes::close_around`]).
pub struct Nodes {
    grid_mm: Vec<f64>,
    costs: Vec<[f32; 8]>,
    /// Per pose, whether the map ruled out every position.
    map_closed: Vec<bool>,
}

/// The index of a configuration in [`Branch::ALL`].
fn branch_index(b: Branch) -> usize {
    (usize::from(!b.shoulder_front) << 2)
        | (usize::from(!b.elbow_up) << 1)
        | usize::from(!b.q5_positive)
}

/// The cost of pose `i` from `base` in each configuration: its cheapest admissible solution's
/// (among meshes, the cheapest that keeps the clearance), infinite where none is.
fn node_costs(
    input: &ProfileInput,
    scales: &Scales,
    i: usize,
    base: &Vector3<f64>,
    data: &mut Data,
) -> [f32; 8] {
    let mut sols: Vec<(f64, Solution)> = input
        .aims
        .solutions(input.model, i, base, data)
        .into_iter()
        .filter(|s| admissible_target(input.model, &s.joints))
        .map(|s| (pose_cost(scales, &s.joints), s))
        .collect();
    sols.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut costs = [f32::INFINITY; 8];
    for (c, s) in sols {
        let b = branch_index(s.branch);
        if costs[b].is_finite() {
            continue;
        }
        let clear = input.cell.is_none_or(|cell| {
            cell.track_contact(input.model, base, &[s.joints], false)
                .is_none()
        });
        if clear {
            costs[b] = c as f32;
        }
    }
    costs
}

impl Nodes {
    /// The nodes of `input`'s pass (with `strokes`).
    pub fn of(input: &ProfileInput, strokes: &[Range<usize>]) -> Nodes {
        let grid_mm = input.rail.grid_mm(grid_step_mm(input, strokes));
        let m = grid_mm.len();
        let scales = Scales::of(input.model);
        let rows: Vec<(Vec<[f32; 8]>, bool)> = (0..input.aims.len())
            .into_par_iter()
            .map_init(Data::default, |data, i| {
                let mut row = vec![[f32::INFINITY; 8]; m];
                let mut map_open = false;
                for (k, &r) in grid_mm.iter().enumerate() {
                    let base = input
                        .motion
                        .relative_base(&input.rail.at(r), input.times_s[i]);
                    if input
                        .prefilter
                        .is_some_and(|f| input.aims.rejected(f, i, &base))
                    {
                        continue;
                    }
                    map_open = true;
                    if input
                        .cell
                        .is_some_and(|c| c.pedestal_contact(input.model, &base).is_some())
                    {
                        continue;
                    }
                    row[k] = node_costs(input, &scales, i, &base, data);
                }
                (row, !map_open && input.prefilter.is_some())
            })
            .collect();
        let map_closed = rows.iter().map(|r| r.1).collect();
        let costs = rows.into_iter().flat_map(|r| r.0).collect();
        Nodes {
            grid_mm,
            costs,
            map_closed,
        }
    }

    /// Closes, in every configuration, the nodes within [`CLOSED_POSES`] poses and
    /// [`CLOSED_STEPS`] grid steps of each `(pose, rail position)` of `closed` (where an exact
    /// track along an earlier profile broke).
    pub fn close_around(&mut self, closed: &[(usize, f64)]) {
        let (m, n) = (
            self.grid_mm.len(),
            self.costs.len() / self.grid_mm.len().max(1),
        );
        let step = self.grid_mm.get(1).map_or(1.0, |g| g - self.grid_mm[0]);
        for &(pose, r) in closed {
            for i in pose.saturating_sub(CLOSED_POSES)..(pose + CLOSED_POSES + 1).min(n) {
                for k in 0..m {
                    if (self.grid_mm[k] - r).abs() <= CLOSED_STEPS * step + 1e-9 {
                        self.costs[i * m + k] = [f32::INFINITY; 8];
                    }
                }
            }
        }
    }

    fn cost(&self, i: usize, k: usize, b: usize) -> f64 {
        f64::from(self.costs[i * self.grid_mm.len() + k][b])
    }

    /// The open positions of pose `i` in any configuration, mm (lowest, highest).
    fn open_range(&self, i: usize) -> Option<(f64, f64)> {
        let m = self.grid_mm.len();
        let open: Vec<usize> = (0..m)
            .filter(|&k| self.costs[i * m + k].iter().any(|c| c.is_finite()))
            .collect();
        Some((self.grid_mm[*open.first()?], self.grid_mm[*open.last()?]))
    }
}

/// Which way a monotone rail goes.
#[derive(Clone, Copy, PartialEq)]
enum Way {
    Either,
    Up,
    Down,
}

impl Way {
    /// The ways `rail` may go during a pass: one way either way when monotone.
    fn of(rail: &RailMotion) -> &'static [Way] {
        if rail.monotone {
            &[Way::Up, Way::Down]
        } else {
            &[Way::Either]
        }
    }
}

/// One run of the programme in configuration `b`: its cost and profile (grid indices), or the
/// pose at which it dies and the positions attainable there.
fn run(
    nodes: &Nodes,
    input: &ProfileInput,
    b: usize,
    way: Way,
) -> Result<(f64, Vec<usize>), (usize, Vec<usize>)> {
    let (m, n) = (nodes.grid_mm.len(), input.aims.len());
    let g = &nodes.grid_mm;
    let mut cost: Vec<f64> = (0..m).map(|k| nodes.cost(0, k, b)).collect();
    let mut back: Vec<u32> = Vec::with_capacity(n.saturating_sub(1) * m);
    if cost.iter().all(|c| c.is_infinite()) {
        return Err((0, Vec::new()));
    }
    let (mut next, mut attainable) = (vec![f64::INFINITY; m], Vec::with_capacity(m));
    for i in 1..n {
        let reach = input.rail.speed_mm_s * (input.times_s[i] - input.times_s[i - 1]).max(0.0);
        next.fill(f64::INFINITY);
        attainable.clear();
        for k in 0..m {
            let (mut best, mut from) = (f64::INFINITY, 0);
            let lo = g.partition_point(|&r| r < g[k] - reach - 1e-9);
            let hi = g.partition_point(|&r| r <= g[k] + reach + 1e-9);
            let allowed = match way {
                Way::Either => lo..hi,
                Way::Up => lo..k + 1,
                Way::Down => k..hi,
            };
            for j in allowed {
                let c = cost[j] + LAMBDA_PER_MM * (g[k] - g[j]).abs();
                if c < best {
                    (best, from) = (c, j);
                }
            }
            if best.is_finite() {
                attainable.push(k);
                next[k] = best + nodes.cost(i, k, b);
            }
            back.push(from as u32);
        }
        if next.iter().all(|c| c.is_infinite()) {
            return Err((i, attainable));
        }
        std::mem::swap(&mut cost, &mut next);
    }
    let (mut k, total) = cost
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, c)| (k, *c))
        .expect("a grid position");
    let mut ks = vec![k; n];
    for i in (1..n).rev() {
        k = back[(i - 1) * m + k] as usize;
        ks[i - 1] = k;
    }
    Ok((total, ks))
}

/// The rail's profile for the pass over `nodes` (of `input`), or where every profile breaks.
pub fn profile(
    nodes: &Nodes,
    input: &ProfileInput,
    strokes: &[Range<usize>],
) -> Result<Profile, ProfileBreak> {
    let ways = Way::of(input.rail);
    let mut best: Option<(f64, Vec<usize>, usize)> = None;
    let mut furthest: Option<(usize, Vec<usize>)> = None;
    for b in 0..8 {
        for &way in ways {
            match run(nodes, input, b, way) {
                Ok((c, ks)) => {
                    if best.as_ref().is_none_or(|(bc, ..)| c < *bc) {
                        best = Some((c, ks, b));
                    }
                }
                Err((pose, att)) => {
                    if furthest.as_ref().is_none_or(|(p, _)| pose > *p) {
                        furthest = Some((pose, att));
                    }
                }
            }
        }
    }
    let Some((_, ks, b)) = best else {
        let (pose, attainable) = furthest.expect("some configuration ran");
        return Err(broken(nodes, pose, &attainable));
    };
    let raw_mm: Vec<f64> = ks.iter().map(|&k| nodes.grid_mm[k]).collect();
    let rail_mm = smooth(nodes, input, &ks, b, strokes);
    Ok(Profile { rail_mm, raw_mm })
}

/// How far the programme gets in any configuration: the number of leading poses some profile
/// paints (the whole pass when one does). A relaxation of the pass (joint steps and
/// collisions along the motion left out), so that no pass paints more.
pub fn reach(input: &ProfileInput, strokes: &[Range<usize>]) -> usize {
    let nodes = Nodes::of(input, strokes);
    let ways = Way::of(input.rail);
    let n = input.aims.len();
    (0..8)
        .flat_map(|b| ways.iter().map(move |&w| (b, w)))
        .map(|(b, w)| match run(&nodes, input, b, w) {
            Ok(_) => n,
            Err((pose, _)) => pose,
        })
        .max()
        .unwrap_or(0)
}

/// The break at `pose`, whose attainable grid positions are `attainable`.
fn broken(nodes: &Nodes, pose: usize, attainable: &[usize]) -> ProfileBreak {
    match (nodes.open_range(pose), attainable) {
        (Some(reachable_mm), [first, .., last]) | (Some(reachable_mm), [first @ last]) => {
            ProfileBreak::RailSpeed {
                pose,
                reachable_mm,
                attainable_mm: (nodes.grid_mm[*first], nodes.grid_mm[*last]),
            }
        }
        (Some(reachable_mm), []) => ProfileBreak::RailSpeed {
            pose,
            reachable_mm,
            attainable_mm: (f64::NAN, f64::NAN),
        },
        (None, _) => ProfileBreak::Unreachable {
            pose,
            map: nodes.map_closed[pose],
        },
    }
}

/// One pass of the moving mean over `stroke` of `r` (times `t`), each value kept within its
/// pose's `bounds`.
fn moving_mean(r: &mut [f64], t: &[f64], stroke: &Range<usize>, bounds: &[(f64, f64)]) {
    let (mut lo, mut hi, mut sum) = (stroke.start, stroke.start, 0.0);
    let raw = r[stroke.clone()].to_vec();
    for i in stroke.clone() {
        while hi < stroke.end && t[hi] <= t[i] + SMOOTH_HALF_WIDTH_S {
            sum += raw[hi - stroke.start];
            hi += 1;
        }
        while t[lo] < t[i] - SMOOTH_HALF_WIDTH_S {
            sum -= raw[lo - stroke.start];
            lo += 1;
        }
        r[i] = (sum / (hi - lo) as f64).clamp(bounds[i].0, bounds[i].1);
    }
}

/// [`SMOOTH_PASSES`] moving means of the profile `ks` over [`SMOOTH_HALF_WIDTH_S`] either side, kept inside each
/// pose's interval of open positions (in configuration `b`, around its own) and, on a monotone
/// rail, monotone.
fn smooth(
    nodes: &Nodes,
    input: &ProfileInput,
    ks: &[usize],
    b: usize,
    strokes: &[Range<usize>],
) -> Vec<f64> {
    let (g, m, t) = (&nodes.grid_mm, nodes.grid_mm.len(), input.times_s);
    let open = |i: usize, k: usize| nodes.cost(i, k, b).is_finite();
    let bounds: Vec<(f64, f64)> = ks
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            let (mut lo, mut hi) = (k, k);
            while lo > 0 && open(i, lo - 1) {
                lo -= 1;
            }
            while hi + 1 < m && open(i, hi + 1) {
                hi += 1;
            }
            (g[lo], g[hi])
        })
        .collect();
    let mut r: Vec<f64> = ks.iter().map(|&k| g[k]).collect();
    for _ in 0..SMOOTH_PASSES {
        for stroke in strokes {
            moving_mean(&mut r, t, stroke, &bounds);
        }
    }
    if input.rail.monotone && r.len() > 1 {
        let up = r[r.len() - 1] >= r[0];
        for i in 1..r.len() {
            r[i] = if up {
                r[i].max(r[i - 1])
            } else {
                r[i].min(r[i - 1])
            };
        }
    }
    r
}
