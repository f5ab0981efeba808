//! End-to-end tests of `basepos check`: its verdict and exit status.

use crate::util::*;

#[test]
fn check_exit_status_tells_feasible_from_infeasible() {
    let map = small_map();
    let v = json(&basepos(&[
        "check",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--format",
        "json",
        "--map",
        &map,
    ]));
    assert_eq!(v["feasible"], true);
    let out = basepos(&[
        "check",
        &repo("data/paths/scenario4_flat_3500.csv"),
        "--format",
        "json",
        "--grid",
        "3,6,6",
        "--map",
        &map,
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["feasible"], false);
    let runs = v["runs"].as_array().unwrap();
    if !runs.is_empty() {
        assert_eq!(runs[0]["first"], 0);
        assert_eq!(runs.last().unwrap()["last"], 65);
    }
    let bad = tmp("check_bad.csv", "x,y,z\n");
    assert_eq!(
        basepos(&["check", &bad, "--map", &map]).status.code(),
        Some(2)
    );
}
