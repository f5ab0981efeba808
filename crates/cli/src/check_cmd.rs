//! `basepos check`: does the segment fit one base position, and if not, how to cut it
//! (method section 9). Exit status 0 when feasible, 1 when infeasible.

use anyhow::Result;
use basepos_kinematics::Pose;
use basepos_planner::check::check;

use crate::map_cmd::map_for;
use crate::output::{CheckOut, to_json};
use crate::segment::{SegmentArgs, load_segment};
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
    match a.format {
        Format::Json => say!("{}", to_json(&CheckOut::from(&c))),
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
