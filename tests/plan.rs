//! End-to-end tests of `basepos plan` on the bundled scenarios: JSON and text answers, `--all`, a given base, the map's first use.

use std::process::{Command, Output};

use crate::util::*;

/// The README's first command, with the map cached.
#[test]
fn plan_scenario_one_json() {
    seed_default_map();
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--format",
        "json",
        "--top",
        "3",
    ]);
    let v = json(&out);
    assert_eq!(v["counts"]["candidates"], 4620);
    assert!(v["counts"]["feasible"].as_u64().unwrap() > 0);
    assert_eq!(v["best"]["joints_deg"].as_array().unwrap().len(), 66);
    assert_eq!(v["ranking"].as_array().unwrap().len(), 3);
    assert_eq!(v["ranking"][0]["index"], v["best"]["index"]);
    let w: f64 = v["weights"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .sum();
    assert!((w - 1.0).abs() < 1e-9);
    assert!(v["timing_ms"]["ik"].as_f64().is_some());
}

#[test]
fn plan_scenario_four_has_no_best_and_exits_one() {
    let map = small_map();
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario4_flat_3500.csv"),
        "--format",
        "json",
        "--grid",
        "5,8,8",
        "--map",
        &map,
    ]);
    let v = json_infeasible(&out);
    assert!(v["best"].is_null());
    assert_eq!(v["counts"]["feasible"], 0);
    // Every candidate's first failure, counted by rule.
    let d = &v["diagnosis"];
    let by_rule: u64 = d["by_rule"]
        .as_object()
        .unwrap()
        .values()
        .map(|n| n.as_u64().unwrap())
        .sum();
    assert_eq!(
        by_rule + d["outside_platform"].as_u64().unwrap(),
        d["candidates"].as_u64().unwrap()
    );
    assert_eq!(d["candidates"], v["counts"]["distinct"]);
    assert!(d["worst_pose"].is_u64());
    assert_eq!(d["next"][0], "check_and_cover", "{d}");
}

/// Why none is feasible, in the three cases a user meets first: a platform far from the part
/// (none of the set on it), an arm too small for the segment (the IRB 5400 on scenario 4), and
/// an arm whose joints do not fit (the IRB 6640 upright on scenario 1).
#[test]
fn nothing_feasible_says_why_and_what_to_try() {
    let run = |args: &[&str]| {
        let out = basepos(args);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let map = small_map();
    let far = run(&[
        "plan",
        &repo("data/paths/hood_1400x1150.csv"),
        "--platform=8000,9000,8000,9000,0,600",
        "--map",
        &map,
    ]);
    assert!(
        far.contains(
            "why none: of the 4221 candidates of the cone grid, outside the platform 4221"
        ),
        "{far}"
    );
    assert!(far.contains("to try: every candidate of the cone grid lies outside the platform"));
    let irb5400 = run(&[
        "plan",
        &repo("data/paths/scenario4_flat_3500.csv"),
        "--robot",
        &repo("data/robots/urdf/abb_irb5400_support/urdf/irb5400.urdf"),
        "--robot-overlay",
        &repo("data/robots/urdf/irb5400_overlay.toml"),
        "--no-map",
        "--grid",
        "4,8,8",
    ]);
    assert!(
        irb5400.contains("why none: of the 297 candidates"),
        "{irb5400}"
    );
    assert!(irb5400.contains("the pose that stopped the most candidates: pose "));
    assert!(irb5400.contains("to try: the segment may be too large for one base: `basepos check`"));
    let irb6640 = run(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--robot",
        &repo("data/robots/urdf/abb_irb6640_support/urdf/irb6640_185_280.urdf"),
        "--no-map",
        "--grid",
        "4,8,8",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&irb6640).unwrap();
    let d = &v["diagnosis"];
    assert!(
        d["next"]
            .as_array()
            .unwrap()
            .iter()
            .any(|s| s == "mount_or_yaw"),
        "{d}"
    );
}

#[test]
fn plan_all_and_joints_out() {
    let joints = tmp("joints.csv", "");
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario3_left_1800.csv"),
        "--format",
        "json",
        "--all",
        "--grid",
        "10,10,10",
        "--platform=-5000,5000,-5000,5000,-5000,5000",
        "--joints-out",
        &joints,
        "--no-map",
    ]);
    let v = json(&out);
    let all = v["candidates"].as_array().unwrap();
    assert_eq!(all.len(), 10 * 10 * 11 + 11);
    assert!(all.iter().all(|c| {
        ["outside_platform", "pruned", "infeasible", "feasible"]
            .contains(&c["status"].as_str().unwrap())
    }));
    assert!(!v["best"].is_null());
    let csv = std::fs::read_to_string(&joints).unwrap();
    assert_eq!(csv.lines().count(), 67);
}

