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
        let _ = writeln!(
            out,
            "conveyor: the part moves at {} mm/s ({:.1} mm/s)",
            point(&m.motion.conveyor_mm_s),
            m.motion.conveyor_mm_s.norm()
        );
    }
    out
}

/// The best pass: its duration, the rail's profile and the tracking window.
fn pass_text(p: &PassMotion) -> String {
    let mut out = String::new();
    let duration = p.t_s.last().copied().unwrap_or(0.0);
    let _ = write!(out, "best pass: {duration:.2} s from the first pose to the last");
    if p.rounds > 1 {
        let _ = write!(
            out,
            " ({} rounds of track and timing; the part's place agrees within {:.2} mm)",
            p.rounds, p.part_gap_mm
        );
    }
    out.push('\n');
    if let Some(r) = &p.rail {
        let lo = r.rail_mm.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = r.rail_mm.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let _ = writeln!(
            out,
            "  rail: {lo:.0}-{hi:.0} mm, travel {:.0} mm, peak speed {:.0} of {} mm/s, peak acceleration {:.0} of {} mm/s^2",
            r.travel_mm, r.peak_speed_mm_s, r.speed_limit_mm_s, r.peak_accel_mm_s2, r.accel_limit_mm_s2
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
        "  yaw {}: {}",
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
