//! `basepos check`: does the segment fit one base position, and if not, how to cut it
//! (method section 9). Exit status 0 when feasible, 1 when infeasible.

use anyhow::Result;
use basepos_commands::answer::check_answer;
use basepos_commands::map::MapPrefilter;
use basepos_commands::report_file::check_report;
use basepos_commands::text::check_text;

use crate::map_cmd::prefilter_for;
use crate::options::SegmentArgs;
use crate::output::{CheckOut, to_json};
use crate::{Format, Outcome, load_segment, write_output};

/// Runs `basepos check`.
pub fn run(a: SegmentArgs) -> Result<Outcome> {
    crate::check_outputs(&[("--report", a.report.as_deref())])?;
    let seg = load_segment(&a, &a.path)?;
    let prefilter = prefilter_for(&seg.model, a.map.as_deref(), false)?;
    let c = check_answer(&seg, prefilter.as_ref().map(MapPrefilter::as_prefilter));
    let text = check_text(&c, &seg);
    if let Some(path) = &a.report {
        let page = check_report(&seg, &c, text.clone(), crate::command_line());
        write_output(path, "--report", &page)?;
    }
    match a.format {
        Format::Json | Format::Jsonl => say!(
            "{}",
            to_json(&CheckOut::new(&c, seg.settings.cell.as_deref()))
        ),
        Format::Text => crate::emit(&text),
    }
    Ok(if c.feasible() {
        Outcome::Done
    } else {
        Outcome::Infeasible
    })
}
