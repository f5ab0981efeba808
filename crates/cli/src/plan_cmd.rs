//! `basepos plan`: the best base position for a path segment (method sections 2, 4-7 and 10).

use std::path::PathBuf;

use anyhow::{Result, bail};
use basepos_kinematics::Pose;
use basepos_planner::plan::{CandidateResult, Plan, evaluate_base, strokes_of};
use basepos_planner::speed::{SpeedProfile, rank_by_speed, simulate};
use basepos_planner::{Failure, Prefilter, Reason, Track, plan};
use clap::Args;

use crate::map_cmd::map_for;
use crate::output::{GivenBaseOut, PlanOut, Speeds, contact_names, joints_deg, to_json};
use crate::segment::{Segment, SegmentArgs, SpeedArg, load_segment, numbers};
use crate::{Format, Outcome, count, write_output};
use basepos_collision::Cell;

/// `basepos plan` options.
#[derive(Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub segment: SegmentArgs,
    /// Plain search without the reachability map.
    #[arg(long, conflicts_with = "map")]
    pub no_map: bool,
    /// How many ranked entries to print.
    #[arg(long, default_value = "10", value_parser = count, allow_negative_numbers = true)]
    pub top: usize,
    /// Also list every candidate with its status.
    #[arg(long)]
    pub all: bool,
    #[command(flatten)]
    pub speed: SpeedArg,
    /// Rank the feasible bases by xi* (the paper's) or by the deviation of the gun speed (then
    /// xi*).
    #[arg(long, value_enum, default_value = "xi")]
    pub rank_by: RankBy,
    /// Evaluate this one base position (F0, mm) instead of the grid: feasible or why not, its
    /// criteria, and with `--grid` its xi* against the grid's feasible set.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub base: Option<String>,
    /// Write an ABB RAPID module for the best base (or `--base`) here (`-` for standard output).
    #[arg(long, value_name = "FILE.mod")]
    pub rapid: Option<PathBuf>,
    /// Write the best track here (CSV, one row per pose, degrees; `-` for standard output).
    #[arg(long, value_name = "FILE")]
    pub joints_out: Option<PathBuf>,
}

fn plan_text(
    p: &Plan,
    top: usize,
    all: bool,
    speeds: &Speeds,
    cell: Option<&Cell>,
    mesh_ms: Option<f64>,
) -> String {
    let mut s = String::new();
    let c = &p.counts;
    match p.best() {
        None => s.push_str("best base position: none feasible\n"),
        Some(b) => {
            let t = b.track.as_ref().expect("feasible");
            let pos = b.candidate.position_mm;
            s.push_str(&format!(
                "best base position: {:.1} {:.1} {:.1} mm  index {:?}  xi* {:.4}\n",
                pos.x,
                pos.y,
                pos.z,
                b.candidate.index,
                b.xi_star.unwrap_or(0.0)
            ));
            s.push_str(&format!(
                "criteria xi1 {:.4}  xi2 {:.4}  xi3 {:.4}\n",
                t.xi[0], t.xi[1], t.xi[2]
            ));
            if let Some(sp) = speeds.of.get(&p.ranking[0]) {
                s.push_str(&speed_text(sp));
                s.push('\n');
            }
            if let (Some(c), Some(cell)) = (&p.best_clearance, cell) {
                let (solid, object, _) = contact_names(cell, &c.contact());
                s.push_str(&format!(
                    "clearance {:.1} mm (at least {:.0} asked): {solid} to {object}, near pose {}\n",
                    c.distance_mm,
                    cell.clearance_mm(),
                    c.pose
                ));
            }
        }
    }
    match p.weights {
        Some(w) => s.push_str(&format!(
            "weights  w1 {:.4}  w2 {:.4}  w3 {:.4}\n",
            w[0], w[1], w[2]
        )),
        None => s.push_str("weights  none (no feasible candidate)\n"),
    }
    s.push_str(&format!(
        "candidates {} ({} distinct): outside platform {}, pruned by map {}, IK checked {}, {}feasible {}\n",
        c.candidates,
        c.distinct,
        c.outside_platform,
        c.pruned,
        c.ik_checked,
        cell.map_or(String::new(), |_| format!("collision {}, ", c.collision)),
        c.feasible
    ));
    for (rank, &i) in p.ranking.iter().take(top).enumerate() {
        let r = &p.results[i];
        let pos = r.candidate.position_mm;
        s.push_str(&format!(
            "  #{:<3} {:>9.1} {:>9.1} {:>9.1} mm  index {:?}  xi* {:.4}\n",
            rank + 1,
            pos.x,
            pos.y,
            pos.z,
            r.candidate.index,
            r.xi_star.unwrap_or(0.0)
        ));
    }
    let n = &p.naive;
    s.push_str(&format!(
        "naive base (P'c + 2500 mm n) {:.1} {:.1} {:.1}: {}\n",
        n.position_mm.x,
        n.position_mm.y,
        n.position_mm.z,
        match (n.track.is_some(), n.xi_star, n.better_candidates) {
            (false, _, _) => "infeasible".to_string(),
            (true, Some(x), Some(b)) => format!("feasible, xi* {x:.4}, {b} candidates better"),
            (true, _, _) => "feasible".to_string(),
        }
    ));
    if let Some(sp) = &speeds.naive {
        s.push_str(&format!("  naive {}\n", speed_text(sp)));
    }
    if let Some(src) = &speeds.source
        && (!speeds.of.is_empty() || speeds.naive.is_some())
    {
        s.push_str(&format!("axis limits: {src}\n"));
    }
    let t = &p.timing;
    s.push_str(&format!(
        "timing ms: setup {:.1}  prune {:.1}  ik {:.1}  rank {:.1}  {}total {:.1}\n",
        t.setup,
        t.prune,
        t.ik,
        t.rank,
        cell.map_or(String::new(), |_| format!("clearance {:.1}  ", t.clearance)),
        t.total
    ));
    if let Some(ms) = mesh_ms {
        s.push_str(&format!(
            "meshes read and indexed in {ms:.1} ms (not in the total)\n"
        ));
    }
    if all {
        s.push_str("every candidate (index, position mm, status, first failure):\n");
        for r in &p.results {
            s.push_str(&candidate_line(r, cell));
        }
    }
    s
}

