//! `--report FILE.html`: the command's answer as one self-contained HTML file
//! (`basepos-report`), written safely like every file we write.

use std::path::Path;

use anyhow::Result;
use basepos_planner::plan::{evaluate_base, strokes_of};
use basepos_planner::{SurfacePoint, Track};
use basepos_report::{Answer, Report, Station, render};
use nalgebra::Vector3;

use crate::segment::Segment;
use crate::write_output;

/// The command line as typed, each word quoted when it needs to be.
fn command_line() -> String {
    std::env::args()
        .enumerate()
        .map(|(i, a)| {
            let a = if i == 0 { "basepos".to_string() } else { a };
            if a.is_empty() || a.contains(|c: char| c.is_whitespace() || "'\"$\\`".contains(c)) {
                format!("'{}'", a.replace('\'', "'\\''"))
            } else {
                a
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A base's station for the report: its poses, and its track replanned on its own points
/// (`poses` of the segment, as the station's own path with its strokes).
pub fn station(
    seg: &Segment,
    label: String,
    poses: Vec<usize>,
    points: &[SurfacePoint],
    base_mm: Vector3<f64>,
    xi_star: Option<f64>,
) -> Station {
    let track: Option<Track> = evaluate_base(&seg.model, points, &seg.settings, &base_mm).ok();
    Station {
        label,
        poses,
        base_mm,
        track,
        xi_star,
    }
}

/// Writes the report of `answer` to `path`, with `summary` (the command's text answer).
pub fn write(path: &Path, seg: &Segment, summary: String, answer: Answer) -> Result<()> {
    let strokes = strokes_of(&seg.points);
    let html = render(&Report {
        command: command_line(),
        summary,
        model: &seg.model,
        points: &seg.points,
        standoff_mm: seg.settings.standoff_mm,
        strokes: &strokes,
        cell: seg.settings.cell.as_deref(),
        answer,
    });
    write_output(path, "--report", &html)
}
