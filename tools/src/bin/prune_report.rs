//! Why candidates that the map keeps still fail (the map's pruning power). For each path segment,
//! plans with the map and sorts the candidates that reach IK without a feasible track into
//! those with a pose that no admissible configuration reaches (the map could in principle have
//! rejected them) and those whose every pose is reachable one by one (they fail on track
//! continuity, which no per-pose map can see). Of the unreachable poses it counts those that
//! are reachable inside the wrist margin only.
//!
//! Run: `cargo run --release -p basepos-tools --bin prune-report -- MAP.bpmap PATH.csv...`
//! (the default map is in `~/.cache/basepos/` once `basepos plan` has run).

use std::path::Path;
use std::process::ExitCode;

use basepos_kinematics::{Data, Pose, Robot};
use basepos_planner::plan::SearchSpace;
use basepos_planner::{PlanSettings, Status, plan};
use basepos_reachmap::ReachMap;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: prune-report MAP.bpmap PATH.csv...");
        return ExitCode::from(2);
    }
    let model = Robot::irb5500();
    let map = match ReachMap::open(Path::new(&args[0]), &model) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let settings = PlanSettings::default();
    let mut data = Data::default();
    for file in &args[1..] {
        let points = match basepos_tools::read_points(file) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        let result = plan(&model, &points, &settings, Some(&|p: &Pose| map.allows(p)));
        let segment = SearchSpace::new(&model, &points, &settings);
        let (mut continuity, mut unreachable, mut poses, mut margin_only) = (0, 0, 0, 0);
        for r in result
            .results()
            .iter()
            .filter(|r| r.outcome.status() == Status::Infeasible)
        {
            let mut bad = 0;
            for i in 0..segment.aims().len() {
                let target = segment.aims().flange.at(i, &r.candidate.position_mm);
                let solutions = model.ik_all(&target, &mut data);
                if !solutions
                    .as_slice()
                    .iter()
                    .any(|s| model.admissible(&s.joints))
                {
                    bad += 1;
                    margin_only += usize::from(!solutions.as_slice().is_empty());
                }
            }
            poses += bad;
            if bad == 0 {
                continuity += 1;
            } else {
                unreachable += 1;
            }
        }
        let c = result.counts;
        let infeasible = c.distinct - c.outside_platform - c.feasible;
        println!("{file}");
        println!(
            "  infeasible candidates {infeasible}, pruned by the map {} ({:.1} %)",
            c.pruned,
            100.0 * c.pruned as f64 / infeasible.max(1) as f64
        );
        println!(
            "  kept but infeasible {}: {unreachable} with an unreachable pose ({poses} such poses, \
             {margin_only} of them reachable only inside the wrist margin), {continuity} with \
             every pose reachable (track continuity)",
            unreachable + continuity
        );
        println!(
            "  best possible share for a per-pose map: {:.1} %",
            100.0 * (infeasible - continuity) as f64 / infeasible.max(1) as f64
        );
    }
    ExitCode::SUCCESS
}
