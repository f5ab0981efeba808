//! Interlocks (docs/booth.md, "Interlocks"): where two robots would come closer than the
//! clearance, the one whose current activity started later waits before it until the other
//! has finished its own (both hold at the interlock until both are there, as `WaitSyncTask`
//! does); where that would wait for an interlock the other passes later, the other one waits.
//! A robot that stands in the way while it waits waits one activity earlier. The schedule is
//! timed again and checked from the start, until no two robots meet.

use crate::meet::{Body, Closest, Conflict, closest_sampled, first_conflict};
use crate::schedule::{Activity, ActivityKind, Schedule, Sync, timed};

/// Most interlocks one booth may need.
const MAX_INTERLOCKS: usize = 200;

/// The interlocks that could separate the robots of conflict `c` in `s`, best first: the robot
/// whose current activity started later waits before it until the other has finished its own,
/// else the other way round; or why none can.
fn interlocks_for(s: &Schedule, c: &Conflict) -> Result<Vec<Sync>, &'static str> {
    let [a, b] = c.robots;
    let (ia, ib) = (s.activity_at(a, c.t_s), s.activity_at(b, c.t_s));
    // A robot waiting, or done, stands where it is before its next activity (its count of
    // activities once done); it must have waited before it came there.
    let standing = |r: usize, i: usize| s.robots[r].get(i).is_none_or(|x| c.t_s < x.start_s);
    let started = |r: usize, i: usize| s.robots[r].get(i).map_or(f64::INFINITY, |x| x.start_s);
    let later_a = started(a, ia) > started(b, ib) || (started(a, ia) == started(b, ib) && a > b);
    let orders = match later_a {
        true => [(a, ia, b, ib), (b, ib, a, ia)],
        false => [(b, ib, a, ia), (a, ia, b, ib)],
    };
    let waits = |(x, ix, y, iy): (usize, usize, usize, usize)| -> Option<Sync> {
        let ix = match (standing(x, ix), ix) {
            (false, _) => ix,
            (true, i) if i > 0 => i - 1,
            _ => return None,
        };
        (iy < s.robots[y].len()).then_some(Sync {
            a: x,
            before_a: ix,
            b: y,
            before_b: iy + 1,
        })
    };
    // Coarser: the waiter holds before it came to its station until the other has left its own.
    let moves = |r: usize| {
        let acts = &s.robots[r];
        move |k: usize| acts.get(k).is_some_and(|a| a.kind == ActivityKind::Move)
    };
    let station = |(x, ix, y, iy): (usize, usize, usize, usize)| -> Option<Sync> {
        let (mx, my) = (moves(x), moves(y));
        let came = (0..=ix.min(s.robots[x].len()))
            .rev()
            .find(|&k| mx(k))
            .unwrap_or(0);
        let leaves = (iy + 1..s.robots[y].len()).find(|&k| my(k))?;
        Some(Sync {
            a: x,
            before_a: came,
            b: y,
            before_b: leaves,
        })
    };
    let mut found: Vec<Sync> = orders.into_iter().filter_map(waits).collect();
    found.extend(orders.into_iter().filter_map(station));
    match found.is_empty() {
        true => Err("each robot stands in the other's way before its first run or after its last"),
        false => Ok(found),
    }
}

/// Adds `new` to `syncs` if it keeps the robots' interlocks in one order: two interlocks of
/// the same robots hold them at points `(x1, y1)` and `(x2, y2)` of their activities, which
/// both pass in order only when `x1 <= x2` and `y1 <= y2` or the other way round (else each
/// would wait for the other). An interlock of the same waiter that the new one makes wait no
/// later, for no less of the other's work, is dropped: the new one holds it. `false` when it
/// adds nothing or would cross another.
fn add(syncs: &mut Vec<Sync>, new: Sync) -> bool {
    if syncs.contains(&new) {
        return false;
    }
    let held = |s: &Sync| {
        let same = s.a == new.a && s.b == new.b;
        same && s.before_a >= new.before_a && s.before_b <= new.before_b
    };
    let crosses = |s: &Sync| {
        let (x, y) = match (s.a == new.a && s.b == new.b, s.a == new.b && s.b == new.a) {
            (true, _) => (s.before_a, s.before_b),
            (_, true) => (s.before_b, s.before_a),
            _ => return false,
        };
        let (nx, ny) = (new.before_a, new.before_b);
        !((x <= nx && y <= ny) || (x >= nx && y >= ny))
    };
    if syncs.iter().filter(|s| !held(s)).any(crosses) {
        return false;
    }
    syncs.retain(|s| !held(s));
    syncs.push(new);
    true
}

/// Why interlocks could not keep two robots apart: the conflict that stayed, and why.
pub(crate) type Unresolved = (Conflict, &'static str);

/// The schedule of `activities` with the interlocks that keep every two robots
/// `clearance_mm` apart, and where each pair comes closest.
pub(crate) fn resolve(
    activities: Vec<Vec<Activity>>,
    bodies: &[Body],
    clearance_mm: f64,
) -> Result<(Schedule, Vec<Closest>), Unresolved> {
    let mut syncs = Vec::new();
    for _ in 0..=MAX_INTERLOCKS {
        let s = timed(activities.clone(), syncs.clone()).expect("interlocks kept in one order");
        let (conflict, closest) = first_conflict(&s, bodies, clearance_mm);
        let Some(c) = conflict else {
            return Ok((s, closest));
        };
        let options = interlocks_for(&s, &c).map_err(|why| (c, why))?;
        if !options.into_iter().any(|sync| add(&mut syncs, sync)) {
            return Err((
                c,
                "waiting for the other robot's activity does not keep them apart, or would wait for an interlock the other passes later",
            ));
        }
    }
    let s = timed(activities, syncs).expect("interlocks kept in one order");
    let (c, _) = first_conflict(&s, bodies, clearance_mm);
    Err((
        c.expect("the last check found a conflict"),
        "more than 200 interlocks",
    ))
}

/// The schedule without any interlock (the naive one): its first conflict, if any, and where
/// its robots come closest.
pub(crate) fn naive(
    activities: Vec<Vec<Activity>>,
    bodies: &[Body],
    clearance_mm: f64,
) -> (Option<Conflict>, Option<Closest>) {
    let s = timed(activities, Vec::new()).expect("no interlock to order");
    (
        first_conflict(&s, bodies, clearance_mm).0,
        closest_sampled(&s, bodies),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sync(a: usize, before_a: usize, b: usize, before_b: usize) -> Sync {
        Sync::new(a, before_a, b, before_b)
    }

    #[test]
    fn interlocks_of_two_robots_keep_one_order() {
        let mut syncs = vec![sync(0, 3, 1, 2)];
        // Later for both robots: in order.
        assert!(add(&mut syncs, sync(0, 5, 1, 4)));
        // Earlier for one and later for the other: each would wait for the other.
        assert!(!add(&mut syncs, sync(1, 5, 0, 1)));
        // The same again adds nothing.
        assert!(!add(&mut syncs, sync(0, 5, 1, 4)));
        // The same waiter, waiting no later for more of the other's work: it replaces the old.
        assert!(add(&mut syncs, sync(0, 3, 1, 3)));
        assert_eq!(syncs, vec![sync(0, 5, 1, 4), sync(0, 3, 1, 3)]);
    }
}
