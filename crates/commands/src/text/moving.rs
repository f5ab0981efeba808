//! What `plan --moving` and `plan --conveyor` print after the plan: the motion, the best pass's
//! rail profile and tracking window, and where each broken pass broke.

use std::fmt::Write as _;

use basepos_planner::moving::{Break, MovingPlan, PassMotion};

use super::plan::yaw_text;

/// Rows of the rail's profile printed, evenly in time.
const PROFILE_ROWS: usize = 12;

/// A point as `[x, y, z]` mm.
fn point(v: &nalgebra::Vector3<f64>) -> String {
    format!("[{:.1}, {:.1}, {:.1}]", v.x, v.y, v.z)
}

/// The motion line of a moving plan.
fn motion_text(m: &MovingPlan) -> String {
    let mut out = String::new();
    if let Some(r) = &m.motion.rail {
        let _ = writeln!(
            out,
            "moving pass: rail {} -> {} ({:.0} mm, profile grid {} mm), speed <= {} mm/s, acceleration <= {} mm/s^2{}",
            point(&r.from_mm),
            point(&r.to_mm),
            r.length_mm(),
            r.step_mm,
            r.speed_mm_s,
            r.accel_mm_s2,
            if r.monotone { ", one way" } else { "" }
        );
    }
    if m.motion.has_conveyor() {
        let speed = m.motion.conveyor_mm_s.norm();
        let _ = writeln!(
            out,
            "conveyor: the part moves at {} mm/s ({speed:.1} mm/s), {:.0} mm over the pass at the programmed speed ({:.2} s)",
            point(&m.motion.conveyor_mm_s),
            speed * m.nominal_s,
            m.nominal_s
        );
    }
    out
}

/// The best pass: its duration, the rail's profile and the tracking window.
fn pass_text(p: &PassMotion) -> String {
    let mut out = String::new();
    let duration = p.t_s.last().copied().unwrap_or(0.0);
    let _ = write!(
        out,
        "best pass: {duration:.2} s from the first pose to the last"
    );
    if p.rounds > 1 {
        let _ = write!(
            out,
            " ({} rounds of track and timing; the part's place agrees within {:.2} mm)",
            p.rounds, p.part_gap_mm
        );
    }
    out.push('\n');
    if let Some(r) = &p.rail {
        let (lo, hi) = r.range_mm();
        let _ = writeln!(
            out,
            "  rail: {lo:.0}-{hi:.0} mm, travel {:.0} mm, peak speed {:.0} of {} mm/s, peak acceleration {:.0} of {} mm/s^2",
            r.travel_mm,
            r.peak_speed_mm_s,
            r.speed_limit_mm_s,
            r.peak_accel_mm_s2,
            r.accel_limit_mm_s2
        );
        let _ = writeln!(out, "  rail profile:    t s    rail mm   speed mm/s   pose");
        let n = r.rail_mm.len();
        let mut last = usize::MAX;
        for k in 0..=PROFILE_ROWS {
            let t = duration * k as f64 / PROFILE_ROWS as f64;
            let i = p.t_s.partition_point(|&x| x < t).min(n - 1);
            if i != last {
                let _ = writeln!(
                    out,
                    "               {:>7.2}  {:>9.1}  {:>11.1}  {:>5}",
                    p.t_s[i], r.rail_mm[i], r.speed_mm_s[i], i
                );
                last = i;
            }
        }
    }
    if let Some(o) = &p.part_offset_mm {
        let (first, last) = (o[0], o[o.len() - 1]);
        let _ = writeln!(
            out,
            "  tracking window: the part has moved {} mm when painting starts and {} mm when it ends ({:.1} mm in {duration:.2} s)",
            point(&first),
            point(&last),
            (last - first).norm()
        );
    }
    out
}

/// One broken pass, for people.
fn break_text(yaw_deg: f64, b: &Break) -> String {
    let mut line = format!(
        "  {}: {}",
        yaw_text(yaw_deg),
        super::failure_text(&b.failure, None)
    );
    if let Some((lo, hi)) = b.tried_mm {
        let _ = write!(line, "; rail positions tried {lo:.0}-{hi:.0} mm");
    }
    if let Some(((a, z), (c, d))) = b.rail_speed {
        let _ = write!(
            line,
            "; it is reached from {a:.0}-{z:.0} mm, the rail can be at {c:.0}-{d:.0} mm by then"
        );
    }
    line + "\n"
}

/// The moving part of `plan --moving`'s text.
pub fn moving_text(m: &MovingPlan) -> String {
    let mut out = motion_text(m);
    if let Some(p) = m.best_motion() {
        out.push_str(&pass_text(p));
    }
    let broken: Vec<String> = m
        .plan
        .results()
        .iter()
        .zip(&m.breaks)
        .filter_map(|(r, b)| Some(break_text(r.candidate.yaw_deg, b.as_ref()?)))
        .collect();
    if !broken.is_empty() {
        let _ = writeln!(out, "passes that break ({}):", broken.len());
        for line in broken.iter().take(10) {
            out.push_str(line);
        }
    }
    out
}

/// What `cover --moving` prints: each pass with its poses, yaw, time and rail, the count
/// against the lower bound, and what is left unpainted.
pub fn moving_cover_text(
    c: &basepos_planner::moving::MovingCover,
    files: &[Option<String>],
    poses: usize,
) -> String {
    let mut out = String::new();
    let total: usize = c.passes.iter().map(|p| p.poses.len()).sum();
    let _ = writeln!(
        out,
        "{} moving pass{} paint {total} poses (lower bound {}{})",
        c.passes.len(),
        if c.passes.len() == 1 { "" } else { "es" },
        c.lower_bound,
        if c.passes.len() == c.lower_bound {
            ": the fewest"
        } else {
            ""
        }
    );
    for (k, (p, file)) in c.passes.iter().zip(files).enumerate() {
        let Some(best) = p.plan.plan.best() else {
            continue;
        };
        let Some(m) = best.feasible.motion.as_deref() else {
            continue;
        };
        let duration = m.t_s.last().copied().unwrap_or(0.0);
        let _ = write!(
            out,
            "  pass {:>2}: poses {}-{} ({})  {}  {duration:.2} s",
            k + 1,
            p.poses.start,
            p.poses.end - 1,
            p.poses.len(),
            yaw_text(best.candidate.yaw_deg),
        );
        if let Some(r) = &m.rail {
            let (lo, hi) = r.range_mm();
            let _ = write!(
                out,
                "  rail {lo:.0}-{hi:.0} mm, travel {:.0} mm",
                r.travel_mm
            );
        }
        if let Some(f) = file {
            let _ = write!(out, "  {f}");
        }
        out.push('\n');
    }
    if let Some(from) = c.unpainted_from {
        let _ = writeln!(
            out,
            "poses {from}-{} are not painted: no pass from the rail paints pose {from}",
            poses - 1
        );
    }
    out
}
