//! Planning with the map gives exactly what planning without it gives (method section 8), on all
//! example segments; the map-only verdict of the check is certain.

use basepos_kinematics::{Pose, Robot};
use basepos_planner::check::check;
use basepos_planner::{PlanSettings, Status, parse_path, plan};
use basepos_reachmap::{BuildSettings, ReachMap, build};

fn scenario(name: &str) -> Vec<basepos_planner::SurfacePoint> {
    let path = format!("{}/../../data/paths/{name}", env!("CARGO_MANIFEST_DIR"));
    parse_path(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A small map, quick to build, with the same guarantee as the default one.
fn small_map(model: &Robot) -> ReachMap {
    let s = BuildSettings {
        cell_mm: 80.0,
        direction_cells: 16,
        arm_step_deg: 2.0,
        wrist_step_deg: 4.0,
    };
    ReachMap::from_data(build(model, &s, &|_, _| {}).unwrap())
}

#[test]
fn same_feasible_set_weights_and_ranking_with_and_without_the_map() {
    let model = Robot::irb5500();
    let map = small_map(&model);
    let settings = PlanSettings::default();
    for name in [
        "scenario1_flat_1800.csv",
        "scenario2_right_1800.csv",
        "scenario3_left_1800.csv",
        "scenario4_flat_3500.csv",
    ] {
        let points = scenario(name);
        let plain = plan(&model, &points, &settings, None);
        let pruned = plan(&model, &points, &settings, Some(&|p: &Pose| map.allows(p)));
        assert_eq!(plain.ranking(), pruned.ranking(), "{name}");
        assert_eq!(plain.normalisation(), pruned.normalisation(), "{name}");
        assert_eq!(plain.counts.feasible, pruned.counts.feasible, "{name}");
        for (a, b) in plain.results().iter().zip(pruned.results()) {
            assert_eq!(
                a.outcome.status() == Status::Feasible,
                b.outcome.status() == Status::Feasible,
                "{name} {:?}",
                a.candidate.index
            );
            let xi = |r: &basepos_planner::plan::CandidateResult| {
                r.outcome.feasible().map(|f| f.xi_star)
            };
            assert_eq!(xi(a), xi(b));
        }
        assert!(pruned.counts.pruned > 0, "{name}: the map pruned nothing");
    }
}

#[test]
fn large_patch_is_infeasible_by_the_map_alone() {
    let model = Robot::irb5500();
    let map = small_map(&model);
    let c = check(
        &model,
        &scenario("scenario4_flat_3500.csv"),
        &PlanSettings::default(),
        Some(&|p: &Pose| map.allows(p)),
    );
    assert!(!c.feasible());
    let basepos_planner::check::Verdict::Infeasible {
        coverage: Some(cov),
        ..
    } = c.verdict
    else {
        panic!("{c:?}");
    };
    assert!(cov.exact <= cov.prefilter_bound && cov.prefilter_bound < 1.0);
    assert!(!c.runs().is_empty());
}
