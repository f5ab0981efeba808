//! The files of a cover's stations in an output folder (`cover --out-dir`, Python's
//! `cover(..., out_dir=)`): each station's path (`station_NN.csv`, the input's own rows, which
//! `plan` reads with the same options), its plan (`station_NN.plan.json`) and, for a path, its
//! RAPID module (`station_NN.mod`), with a manifest of what was written, all written as one set.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use basepos_outfile::escape::shell_word;
use basepos_planner::Order;
use basepos_planner::cover::Station;
use basepos_planner::path_writer::{PathSource, write_points};
use basepos_planner::plan::evaluate_base;
use clap::ValueEnum;

use crate::Notes;
use crate::options::SegmentArgs;
use crate::output::{GivenBaseOut, MovingOut, PlanOut, to_json};
use crate::rapid_options::{ProgrammedPass, RapidArg, module_of};
use crate::segment::Segment;
use basepos_planner::moving::MovingCover;

/// What the station files are written with: the segment's options (for each file's `plan`
/// line), the robot program's, and the command that made them (for the headers).
pub struct StationWriting<'a> {
    /// The segment's options.
    pub segment: &'a SegmentArgs,
    /// The robot program's options.
    pub rapid: &'a RapidArg,
    /// The command as typed (or the Python call), for the files' headers.
    pub command: &'a str,
}

/// What [`write_stations`] wrote: each station's path file, and how many files in all.
pub struct Written {
    /// The path file of each station, in station order.
    pub paths: Vec<PathBuf>,
    /// The files written (the manifest included).
    pub files: usize,
}

/// The name of a value of an option's enum, as the option takes it.
fn option_name<T: ValueEnum>(v: &T) -> String {
    v.to_possible_value()
        .map_or_else(String::new, |p| p.get_name().to_string())
}

/// The option words that plan a station's file with the settings the cover used.
fn plan_options(a: &SegmentArgs, seg: &Segment) -> String {
    let s = &seg.settings;
    let g = &s.grid;
    let mut o = format!(
        "--standoff {} --grid {},{},{} --radii {},{} --max-joint-step {} --spray {}",
        s.standoff_mm,
        g.k,
        g.l,
        g.q,
        g.r_min_mm,
        g.r_max_mm,
        a.max_joint_step,
        option_name(&a.spray)
    );
    let mut word = |w: String| o.push_str(&format!(" {}", shell_word(w.as_ref())));
    if let Some(b) = &s.platform {
        let (lo, hi) = (b.min_mm, b.max_mm);
        word(format!(
            "--platform={},{},{},{},{},{}",
            lo.x, hi.x, lo.y, hi.y, lo.z, hi.z
        ));
    }
    if a.candidates != "cone" {
        word(format!("--candidates={}", a.candidates));
    }
    if let Some(y) = &a.yaw {
        word(format!("--yaw={y}"));
    }
    if let Some(m) = a.mount {
        word(format!("--mount={}", option_name(&m)));
    }
    for w in a.robot.words() {
        word(w);
    }
    if s.track.order == Order::Targets {
        word("--targets".into());
    }
    // A cloud's stations are written in mm, the CSV default; a CSV's keep the unit asked.
    if let (Some(u), Some(_)) = (a.units, &seg.csv_text) {
        word(format!("--units={}", option_name(&u)));
    }
    for (flag, files) in [("--part", &a.part), ("--obstacle", &a.obstacle)] {
        for f in files {
            word(format!("{flag}={}", f.display()));
        }
    }
    if let Some(cell) = &s.cell {
        word(format!("--clearance={}", cell.clearance_mm()));
        word(format!("--mesh-units={}", option_name(&a.mesh_units)));
    }
    if a.self_collision {
        word("--self-collision".into());
    }
    if let Some(mm) = a.max_gap {
        word(format!("--max-gap={mm}"));
    }
    word(format!("--speed={}", s.speed.programmed_mm_s));
    if s.speed.run_up_mm > 0.0 {
        word(format!("--run-up={}", s.speed.run_up_mm));
    }
    o
}

/// Where a segment's points came from, for writing a part of them as a path file.
fn source_of(seg: &Segment) -> PathSource<'_> {
    match &seg.csv_text {
        Some(text) => PathSource::Csv(text),
        None => PathSource::Cloud,
    }
}

/// The `--out-dir` folder, checked before any work: made when missing (its parent must
/// exist), refused when it is something else, and a station file in it checked writable.
pub fn prepare_out_dir(dir: &Path) -> Result<()> {
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => bail!("{}: is a file, not a folder", dir.display()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => std::fs::create_dir(dir)
            .map_err(|e| anyhow::anyhow!("{}: cannot be made: {e}", dir.display()))?,
        Err(e) => bail!("{}: {e}", dir.display()),
    }
    basepos_outfile::check_writable(&dir.join("station_01.csv")).map_err(|e| anyhow::anyhow!("{e}"))
}

/// The file in an `--out-dir` folder that lists the files `cover` wrote there (one name a
/// line after its comment): the next cover removes those it does not write again, and never
/// a file that is not listed.
pub const MANIFEST: &str = "cover-files.txt";

