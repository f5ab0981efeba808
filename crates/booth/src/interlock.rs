//! Interlocks (docs/booth.md, "Interlocks"): where two robots would come closer than the
//! clearance, the one whose current activity started later waits before it until the other
//! has finished its own (both hold at the interlock until both are there, as `WaitSyncTask`
//! does). A robot that stands in the way while it waits waits one activity earlier. The
//! schedule is timed again and checked from the start, until no two robots meet.

use crate::BoothError;
use crate::meet::{Body, Closest, Conflict, first_conflict};
use crate::schedule::{Activity, Schedule, Sync, timed};

/// Most interlocks one booth may need.
const MAX_INTERLOCKS: usize = 200;

/// The interlock that separates the robots of conflict `c` in `s`, or why none does.
fn interlock_for(s: &Schedule, c: &Conflict) -> Result<Sync, &'static str> {
    let [a, b] = c.robots;
    let (ia, ib) = (s.activity_at(a, c.t_s), s.activity_at(b, c.t_s));
    let (na, nb) = (s.robots[a].len(), s.robots[b].len());
    if ia == na || ib == nb {
        return Err("one robot has finished where the other must work");
    }
    let started = |r: usize, i: usize| s.robots[r][i].start_s;
    let (x, ix, y, iy) =
        match started(a, ia) > started(b, ib) || (started(a, ia) == started(b, ib) && a > b) {
            true => (a, ia, b, ib),
            false => (b, ib, a, ia),
        };
    // A robot waiting where the other must pass has to wait before it came there.
    let waiting = |r: usize, i: usize| c.t_s < s.robots[r][i].start_s;
    let (x, ix, y, iy) = match (waiting(x, ix), ix) {
        (false, _) => (x, ix, y, iy),
        (true, i) if i > 0 => (x, i - 1, y, iy),
        (true, _) if !waiting(y, iy) => (y, iy, x, ix),
        _ => return Err("both robots stand in each other's way before their first runs"),
    };
    Ok(Sync {
        a: x,
        before_a: ix,
        b: y,
        before_b: iy + 1,
    })
}

/// Adds `new` to `syncs` so that the robots' interlocks stay in one order (none waits for an
/// interlock the other passes only after a later one): an older interlock the new one implies
/// is dropped, one it would cross raises the new one's signal. `false` when it adds nothing.
fn add(syncs: &mut Vec<Sync>, mut new: Sync) -> bool {
    let seen_as = |s: &Sync| match (s.a == new.a && s.b == new.b, s.a == new.b && s.b == new.a) {
        (true, _) => Some((s.before_a, s.before_b)),
        (_, true) => Some((s.before_b, s.before_a)),
        _ => None,
    };
    for s in syncs.iter() {
        if let Some((ex, ey)) = seen_as(s)
            && ex <= new.before_a
            && ey > new.before_b
        {
            new.before_b = ey;
        }
    }
    if syncs.contains(&new) {
        return false;
    }
    syncs.retain(|s| seen_as(s).is_none_or(|(ex, ey)| !(ex >= new.before_a && ey <= new.before_b)));
    syncs.push(new);
    true
}

/// The schedule of `activities` with the interlocks that keep every two robots
/// `clearance_mm` apart, and where each pair comes closest.
pub(crate) fn resolve(
    activities: Vec<Vec<Activity>>,
    bodies: &[Body],
    clearance_mm: f64,
    names: &[String],
) -> Result<(Schedule, Vec<Closest>), BoothError> {
    let mut syncs = Vec::new();
    let unresolved = |c: &Conflict, why| BoothError::Unresolved {
        a: names[c.robots[0]].clone(),
        b: names[c.robots[1]].clone(),
        t_s: c.t_s,
        distance_mm: c.distance_mm,
        why,
    };
    for _ in 0..=MAX_INTERLOCKS {
        let s = timed(activities.clone(), syncs.clone()).expect("interlocks kept in one order");
        let (conflict, closest) = first_conflict(&s, bodies, clearance_mm);
        let Some(c) = conflict else {
            return Ok((s, closest));
        };
        let sync = interlock_for(&s, &c).map_err(|why| unresolved(&c, why))?;
        if !add(&mut syncs, sync) {
            return Err(unresolved(
                &c,
                "waiting for the other robot's activity does not keep them apart",
            ));
        }
    }
    let s = timed(activities, syncs).expect("interlocks kept in one order");
    let (c, _) = first_conflict(&s, bodies, clearance_mm);
    let c = c.expect("the last check found a conflict");
    Err(unresolved(&c, "more than 200 interlocks"))
}

/// The first conflict of the schedule without any interlock (the naive one), if any.
pub(crate) fn naive_conflict(
    activities: Vec<Vec<Activity>>,
    bodies: &[Body],
    clearance_mm: f64,
) -> Option<Conflict> {
    let s = timed(activities, Vec::new()).expect("no interlock to order");
    first_conflict(&s, bodies, clearance_mm).0
}
