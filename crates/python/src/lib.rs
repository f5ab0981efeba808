//! The Python package `basepos`: the planner's commands from Python, with the CLI's options
//! as keyword arguments and the CLI's JSON answers as dicts (docs/python.md). The work runs in
//! Rust without the GIL; the reachability map is opened once per process.

mod arrays;
mod errors;
mod maps;
mod options;
mod path;
mod robot;
mod score;

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;
use basepos_commands::answer::{
    CoverOptions, PlanOptions, cover_answer, cover_json, moving_cover_answer, plan_answer,
};
use basepos_commands::map::MapPrefilter;
use basepos_commands::options::SegmentArgs;
use basepos_commands::output::{CheckOut, joints_deg, to_json};
use basepos_commands::segment::{Segment, SegmentFile, load_segment, segment_of};
use clap::Parser;
use numpy::PyArray2;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{Notes, to_py};

/// `plan`'s options: the segment's and the plan's, as `basepos plan` takes them.
#[derive(Parser)]
#[command(name = "plan")]
struct PlanCall {
    #[command(flatten)]
    segment: SegmentArgs,
    #[command(flatten)]
    plan: PlanOptions,
    #[command(flatten)]
    rapid_options: basepos_commands::rapid_options::RapidArg,
    /// The ABB RAPID module of the planned base, written here (as `plan --rapid`).
    #[arg(long)]
    rapid: Option<PathBuf>,
}

/// `check`'s options, as `basepos check` takes them.
#[derive(Parser)]
#[command(name = "check")]
struct CheckCall {
    #[command(flatten)]
    segment: SegmentArgs,
}

/// `cover`'s options, as `basepos cover` takes them.
#[derive(Parser)]
#[command(name = "cover")]
struct CoverCall {
    #[command(flatten)]
    segment: SegmentArgs,
    #[command(flatten)]
    cover: CoverOptions,
    #[command(flatten)]
    rapid_options: basepos_commands::rapid_options::RapidArg,
    /// The folder for each station's files (as `cover --out-dir`).
    #[arg(long)]
    out_dir: Option<PathBuf>,
}

/// The path a call plans: a file to read, or a `basepos.Path` read before.
enum Input {
    /// A path file.
    File(PathBuf),
    /// Points read before, and their name.
    Read(String, Arc<SegmentFile>),
}

impl Input {
    /// The `path` argument: a `basepos.Path`, or a file name (str or os.PathLike).
    fn of(path: &Bound<'_, PyAny>) -> PyResult<Input> {
        if let Ok(p) = path.cast::<path::Path>() {
            let p = p.get();
            return Ok(Input::Read(p.name.clone(), p.read.clone()));
        }
        let file: PathBuf = path.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "path: give a basepos.Path or a path file's name (str or os.PathLike)",
            )
        })?;
        Ok(Input::File(file))
    }

    /// The command's words: its name, the path, the keyword options.
    fn words(&self, command: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
        let path = match self {
            Input::File(f) => f.display().to_string(),
            Input::Read(name, _) => name.clone(),
        };
        options::words(&[command.to_string(), path], options)
    }

    /// The segment of a call with the segment options `a`.
    fn segment(&self, a: &SegmentArgs, notes: &Notes) -> anyhow::Result<Segment> {
        let sink = |t: &str| notes.say(t);
        let quiet = Default::default();
        match self {
            Input::File(f) => load_segment(a, f, &sink, quiet),
            Input::Read(name, read) => {
                if a.units.is_some() {
                    anyhow::bail!(
                        "units: this Path was read already: give units to read_path or Path.from_arrays"
                    );
                }
                let read = SegmentFile::clone(read);
                segment_of(a, read, std::path::Path::new(name), &sink, quiet)
            }
        }
    }
}

/// A JSON text as Python objects (`json.loads`).
fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Runs `work` without the GIL, then raises its notes as warnings and its error as an
/// exception.
fn detached<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&Notes) -> anyhow::Result<T> + Send,
) -> PyResult<T> {
    let notes = Notes::default();
    let done = py.detach(|| work(&notes));
    notes.warn(py)?;
    done.map_err(to_py)
}

