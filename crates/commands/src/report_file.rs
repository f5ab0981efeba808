//! `--report FILE.html`: a command's answer as one self-contained HTML page (`basepos-report`):
//! the robot, the path and its strokes, the cell, the candidates, and the answer drawn.

use basepos_planner::check::SegmentCheck;
use basepos_planner::cover::Cover;
use basepos_planner::plan::strokes_of;
use basepos_report::{Answer, Report, render};

use crate::answer::PlanAnswer;
use crate::segment::Segment;

/// The page of `answer` for `seg`, with `summary` (the command's text answer) and `command`
/// (the command line that asked, for the page's header).
fn page(seg: &Segment, summary: String, answer: Answer, command: String) -> String {
    let strokes = strokes_of(&seg.points);
    render(&Report {
        command,
        summary,
        model: &seg.model,
        points: &seg.points,
        standoff_mm: seg.settings.standoff_mm,
        strokes: &strokes,
        cell: seg.settings.cell.as_deref(),
        candidates: seg.settings.candidates.clone(),
        answer,
    })
}

/// The report of a plan that searched a candidate set, its `top` ranks drawn; none for a
/// given base (`--base`), which has no ranking to draw.
pub fn plan_report(
    seg: &Segment,
    answer: &PlanAnswer,
    top: usize,
    summary: String,
    command: String,
) -> Option<String> {
    let (plan, refined) = match answer {
        PlanAnswer::Searched { plan, refined } => {
            (plan, refined.as_ref().and_then(|(r, _)| r.as_ref()))
        }
        PlanAnswer::Moving(m) => (&m.plan, None),
        PlanAnswer::Given { .. } => return None,
    };
    let shown = Answer::Plan { plan, top, refined };
    Some(page(seg, summary, shown, command))
}

/// The report of a check.
pub fn check_report(seg: &Segment, c: &SegmentCheck, summary: String, command: String) -> String {
    page(seg, summary, Answer::Check(c), command)
}

/// The report of a cover.
pub fn cover_report(seg: &Segment, found: &Cover, summary: String, command: String) -> String {
    page(seg, summary, Answer::Cover(found), command)
}

/// The report of a booth: its robots at their stations over the works' points, and the cycle's
/// Gantt chart.
pub fn booth_report(
    booth: &crate::booth::LoadedBooth,
    plan: &basepos_booth::BoothPlan,
    summary: String,
    command: String,
) -> String {
    basepos_report::render_booth(&basepos_report::BoothReport {
        command,
        summary,
        plan,
        works: booth.segments[0].iter().map(|s| &s.points[..]).collect(),
    })
}
