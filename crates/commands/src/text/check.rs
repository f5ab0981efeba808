//! What `basepos check` prints for people: the verdict, what one base reaches, the cut.

use basepos_planner::check::{Coverage, Cut, SegmentCheck, Verdict};

use super::plan::{failure_text, yaw_text};
use crate::segment::Segment;

/// `check`'s answer for people.
pub fn check_text(c: &SegmentCheck, seg: &Segment) -> String {
    let mut t = String::new();
    match &c.verdict {
        Verdict::Feasible { witness, .. } => put!(
            t,
            "feasible: a base at {:.1} {:.1} {:.1} mm{} paints the whole segment ({:.1} ms); it is the first found, not ranked: `basepos plan` gives the best",
            witness.position_mm.x,
            witness.position_mm.y,
            witness.position_mm.z,
            yaw_text(witness.yaw_deg),
            c.timing_ms.0
        ),
        Verdict::Infeasible { coverage: None, .. } => put!(
            t,
            "infeasible: no candidate of {} lies in the platform (all outside it); widen the \
             platform box, give floor bases (`--candidates box:STEP_MM`, a rail or a file, \
             docs/method.md section 14), or score a base you choose with `basepos plan --base X,Y,Z`",
            seg.settings.candidates.describe()
        ),
        Verdict::Infeasible {
            certain_by_prefilter,
            coverage: Some(cov),
            cut,
        } => {
            t.push_str(&coverage_line(cov, *certain_by_prefilter, c.timing_ms.0));
            t.push_str(&cut_text(cut, seg, c.timing_ms.1));
        }
    }
    t
}

/// How much one base reaches, and whether the map alone decided.
fn coverage_line(cov: &Coverage, certain: bool, ms: f64) -> String {
    format!(
        "infeasible{}: one base reaches at most {:.0}% of the poses (map bound), exactly {:.0}% ({ms:.1} ms)\n",
        if certain {
            ", certain by the map alone"
        } else {
            ""
        },
        100.0 * cov.prefilter_bound,
        100.0 * cov.exact,
    )
}

/// The cut into runs, or why there is none.
fn cut_text(cut: &Cut, seg: &Segment, ms: f64) -> String {
    let mut t = String::new();
    let (runs, complete) = match cut {
        Cut::Unordered => {
            put!(
                t,
                "a target set has no order to cut along; `basepos cover` finds the fewest stations"
            );
            return t;
        }
        Cut::Impossible => {
            put!(
                t,
                "some pose cannot be reached from any candidate of its own grid; no cut helps"
            );
            return t;
        }
        Cut::Runs { runs, complete } => (runs, *complete),
    };
    if complete {
        put!(t, "cut into {} run(s) ({ms:.1} ms):", runs.len());
    } else {
        let last = runs.last().map_or(0, |r| r.last);
        put!(
            t,
            "the cut stopped after {} runs at pose {last} of {} ({ms:.1} ms): this path \
             needs more stations than a segment should; regenerate it (the reasons \
             below say where it breaks; an ellipse axis that flips by half a turn \
             needs --spray symmetric)",
            runs.len(),
            seg.points.len(),
        );
    }
    let cell = seg.settings.cell.as_deref();
    for r in runs {
        let p = r.best.position_mm;
        let ends = r.ends_because.as_ref().map_or(String::new(), |f| {
            format!("  ends at {}", failure_text(f, cell))
        });
        put!(
            t,
            "  poses {:>3}..={:<3} base {:.1} {:.1} {:.1} mm{}  xi* {:.4}{ends}",
            r.first,
            r.last,
            p.x,
            p.y,
            p.z,
            yaw_text(r.best.yaw_deg),
            r.xi_star
        );
    }
    t
}