/// The best base for a path segment, as `basepos plan --format json` answers it; with
/// `joints=True`, a pair (answer, track) where track is the best base's joint values, (n, 6)
/// degrees, or None.
#[pyfunction]
#[pyo3(signature = (path, *, joints=false, **options))]
fn plan<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    joints: bool,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let input = Input::of(path)?;
    let call: PlanCall = options::parse(&input.words("plan", options)?)?;
    let (json, track) = detached(py, |notes| {
        let mut seg = input.segment(&call.segment, notes)?;
        seg.settings.speed = call.plan.speed_settings(seg.settings.speed)?;
        let (a, o) = (&call.segment, &call.plan);
        let map = match o.searches(a) {
            true => maps::prefilter(&seg.model, a.map.as_deref(), o.no_map, &|t| notes.say(t))?,
            false => None,
        };
        let answer = plan_answer(a, &seg, o, map.as_deref().map(MapPrefilter::as_prefilter))?;
        if let Some(out) = &call.rapid {
            write_module(&seg, &answer, &call, out, notes)?;
        }
        let track = answer.planned().map(|(_, _, t, _)| joints_deg(t));
        Ok((answer.json(&seg, o), track))
    })?;
    let answer = from_json(py, &json)?;
    if !joints {
        return Ok(answer);
    }
    let track = track.map(|rows| {
        let a = Array2::from_shape_fn((rows.len(), 6), |(i, j)| rows[i][j]);
        PyArray2::from_owned_array(py, a).into_any()
    });
    Ok((answer, track).into_pyobject(py)?.into_any())
}

/// `rapid=FILE`: the planned base's module written there atomically (as `plan --rapid`), or a
/// note that no base is feasible.
fn write_module(
    seg: &basepos_commands::segment::Segment,
    answer: &basepos_commands::answer::PlanAnswer,
    call: &PlanCall,
    out: &std::path::Path,
    notes: &Notes,
) -> anyhow::Result<()> {
    let origin = "basepos.plan (Python)";
    let module =
        basepos_commands::rapid_options::plan_module(seg, answer, &call.rapid_options, origin)
            .context("rapid")?;
    match module {
        Some(m) => basepos_outfile::write_bytes(out, m.as_bytes())
            .map_err(|e| anyhow::anyhow!("rapid: {e}")),
        None => {
            notes.say(&format!(
                "note: no feasible base, so no program: nothing written to {}",
                out.display()
            ));
            Ok(())
        }
    }
}

/// Whether a segment fits one base, and how to cut it, as `basepos check --format json`
/// answers it.
#[pyfunction]
#[pyo3(signature = (path, **options))]
fn check<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let input = Input::of(path)?;
    let call: CheckCall = options::parse(&input.words("check", options)?)?;
    let json = detached(py, |notes| {
        let seg = input.segment(&call.segment, notes)?;
        let a = &call.segment;
        let map = maps::prefilter(&seg.model, a.map.as_deref(), false, &|t| notes.say(t))?;
        let f = map.as_deref().map(MapPrefilter::as_prefilter);
        let c = basepos_commands::answer::check_answer(&seg, f);
        Ok(to_json(&CheckOut::new(&c, seg.settings.cell.as_deref())))
    })?;
    from_json(py, &json)
}

