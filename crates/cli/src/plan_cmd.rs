//! `basepos plan`: the best base position for a path segment (method sections 2, 4-7 and 10).

use std::path::PathBuf;

use anyhow::Result;
use basepos_kinematics::Pose;
use basepos_planner::plan::evaluate_base;
use basepos_planner::plan::{CandidateResult, Plan};
use basepos_planner::{Failure, Prefilter, Reason, Track, plan};
use clap::Args;

use crate::map_cmd::map_for;
use crate::output::{GivenBaseOut, PlanOut, joints_deg, to_json};
use crate::segment::{SegmentArgs, load_segment, numbers};
use crate::{Format, Outcome, count, write_output};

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
    /// Evaluate this one base position (F0, mm) instead of the grid: feasible or why not, its
    /// criteria, and with `--grid` its xi* against the grid's feasible set.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub base: Option<String>,
    /// Write the best track here (CSV, one row per pose, degrees; `-` for standard output).
    #[arg(long, value_name = "FILE")]
    pub joints_out: Option<PathBuf>,
}

fn plan_text(p: &Plan, top: usize, all: bool) -> String {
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
        "candidates {} ({} distinct): outside platform {}, pruned by map {}, IK checked {}, feasible {}\n",
        c.candidates, c.distinct, c.outside_platform, c.pruned, c.ik_checked, c.feasible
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
    let t = &p.timing;
    s.push_str(&format!(
        "timing ms: setup {:.1}  prune {:.1}  ik {:.1}  rank {:.1}  total {:.1}\n",
        t.setup, t.prune, t.ik, t.rank, t.total
    ));
    if all {
        s.push_str("every candidate (index, position mm, status, first failure):\n");
        for r in &p.results {
            s.push_str(&candidate_line(r));
        }
    }
    s
}

/// One line of `--all`: index, position, status and why it failed (or its xi*).
fn candidate_line(r: &CandidateResult) -> String {
    let pos = r.candidate.position_mm;
    let [k, l, q] = r.candidate.index;
    let why = match (&r.failure, r.xi_star) {
        (Some(f), _) => failure_text(f),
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
pub fn failure_text(f: &Failure) -> String {
    let rule = match f.reason {
        Reason::Reach => "no IK solution within the joint limits".to_string(),
        Reason::JointLimit(j) => format!("joint {} limit", j + 1),
        Reason::WristMargin => "wrist margin".to_string(),
        Reason::JointStep(j) => format!("joint {} step", j + 1),
        Reason::Prefilter => "rejected by the map".to_string(),
        Reason::Configuration => {
            "no solution in the track's configuration at the stroke's start".to_string()
        }
    };
    format!("pose {}: {rule}", f.pose)
}

/// Writes a track as CSV (`pose,q1..q6`, degrees) to `--joints-out`, or says why not.
fn write_track(out: &std::path::Path, track: Option<&Track>) -> Result<()> {
    match track {
        Some(track) => {
            let mut csv = String::from("pose,q1,q2,q3,q4,q5,q6\n");
            for (i, row) in joints_deg(track).iter().enumerate() {
                let v: Vec<String> = row.iter().map(|x| format!("{x:.6}")).collect();
                csv.push_str(&format!("{i},{}\n", v.join(",")));
            }
            write_output(out, "--joints-out", &csv)
        }
        None => {
            eprintln!(
                "note: no feasible base, so no track: nothing written to {}",
                out.display()
            );
            Ok(())
        }
    }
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
    if let Some(out) = &a.joints_out {
        write_track(out, track.as_ref().ok())?;
    }
    let v = GivenBaseOut::new(&base, &track, grid.as_ref());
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
                    failure_text(f)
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

/// Runs `basepos plan`.
pub fn run(a: PlanArgs) -> Result<Outcome> {
    if let Some(text) = &a.base {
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
    if let Some(out) = &a.joints_out {
        write_track(out, p.best().and_then(|b| b.track.as_ref()))?;
    }
    match a.segment.format {
        Format::Json => say!("{}", to_json(&PlanOut::new(&p, a.top, a.all))),
        Format::Text => crate::emit(&plan_text(&p, a.top, a.all)),
    }
    Ok(Outcome::Done)
}
