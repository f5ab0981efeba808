//! The robot programs of a booth (docs/rapid.md, "Booth tasks"): one RAPID module per robot, its
//! task `T_ROB1`, `T_ROB2` ... in `[[robot]]` order (a MultiMove system's task names; rename
//! them to the controller's), each run a leg from its station, each interlock a `WaitSyncTask`
//! that the two robots' modules declare alike.

use anyhow::Result;
use basepos_booth::{ActivityKind, BoothPlan};
use basepos_planner::plan::SpeedSettings;
use basepos_rapid::{Program, Step, Task};

use crate::rapid_options::RapidArg;

/// The controller task of robot `r` (0-based).
fn task_name(r: usize) -> String {
    format!("T_ROB{}", r + 1)
}

/// The steps of robot `r`'s task: each activity's interlocks before it, a run's arrival and
/// strokes (a move or a transition is the next leg's arrival), the interlocks after the last.
fn steps(plan: &BoothPlan, r: usize) -> Vec<Step> {
    let acts = &plan.schedule.robots[r];
    let syncs_before = |i: usize| {
        plan.interlocks
            .iter()
            .filter(move |l| {
                (l.waits == r && l.activities[0] == i) || (l.leaves == r && l.activities[1] == i)
            })
            .map(|l| Step::Sync(l.id))
    };
    let mut out = Vec::new();
    let mut leg = 0;
    for (i, a) in acts.iter().enumerate() {
        match a.kind {
            ActivityKind::Paint(_) => {
                // The run's arrival came with the move before it (or before the cycle).
                if i == 0 {
                    out.push(Step::Arrive(leg));
                }
                out.extend(syncs_before(i));
                out.push(Step::Paint(leg));
                leg += 1;
            }
            ActivityKind::Move | ActivityKind::Transition => {
                out.extend(syncs_before(i));
                out.push(Step::Arrive(leg));
            }
        }
    }
    out.extend(syncs_before(acts.len()));
    out
}

/// The module of each robot (file name, text), or why a robot has none: `speed` is each
/// robot's painting speed, `origin` the command for the headers.
fn booth_modules(
    plan: &BoothPlan,
    speed: &[SpeedSettings],
    options: &RapidArg,
    origin: &str,
) -> Vec<(String, Result<String>)> {
    (0..plan.robots.len())
        .map(|r| {
            let file = format!("{}.mod", file_stem(&plan.robots[r].name, r));
            (file, module(plan, r, &speed[r], options, origin))
        })
        .collect()
}

/// Writes each robot's module into `dir`, all or nothing; a robot whose module cannot be made
/// (no tool load known) is said in `notes`. Returns how many were written.
pub fn write_booth_modules(
    dir: &std::path::Path,
    booth: &super::LoadedBooth,
    plan: &BoothPlan,
    options: &RapidArg,
    origin: &str,
    notes: crate::Notes,
) -> Result<usize> {
    let speeds: Vec<SpeedSettings> = booth.segments.iter().map(|s| s[0].settings.speed).collect();
    let mut files = Vec::new();
    for (name, module) in booth_modules(plan, &speeds, options, origin) {
        match module {
            Ok(text) => files.push((dir.join(&name), text.into_bytes())),
            Err(e) => notes(&format!("note: no {name}: {e}")),
        }
    }
    basepos_outfile::write_set(&files)?;
    Ok(files.len())
}

/// A file name from a robot's name: its own when it is letters, digits, `-` and `_`.
fn file_stem(name: &str, r: usize) -> String {
    let plain = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    match plain {
        true => name.to_string(),
        false => format!("robot{}", r + 1),
    }
}

fn module(
    plan: &BoothPlan,
    r: usize,
    speed: &SpeedSettings,
    o: &RapidArg,
    origin: &str,
) -> Result<String> {
    let robot = &plan.turned[r];
    let tool_load = o.load_for(robot)?;
    let runs: Vec<(nalgebra::Vector3<f64>, &[basepos_kinematics::Joints])> = plan.robots[r]
        .stations
        .iter()
        .flat_map(|s| {
            s.runs
                .iter()
                .map(move |run| (s.position_mm, &run.joints[..]))
        })
        .collect();
    let prefixes: Vec<String> = (0..runs.len()).map(|k| format!("L{:02}_", k + 1)).collect();
    // Each run is one stroke of its leg.
    let strokes: Vec<[std::ops::Range<usize>; 1]> = runs
        .iter()
        .map(|(_, j)| {
            [std::ops::Range {
                start: 0,
                end: j.len(),
            }]
        })
        .collect();
    let name = format!("Booth{}", r + 1);
    let legs = runs
        .iter()
        .zip(&prefixes)
        .zip(&strokes)
        .map(|(((base_mm, joints), leg), strokes)| Program {
            name: &name,
            origin,
            model: robot,
            base_mm: *base_mm,
            joints,
            strokes,
            speed,
            gun_signal: &o.gun_signal,
            base_in: o.rapid_base.into(),
            track_axes: o.track_axes,
            tool_load,
            leg,
            along: None,
        })
        .collect();
    let interlocks = plan
        .interlocks
        .iter()
        .filter(|l| l.waits == r || l.leaves == r)
        .map(|l| {
            let mut tasks = [task_name(l.waits), task_name(l.leaves)];
            tasks.sort();
            (l.id, tasks.to_vec())
        })
        .collect();
    let origin = format!(
        "{origin} (robot `{}`, task {})",
        plan.robots[r].name,
        task_name(r)
    );
    Ok(Task {
        name: &name,
        origin: &origin,
        legs,
        steps: steps(plan, r),
        interlocks,
    }
    .module())
}
