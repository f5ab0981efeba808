//! Who paints what (docs/booth.md, "Assignment"): each work's strokes are cut where the set of
//! stations that can paint them changes, into units; each unit goes to one robot's station.
//! A unit only one robot reaches goes to it; the rest are dealt longest first to the robot
//! whose painting time is then the smallest (LPT), then moved one at a time while that shortens
//! the cycle (the schedule's end, moves and transitions included).

use basepos_planner::plan::strokes_of;

use crate::reach::{BoothWork, Reach};

/// A contiguous run of one stroke that the same stations can paint.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// The work (index into the booth's works).
    pub work: usize,
    /// Its stroke (index into the work's strokes).
    pub stroke: usize,
    /// Its first pose (0-based, the work file's order).
    pub first: usize,
    /// Its last pose, inclusive.
    pub last: usize,
    /// The stations that can paint it (indices into [`Reach::stations`]).
    pub options: Vec<usize>,
}

/// The units of every work and the station each is painted from.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// The units, work by work, in the files' order.
    pub units: Vec<Unit>,
    /// The station of each unit (one of its options).
    pub chosen: Vec<usize>,
    /// Poses no station paints, per work.
    pub unassigned: Vec<Vec<usize>>,
}

/// The units of `works` by the stations of `reach`, and the poses nothing paints.
fn units(reach: &Reach, works: &[BoothWork]) -> (Vec<Unit>, Vec<Vec<usize>>) {
    let mut out = Vec::new();
    let mut unassigned = vec![Vec::new(); works.len()];
    for (w, work) in works.iter().enumerate() {
        for (k, stroke) in strokes_of(&work.points).into_iter().enumerate() {
            let mut open: Option<Unit> = None;
            for p in stroke {
                let options = &reach.options[w][p];
                if options.is_empty() {
                    unassigned[w].push(p);
                    out.extend(open.take());
                    continue;
                }
                match &mut open {
                    Some(u) if u.options == *options && u.last + 1 == p => u.last = p,
                    _ => {
                        out.extend(open.take());
                        open = Some(Unit {
                            work: w,
                            stroke: k,
                            first: p,
                            last: p,
                            options: options.clone(),
                        });
                    }
                }
            }
            out.extend(open);
        }
    }
    (out, unassigned)
}

/// How long station `s` paints unit `u`, s (its simulated time from the first pose to the last).
pub(crate) fn unit_time_s(reach: &Reach, u: &Unit, s: usize) -> f64 {
    let st = &reach.stations[s];
    match (st.slot(u.first), st.slot(u.last)) {
        (Some(a), Some(b)) => st.times_s[b] - st.times_s[a],
        _ => 0.0,
    }
}

/// The first assignment: single-option units fixed, the rest dealt longest first.
pub(crate) fn initial(reach: &Reach, works: &[BoothWork], robots: usize) -> Assignment {
    let (units, unassigned) = units(reach, works);
    let mut chosen = vec![usize::MAX; units.len()];
    let mut load = vec![0.0; robots];
    let robot_of = |s: usize| reach.stations[s].robot;
    for (k, u) in units.iter().enumerate() {
        if let [only] = u.options[..] {
            chosen[k] = only;
            load[robot_of(only)] += unit_time_s(reach, u, only);
        }
    }
    let longest = |u: &Unit| {
        u.options
            .iter()
            .map(|&s| unit_time_s(reach, u, s))
            .fold(0.0, f64::max)
    };
    let mut open: Vec<usize> = (0..units.len())
        .filter(|&k| chosen[k] == usize::MAX)
        .collect();
    open.sort_by(|&a, &b| {
        longest(&units[b])
            .total_cmp(&longest(&units[a]))
            .then(a.cmp(&b))
    });
    for k in open {
        let u = &units[k];
        let end = |s: usize| load[robot_of(s)] + unit_time_s(reach, u, s);
        let best = u
            .options
            .iter()
            .copied()
            .min_by(|&a, &b| {
                end(a)
                    .total_cmp(&end(b))
                    .then(robot_of(a).cmp(&robot_of(b)))
            })
            .expect("a unit has an option");
        load[robot_of(best)] += unit_time_s(reach, u, best);
        chosen[k] = best;
    }
    Assignment {
        units,
        chosen,
        unassigned,
    }
}

/// Moves units to other stations while `cycle_s` of the assignment gets shorter, at most
/// `passes` times over all units.
pub(crate) fn improve(
    mut a: Assignment,
    passes: usize,
    cycle_s: impl Fn(&Assignment) -> f64,
) -> Assignment {
    let mut best = cycle_s(&a);
    for _ in 0..passes {
        let mut better = false;
        for k in 0..a.units.len() {
            let was = a.chosen[k];
            for o in a.units[k].options.clone() {
                if o == a.chosen[k] {
                    continue;
                }
                let keep = a.chosen[k];
                a.chosen[k] = o;
                let c = cycle_s(&a);
                if c < best - 1e-9 {
                    best = c;
                } else {
                    a.chosen[k] = keep;
                }
            }
            better |= a.chosen[k] != was;
        }
        if !better {
            break;
        }
    }
    a
}
