//! `--report FILE.html`: the command's answer as one self-contained HTML file
//! (`basepos-report`), written safely like every file we write.

use std::path::Path;

use anyhow::Result;
use basepos_planner::plan::strokes_of;
use basepos_report::{Answer, Report, render};

use crate::segment::Segment;
use crate::write_output;

/// Writes the report of `answer` to `path`, with `summary` (the command's text answer).
pub fn write(path: &Path, seg: &Segment, summary: String, answer: Answer) -> Result<()> {
    let strokes = strokes_of(&seg.points);
    let html = render(&Report {
        command: crate::command_line(),
        summary,
        model: &seg.model,
        points: &seg.points,
        standoff_mm: seg.settings.standoff_mm,
        strokes: &strokes,
        cell: seg.settings.cell.as_deref(),
        candidates: seg.settings.candidates.clone(),
        answer,
    });
    write_output(path, "--report", &html)
}
