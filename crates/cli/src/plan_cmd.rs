//! `basepos plan`: the best base position for a path segment (method sections 2, 4-7 and 10).
//! Parses the options, calls the planner, prints and writes what it answered.

use std::path::Path;

use anyhow::{Context, Result};
use basepos_commands::answer::{PlanAnswer, plan_answer};
use basepos_commands::rapid_options::plan_module;
use basepos_planner::speed::SpeedProfile;
use basepos_planner::{Prefilter, Track};

use crate::map_cmd::prefilter_for;
use crate::output::joints_deg;
use crate::plan_args::{PlanArgs, plan_segment};
use crate::plan_text::{given_base_text, plan_text, refined_text};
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
    let f = prefilter.as_ref().map(|f| f as &dyn Prefilter);
    let answer = plan_answer(&a.segment, &seg, &a.plan, f)?;
    write_files(&a, &seg, &answer)?;
    let text = match &answer {
        PlanAnswer::Searched { plan, refined } => {
            let text = plan_text(plan, a.plan.top, a.plan.all, &seg);
            if let Some(path) = &a.segment.report {
                let top = a.plan.top;
                let refined = refined.as_ref().and_then(|(r, _)| r.as_ref());
                let shown = basepos_report::Answer::Plan { plan, top, refined };
                crate::report::write(path, &seg, text.clone(), shown)?;
            }
            let extra = refined
                .as_ref()
                .map_or(String::new(), |(r, ms)| refined_text(plan, r.as_ref(), *ms));
            text + &extra
        }
        PlanAnswer::Given {
            given,
            yaw_deg,
            grid,
            ..
        } => given_base_text(given, *yaw_deg, grid.as_ref(), seg.settings.cell.as_deref()),
    };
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
        match answer.planned() {
            Some((_, _, track, speed)) => {
                write_output(out, "--joints-out", &track_csv(track, speed))?
            }
            None => note!(
                "note: no feasible base, so no track: nothing written to {}",
                out.display()
            ),
        }
    }
    Ok(())
}

/// A track as CSV (`t_s,pose,q1..q6`: time at the pose, s, then degrees).
fn track_csv(track: &Track, speed: Option<&SpeedProfile>) -> String {
    let mut csv = String::from("t_s,pose,q1,q2,q3,q4,q5,q6\n");
    for (i, row) in joints_deg(track).iter().enumerate() {
        let v: Vec<String> = row.iter().map(|x| format!("{x:.6}")).collect();
        let t = speed.map_or(String::new(), |s| format!("{:.4}", s.pose_times_s[i]));
        csv.push_str(&format!("{t},{i},{}\n", v.join(",")));
    }
    csv
}
