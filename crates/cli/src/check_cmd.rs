//! `basepos check`: does the segment fit one base position, and if not, how to cut it
//! (method section 9). Exit status 0 when feasible, 1 when infeasible.

use anyhow::Result;
use basepos_kinematics::Pose;
use basepos_planner::check::{SegmentCheck, check};

use crate::map_cmd::map_for;
use crate::output::{CheckOut, to_json};
use crate::plan_cmd::failure_text;
use crate::segment::{Segment, SegmentArgs, load_segment};
use crate::{Format, Outcome};

/// Runs `basepos check`.
pub fn run(a: SegmentArgs) -> Result<Outcome> {
    let seg = load_segment(&a)?;
    let map = map_for(&seg.model, a.map.as_deref())?;
    let c = check(
        &seg.model,
        &seg.points,
        &seg.settings,
        Some(&|p: &Pose| map.allows(p)),
    );
    let text = check_text(&c, &seg);
    if let Some(path) = &a.report {
        let runs = if c.feasible {
            let w = c.witness.expect("feasible");
            let all = (0..seg.points.len()).collect();
            let label = "the base".into();
            vec![crate::report::station(
                &seg,
                label,
                all,
                &seg.points,
                w.position_mm,
                None,
            )]
        } else {
            c.runs
                .iter()
                .enumerate()
                .map(|(k, r)| {
                    let poses = (r.first..=r.last).collect();
                    let label = format!("run {}", k + 1);
                    let points = &seg.points[r.first..=r.last];
                    let (base, xi) = (r.best.position_mm, Some(r.xi_star));
                    crate::report::station(&seg, label, poses, points, base, xi)
                })
                .collect()
        };
        let answer = basepos_report::Answer::Check { check: &c, runs };
        crate::report::write(path, &seg, text.clone(), answer)?;
    }
    match a.format {
        Format::Json => say!(
            "{}",
            to_json(&CheckOut::new(&c, seg.settings.cell.as_deref()))
        ),
        Format::Text => crate::emit(&text),
    }
    Ok(if c.feasible {
        Outcome::Done
    } else {
        Outcome::Infeasible
    })
}

/// `check`'s answer for people.
fn check_text(c: &SegmentCheck, seg: &Segment) -> String {
    let mut t = String::new();
    if c.feasible {
        let w = c.witness.expect("feasible");
        put!(
            t,
            "feasible: base {:.1} {:.1} {:.1} mm (index {:?}) paints the whole segment ({:.1} ms)",
            w.position_mm.x,
            w.position_mm.y,
            w.position_mm.z,
            w.index,
            c.timing_ms.0
        );
    } else if let Some(cov) = c.coverage {
        put!(
            t,
            "infeasible{}: one base reaches at most {:.0}% of the poses (map bound), exactly {:.0}% ({:.1} ms)",
            if c.certain_by_prefilter {
                ", certain by the map alone"
            } else {
                ""
            },
            100.0 * cov.prefilter_bound,
            100.0 * cov.exact,
            c.timing_ms.0
        );
        if seg.settings.track.order == basepos_planner::Order::Targets {
            put!(
                t,
                "a target set has no order to cut along; `basepos cover` finds the fewest stations"
            );
        } else if c.runs.is_empty() && c.runs_complete {
            put!(
                t,
                "some pose cannot be reached from any candidate of its own grid; no cut helps"
            );
        } else if c.runs_complete {
            put!(
                t,
                "cut into {} run(s) ({:.1} ms):",
                c.runs.len(),
                c.timing_ms.1
            );
        } else {
            let last = c.runs.last().map_or(0, |r| r.last);
            put!(
                t,
                "the cut stopped after {} runs at pose {last} of {} ({:.1} ms): this path \
                 needs more stations than a segment should; regenerate it (the reasons \
                 below say where it breaks; an ellipse axis that flips by half a turn \
                 needs --spray symmetric)",
                c.runs.len(),
                seg.points.len(),
                c.timing_ms.1
            );
        }
        for r in &c.runs {
            let p = r.best.position_mm;
            let ends = r.ends_because.as_ref().map_or(String::new(), |f| {
                format!(
                    "  ends at {}",
                    failure_text(f, seg.settings.cell.as_deref())
                )
            });
            put!(
                t,
                "  poses {:>3}..={:<3} base {:.1} {:.1} {:.1} mm  xi* {:.4}{ends}",
                r.first,
                r.last,
                p.x,
                p.y,
                p.z,
                r.xi_star
            );
        }
    } else {
        put!(
            t,
            "infeasible: no candidate of the cone grid lies in the platform ({} distinct, all \
             outside it); widen the platform box (a floor range z = 0 needs bases off the floor \
             too), or score a base you choose with `basepos plan --base X,Y,Z`",
            seg.settings.grid.distinct()
        );
    }
    t
}
