//! `basepos plan A.csv B.csv DIR ...`: many segments in one process. The robot, the meshes and
//! the map are loaded once; each segment is planned as `plan` would plan it alone, and
//! answered as a text block or one JSON line (JSON Lines, with its `path`). A segment whose
//! file cannot be read gets its error in its place, and the batch goes on.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use basepos_commands::answer::search_plan;
use basepos_commands::map::MapPrefilter;
use basepos_commands::text::plan_text;

use crate::map_cmd::prefilter_for;
use crate::output::{BatchLine, PlanOut, to_json};
use crate::plan_args::{PlanArgs, plan_segment};
use crate::{Format, Outcome};

/// The path files of the arguments, in order: files as given, each folder's `.csv` and `.pcd`
/// entries sorted by name. An entry that is not a regular file (a FIFO, a dangling link) is
/// kept, so that its row says what is wrong with it; a folder without any is said and passed
/// over; none at all is an error.
pub fn path_files(args: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for a in args {
        if !a.is_dir() {
            out.push(a.clone());
            continue;
        }
        let mut found: Vec<PathBuf> = std::fs::read_dir(a)
            .map_err(|e| anyhow::anyhow!("{}: {e}", a.display()))?
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                !p.is_dir()
                    && p.extension().is_some_and(|x| {
                        x.eq_ignore_ascii_case("csv") || x.eq_ignore_ascii_case("pcd")
                    })
            })
            .collect();
        found.sort();
        if found.is_empty() {
            note!(
                "note: {}: no .csv or .pcd path file in this folder",
                a.display()
            );
        }
        out.extend(found);
    }
    if out.is_empty() {
        bail!("no path file to plan in the folders given");
    }
    Ok(out)
}

/// Whether `a` asks for a batch: more than one path, or a folder.
pub fn is_batch(a: &PlanArgs) -> bool {
    !a.more.is_empty() || a.segment.path.is_dir()
}

/// Runs a batch of `plan`s (see the module). Exit status 0 when every segment was planned (a
/// segment with no feasible base included), 2 when any file could not be read.
pub fn run(a: &PlanArgs) -> Result<Outcome> {
    for (given, option) in [
        (a.plan.base.is_some(), "--base"),
        (a.rapid.is_some(), "--rapid"),
        (a.joints_out.is_some(), "--joints-out"),
        (a.segment.report.is_some(), "--report"),
    ] {
        if given {
            bail!(
                "{option} writes one segment's answer: with several paths, run it one path at a time"
            );
        }
    }
    if a.plan.motion.any() {
        bail!(
            "--moving and --conveyor plan one segment's pass: with several paths, run it one path at a time"
        );
    }
    let mut all = vec![a.segment.path.clone()];
    all.extend(a.more.iter().cloned());
    let paths = path_files(&all)?;
    // The first readable segment loads the robot and the meshes; the others reuse them.
    let mut first: Option<crate::segment::Segment> = None;
    let mut prefilter = None;
    let mut failed = false;
    for path in &paths {
        let seg = match &first {
            Some(f) => f.with_path(&a.segment, path, &crate::notes),
            None => plan_segment(a, path),
        };
        let seg = match seg {
            Ok(s) => s,
            Err(e) => {
                failed = true;
                answer_error(a.segment.format, path, &format!("{e:#}"));
                continue;
            }
        };
        if prefilter.is_none() {
            prefilter = Some(prefilter_for(
                &seg.model,
                a.segment.map.as_deref(),
                a.plan.no_map,
            )?);
        }
        let f = prefilter
            .as_ref()
            .and_then(|p| p.as_ref())
            .map(MapPrefilter::as_prefilter);
        let p = search_plan(&seg, f);
        match a.segment.format {
            Format::Json | Format::Jsonl => {
                let source = seg.model.axes().map(|x| x.source.as_str());
                let cell = seg.settings.cell.as_deref();
                let line = BatchLine {
                    path: path.display().to_string(),
                    error: None,
                    plan: Some(
                        PlanOut::new(&p, a.plan.top, a.plan.all, source, cell)
                            .with_mesh_time(seg.mesh_ms),
                    ),
                };
                say!("{}", to_json(&line));
            }
            Format::Text => {
                say!(
                    "== {}",
                    basepos_outfile::escape::one_line(&path.display().to_string())
                );
                crate::emit(&plan_text(&p, a.plan.top, a.plan.all, &seg));
            }
        }
        first.get_or_insert(seg);
    }
    Ok(if failed {
        Outcome::BadInput
    } else {
        Outcome::Done
    })
}

/// A segment that could not be planned, in its place in the answer.
fn answer_error(format: Format, path: &Path, error: &str) {
    match format {
        Format::Json | Format::Jsonl => say!(
            "{}",
            to_json(&BatchLine {
                path: path.display().to_string(),
                error: Some(error.to_string()),
                plan: None,
            })
        ),
        Format::Text => {
            say!(
                "== {}",
                basepos_outfile::escape::one_line(&path.display().to_string())
            );
            say!("error: {}", basepos_outfile::escape::one_line(error));
        }
    }
}
