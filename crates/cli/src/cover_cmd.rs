//! `basepos cover`: the fewest base stations for a surface too large for one base, with a path
//! for each (docs/method.md section 11). Exit status as `check`'s: 0 when one station paints
//! everything, 1 when it takes more (or some poses cannot be painted at all).

use std::path::PathBuf;

use anyhow::Result;
use anyhow::bail;
use basepos_commands::answer::MovingCover;
use basepos_commands::answer::{CoverOptions, cover_answer, moving_cover_answer};
use basepos_commands::map::MapPrefilter;
use basepos_commands::report_file::cover_report;
use basepos_commands::segment::Segment;
use basepos_commands::stations::{
    MANIFEST, StationWriting, passes_written, prepare_out_dir, programs_possible, write_stations,
};
use basepos_commands::text::{cover_text, moving_cover_text};
use clap::Args;

use crate::map_cmd::prefilter_for;
use crate::options::SegmentArgs;
use crate::output::{CoverOut, MovingCoverOut, to_json};
use crate::{Format, Outcome, load_segment, write_output};

/// `basepos cover` options.
#[derive(Args)]
pub struct CoverArgs {
    #[command(flatten)]
    pub segment: SegmentArgs,
    #[command(flatten)]
    pub cover: CoverOptions,
    /// Write each station's path (a CSV that `plan` reads), its `plan` JSON and, for a path, its
    /// RAPID module here.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    #[command(flatten)]
    pub rapid_options: basepos_commands::rapid_options::RapidArg,
}

/// Runs `basepos cover`.
pub fn run(a: CoverArgs) -> Result<Outcome> {
    a.cover.settings()?;
    crate::check_outputs(&[("--report", a.segment.report.as_deref())])?;
    let mut seg = load_segment(&a.segment, &a.segment.path)?;
    seg.settings.speed = a.cover.speed.settings(seg.settings.speed)?;
    if let Some(dir) = &a.out_dir {
        prepare_out_dir(dir).map_err(|e| anyhow::anyhow!("--out-dir {e}"))?;
        if let (true, Err(e)) = (seg.is_path(), a.rapid_options.load_for(&seg.model)) {
            note!("note: no station programs (station_NN.mod) will be written: {e}");
        }
    }
    let prefilter = prefilter_for(&seg.model, a.segment.map.as_deref(), false)?;
    let f = prefilter.as_ref().map(MapPrefilter::as_prefilter);
    if let Some(passes) = moving_cover_answer(&seg, &a.cover, f)? {
        return moving(&a, &seg, &passes);
    }
    let found = cover_answer(&seg, &a.cover, f)?;
    if let (Some(_), Err(e)) = (
        &a.out_dir,
        programs_possible(&a.rapid_options, &found.stations),
    ) {
        note!("note: {e}: no station programs (station_NN.mod); give --rapid-base wobj");
    }
    let files = match &a.out_dir {
        None => vec![None; found.stations.len()],
        Some(dir) => {
            let command = crate::command_line();
            let how = StationWriting {
                segment: &a.segment,
                rapid: &a.rapid_options,
                command: &command,
            };
            let written = write_stations(dir, &how, &seg, &found.stations, &crate::notes)
                .map_err(|e| anyhow::anyhow!("--out-dir {e}"))?;
            crate::wrote(&format!(
                "{} files in {} (--out-dir: {} stations, listed in {MANIFEST})",
                written.files,
                dir.display(),
                found.stations.len()
            ));
            written.paths.into_iter().map(Some).collect()
        }
    };
    let text = cover_text(&found, &files, seg.points.len());
    if let Some(path) = &a.segment.report {
        let page = cover_report(&seg, &found, text.clone(), crate::command_line());
        write_output(path, "--report", &page)?;
    }
    match a.segment.format {
        Format::Json | Format::Jsonl => say!("{}", to_json(&CoverOut::new(&found, &files))),
        Format::Text => crate::emit(&text),
    }
    Ok(if found.stations.len() == 1 && found.uncovered.is_empty() {
        Outcome::Done
    } else {
        Outcome::Infeasible
    })
}

/// `cover --moving`: the passes, their files and the answer.
fn moving(a: &CoverArgs, seg: &Segment, passes: &MovingCover) -> Result<Outcome> {
    if a.segment.report.is_some() {
        bail!("cover --moving has no report page yet: plan a pass with `plan --moving --report`");
    }
    let command = crate::command_line();
    let how = StationWriting {
        segment: &a.segment,
        rapid: &a.rapid_options,
        command: &command,
    };
    let motion = &a.cover.motion;
    let (files, written) = passes_written(
        a.out_dir.as_deref(),
        &how,
        seg,
        motion,
        passes,
        &crate::notes,
    )
    .map_err(|e| anyhow::anyhow!("--out-dir {e}"))?;
    if let Some(dir) = &a.out_dir {
        crate::wrote(&format!(
            "{written} files in {} (--out-dir: {} passes, listed in {MANIFEST})",
            dir.display(),
            passes.passes.len()
        ));
    }
    match a.segment.format {
        Format::Json | Format::Jsonl => say!("{}", to_json(&MovingCoverOut::new(passes, &files))),
        Format::Text => crate::emit(&moving_cover_text(passes, &files, seg.points.len())),
    }
    Ok(match (passes.passes.len(), passes.unpainted_from) {
        (1, None) => Outcome::Done,
        _ => Outcome::Infeasible,
    })
}