#[test]
fn plan_with_the_map_agrees_with_the_plain_search() {
    let map = small_map();
    let f = repo("data/paths/scenario2_right_1800.csv");
    let with = json(&basepos(&["plan", &f, "--format", "json", "--map", &map]));
    let without = json(&basepos(&["plan", &f, "--format", "json", "--no-map"]));
    assert_eq!(with["ranking"], without["ranking"]);
    assert_eq!(with["weights"], without["weights"]);
    assert!(with["counts"]["pruned_by_map"].as_u64().unwrap() > 0);
    assert_eq!(without["counts"]["pruned_by_map"], 0);
}

/// `--all` in text lists every distinct candidate with its status and the first reason it
/// failed: the pose and the rule (map, reach, joint limit with the joint, wrist margin, step).
#[test]
fn plan_all_in_text_says_why_each_candidate_failed() {
    let map = small_map();
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--all",
        "--grid",
        "4,6,5",
        "--map",
        &map,
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<&str> = text.lines().filter(|l| l.starts_with("  [")).collect();
    assert_eq!(rows.len(), 4 * 6 * 6 + 6, "{text}");
    let pruned: Vec<&&str> = rows.iter().filter(|r| r.contains(" pruned ")).collect();
    assert!(!pruned.is_empty());
    assert!(pruned.iter().all(|r| r.contains(": rejected by the map")));
    let infeasible: Vec<&&str> = rows.iter().filter(|r| r.contains(" infeasible ")).collect();
    assert!(infeasible.iter().all(|r| {
        r.contains("pose ")
            && ["no IK solution", "limit", "wrist margin", "step"]
                .iter()
                .any(|w| r.contains(w))
    }));
    assert!(
        rows.iter()
            .filter(|r| r.contains(" feasible "))
            .all(|r| r.contains("xi* "))
    );
    // The JSON gives the same reasons, with the joint 1-based.
    let v = json(&basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--all",
        "--grid",
        "4,6,5",
        "--map",
        &map,
        "--format",
        "json",
    ]));
    for c in v["candidates"].as_array().unwrap() {
        let f = &c["failure"];
        match c["status"].as_str().unwrap() {
            "pruned" => assert_eq!(f["reason"], "map"),
            "infeasible" => {
                let r = f["reason"].as_str().unwrap();
                assert!(["reach", "joint_limit", "wrist_margin", "joint_step"].contains(&r));
                assert_eq!(f["joint"].is_null(), !r.starts_with("joint"), "{c}");
                assert!(f["pose"].as_u64().unwrap() < 66);
            }
            _ => assert!(f.is_null()),
        }
    }
}

/// With nothing feasible there are no weights (null) and no track file.
#[test]
fn nothing_feasible_has_no_weights_and_writes_no_track() {
    let map = small_map();
    let joints = test_dir().join("none.csv");
    let _ = std::fs::remove_file(&joints);
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario4_flat_3500.csv"),
        "--format",
        "json",
        "--grid",
        "3,6,6",
        "--map",
        &map,
        "--joints-out",
        joints.to_str().unwrap(),
    ]);
    let v = json_infeasible(&out);
    assert!(v["best"].is_null() && v["weights"].is_null());
    assert!(!joints.exists());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nothing written"));
    let text = basepos(&[
        "plan",
        &repo("data/paths/scenario4_flat_3500.csv"),
        "--grid",
        "3,6,6",
        "--map",
        &map,
    ]);
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("weights  none"), "{text}");
}

/// A path whose angles all lie within +-2 pi, and read as radians still describe a gentle
/// surface, draws a warning, and still plans; a gently curved part in degrees (all its angles
/// under 6.1 degrees) does not.
#[test]
fn radian_paths_draw_a_warning() {
    let map = small_map();
    let degrees = std::fs::read_to_string(repo("data/paths/scenario1_flat_1800.csv")).unwrap();
    let mut lines = degrees.lines();
    let mut radians = String::new();
    for l in lines.by_ref() {
        radians.push_str(l);
        radians.push('\n');
        if l.starts_with("x,") {
            break;
        }
    }
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        let r: Vec<String> = v[3..].iter().map(|d| d.to_radians().to_string()).collect();
        radians.push_str(&format!("{},{},{},{}\n", v[0], v[1], v[2], r.join(",")));
    }
    let f = tmp("radians.csv", &radians);
    let out = basepos(&["plan", &f, "--grid", "3,6,4", "--map", &map]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("radians?"));
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--grid",
        "3,6,4",
        "--map",
        &map,
    ]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("radians?"));
    let small = repo("data/paths/raster_strokes_along.csv");
    let out = basepos(&["plan", &small, "--grid", "3,6,4", "--map", &map]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("radians?"));
}