/// One line of `--all`: index, position, status and why it failed (or its xi*).
fn candidate_line(r: &CandidateResult, cell: Option<&Cell>) -> String {
    let pos = r.candidate.position_mm;
    let [k, l, q] = r.candidate.index;
    let why = match (&r.failure, r.xi_star) {
        (Some(f), _) => failure_text(f, cell),
        (None, Some(x)) => format!("xi* {x:.4}"),
        (None, None) => String::new(),
    };
    format!(
        "  [{k:>2},{l:>2},{q:>2}] {:>9.1} {:>9.1} {:>9.1}  {:<16} {why}\n",
        pos.x,
        pos.y,
        pos.z,
        r.status.name()
    )
}

/// `pose N: <the rule broken>`, for people.
pub fn failure_text(f: &Failure, cell: Option<&Cell>) -> String {
    let rule = match f.reason {
        Reason::Reach => "no IK solution within the joint limits".to_string(),
        Reason::JointLimit(j) => format!("joint {} limit", j + 1),
        Reason::WristMargin => "wrist margin".to_string(),
        Reason::JointStep(j) => format!("joint {} step", j + 1),
        Reason::Prefilter => "rejected by the map".to_string(),
        Reason::Configuration => {
            "no solution in the track's configuration at the stroke's start".to_string()
        }
        Reason::Collision(c) => match cell {
            Some(cell) => {
                let (solid, other, is_static) = contact_names(cell, &c);
                if is_static {
                    return format!("collision before IK: {solid} within the clearance of {other}");
                }
                format!("collision: {solid} within the clearance of {other}")
            }
            None => "collision".to_string(),
        },
    };
    format!("pose {}: {rule}", f.pose)
}

/// `--rank-by`.
#[derive(Clone, Copy, Debug, clap::ValueEnum, PartialEq, Eq)]
pub enum RankBy {
    /// xi*, the paper's ranking.
    Xi,
    /// The time-weighted deviation of the gun speed, then xi*.
    Speed,
}

/// The gun speed along `track` for the segment's strokes, when the robot has axis limits and
/// the poses are a path.
fn speed_of(seg: &Segment, track: &Track, programmed: f64) -> Option<SpeedProfile> {
    if seg.settings.track.order == basepos_planner::Order::Targets {
        return None;
    }
    simulate(&seg.model, &strokes_of(&seg.points), track, programmed)
}

