//! `basepos cover`: the fewest base stations for a surface too large for one base, with a path
//! for each (docs/method.md section 11). Exit status as `check`'s: 0 when one station paints
//! everything, 1 when it takes more (or some poses cannot be painted at all).

use std::path::PathBuf;

use anyhow::Result;
use basepos_commands::answer::{CoverOptions, cover_answer};
use basepos_commands::stations::{
    MANIFEST, StationWriting, prepare_out_dir, programs_possible, write_stations,
};
use basepos_planner::cover::{Cover, SearchedBases};
use basepos_planner::{Order, Prefilter};
use clap::Args;

use crate::load_segment;
use crate::map_cmd::prefilter_for;
use crate::options::SegmentArgs;
use crate::output::{CoverOut, to_json};
use crate::{Format, Outcome};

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
        let path = seg.settings.track.order == Order::Path;
        if let (true, Err(e)) = (path, a.rapid_options.load_for(&seg.model)) {
            note!("note: no station programs (station_NN.mod) will be written: {e}");
        }
    }
    let prefilter = prefilter_for(&seg.model, a.segment.map.as_deref(), false)?;
    let f = prefilter.as_ref().map(|f| f as &dyn Prefilter);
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
        crate::report::write(
            path,
            &seg,
            text.clone(),
            basepos_report::Answer::Cover(&found),
        )?;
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

/// `cover`'s answer for people.
fn cover_text(found: &Cover, files: &[Option<PathBuf>], poses: usize) -> String {
    let mut t = String::new();
    let minimal = found.lower_bound == found.stations.len();
    put!(
        t,
        "{} station(s) for {poses} poses ({}; lower bound {}), platform travel {:.0} mm ({:.0} ms)",
        found.stations.len(),
        if minimal {
            "minimal"
        } else {
            "not proven minimal"
        },
        found.lower_bound,
        found.travel_mm,
        found.timing_ms
    );
    for (k, (s, f)) in found.stations.iter().zip(files).enumerate() {
        let p = s.base.position_mm;
        put!(
            t,
            "  station {:>2}: {:>4} poses  base {:.1} {:.1} {:.1} mm{}  xi* {}{}",
            k + 1,
            s.poses.len(),
            p.x,
            p.y,
            p.z,
            crate::plan_text::yaw_text(s.base.yaw_deg),
            s.xi_star.map_or("-".into(), |x| format!("{x:.4}")),
            f.as_ref()
                .map_or(String::new(), |f| format!("  {}", f.display()))
        );
    }
    if found.stations.iter().any(|s| s.xi_star.is_none()) {
        put!(
            t,
            "  xi* -: the station's base came from the cover's pool (bases that reach many poses at once), so it is scored alone, not ranked against a grid; its plan.json has its criteria"
        );
    }
    if !found.uncovered.is_empty() {
        put!(
            t,
            "  {} poses cannot be painted from {}: {}",
            found.uncovered.len(),
            searched_words(found),
            basepos_commands::output::index_ranges(&found.uncovered)
        );
    }
    t
}

/// The bases a cover searched, as the text names them ("none of the rail's 71 positions").
fn searched_words(found: &Cover) -> String {
    let yaw = found.stations.first().map_or(String::new(), |s| {
        format!(" at yaw {:.0} deg", s.base.yaw_deg)
    });
    match found.searched {
        SearchedBases::ConeGrids => "any candidate of their patch's cone grid (--grid)".into(),
        SearchedBases::Rail(n) => format!("any of the rail's {n} positions{yaw}"),
        SearchedBases::Lattice(n) => format!("any of the box's {n} lattice bases"),
        SearchedBases::Listed(n) => format!("any of the {n} listed bases"),
    }
}