/// The names the manifest in `dir` lists (none without one).
fn listed_files(dir: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) else {
        return Vec::new();
    };
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .filter(|l| !l.contains('/') && *l != MANIFEST && !l.starts_with('.'))
        .map(String::from)
        .collect()
}

/// The manifest of the files `written` in a folder.
fn manifest(written: &[(PathBuf, String)]) -> String {
    let mut text = String::from(
        "# The files basepos cover wrote in this folder; the next cover removes those it does not write again.\n",
    );
    for (f, _) in written {
        if let Some(name) = f.file_name() {
            text.push_str(&basepos_outfile::escape::one_line(&name.to_string_lossy()));
            text.push('\n');
        }
    }
    text
}

/// The files of an earlier cover in `dir` (by its manifest) that this cover does not write.
fn stale_station_files(dir: &Path, written: &[(PathBuf, String)]) -> Vec<PathBuf> {
    let mut stale: Vec<PathBuf> = listed_files(dir)
        .into_iter()
        .map(|name| dir.join(name))
        .filter(|p| !written.iter().any(|(f, _)| f.file_name() == p.file_name()))
        .filter(|p| std::fs::symlink_metadata(p).is_ok_and(|m| m.is_file()))
        .collect();
    stale.sort();
    stale
}

/// Whether the stations can have robot programs where `--rapid-base` puts the base: on a rail,
/// only at one yaw ([`basepos_rapid::one_turn_on_a_rail`]).
pub fn programs_possible(
    rapid: &RapidArg,
    stations: &[Station],
) -> Result<(), basepos_rapid::RapidError> {
    let yaws: Vec<f64> = stations.iter().map(|s| s.base.yaw_deg).collect();
    basepos_rapid::one_turn_on_a_rail(rapid.rapid_base.into(), &yaws)
}

/// The files of each station: `station_NN.csv` (its path, which `plan` reads with the same
/// options), `station_NN.plan.json` (its plan) and, for a path, `station_NN.mod`; with the
/// path files.
fn station_files(
    dir: &Path,
    a: &StationWriting,
    seg: &Segment,
    stations: &[Station],
) -> (Vec<(PathBuf, String)>, Vec<PathBuf>) {
    let options = plan_options(a.segment, seg);
    let path_source = source_of(seg);
    let command = a.command;
    // A path station's robot program (a target set has no order to program), when the tool's
    // load is known and the stations can share where the base goes.
    let possible = programs_possible(a.rapid, stations).is_ok();
    let load = a.rapid.load_for(&seg.model).ok().filter(|_| possible);
    let source = seg.model.axes().map(|x| x.source.as_str());
    let cell = seg.settings.cell.as_deref();
    let (mut out, mut paths) = (Vec::new(), Vec::new());
    for (k, s) in stations.iter().enumerate() {
        let name = |ext: &str| dir.join(format!("station_{:02}.{ext}", k + 1));
        let file = name("csv");
        // A station whose base its own plan finds is planned again by `plan`; one whose base
        // came from the cover's pool is scored again at that base (`--base`).
        let pool_base = s.xi_star.is_none().then(|| {
            let b = &s.base;
            let p = b.position_mm;
            format!(" --base={},{},{},{}", p.x, p.y, p.z, b.yaw_deg)
        });
        let comments = format!(
            "# Station {} of {}, {} poses of the input, written by: {command}\n# Plan it with: basepos plan {}{} {options}\n",
            k + 1,
            stations.len(),
            s.poses.len(),
            shell_word(file.as_os_str()),
            pool_base.as_deref().unwrap_or(""),
        );
        out.push((
            file.clone(),
            write_points(path_source, &s.points, &comments),
        ));
        let json = match &pool_base {
            None => to_json(&PlanOut::new(&s.plan, 10, false, source, cell)),
            Some(_) => {
                let turned = seg.model.with_base_yaw(s.base.yaw_deg);
                let given =
                    evaluate_base(&turned, &s.points, &seg.settings, &s.base.position_mm, None);
                to_json(&GivenBaseOut::new(&given, s.base.yaw_deg, None, cell))
            }
        } + "\n";
        out.push((name("plan.json"), json));
        if let (Some(track), Order::Path, Some(_)) = (&s.track, seg.settings.track.order, &load) {
            let station = ProgrammedPass {
                name: &format!("Station{:02}", k + 1),
                base_mm: s.base.position_mm,
                yaw_deg: s.base.yaw_deg,
                track,
                motion: None,
            };
            let origin = format!("{command}, station {}", k + 1);
            if let Ok(module) = module_of(seg, &s.points, &station, a.rapid, &origin) {
                out.push((name("mod"), module));
            }
        }
        paths.push(file);
    }
    (out, paths)
}