/// One line about a speed profile, for people.
fn speed_text(s: &SpeedProfile) -> String {
    format!(
        "gun speed mean {:.0} mm/s  std {:.1}  min {:.0}  below 95 % on {:.0} % of the length  painting {:.2} s (+{:.2} s transitions){}",
        s.mean_mm_s,
        s.std_mm_s,
        s.min_mm_s,
        100.0 * s.slow_share,
        s.time_s,
        s.transition_s,
        s.limiting_axis
            .map_or(String::new(), |a| format!("  limited by axis {a}"))
    )
}

/// Writes a track as CSV (`t_s,pose,q1..q6`: time at the pose, s, then degrees) to
/// `--joints-out`, or says why not.
fn write_track(
    out: &std::path::Path,
    track: Option<&Track>,
    speed: Option<&SpeedProfile>,
) -> Result<()> {
    match track {
        Some(track) => {
            let mut csv = String::from("t_s,pose,q1,q2,q3,q4,q5,q6\n");
            for (i, row) in joints_deg(track).iter().enumerate() {
                let v: Vec<String> = row.iter().map(|x| format!("{x:.6}")).collect();
                let t = speed.map_or(String::new(), |s| format!("{:.4}", s.pose_times_s[i]));
                csv.push_str(&format!("{t},{i},{}\n", v.join(",")));
            }
            write_output(out, "--joints-out", &csv)
        }
        None => {
            note!(
                "note: no feasible base, so no track: nothing written to {}",
                out.display()
            );
            Ok(())
        }
    }
}

/// Writes the RAPID module of `track` from `base_mm` to `--rapid`, or says why not.
fn write_rapid(
    a: &PlanArgs,
    seg: &Segment,
    planned: Option<(&nalgebra::Vector3<f64>, &Track)>,
) -> Result<()> {
    let Some(out) = &a.rapid else {
        return Ok(());
    };
    let Some((base_mm, track)) = planned else {
        note!(
            "note: no feasible base, so no program: nothing written to {}",
            out.display()
        );
        return Ok(());
    };
    if seg.settings.track.order == basepos_planner::Order::Targets {
        bail!("--rapid: a target set has no path order to program; plan it as a path");
    }
    let origin = crate::command_line();
    let strokes = strokes_of(&seg.points);
    let module = crate::rapid::Program {
        name: "BasePos",
        origin: &origin,
        model: &seg.model,
        base_mm: *base_mm,
        joints: &track.joints,
        strokes: &strokes,
        speed_mm_s: a.speed.mm_s,
    }
    .module();
    write_output(out, "--rapid", &module)
}

/// `basepos plan --base`: one given base, scored against the grid when `--grid` is given.
fn run_given_base(a: &PlanArgs, text: &str) -> Result<Outcome> {
    let seg = load_segment(&a.segment)?;
    let [x, y, z] = numbers::<3>(text, "base")?;
    let base = nalgebra::Vector3::new(x, y, z);
    let track = evaluate_base(&seg.model, &seg.points, &seg.settings, &base);
    let grid = match &a.segment.grid {
        None => None,
        Some(_) => {
            let map = if a.no_map {
                None
            } else {
                Some(map_for(&seg.model, a.segment.map.as_deref())?)
            };
            let allows = map.as_ref().map(|m| move |p: &Pose| m.allows(p));
            Some(plan(
                &seg.model,
                &seg.points,
                &seg.settings,
                allows.as_ref().map(|f| f as &dyn Prefilter),
            ))
        }
    };
    let speed = track
        .as_ref()
        .ok()
        .and_then(|t| speed_of(&seg, t, a.speed.mm_s));
    write_rapid(a, &seg, track.as_ref().ok().map(|t| (&base, t)))?;
    if let Some(out) = &a.joints_out {
        write_track(out, track.as_ref().ok(), speed.as_ref())?;
    }
    let cell = seg.settings.cell.as_deref();
    let v = GivenBaseOut::new(&base, &track, grid.as_ref(), speed.as_ref(), cell);
    match a.segment.format {
        Format::Json => say!("{}", to_json(&v)),
        Format::Text => {
            match &track {
                Ok(t) => say!(
                    "base {x:.1} {y:.1} {z:.1} mm: feasible; criteria xi1 {:.4}  xi2 {:.4}  xi3 {:.4}",
                    t.xi[0],
                    t.xi[1],
                    t.xi[2]
                ),
                Err(f) => say!(
                    "base {x:.1} {y:.1} {z:.1} mm: infeasible ({})",
                    failure_text(f, cell)
                ),
            }
            match (&grid, v.xi_star, v.better_candidates) {
                (_, Some(s), Some(b)) => say!(
                    "xi* {s:.4} against the grid's {} feasible candidates ({b} better)",
                    grid.as_ref().map_or(0, |g| g.counts.feasible)
                ),
                (Some(g), _, _) if track.is_ok() && g.weights.is_none() => {
                    say!("no xi*: the grid has no feasible candidate to normalise against")
                }
                (None, _, _) if track.is_ok() => say!(
                    "no xi*: it needs a feasible set to normalise against; give --grid K,L,Q to use a cone grid's"
                ),
                _ => {}
            }
        }
    }
    Ok(Outcome::Done)
}