/// The fewest base stations for a surface, as `basepos cover --format json` answers it; with
/// `out_dir=`, each station's files are written there as `cover --out-dir` writes them (else
/// `path_file` is None).
#[pyfunction]
#[pyo3(signature = (path, **options))]
fn cover<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let input = Input::of(path)?;
    let call: CoverCall = options::parse(&input.words("cover", options)?)?;
    let json = detached(py, |notes| {
        let mut seg = input.segment(&call.segment, notes)?;
        seg.settings.speed = call.cover.speed.settings(seg.settings.speed)?;
        let a = &call.segment;
        let map = maps::prefilter(&seg.model, a.map.as_deref(), false, &|t| notes.say(t))?;
        if let Some(dir) = &call.out_dir {
            basepos_commands::stations::prepare_out_dir(dir).context("out_dir")?;
        }
        let f = map.as_deref().map(MapPrefilter::as_prefilter);
        if let Some(passes) = moving_cover_answer(&seg, &call.cover, f)? {
            let how = basepos_commands::stations::StationWriting {
                segment: a,
                rapid: &call.rapid_options,
                command: "basepos.cover (Python)",
            };
            let note = |t: &str| notes.say(t);
            let motion = &call.cover.motion;
            let (files, _) = basepos_commands::stations::passes_written(
                call.out_dir.as_deref(),
                &how,
                &seg,
                motion,
                &passes,
                &note,
            )
            .context("out_dir")?;
            let out = basepos_commands::output::MovingCoverOut::new(&passes, &files);
            return Ok(to_json(&out));
        }
        let found = cover_answer(&seg, &call.cover, f)?;
        let Some(dir) = &call.out_dir else {
            return Ok(cover_json(&found));
        };
        let how = basepos_commands::stations::StationWriting {
            segment: a,
            rapid: &call.rapid_options,
            command: "basepos.cover (Python)",
        };
        let note = |t: &str| notes.say(t);
        let written =
            basepos_commands::stations::write_stations(dir, &how, &seg, &found.stations, &note)
                .context("out_dir")?;
        let files: Vec<Option<PathBuf>> = written.paths.into_iter().map(Some).collect();
        Ok(to_json(&basepos_commands::output::CoverOut::new(
            &found, &files,
        )))
    })?;
    from_json(py, &json)
}

/// `booth`'s options beyond the file: where the robot programs go, and their options.
#[derive(Parser)]
#[command(name = "booth")]
struct BoothCall {
    #[command(flatten)]
    rapid_options: basepos_commands::rapid_options::RapidArg,
    /// Each robot's RAPID module, written here (as `booth --out-dir`).
    #[arg(long)]
    out_dir: Option<PathBuf>,
}

/// Several robots on one part, as `basepos booth FILE --format json` answers it; with
/// `out_dir=` (and the `rapid_*` options) each robot's RAPID module is written there.
#[pyfunction]
#[pyo3(signature = (file, **options))]
fn booth<'py>(
    py: Python<'py>,
    file: PathBuf,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let call: BoothCall = options::parse(&options::words(&["booth".into()], options)?)?;
    let json = detached(py, |notes| {
        let note = |t: &str| notes.say(t);
        if let Some(dir) = &call.out_dir {
            basepos_commands::stations::prepare_out_dir(dir).context("out_dir")?;
        }
        // The maps of this process, opened once (a study's worker plans many variants).
        let open = |model: &basepos_kinematics::Model, explicit: Option<&std::path::Path>| {
            maps::prefilter(model, explicit, false, &note)
        };
        let loaded = basepos_commands::booth::load_booth(&file, &note, Default::default(), &open)?;
        let started = std::time::Instant::now();
        let plan = basepos_commands::booth::booth_answer(&loaded)?;
        let ms = started.elapsed().as_secs_f64() * 1e3;
        if let Some(dir) = &call.out_dir {
            let origin = "basepos.booth (Python)";
            basepos_commands::booth::write_booth_modules(
                dir,
                &loaded,
                &plan,
                &call.rapid_options,
                origin,
                &note,
            )
            .context("out_dir")?;
        }
        let out = basepos_commands::output::BoothOut::new(&plan, loaded.file.clearance_mm, ms);
        Ok(to_json(&out))
    })?;
    from_json(py, &json)
}

/// The module `basepos`.
#[pymodule]
fn basepos(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<path::Path>()?;
    m.add_function(wrap_pyfunction!(path::read_path, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(cover, m)?)?;
    m.add_function(wrap_pyfunction!(booth, m)?)?;
    m.add_function(wrap_pyfunction!(score::score_bases, m)?)?;
    Ok(())
}