/// Writes every station's files and the folder's manifest, all or nothing
/// ([`basepos_outfile::write_set`]: a reader sees the old set or the new one). Then removes
/// the files an earlier cover wrote there (by its manifest) and this one did not (saying so).
/// Returns the path files.
pub fn write_stations(
    dir: &Path,
    a: &StationWriting,
    seg: &Segment,
    stations: &[Station],
    notes: Notes,
) -> Result<Written> {
    let (files, paths) = station_files(dir, a, seg, stations);
    write_in(dir, files, paths, notes)
}

/// The files of each pass of a moving cover: `pass_NN.csv` (its path, which `plan --moving`
/// reads with the same options), `pass_NN.plan.json` (its plan) and `pass_NN.mod` (its
/// program, the rail along the pass), when the tool's load is known; with the path files.
fn pass_files(
    dir: &Path,
    a: &StationWriting,
    seg: &Segment,
    motion: &crate::motion_args::MotionArgs,
    cover: &MovingCover,
) -> (Vec<(PathBuf, String)>, Vec<PathBuf>) {
    let mut options = plan_options(a.segment, seg) + " --moving";
    if let Some(r) = cover.passes.first().and_then(|p| p.plan.motion.rail) {
        options += &format!(
            " --rail-speed={} --rail-accel={}",
            r.speed_mm_s, r.accel_mm_s2
        );
    }
    if motion.rail_monotone {
        options += " --rail-monotone";
    }
    let (source, command) = (source_of(seg), a.command);
    let axes = seg.model.axes().map(|x| x.source.as_str());
    let cell = seg.settings.cell.as_deref();
    let (mut out, mut paths) = (Vec::new(), Vec::new());
    for (k, p) in cover.passes.iter().enumerate() {
        let name = |ext: &str| dir.join(format!("pass_{:02}.{ext}", k + 1));
        let file = name("csv");
        let comments = format!(
            "# Pass {} of {}, poses {}-{} of the input, written by: {command}\n# Plan it with: basepos plan {} {options}\n",
            k + 1,
            cover.passes.len(),
            p.poses.start,
            p.poses.end - 1,
            shell_word(file.as_os_str()),
        );
        let points = &seg.points[p.poses.clone()];
        out.push((file.clone(), write_points(source, points, &comments)));
        let json =
            PlanOut::new(&p.plan.plan, 10, false, axes, cell).with_moving(MovingOut::new(&p.plan));
        out.push((name("plan.json"), to_json(&json) + "\n"));
        if let Some(best) = p.plan.plan.best() {
            let pass = ProgrammedPass {
                name: &format!("Pass{:02}", k + 1),
                base_mm: best.candidate.position_mm,
                yaw_deg: best.candidate.yaw_deg,
                track: &best.feasible.track,
                motion: best.feasible.motion.as_deref(),
            };
            let origin = format!("{command}, pass {}", k + 1);
            if let Ok(module) = module_of(seg, points, &pass, a.rapid, &origin) {
                out.push((name("mod"), module));
            }
        }
        paths.push(file);
    }
    (out, paths)
}

/// Writes every pass's files of a moving cover and the folder's manifest, as
/// [`write_stations`] does for stations.
pub fn write_passes(
    dir: &Path,
    a: &StationWriting,
    seg: &Segment,
    motion: &crate::motion_args::MotionArgs,
    cover: &MovingCover,
    notes: Notes,
) -> Result<Written> {
    let (files, paths) = pass_files(dir, a, seg, motion, cover);
    write_in(dir, files, paths, notes)
}

/// The passes' path files (in pass order) and how many files were written: with `dir`, by
/// [`write_passes`]; without, none.
pub fn passes_written(
    dir: Option<&Path>,
    a: &StationWriting,
    seg: &Segment,
    motion: &crate::motion_args::MotionArgs,
    cover: &MovingCover,
    notes: Notes,
) -> Result<(Vec<Option<String>>, usize)> {
    let Some(dir) = dir else {
        return Ok((vec![None; cover.passes.len()], 0));
    };
    let written = write_passes(dir, a, seg, motion, cover, notes)?;
    let paths = written.paths.iter().map(|p| Some(p.display().to_string()));
    Ok((paths.collect(), written.files))
}

/// Writes `files` in `dir` with its manifest, all or nothing, then removes what an earlier
/// cover wrote there and this one did not.
fn write_in(
    dir: &Path,
    files: Vec<(PathBuf, String)>,
    paths: Vec<PathBuf>,
    notes: Notes,
) -> Result<Written> {
    let stale = stale_station_files(dir, &files);
    let mut set: Vec<(PathBuf, Vec<u8>)> = files
        .iter()
        .map(|(f, text)| (f.clone(), text.clone().into_bytes()))
        .collect();
    set.push((dir.join(MANIFEST), manifest(&files).into_bytes()));
    basepos_outfile::write_set(&set)
        .map_err(|e| anyhow::anyhow!("{e}; no station file was changed"))?;
    for stale in stale {
        if std::fs::remove_file(&stale).is_ok() {
            notes(&format!(
                "note: removed {}, left by an earlier cover",
                stale.display()
            ));
        }
    }
    Ok(Written {
        paths,
        files: set.len(),
    })
}