/// The gun speeds a plan reports: the best and `top` entries (every feasible one to rank by
/// speed, which then reorders the ranking) and the naive base.
pub fn plan_speeds(
    seg: &Segment,
    p: &mut Plan,
    top: usize,
    rank_by: RankBy,
    programmed: f64,
) -> Speeds {
    let mut speeds = Speeds {
        source: seg.model.axes().map(|a| a.source.clone()),
        ..Speeds::default()
    };
    let wanted: Vec<usize> = match rank_by {
        RankBy::Speed => p.ranking.clone(),
        RankBy::Xi => p.ranking.iter().take(top.max(1)).copied().collect(),
    };
    for i in wanted {
        if let Some(s) = p.results[i]
            .track
            .as_ref()
            .and_then(|t| speed_of(seg, t, programmed))
        {
            speeds.of.insert(i, s);
        }
    }
    speeds.naive = p
        .naive
        .track
        .as_ref()
        .and_then(|t| speed_of(seg, t, programmed));
    if rank_by == RankBy::Speed {
        rank_by_speed(p, |i| speeds.of.get(&i).map(|s| s.std_mm_s));
    }
    speeds
}

/// Runs `basepos plan`.
pub fn run(a: PlanArgs) -> Result<Outcome> {
    a.speed.checked()?;
    if let Some(text) = &a.base {
        if a.segment.report.is_some() {
            bail!("--report shows a search of the cone grid; it does not go with --base");
        }
        return run_given_base(&a, text);
    }
    let seg = load_segment(&a.segment)?;
    let map = if a.no_map {
        None
    } else {
        Some(map_for(&seg.model, a.segment.map.as_deref())?)
    };
    let allows = map.as_ref().map(|m| move |p: &Pose| m.allows(p));
    let p = plan(
        &seg.model,
        &seg.points,
        &seg.settings,
        allows.as_ref().map(|f| f as &dyn Prefilter),
    );
    let mut p = p;
    let speeds = plan_speeds(&seg, &mut p, a.top, a.rank_by, a.speed.mm_s);
    let best = p
        .best()
        .and_then(|b| Some((&b.candidate.position_mm, b.track.as_ref()?)));
    write_rapid(&a, &seg, best)?;
    if let Some(out) = &a.joints_out {
        let best = p.ranking.first().copied();
        write_track(
            out,
            best.and_then(|i| p.results[i].track.as_ref()),
            best.and_then(|i| speeds.of.get(&i)),
        )?;
    }
    let cell = seg.settings.cell.as_deref();
    let text = plan_text(&p, a.top, a.all, &speeds, cell, seg.mesh_ms);
    if let Some(path) = &a.segment.report {
        let best = p.ranking.first().and_then(|i| speeds.of.get(i));
        let answer = basepos_report::Answer::Plan {
            plan: &p,
            best_speed: best,
            naive_speed: speeds.naive.as_ref(),
            top: a.top,
        };
        crate::report::write(path, &seg, text.clone(), answer)?;
    }
    match a.segment.format {
        Format::Json => say!(
            "{}",
            to_json(&PlanOut::new(&p, a.top, a.all, &speeds, cell).with_mesh_time(seg.mesh_ms))
        ),
        Format::Text => crate::emit(&text),
    }
    Ok(Outcome::Done)
}
