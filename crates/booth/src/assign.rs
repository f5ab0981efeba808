//! Who paints what (docs/booth.md, "Assignment"): each work's strokes are cut into units where
//! the set of stations that can paint them changes, or the nearest of those stations; each unit
//! goes to one robot's station. A unit only one robot reaches goes to it; the others first go
//! to their nearest station (each robot paints what lies in front of it, so that robots
//! sharing a track or a part work apart), then are moved one at a time to another station while
//! that shortens the cycle (the schedule's end, moves and transitions included).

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

/// The station among `options` nearest to pose `p` of `work`.
fn nearest(reach: &Reach, work: &BoothWork, p: usize, options: &[usize]) -> usize {
    let at = work.points[p].frame.translation.vector;
    let d = |s: usize| (reach.stations[s].base_mm - at).norm();
    *options
        .iter()
        .min_by(|&&a, &&b| d(a).total_cmp(&d(b)).then(a.cmp(&b)))
        .expect("a pose with options")
}

/// The units of `works` by the stations of `reach`, each with its nearest station, and the
/// poses nothing paints.
fn units(reach: &Reach, works: &[BoothWork]) -> (Vec<(Unit, usize)>, Vec<Vec<usize>>) {
    let mut out = Vec::new();
    let mut unassigned = vec![Vec::new(); works.len()];
    for (w, work) in works.iter().enumerate() {
        for (k, stroke) in strokes_of(&work.points).into_iter().enumerate() {
            let mut open: Option<(Unit, usize)> = None;
            for p in stroke {
                let options = &reach.options[w][p];
                if options.is_empty() {
                    unassigned[w].push(p);
                    out.extend(open.take());
                    continue;
                }
                let near = nearest(reach, work, p, options);
                match &mut open {
                    Some((u, n)) if u.options == *options && *n == near && u.last + 1 == p => {
                        u.last = p
                    }
                    _ => {
                        out.extend(open.take());
                        let unit = Unit {
                            work: w,
                            stroke: k,
                            first: p,
                            last: p,
                            options: options.clone(),
                        };
                        open = Some((unit, near));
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

/// The first assignment: each unit to its nearest station.
pub(crate) fn initial(reach: &Reach, works: &[BoothWork]) -> Assignment {
    let (units, unassigned) = units(reach, works);
    let chosen = units.iter().map(|(_, near)| *near).collect();
    Assignment {
        units: units.into_iter().map(|(u, _)| u).collect(),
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
