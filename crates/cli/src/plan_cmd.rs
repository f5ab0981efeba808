//! `basepos plan`: the best base position for a path segment (method sections 2, 4-7 and 10).
//! Parses the options, calls the planner, prints and writes what it answered.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use basepos_planner::plan::{
    Assessed, Plan, RankBy, SpeedSettings, evaluate_base, refine, strokes_of,
};
use basepos_planner::speed::SpeedProfile;
use basepos_planner::{Order, Prefilter, Track, plan};
use clap::Args;
use nalgebra::Vector3;

use crate::map_cmd::prefilter_for;
use crate::output::{GivenBaseOut, PlanOut, RefinedOut, joints_deg, to_json};
use crate::plan_text::{given_base_text, plan_text, refined_text};
use crate::segment::{Segment, SegmentArgs, SpeedArg, load_segment, numbers};
use crate::{Format, Outcome, count, write_output};

/// `basepos plan` options.
#[derive(Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub segment: SegmentArgs,
    /// More path files or folders (their .csv and .pcd files): a batch, planned in one process
    /// with the robot, meshes and map loaded once; one answer per segment (with `--format
    /// json`, one JSON line each).
    #[arg(value_name = "MORE")]
    pub more: Vec<PathBuf>,
    /// Plain search without the reachability map.
    #[arg(long, conflicts_with = "map")]
    pub no_map: bool,
    /// How many ranked entries to print (each with its gun speed).
    #[arg(long, default_value = "10", value_parser = count, allow_negative_numbers = true)]
    pub top: usize,
    /// Also list every candidate with its status.
    #[arg(long)]
    pub all: bool,
    #[command(flatten)]
    pub speed: SpeedArg,
    #[command(flatten)]
    pub rapid_options: crate::rapid::RapidArg,
    /// Rank the feasible bases by xi* (the paper's) or by the deviation of the gun speed (then
    /// xi*).
    #[arg(long, value_enum, default_value = "xi")]
    pub rank_by: RankByArg,
    /// Evaluate this one base position (F0, mm; optionally turned by YAW degrees about z)
    /// instead of the grid: feasible or why not, its criteria, and with `--grid` or
    /// `--candidates` its xi* against that set's feasible bases.
    #[arg(long, value_name = "X,Y,Z[,YAW]", allow_hyphen_values = true)]
    pub base: Option<String>,
    /// Write an ABB RAPID module for the best base (or `--base`) here (`-` for standard output).
    #[arg(long, value_name = "FILE.mod")]
    pub rapid: Option<PathBuf>,
    /// Write the best track here (CSV, one row per pose, degrees; `-` for standard output).
    #[arg(long, value_name = "FILE")]
    pub joints_out: Option<PathBuf>,
    /// Refine the best base between the candidates: a local search from the best few over the
    /// position (and the yaw, with a yaw range or `face`), scored against the grid's
    /// normalisation (docs/method.md section 14). The track, module and report stay the best
    /// candidate's; the refined base is reported beside it.
    #[arg(long, conflicts_with = "base")]
    pub refine: bool,
}

/// `--rank-by`.
#[derive(Clone, Copy, Debug, clap::ValueEnum, PartialEq, Eq)]
pub enum RankByArg {
    /// xi*, the paper's ranking.
    Xi,
    /// The time-weighted deviation of the gun speed, then xi*.
    Speed,
}

/// The segment of `a` read from `path`, with the plan's speed and ranking settings.
pub fn plan_segment(a: &PlanArgs, path: &Path) -> Result<Segment> {
    let mut seg = load_segment(&a.segment, path)?;
    seg.settings.speed = a.speed.settings(SpeedSettings {
        profiled: a.top,
        rank_by: match a.rank_by {
            RankByArg::Xi => RankBy::Xi,
            RankByArg::Speed => RankBy::Speed,
        },
        ..seg.settings.speed
    })?;
    Ok(seg)
}

/// Runs `basepos plan`.
pub fn run(a: PlanArgs) -> Result<Outcome> {
    if a.base.is_some() && a.segment.report.is_some() {
        bail!("--report shows a search of the cone grid; it does not go with --base");
    }
    crate::check_outputs(&[
        ("--rapid", a.rapid.as_deref()),
        ("--joints-out", a.joints_out.as_deref()),
        ("--report", a.segment.report.as_deref()),
    ])?;
    if crate::batch::is_batch(&a) {
        return crate::batch::run(&a);
    }
    let seg = plan_segment(&a, &a.segment.path)?;
    if a.rapid.is_some() {
        a.rapid_options.load_for(&seg.model).context("--rapid")?;
        let yawed = crate::candidates_arg::turns(&seg.settings)
            || a.base.as_deref().is_some_and(|b| b.split(',').count() == 4);
        if yawed && a.rapid_options.rapid_base == crate::rapid::RapidBase::Track {
            bail!(
                "--rapid: a turned base (--yaw, a yaw column, or --base X,Y,Z,YAW) cannot be set by a rail's linear axes: give --rapid-base wobj"
            );
        }
    }
    if let Some(text) = &a.base {
        return run_given_base(&a, &seg, text);
    }
    let prefilter = prefilter_for(&seg.model, a.segment.map.as_deref(), a.no_map)?;
    let p = plan(
        &seg.model,
        &seg.points,
        &seg.settings,
        prefilter.as_ref().map(|f| f as &dyn Prefilter),
    );
    let best = p.best();
    write_files(
        &a,
        &seg,
        best.map(|b| {
            (
                &b.candidate.position_mm,
                b.candidate.yaw_deg,
                &b.feasible.track,
                b.feasible.speed.as_ref(),
            )
        }),
    )?;
    let cell = seg.settings.cell.as_deref();
    let text = plan_text(&p, a.top, a.all, &seg);
    if let Some(path) = &a.segment.report {
        let answer = basepos_report::Answer::Plan {
            plan: &p,
            top: a.top,
        };
        crate::report::write(path, &seg, text.clone(), answer)?;
    }
    let refined = a.refine.then(|| {
        let t = std::time::Instant::now();
        let r = refine(&seg.model, &seg.points, &seg.settings, &p);
        (r, t.elapsed().as_secs_f64() * 1e3)
    });
    match a.segment.format {
        Format::Json | Format::Jsonl => {
            let source = seg.model.axes().map(|a| a.source.as_str());
            let out = PlanOut::new(&p, a.top, a.all, source, cell)
                .with_mesh_time(seg.mesh_ms)
                .with_refined(
                    refined
                        .as_ref()
                        .map(|(r, ms)| r.as_ref().map(|r| RefinedOut::new(r, *ms))),
                );
            summary(&a, &(to_json(&out) + "\n"));
        }
        Format::Text => {
            let extra = refined.map_or(String::new(), |(r, ms)| refined_text(&p, r.as_ref(), ms));
            summary(&a, &(text + &extra))
        }
    }
    Ok(Outcome::Done)
}

