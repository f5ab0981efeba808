//! End-to-end tests of `basepos robot`: forward and inverse kinematics from the command line.

use crate::util::*;

#[test]
fn robot_fk_matches_the_spec_at_zero_and_takes_negative_numbers() {
    let v = json(&basepos(&[
        "robot", "fk", "0", "0", "0", "0", "0", "0", "--format", "json",
    ]));
    let p = &v["flange"]["position_mm"];
    assert!((p[0].as_f64().unwrap() - 1722.101).abs() < 1e-3);
    assert!((v["tcp"]["position_mm"][0].as_f64().unwrap() - 1972.101).abs() < 1e-3);
    let out = basepos(&["robot", "fk", "0", "-30", "10", "0", "-90", "0"]);
    assert!(out.status.success());
}

#[test]
fn robot_ik_round_trips_fk() {
    let q = ["10", "20", "-15", "30", "-60", "45"];
    let mut args = vec!["robot", "fk"];
    args.extend(q);
    args.extend(["--format", "json"]);
    let fk = json(&basepos(&args));
    let p = &fk["tcp"]["position_mm"];
    let ypr = &fk["tcp"]["ypr_deg"];
    let vals: Vec<String> = [&p[0], &p[1], &p[2], &ypr[0], &ypr[1], &ypr[2]]
        .iter()
        .map(|v| v.to_string())
        .collect();
    let mut ik_args = vec!["robot", "ik"];
    ik_args.extend(vals.iter().map(String::as_str));
    ik_args.extend(["--format", "json"]);
    let ik = json(&basepos(&ik_args));
    let sols = ik["solutions"].as_array().unwrap();
    let want: Vec<f64> = q.iter().map(|s| s.parse().unwrap()).collect();
    assert!(sols.iter().any(|s| {
        let j: Vec<f64> = s["joints_deg"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        j.iter()
            .zip(&want)
            .all(|(a, b)| ((a - b + 180.0).rem_euclid(360.0) - 180.0).abs() < 1e-4)
            && s["wrist_ok"] == true
    }));
}

#[test]
fn robot_bad_input_is_one_line_and_non_zero() {
    for args in [
        vec!["robot", "fk", "1", "2", "3"],
        vec!["robot", "fk", "1", "2", "3", "4", "5", "x"],
        vec!["robot", "fk", "1", "2", "3", "4", "5", "nan"],
        vec!["robot", "ik", "1", "2", "3"],
    ] {
        let out = basepos(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).starts_with("error:"),
            "{args:?}"
        );
    }
    let bad = tmp("bad_robot.toml", "name = \"x\"\n");
    let out = basepos(&["robot", "fk", "0", "0", "0", "0", "0", "0", "--robot", &bad]);
    assert_eq!(out.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(
        msg.contains("bad_robot.toml") && msg.contains("missing field"),
        "{msg}"
    );
    assert_eq!(msg.lines().count(), 1, "{msg}");
}

#[test]
fn numerical_ik_plans_scenario_1_as_the_closed_form_does() {
    // The bundled robot with `ik = "numeric"`: its IK is the general chain's multi-start, and
    // the plan finds the same feasible bases, the same best base and the same scores.
    let text = std::fs::read_to_string(repo("data/robots/irb5500.toml")).unwrap();
    let numeric = test_dir().join("irb5500_numeric.toml");
    std::fs::write(&numeric, format!("ik = \"numeric\"\n{text}")).unwrap();
    let path = repo("data/paths/scenario1_flat_1800.csv");
    let plan = |robot: &str| {
        json(&basepos(&[
            "plan", &path, "--robot", robot, "--no-map", "--all", "--format", "json",
        ]))
    };
    let (closed, general) = (
        plan(&repo("data/robots/irb5500.toml")),
        plan(numeric.to_str().unwrap()),
    );
    let feasible = |p: &serde_json::Value| -> Vec<(String, f64)> {
        p["candidates"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["status"] == "feasible")
            .map(|c| (c["index"].to_string(), c["xi_star"].as_f64().unwrap()))
            .collect()
    };
    let (a, b) = (feasible(&closed), feasible(&general));
    assert_eq!(a.len(), 12);
    assert_eq!(a.len(), b.len());
    for ((ia, xa), (ib, xb)) in a.iter().zip(&b) {
        assert_eq!(ia, ib);
        assert!((xa - xb).abs() < 1e-6, "{ia}: {xa} {xb}");
    }
    assert_eq!(closed["best"]["index"], general["best"]["index"]);
}
