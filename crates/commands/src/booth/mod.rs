//! `basepos booth BOOTH.toml` without a terminal (docs/booth.md): the booth file read, each
//! robot's segments (one per work, with the robot's and the work's `plan` keys) and map
//! loaded, the booth planned ([`basepos_booth::plan_booth`]), and its robot programs.

mod file;
mod programs;

pub use file::{
    BoothFile, MAX_BOOTH_FILE_BYTES, RobotEntry, WorkEntry, parse_booth_file, read_booth_file,
};
pub use programs::write_booth_modules;

use std::path::Path;
use std::sync::Arc;

use anyhow::{Result, bail};
pub use basepos_booth::BoothPlan;
use basepos_booth::{BoothRobot, BoothWork, plan_booth};
use basepos_planner::SurfacePoint;
use basepos_planner::candidates::{CandidateSet, YawRule};
use basepos_planner::plan::SearchSpace;
use basepos_planner::progress::ProgressHook;
use clap::Parser;

use crate::Notes;
use crate::map::{BuildProgress, MapPrefilter, prefilter_for};
use crate::robot::Model;
use crate::segment::{Segment, load_segment};
use file::Words;

/// A booth file and what it names, loaded.
pub struct LoadedBooth {
    /// The file.
    pub file: BoothFile,
    /// Each robot's segment of each work: `segments[robot][work]`.
    pub segments: Vec<Vec<Segment>>,
    /// Each robot's map.
    pub maps: Vec<Option<Arc<MapPrefilter>>>,
}

/// How a front end opens a robot's map (`map` key or the robot's cached map): the CLI with a
/// progress bar, Python from the maps its process has opened before.
pub type OpenMap<'a> = &'a dyn Fn(&Model, Option<&Path>) -> Result<Option<Arc<MapPrefilter>>>;

/// The CLI's map opener: [`prefilter_for`] with `progress` shown while a map is built.
pub fn open_map_with<'a>(
    notes: Notes<'a>,
    progress: BuildProgress<'a>,
) -> impl Fn(&Model, Option<&Path>) -> Result<Option<Arc<MapPrefilter>>> + 'a {
    move |model, explicit| Ok(prefilter_for(model, explicit, false, notes, progress)?.map(Arc::new))
}

/// The flag of a word (`--candidates` of `--candidates=rail:...`).
fn flag(word: &str) -> &str {
    word.split('=').next().unwrap_or(word)
}

/// The words of robot `r`'s segment of work `w`: the path, the robot's, the work's and the
/// cell's keys; a key given twice is refused.
fn segment_words(f: &BoothFile, r: usize, w: usize) -> Result<Vec<String>> {
    let (robot, work) = (&f.robots[r], &f.works[w]);
    for word in &robot.words {
        let twice = work
            .words
            .iter()
            .chain(&f.cell_words)
            .any(|x| flag(x) == flag(word));
        if twice && !matches!(flag(word), "--part" | "--obstacle") {
            bail!(
                "`{}` is given for [[robot]] {} and for [[work]] {} or [cell]: give it once",
                flag(word).trim_start_matches("--").replace('-', "_"),
                r + 1,
                w + 1
            );
        }
    }
    let mut words = vec![work.path.display().to_string()];
    words.extend(
        robot
            .words
            .iter()
            .chain(&work.words)
            .chain(&f.cell_words)
            .cloned(),
    );
    Ok(words)
}

/// Reads the booth file at `path` and everything it names; `notes` and the progress hook as
/// for a segment command, `open_map` for each robot's map.
pub fn load_booth(
    path: &Path,
    notes: Notes,
    progress: ProgressHook,
    open_map: OpenMap,
) -> Result<LoadedBooth> {
    let file = read_booth_file(path)?;
    if file.robots.is_empty() || file.works.is_empty() {
        bail!(
            "{}: a booth needs at least one [[robot]] and one [[work]]",
            path.display()
        );
    }
    let mut segments = Vec::with_capacity(file.robots.len());
    let mut maps = Vec::with_capacity(file.robots.len());
    for r in 0..file.robots.len() {
        let mut row = Vec::with_capacity(file.works.len());
        let mut map_args = None;
        for w in 0..file.works.len() {
            let at = format!(
                "{}: [[robot]] {} with [[work]] {}",
                path.display(),
                r + 1,
                w + 1
            );
            let words = segment_words(&file, r, w).map_err(|e| anyhow::anyhow!("{at}: {e}"))?;
            let a = Words::try_parse_from(&words)
                .map_err(|e| anyhow::anyhow!("{at}: {}", first_line(&e.to_string())))?
                .segment;
            let mut seg = load_segment(&a, &a.path, notes, progress.clone())
                .map_err(|e| anyhow::anyhow!("{at}: {e:#}"))?;
            if let Some(v) = file.speed_mm_s {
                seg.settings.speed.programmed_mm_s = v;
            }
            map_args.get_or_insert(a.map.clone());
            row.push(seg);
        }
        one_facing_yaw(&mut row);
        let explicit = map_args.expect("a booth has a work");
        maps.push(open_map(&row[0].model, explicit.as_deref())?);
        segments.push(row);
    }
    Ok(LoadedBooth {
        file,
        segments,
        maps,
    })
}

/// `yaw = "face"` on a rail: the one yaw that faces all the robot's works together (a carriage
/// does not turn its robot between works), given to every segment of the robot.
fn one_facing_yaw(row: &mut [Segment]) {
    let first = &row[0].settings;
    if !matches!(
        (&first.yaw, &first.candidates),
        (YawRule::Face, CandidateSet::Rail { .. })
    ) {
        return;
    }
    let all: Vec<SurfacePoint> = row.iter().flat_map(|s| s.points.iter().cloned()).collect();
    if let Some(yaw) = SearchSpace::rail_facing_yaw(&row[0].model, &all, &row[0].settings) {
        for s in row {
            s.settings.yaw = YawRule::Each(vec![yaw]);
        }
    }
}

/// Clap's error without its usage lines.
fn first_line(text: &str) -> String {
    text.lines()
        .next()
        .unwrap_or_default()
        .trim_start_matches("error: ")
        .to_string()
}

/// Plans a loaded booth.
pub fn booth_answer(b: &LoadedBooth) -> Result<BoothPlan> {
    let robots: Vec<BoothRobot> = b
        .file
        .robots
        .iter()
        .zip(&b.segments)
        .zip(&b.maps)
        .map(|((entry, segs), map)| BoothRobot {
            name: entry.name.clone(),
            robot: segs[0].model.clone(),
            settings: segs.iter().map(|s| s.settings.clone()).collect(),
            paints: (0..b.file.works.len())
                .map(|w| entry.works.as_ref().is_none_or(|l| l.contains(&w)))
                .collect(),
            prefilter: map.as_deref().map(MapPrefilter::as_prefilter),
            rail_speed_mm_s: entry.rail_speed_mm_s,
            rail_accel_mm_s2: entry.rail_accel_mm_s2,
        })
        .collect();
    let works: Vec<BoothWork> = b
        .file
        .works
        .iter()
        .zip(&b.segments[0])
        .map(|(w, s)| BoothWork {
            name: w.path.display().to_string(),
            points: s.points.clone(),
        })
        .collect();
    Ok(plan_booth(&robots, &works, b.file.clearance_mm)?)
}
