//! What `basepos booth` prints for people: the cycle against its bound, how close the robots
//! come, each robot's stations and runs, the interlocks and what nobody paints.

use crate::output::{BoothOut, index_ranges};

/// `booth`'s text answer; `works` names the works (their path files).
pub fn booth_text(b: &BoothOut, works: &[String]) -> String {
    let mut t = String::new();
    let gap = b
        .gap
        .map_or(String::new(), |g| format!(" (gap {:.1} %)", 100.0 * g));
    put!(
        t,
        "cycle {:.2} s for {} robots; lower bound {:.2} s{gap}: painting shared {:.2} s, what only one robot reaches {:.2} s ({:.0} ms)",
        b.cycle_s,
        b.robots.len(),
        b.lower_bound_s,
        b.shared_bound_s,
        b.only_one_bound_s,
        b.timing_ms
    );
    match (&b.min_robot_distance_mm, &b.closest) {
        (Some(d), Some(c)) => put!(
            t,
            "robots at least {d:.0} mm apart (clearance {:.0} mm): closest {} and {} at {:.2} s",
            b.clearance_mm,
            c.robots[0],
            c.robots[1],
            c.t_s
        ),
        _ => put!(t, "one robot: no other to keep apart from"),
    }
    for r in &b.robots {
        t.push_str(&robot_lines(r, works));
    }
    for l in &b.interlocks {
        let run = |z: &Option<crate::output::ZoneRunOut>| {
            z.as_ref().map_or("its move".to_string(), |z| {
                format!("{} {}-{}", work_name(works, z.work), z.first, z.last)
            })
        };
        put!(
            t,
            "  interlock {}: {} waits {:.2} s before {} until {} has painted {}",
            l.id,
            l.robots[0],
            l.wait_s,
            run(&l.zone[0]),
            l.robots[1],
            run(&l.zone[1])
        );
    }
    if let (Some(c), Some(n)) = (&b.naive_conflict, &b.naive_closest) {
        put!(
            t,
            "  without interlocks {} and {} come within the clearance at {:.2} s; the closest two robots come is {:.0} mm ({} and {} at {:.2} s)",
            c.robots[0],
            c.robots[1],
            c.t_s,
            n.distance_mm,
            n.robots[0],
            n.robots[1],
            n.t_s
        );
    }
    for u in &b.unassigned {
        put!(
            t,
            "  {}: {} poses no robot paints ({}), searched: {}",
            work_name(works, u.work),
            u.poses.len(),
            index_ranges(&u.poses),
            u.searched.join("; ")
        );
    }
    t
}

/// A robot's line, then a line per station with its runs.
fn robot_lines(r: &crate::output::BoothRobotOut, works: &[String]) -> String {
    let mut t = String::new();
    put!(
        t,
        "  {}: {} station(s), busy {:.2} s, waiting {:.2} s, done at {:.2} s",
        r.name,
        r.stations.len(),
        r.busy_s,
        r.wait_s,
        r.end_s
    );
    for (k, s) in r.stations.iter().enumerate() {
        let p = s.position_mm;
        let runs: Vec<String> = s
            .runs
            .iter()
            .map(|run| format!("{} {}-{}", work_name(works, run.work), run.first, run.last))
            .collect();
        put!(
            t,
            "    station {}: base {:.0} {:.0} {:.0} mm yaw {:.0} deg: {}",
            k + 1,
            p[0],
            p[1],
            p[2],
            s.yaw_deg,
            runs.join(", ")
        );
    }
    t
}

/// A work's name for the text: its file's name.
fn work_name(works: &[String], w: usize) -> String {
    works.get(w).map_or(format!("work {w}"), |p| {
        std::path::Path::new(p)
            .file_name()
            .map_or(p.clone(), |n| n.to_string_lossy().into_owned())
    })
}
