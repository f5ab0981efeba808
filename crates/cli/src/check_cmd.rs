//! `basepos check`: does the segment fit one base position, and if not, how to cut it
//! (method section 9). Exit status 0 when feasible, 1 when infeasible.

use anyhow::Result;
use basepos_planner::check::check;
use serde_json::json;

use crate::map_cmd::map_for;
use crate::plan_cmd::{SegmentArgs, load_segment};
use crate::{Format, Outcome};

/// Runs `basepos check`.
pub fn run(a: SegmentArgs) -> Result<Outcome> {
    let seg = load_segment(&a)?;
    let map = map_for(&seg.model, a.map.as_deref())?;
    let c = check(
        &seg.model,
        &seg.points,
        &seg.settings,
        Some(&|p: &basepos_kinematics::Pose| map.allows(p)),
    );
    let runs: Vec<_> = c
        .runs
        .iter()
        .map(|r| {
            let p = r.best.position_mm;
            json!({"first": r.first, "last": r.last, "position_mm": [p.x, p.y, p.z], "index": r.best.index, "xi_star": r.xi_star})
        })
        .collect();
    match a.format {
        Format::Json => say!(
            "{}",
            json!({
                "feasible": c.feasible,
                "certain_by_map": c.certain_by_prefilter,
                "witness": c.witness.map(|w| json!({"position_mm": [w.position_mm.x, w.position_mm.y, w.position_mm.z], "index": w.index})),
                "coverage": c.coverage.map(|v| json!({
                    "map_bound": v.prefilter_bound,
                    "exact": v.exact,
                    "position_mm": [v.candidate.position_mm.x, v.candidate.position_mm.y, v.candidate.position_mm.z],
                    "index": v.candidate.index,
                })),
                "runs": runs,
                "timing_ms": {"verdict": c.timing_ms.0, "cut": c.timing_ms.1},
            })
        ),
        Format::Text => {
            if c.feasible {
                let w = c.witness.expect("feasible");
                say!(
                    "feasible: base {:.1} {:.1} {:.1} mm (index {:?}) paints the whole segment ({:.1} ms)",
                    w.position_mm.x,
                    w.position_mm.y,
                    w.position_mm.z,
                    w.index,
                    c.timing_ms.0
                );
            } else {
                let cov = c.coverage.expect("infeasible");
                say!(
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
                if c.runs.is_empty() {
                    say!(
                        "some pose cannot be reached from any candidate of its own grid; no cut helps"
                    );
                } else {
                    say!(
                        "cut into {} run(s) ({:.1} ms):",
                        c.runs.len(),
                        c.timing_ms.1
                    );
                }
                for r in &c.runs {
                    let p = r.best.position_mm;
                    say!(
                        "  poses {:>3}..={:<3} base {:.1} {:.1} {:.1} mm  xi* {:.4}",
                        r.first,
                        r.last,
                        p.x,
                        p.y,
                        p.z,
                        r.xi_star
                    );
                }
            }
        }
    }
    Ok(if c.feasible {
        Outcome::Done
    } else {
        Outcome::Infeasible
    })
}