/// The answer on standard output, or on standard error when a file goes to standard output
/// (`-`), so that each stream holds one output.
fn summary(a: &PlanArgs, text: &str) {
    let dash = Path::new("-");
    let files = [&a.joints_out, &a.rapid, &a.segment.report];
    if files.iter().any(|f| f.as_deref() == Some(dash)) {
        eprint!("{text}");
    } else {
        crate::emit(text);
    }
}

/// `basepos plan --base`: one given base, scored against the grid when `--grid` is given.
fn run_given_base(a: &PlanArgs, seg: &Segment, text: &str) -> Result<Outcome> {
    let (base, yaw_deg) = base_and_yaw(text)?;
    let searched =
        a.segment.grid.is_some() || a.segment.candidates != "cone" || a.segment.yaw.is_some();
    let grid: Option<Plan> = match searched {
        false => None,
        true => {
            let prefilter = prefilter_for(&seg.model, a.segment.map.as_deref(), a.no_map)?;
            let f = prefilter.as_ref().map(|f| f as &dyn Prefilter);
            Some(plan(&seg.model, &seg.points, &seg.settings, f))
        }
    };
    let turned = seg.model.with_base_yaw(yaw_deg);
    let given: Assessed = evaluate_base(&turned, &seg.points, &seg.settings, &base, grid.as_ref());
    let track = given.track.as_ref().ok();
    write_files(
        a,
        seg,
        track.map(|t| (&base, yaw_deg, t, given.speed.as_ref())),
    )?;
    let cell = seg.settings.cell.as_deref();
    match a.segment.format {
        Format::Json | Format::Jsonl => say!(
            "{}",
            to_json(&GivenBaseOut::new(&given, yaw_deg, grid.as_ref(), cell))
        ),
        Format::Text => crate::emit(&given_base_text(&given, yaw_deg, grid.as_ref(), cell)),
    }
    Ok(Outcome::Done)
}

/// `--base X,Y,Z[,YAW]`: a position in mm and a yaw in degrees (0 when not given).
fn base_and_yaw(text: &str) -> Result<(Vector3<f64>, f64)> {
    if text.split(',').count() == 4 {
        let [x, y, z, yaw] = numbers::<4>(text, "base")?;
        if yaw.abs() > 360.0 {
            bail!("--base {text}: yaw {yaw} deg is beyond +-360");
        }
        return Ok((Vector3::new(x, y, z), yaw));
    }
    let [x, y, z] = numbers::<3>(text, "base")?;
    Ok((Vector3::new(x, y, z), 0.0))
}

/// The planned base (position, yaw in degrees), its track and gun speed, when one is feasible.
type Planned<'a> = (&'a Vector3<f64>, f64, &'a Track, Option<&'a SpeedProfile>);

/// `--rapid` and `--joints-out` for the planned base, or a note that there is none.
fn write_files(a: &PlanArgs, seg: &Segment, planned: Option<Planned>) -> Result<()> {
    if let Some(out) = &a.rapid {
        write_rapid(
            out,
            seg,
            &a.rapid_options,
            planned.map(|(b, yaw, t, _)| (b, yaw, t)),
        )?;
    }
    if let Some(out) = &a.joints_out {
        match planned {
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

/// Writes the RAPID module of `track` from `base_mm` to `out`, or says why not.
fn write_rapid(
    out: &Path,
    seg: &Segment,
    options: &crate::rapid::RapidArg,
    planned: Option<(&Vector3<f64>, f64, &Track)>,
) -> Result<()> {
    let Some((base_mm, yaw_deg, track)) = planned else {
        note!(
            "note: no feasible base, so no program: nothing written to {}",
            out.display()
        );
        return Ok(());
    };
    if seg.settings.track.order == Order::Targets {
        bail!("--rapid: a target set has no path order to program; plan it as a path");
    }
    let origin = crate::command_line();
    let strokes = strokes_of(&seg.points);
    let turned = seg.model.with_base_yaw(yaw_deg);
    let module = crate::rapid::Program {
        name: "BasePos",
        origin: &origin,
        model: &turned,
        base_mm: *base_mm,
        joints: &track.joints,
        strokes: &strokes,
        speed: &seg.settings.speed,
        gun_signal: &options.gun_signal,
        base_in: options.rapid_base,
        track_axes: options.track_axes,
        tool_load: options.load_for(&seg.model)?,
    }
    .module();
    write_output(out, "--rapid", &module)
}
