//! `basepos plan`: the best base position for a path segment (method sections 2, 4-7 and 10).
//! Parses the options, calls the planner, prints and writes what it answered.

use std::path::Path;

use anyhow::{Context, Result};
use basepos_commands::answer::{PlanAnswer, plan_answer};
use basepos_commands::map::MapPrefilter;
use basepos_commands::rapid_options::plan_module;
use basepos_commands::report_file::plan_report;
use basepos_commands::text::{moving_text, plan_text};

use crate::map_cmd::prefilter_for;
use crate::plan_args::{PlanArgs, plan_segment};
use crate::segment::Segment;
use crate::{Format, Outcome, write_output};

/// Runs `basepos plan`.
pub fn run(a: PlanArgs) -> Result<Outcome> {
    a.check()?;
    if crate::batch::is_batch(&a) {
        return crate::batch::run(&a);
    }
    let seg = plan_segment(&a, &a.segment.path)?;
    if a.rapid.is_some() {
        a.rapid_options.load_for(&seg.model).context("--rapid")?;
    }
    let prefilter = match a.plan.searches(&a.segment) {
        true => prefilter_for(&seg.model, a.segment.map.as_deref(), a.plan.no_map)?,
        false => None,
    };
    let f = prefilter.as_ref().map(MapPrefilter::as_prefilter);
    let answer = plan_answer(&a.segment, &seg, &a.plan, f)?;
    write_files(&a, &seg, &answer)?;
    let text = answer.text(&seg, &a.plan);
    if let Some(path) = &a.segment.report {
        // The page's summary is the ranking, without the refined base printed after it.
        let summary = match &answer {
            PlanAnswer::Searched { plan, .. } => plan_text(plan, a.plan.top, a.plan.all, &seg),
            PlanAnswer::Moving(m) => {
                plan_text(&m.plan, a.plan.top, a.plan.all, &seg) + &moving_text(m)
            }
            PlanAnswer::Given { .. } => text.clone(),
        };
        if let Some(page) = plan_report(&seg, &answer, a.plan.top, summary, crate::command_line()) {
            write_output(path, "--report", &page)?;
        }
    }
    match a.segment.format {
        Format::Json | Format::Jsonl => summary(&a, &(answer.json(&seg, &a.plan) + "\n")),
        Format::Text => summary(&a, &text),
    }
    // Nothing feasible is the answer "infeasible", as `check` says it.
    Ok(match answer.planned() {
        Some(_) => Outcome::Done,
        None => Outcome::Infeasible,
    })
}

/// The answer on standard output, or on standard error when a file goes to standard output
/// (`-`), so that each stream holds one output.
fn summary(a: &PlanArgs, text: &str) {
    let dash = Path::new("-");
    let files = [&a.joints_out, &a.rapid, &a.segment.report];
    if files.iter().any(|f| f.as_deref() == Some(dash)) {
        crate::tell(text);
    } else {
        crate::emit(text);
    }
}

/// `--rapid` and `--joints-out` for the planned base, or a note that there is none.
fn write_files(a: &PlanArgs, seg: &Segment, answer: &PlanAnswer) -> Result<()> {
    if let Some(out) = &a.rapid {
        let origin = crate::command_line();
        match plan_module(seg, answer, &a.rapid_options, &origin).context("--rapid")? {
            Some(module) => write_output(out, "--rapid", &module)?,
            None => note!(
                "note: no feasible base, so no program: nothing written to {}",
                out.display()
            ),
        }
    }
    if let Some(out) = &a.joints_out {
        match answer.joints_csv() {
            Some(csv) => write_output(out, "--joints-out", &csv)?,
            None => note!(
                "note: no feasible base, so no track: nothing written to {}",
                out.display()
            ),
        }
    }
    Ok(())
}
