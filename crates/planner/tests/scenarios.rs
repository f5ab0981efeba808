//! The planner on the bundled example segments (docs/examples.md).

use basepos_kinematics::pose::poses_match;
use basepos_kinematics::{Pose, Robot};
use basepos_planner::{PlanSettings, SurfacePoint, gun_poses, parse_path, plan};
use nalgebra::{Translation3, Vector3};

fn scenario(name: &str) -> Vec<SurfacePoint> {
    let path = format!("{}/../../data/paths/{name}", env!("CARGO_MANIFEST_DIR"));
    parse_path(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

const FEASIBLE: [&str; 3] = [
    "scenario1_flat_1800.csv",
    "scenario2_right_1800.csv",
    "scenario3_left_1800.csv",
];

#[test]
fn best_tracks_reproduce_every_gun_pose() {
    let model = Robot::irb5500();
    for name in FEASIBLE {
        let points = scenario(name);
        let settings = PlanSettings::default();
        let p = plan(&model, &points, &settings, None);
        let best = p
            .best()
            .unwrap_or_else(|| panic!("{name}: no feasible base"));
        let track = &best.feasible.track;
        let guns = gun_poses(&points, settings.standoff_mm);
        assert_eq!(track.joints.len(), guns.len());
        let base = Pose::from_parts(
            Translation3::from(best.candidate.position_mm),
            *model.mount(),
        );
        for (i, (q, g)) in track.joints.iter().zip(&guns).enumerate() {
            let tcp = base * model.tcp(q);
            assert!(poses_match(&tcp, &g.0), "{name}: pose {i}");
            assert!(
                model.admissible(q),
                "{name}: pose {i} out of limits or wrist margin: {q:?}"
            );
        }
        for w in track.joints.windows(2) {
            assert!((w[1] - w[0]).amax() <= settings.track.max_joint_step_rad + 1e-12);
        }
        // The ranking is ascending in xi* and the weights sum to 1.
        let xs: Vec<f64> = p.ranked().map(|r| r.feasible.xi_star).collect();
        assert!(xs.windows(2).all(|w| w[0] <= w[1]));
        assert!((p.normalisation().unwrap().weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(p.counts.candidates, 4620);
        assert_eq!(p.counts.distinct, 4221);
    }
}

#[test]
fn large_patch_has_no_feasible_base() {
    let p = plan(
        &Robot::irb5500(),
        &scenario("scenario4_flat_3500.csv"),
        &PlanSettings::default(),
        None,
    );
    assert!(p.best().is_none());
    assert_eq!(p.counts.feasible, 0);
    assert_eq!(p.normalisation(), None);
}

#[test]
fn ranking_is_the_same_with_one_and_two_threads() {
    let model = Robot::irb5500();
    let points = scenario("scenario2_right_1800.csv");
    let settings = PlanSettings::default();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| plan(&model, &points, &settings, None))
    };
    let (a, b, c) = (run(1), run(2), run(2));
    assert_eq!(b.ranking(), c.ranking(), "repeated runs differ");
    assert_eq!(a.ranking(), b.ranking());
    assert_eq!(a.normalisation(), b.normalisation());
    for (x, y) in a.results().iter().zip(b.results()) {
        assert_eq!(x.outcome.status(), y.outcome.status());
        let xi =
            |r: &basepos_planner::plan::CandidateResult| r.outcome.feasible().map(|f| f.xi_star);
        assert_eq!(xi(x), xi(y));
    }
}

#[test]
fn platform_box_excludes_candidates() {
    let model = Robot::irb5500();
    let points = scenario("scenario1_flat_1800.csv");
    let settings = PlanSettings {
        grid: basepos_planner::ConeGridSpec {
            k: 4,
            l: 8,
            q: 4,
            r_min_mm: 600.0,
            r_max_mm: 3000.0,
        },
        platform: Some(basepos_planner::PlatformBox {
            min_mm: Vector3::new(-1e5, -1e5, -1e5),
            max_mm: Vector3::new(1e5, 1e5, 1500.0),
        }),
        ..PlanSettings::default()
    };
    let p = plan(&model, &points, &settings, None);
    let above = p
        .results()
        .iter()
        .filter(|r| r.candidate.position_mm.z > 1500.0)
        .count();
    assert!(above > 0);
    assert_eq!(p.counts.outside_platform, above);
}

#[test]
fn check_cuts_the_large_patch_into_feasible_runs() {
    use basepos_planner::check::{check, first_feasible};
    let model = Robot::irb5500();
    let settings = PlanSettings::default();
    for name in FEASIBLE {
        assert!(
            check(&model, &scenario(name), &settings, None).feasible(),
            "{name}"
        );
    }
    let points = scenario("scenario4_flat_3500.csv");
    let c = check(&model, &points, &settings, None);
    assert!(!c.feasible());
    let runs = c.runs();
    assert!(runs.len() >= 2, "{runs:?}");
    assert_eq!(runs[0].first, 0);
    assert_eq!(runs.last().unwrap().last, points.len() - 1);
    for (i, r) in runs.iter().enumerate() {
        if i > 0 {
            assert_eq!(r.first, runs[i - 1].last + 1);
        }
        let p = plan(&model, &points[r.first..=r.last], &settings, None);
        assert_eq!(*p.best().unwrap().candidate, r.best, "run {i}");
        if r.last + 1 < points.len() {
            assert!(
                first_feasible(&model, &points[r.first..=r.last + 1], &settings, None).is_none(),
                "run {i} could grow"
            );
        }
    }
}