/// `plan --base X,Y,Z` scores one given base with the same rules: the grid's best base, given
/// back with `--grid`, has the best's xi* and no better candidate; without `--grid` there is no
/// xi*; an unreachable base says why.
#[test]
fn plan_scores_a_given_base() {
    let map = small_map();
    let f = repo("data/paths/scenario1_flat_1800.csv");
    let grid = json(&basepos(&[
        "plan", &f, "--map", &map, "--format", "json", "--grid", "10,20,20",
    ]));
    let p = grid["best"]["position_mm"].as_array().unwrap();
    let base = format!("--base={},{},{}", p[0], p[1], p[2]);
    let v = json(&basepos(&[
        "plan", &f, &base, "--map", &map, "--format", "json", "--grid", "10,20,20",
    ]));
    assert_eq!(v["feasible"], true);
    let close = |a: &serde_json::Value, b: &serde_json::Value| {
        let (a, b) = (a.as_array().unwrap(), b.as_array().unwrap());
        a.iter()
            .zip(b)
            .all(|(x, y)| (x.as_f64().unwrap() - y.as_f64().unwrap()).abs() < 1e-12)
    };
    assert!(close(&v["xi"], &grid["best"]["xi"]));
    assert!(
        (v["xi_star"].as_f64().unwrap() - grid["best"]["xi_star"].as_f64().unwrap()).abs() < 1e-12
    );
    assert_eq!(v["better_candidates"], 0);
    assert_eq!(v["weights"], grid["weights"]);
    let raw = json(&basepos(&["plan", &f, &base, "--format", "json"]));
    assert!(raw["xi_star"].is_null() && close(&raw["xi"], &grid["best"]["xi"]));
    let text = basepos(&["plan", &f, &base]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("give --grid"));
    let far = json_infeasible(&basepos(&[
        "plan", &f, "--base", "0,0,0", "--format", "json",
    ]));
    assert_eq!(far["feasible"], false);
    assert_eq!(far["failure"]["reason"], "reach");
    let slow = basepos(&["plan", &f, "--base", "0,0,0", "--speed", "-5"]);
    assert!(String::from_utf8_lossy(&slow.stderr).contains("--speed -5: must be a positive"));
    let bad = basepos(&["plan", &f, "--base", "1,2"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--base 1,2: expected 3"));
}

/// The cached map is built on first use and reused after (a robot with narrow joint ranges has
/// a map that builds in a moment).
#[test]
fn plan_builds_and_caches_the_map_on_first_use() {
    let robot_file = narrow_robot("narrow.toml");
    let bundled = std::fs::read_to_string(repo("data/robots/irb5500.toml")).unwrap();
    assert_ne!(std::fs::read_to_string(&robot_file).unwrap(), bundled);
    let cache = test_dir().join("first_use_cache");
    let _ = std::fs::remove_dir_all(&cache);
    let run = || {
        Command::new(env!("CARGO_BIN_EXE_basepos"))
            .args([
                "plan",
                &repo("data/paths/scenario1_flat_1800.csv"),
                "--robot",
                &robot_file,
                "--grid",
                "2,4,3",
            ])
            .env("BASEPOS_MAP_DIR", &cache)
            .output()
            .unwrap()
    };
    let first = run();
    assert!(
        answered(&first),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(String::from_utf8_lossy(&first.stderr).contains("building it once"));
    let maps = std::fs::read_dir(&cache)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".bpmap"))
        .count();
    assert_eq!(maps, 1, "one map, beside its lock");
    let second = run();
    assert!(answered(&second));
    assert!(
        second.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    let answer = |o: &Output| {
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        text.lines()
            .filter(|l| !l.starts_with("timing"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(answer(&first), answer(&second));
}

/// The text reads on its own: what the base position is, that a lower xi* is
/// better, no grid index outside `--all`, `check`'s base is not ranked, the weights after
/// collisions, a one-pose path without speed figures, and the `--base` sentence whole.
#[test]
fn the_text_explains_itself() {
    let map = small_map();
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let text = |args: &[&str]| {
        let o = basepos(args);
        assert!(
            o.status.code().is_some_and(|c| c < 2),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let plan = text(&["plan", &scenario, "--map", &map]);
    assert!(
        plan.starts_with("best base (robot frame origin, F1): "),
        "{plan}"
    );
    assert!(plan.contains("xi* ranks the feasible bases: lower is better"));
    assert!(!plan.contains("index ["), "{plan}");
    let check = text(&["check", &scenario, "--map", &map]);
    assert!(
        check.contains("not ranked: `basepos plan` gives the best"),
        "{check}"
    );
    let wall = repo("data/parts/booth_wall.stl");
    let meshed = text(&["plan", &scenario, "--map", &map, "--obstacle", &wall]);
    assert!(
        meshed.contains("the CRITIC weights are those of the"),
        "{meshed}"
    );
    let one = tmp(
        "one_pose.csv",
        "x,y,z,yaw,pitch,roll\n0,-1500,1000,0,90,0\n",
    );
    let single = text(&["plan", &one, "--no-map", "--grid", "2,4,3"]);
    assert!(
        single.contains("gun speed: none (no stroke has two poses"),
        "{single}"
    );
    assert!(
        !single.contains("mean 0 mm/s") && !single.contains("-0.0"),
        "{single}"
    );
    let given = text(&["plan", &scenario, "--no-map", "--base=-1504.5,326.1,1173.6"]);
    assert!(
        given.contains("--candidates SET to score this base against that set's feasible bases"),
        "{given}"
    );
}

/// `margins` in JSON, for the best base and a given one, recomputed from the track's own
/// joints and the bundled robot's limits ([-104, 104], [-65, 150], [-70, 70], +-720, +-180,
/// +-720 deg; the wrist singular at q5 = 0 and +-180).
#[test]
fn margins_are_the_tracks_own() {
    let map = small_map();
    let path = repo("data/paths/scenario1_flat_1800.csv");
    let plate = repo("data/parts/scenario1_plate.stl");
    let common = [
        "--part",
        plate.as_str(),
        "--map",
        map.as_str(),
        "--format",
        "json",
    ];
    let mut best = vec!["plan", path.as_str()];
    best.extend_from_slice(&common);
    let v = json(&basepos(&best));
    let b = &v["best"];
    let base = format!(
        "{},{},{}",
        b["position_mm"][0], b["position_mm"][1], b["position_mm"][2]
    );
    let mut given = vec!["plan", path.as_str(), "--base", base.as_str()];
    given.extend_from_slice(&common);
    let g = json(&basepos(&given));
    let limits = [
        (-104.0, 104.0),
        (-65.0, 150.0),
        (-70.0, 70.0),
        (-720.0, 720.0),
        (-180.0, 180.0),
        (-720.0, 720.0),
    ];
    for answer in [b, &g] {
        let m = &answer["margins"];
        let rows: Vec<Vec<f64>> = answer["joints_deg"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| (0..6).map(|k| r[k].as_f64().unwrap()).collect())
            .collect();
        for (j, (lo, hi)) in limits.iter().enumerate() {
            let want = rows
                .iter()
                .map(|q| (q[j] - lo).min(hi - q[j]))
                .fold(f64::INFINITY, f64::min);
            let got = m["joint_limit_deg"][j].as_f64().unwrap();
            assert!(
                (got - want).abs() < 1e-6,
                "q{}: {got} against {want}",
                j + 1
            );
        }
        let wrist = rows
            .iter()
            .map(|q| q[4].abs().min(180.0 - q[4].abs()))
            .fold(f64::INFINITY, f64::min);
        assert!((m["wrist_deg"].as_f64().unwrap() - wrist).abs() < 1e-6);
        assert!(wrist >= m["wrist_margin_deg"].as_f64().unwrap());
        // Scenario 1 is one stroke: every step counts.
        let step = rows
            .windows(2)
            .flat_map(|w| (0..6).map(move |k| (w[1][k] - w[0][k]).abs()))
            .fold(0.0, f64::max);
        assert!((m["max_step_deg"].as_f64().unwrap() - step).abs() < 1e-6);
        assert!(step <= 30.0);
        let c = m["clearance_mm"].as_f64().unwrap();
        assert!(c >= 20.0, "{m}");
        assert_eq!(m["clearance_at"]["object"], "part scenario1_plate.stl");
        assert!(m["speed_shortfall_mm_s"].as_f64().unwrap() >= 0.0);
    }
}
