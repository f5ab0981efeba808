//! End-to-end tests: run the `basepos` binary on the bundled examples and on bad input.

use std::path::PathBuf;
use std::process::{Command, Output};

mod util;
use util::*;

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

/// The default map's cache location (`basepos map path`), seeded with the small map so that
/// the README's first command runs as it does once its map is cached.
fn seed_default_map() {
    static SEEDED: std::sync::OnceLock<()> = std::sync::OnceLock::new();
    SEEDED.get_or_init(|| {
        let out = basepos(&["map", "path"]);
        assert!(out.status.success());
        let path = PathBuf::from(String::from_utf8(out.stdout).unwrap().trim());
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::copy(small_map(), &path).unwrap();
    });
}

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
fn plan_scenario_four_has_no_best_and_exits_zero() {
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
    let v = json(&out);
    assert!(v["best"].is_null());
    assert_eq!(v["counts"]["feasible"], 0);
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
fn plan_bad_input_names_file_and_line() {
    let cases = [
        ("x,y,z,yaw,pitch\n0,0,0,0,0\n", ":1: missing column `roll`"),
        (
            "x,y,z,yaw,pitch,roll\n0,0,0,0,0,0\n0,abc,0,0,0,0\n",
            ":3: `abc` is not a number",
        ),
        ("x,y,z,yaw,pitch,roll\n", "no path points"),
        (
            "x,y,z,qw,qx,qy,qz\n0,0,0,0.5,0,0,0\n",
            ":2: quaternion norm",
        ),
    ];
    for (i, (text, msg)) in cases.iter().enumerate() {
        let f = tmp(&format!("bad{i}.csv"), text);
        let out = basepos(&["plan", &f]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error: ") && err.contains(&f) && err.contains(msg),
            "{err}"
        );
    }
    let out = basepos(&["plan", "/nonexistent/path.csv"]);
    assert_eq!(out.status.code(), Some(2));
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--grid",
        "1,2",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--grid"));
}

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

#[test]
fn map_info_validate_and_query() {
    let map = small_map();
    let info = json(&basepos(&["map", "info", &map, "--format", "json"]));
    assert_eq!(info["matches_robot"], true);
    assert_eq!(info["grid"]["cell_mm"], 80.0);
    let v = json(&basepos(&[
        "map",
        "validate",
        &map,
        "--samples",
        "50000",
        "--format",
        "json",
    ]));
    assert_eq!(v["misses"], 0);
    assert_eq!(v["samples"], 50000);
    // A reachable flange pose (from FK) and one far out of reach.
    let fk = json(&basepos(&[
        "robot", "fk", "20", "30", "-10", "40", "60", "0", "--format", "json",
    ]));
    let (p, y) = (&fk["flange"]["position_mm"], &fk["flange"]["ypr_deg"]);
    let poses = tmp(
        "poses.csv",
        &format!(
            "x,y,z,yaw,pitch,roll\n{},{},{},{},{},{}\n9000,0,0,0,0,0\n",
            p[0], p[1], p[2], y[0], y[1], y[2]
        ),
    );
    let out = basepos(&["map", "query", &map, "--poses", &poses]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout), "1\n0\n");
}

#[test]
fn damaged_or_foreign_maps_are_refused() {
    let map = small_map();
    let bytes = std::fs::read(&map).unwrap();
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 3] ^= 1;
    let cases = [
        (tmp("flipped.bpmap", ""), flipped, "checksum"),
        (
            tmp("short.bpmap", ""),
            bytes[..bytes.len() / 2].to_vec(),
            "truncated",
        ),
        (tmp("empty.bpmap", ""), Vec::new(), "too short"),
    ];
    for (path, content, msg) in cases {
        std::fs::write(&path, content).unwrap();
        let out = basepos(&[
            "plan",
            &repo("data/paths/scenario1_flat_1800.csv"),
            "--map",
            &path,
        ]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error: ") && err.contains(&path) && err.contains(msg),
            "{err}"
        );
    }
    let robot = tmp(
        "narrow.toml",
        &std::fs::read_to_string(repo("data/robots/irb5500.toml"))
            .unwrap()
            .replace("q1 = [-104.0, 104.0]", "q1 = [-90.0, 90.0]"),
    );
    let out = basepos(&["map", "validate", &map, "--robot", &robot]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("another robot"));
    let out = basepos(&["map", "info", &test_dir().to_string_lossy()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("directory"));
}

/// Every kind of bad input of docs/exit-status.md: the command, a part of the message, status 2.
#[test]
fn bad_input_table() {
    let good = std::fs::read_to_string(repo("data/paths/scenario1_flat_1800.csv")).unwrap();
    let robot = std::fs::read_to_string(repo("data/robots/irb5500.toml")).unwrap();
    let paths: &[(&str, String, &str)] = &[
        (
            "missing_col",
            "x,y,z,yaw,pitch\n0,0,0,0,0\n".into(),
            ":1: missing column `roll`",
        ),
        (
            "extra_col",
            "x,y,z,yaw,pitch,roll,speed\n0,0,0,0,0,0,1\n".into(),
            ":1: unknown column `speed`",
        ),
        (
            "extra_value",
            "x,y,z,yaw,pitch,roll\n0,0,0,0,0,0,7\n".into(),
            ":2: 7 values, but the header has 6 columns",
        ),
        ("empty", String::new(), "no header line"),
        (
            "header_only",
            "x,y,z,yaw,pitch,roll\n".into(),
            "no path points",
        ),
        (
            "nan",
            "x,y,z,yaw,pitch,roll\n0,0,NaN,0,0,0\n".into(),
            ":2: `NaN` is not a finite number",
        ),
        (
            "inf",
            "x,y,z,yaw,pitch,roll\n0,0,0,inf,0,0\n".into(),
            ":2: `inf` is not a finite number",
        ),
        (
            "absurd",
            "x,y,z,yaw,pitch,roll\n0,0,0,0,0,0\n3e9,0,0,0,0,0\n".into(),
            ":3: coordinate",
        ),
        (
            "metres",
            "x,y,z,yaw,pitch,roll\n0,0,0,0,0,0\n1.8,0,0,0,0,0\n".into(),
            "not metres",
        ),
        (
            "quat",
            "x,y,z,qw,qx,qy,qz\n0,0,0,0.9,0,0,0\n".into(),
            ":2: quaternion norm",
        ),
        (
            "duplicate",
            "x,y,z,yaw,pitch,roll\n0,0,0,0,0,0\n0,0,0,0,0,0\n".into(),
            ":3: repeats the point of line 2",
        ),
    ];
    for (name, text, msg) in paths {
        let f = tmp(&format!("bad_{name}.csv"), text);
        for cmd in ["plan", "check"] {
            let out = basepos(
                &[cmd, &f, "--no-map"]
                    .iter()
                    .filter(|a| cmd == "plan" || **a != "--no-map")
                    .copied()
                    .collect::<Vec<_>>(),
            );
            assert_eq!(out.status.code(), Some(2), "{cmd} {name}");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(
                err.starts_with(&format!("error: {f}"))
                    && err.contains(msg)
                    && err.lines().count() == 1,
                "{cmd} {name}: {err}"
            );
        }
    }
    // A BOM and CRLF line ends are fine.
    let crlf = tmp(
        "crlf.csv",
        &format!("\u{feff}{}", good.replace('\n', "\r\n")),
    );
    let out = basepos(&["plan", &crlf, "--no-map", "--grid", "2,4,2"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let robots: &[(&str, String, &str)] = &[
        (
            "missing_key",
            robot.replacen("d_mm = 436.0\n", "", 1),
            "missing field `d_mm`",
        ),
        (
            "wrong_type",
            robot.replacen("a_mm = 1300.0", "a_mm = \"long\"", 1),
            ":28: invalid type",
        ),
        (
            "min_max",
            robot.replacen("q3 = [-70.0, 70.0]", "q3 = [70.0, -70.0]", 1),
            "key `limits.q3`: min 70 is greater than max -70",
        ),
        (
            "zero_rows",
            robot.split("[[dh]]").next().unwrap().to_string()
                + &robot[robot.find("[flange]").unwrap()..],
            "missing field `dh`",
        ),
        (
            "short_row",
            robot.replacen("q4 = [-720.0, 720.0]", "q4 = []", 1),
            "q4 = []",
        ),
        (
            "nan",
            robot.replacen("d_mm = 1510.5", "d_mm = nan", 1),
            "key `dh[3]`: NaN is not a finite number",
        ),
        (
            "axis_speed",
            robot.replacen("speed_deg_s = [137.0", "speed_deg_s = [-1.0", 1),
            "key `axes.speed_deg_s`: -1 is not in (0, 1e6)",
        ),
    ];
    for (name, text, msg) in robots {
        let f = tmp(&format!("bad_{name}.toml"), text);
        let out = basepos(&["robot", "fk", "0", "0", "0", "0", "0", "0", "--robot", &f]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with(&format!("error: {f}"))
                && err.contains(msg)
                && err.lines().count() == 1,
            "{name}: {err}"
        );
    }

    let map = small_map();
    let bytes = std::fs::read(&map).unwrap();
    let mut version = bytes.clone();
    version[8] = 99;
    let mut flipped_header = bytes.clone();
    flipped_header[40] ^= 0x80;
    let maps: Vec<(&str, Vec<u8>, &str)> = vec![
        ("other_version", version, "format version 99"),
        ("flipped_header", flipped_header, "damaged header"),
        ("not_a_map", b"hello, this is not a map at all; it is long enough to have a header of bytes in it, really it is; yes it is long enough by now for two hundred bytes I think so far......................................".to_vec(), "wrong magic"),
    ];
    for (name, content, msg) in maps {
        let f = tmp(&format!("bad_{name}.bpmap"), "");
        std::fs::write(&f, content).unwrap();
        let out = basepos(&["map", "validate", &f, "--samples", "10"]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with(&format!("error: {f}")) && err.contains(msg),
            "{name}: {err}"
        );
    }
}

/// Interrupting a map build at any moment never leaves a file at the target that opens as a
/// (half-written) map: the build writes a temporary file and renames it when complete.
#[test]
fn interrupted_map_build_leaves_no_half_map() {
    let mut seed = 12345u64;
    for (i, signal) in ["KILL", "INT", "KILL", "INT", "KILL", "KILL"]
        .iter()
        .enumerate()
    {
        let out = test_dir().join(format!("interrupted{i}.bpmap"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_basepos"))
            .args([
                "map",
                "build",
                "--out",
                &out.to_string_lossy(),
                "--cell-mm",
                "60",
                "--direction-cells",
                "16",
                "--arm-step-deg",
                "1.5",
                "--wrist-step-deg",
                "3",
            ])
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        std::thread::sleep(std::time::Duration::from_millis(50 + (seed >> 33) % 1500));
        let _ = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status();
        let status = child.wait().unwrap();
        if out.exists() {
            // The build finished before the signal: the file must be whole.
            let info = basepos(&["map", "info", &out.to_string_lossy()]);
            assert!(
                info.status.success(),
                "run {i} ({signal}, {status}): {}",
                String::from_utf8_lossy(&info.stderr)
            );
        }
    }
}

/// A reader that stops early (`| head`) ends the output quietly, not with an internal error.
#[test]
fn closed_stdout_is_not_an_error() {
    use std::io::{BufRead, BufReader};
    let map = small_map();
    let rows: String = (0..20_000)
        .map(|i| format!("{},0,1000,0,90,0\n", 1000 + i % 500))
        .collect();
    let poses = tmp("many_poses.csv", &format!("x,y,z,yaw,pitch,roll\n{rows}"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_basepos"))
        .args(["map", "query", &map, "--poses", &poses])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first == "0\n" || first == "1\n");
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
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

/// Files we write: through a link to its target, never over a device, a directory or a
/// read-only file, errors naming the path typed, `-` for standard output.
#[test]
fn joints_out_is_written_safely() {
    use std::os::unix::fs::{PermissionsExt, symlink};
    let map = small_map();
    let path = repo("data/paths/scenario1_flat_1800.csv");
    let plan_to = |out: &str| {
        basepos(&[
            "plan",
            &path,
            "--grid",
            "4,6,5",
            "--map",
            &map,
            "--format",
            "json",
            "--joints-out",
            out,
        ])
    };
    let dir = test_dir().join("joints_out");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("track.csv");
    std::fs::write(&target, "old").unwrap();
    let link = dir.join("link.csv");
    symlink(&target, &link).unwrap();
    assert!(plan_to(link.to_str().unwrap()).status.success());
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let written = std::fs::read_to_string(&target).unwrap();
    assert!(
        written.starts_with("t_s,pose,q1,q2,q3,q4,q5,q6\n0.0000,0,"),
        "{written}"
    );

    let ro = dir.join("ro.csv");
    std::fs::write(&ro, "keep").unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    for (out, msg) in [
        (ro.to_str().unwrap(), "is read-only; not replaced"),
        ("/dev/null", "is not a regular file"),
        (dir.to_str().unwrap(), "is a directory"),
    ] {
        let o = plan_to(out);
        assert_eq!(o.status.code(), Some(2), "{out}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.starts_with(&format!("error: --joints-out {out}: {msg}")) && !err.contains(".tmp"),
            "{err}"
        );
    }
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "keep");
    assert_eq!(
        std::fs::metadata(&ro).unwrap().permissions().mode() & 0o777,
        0o444
    );
    let under_a_file = target.join("x.csv");
    let o = plan_to(under_a_file.to_str().unwrap());
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with(&format!("error: --joints-out {}", under_a_file.display())),
        "{err}"
    );

    // `-` is standard output: the JSON line, then the track.
    let o = basepos(&[
        "plan",
        &path,
        "--grid",
        "4,6,5",
        "--map",
        &map,
        "--joints-out",
        "-",
        "--top",
        "1",
    ]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.starts_with("t_s,pose,q1,q2,q3,q4,q5,q6\n"), "{text}");
    assert!(!std::path::Path::new("-").exists());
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
    let v = json(&out);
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

/// A missing map file is named with the system's reason once; an unwritable cache is found
/// before any work, with the ways out.
#[test]
fn map_errors_are_said_once_and_early() {
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--map",
        "nosuch.bpmap",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
    assert!(err.starts_with("error: nosuch.bpmap"), "{err}");

    let blocker = test_dir().join("a_file");
    std::fs::write(&blocker, "").unwrap();
    let t = std::time::Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_basepos"))
        .args(["plan", &repo("data/paths/scenario1_flat_1800.csv")])
        .env("BASEPOS_MAP_DIR", blocker.join("cache"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("BASEPOS_MAP_DIR") && err.contains("--no-map"),
        "{err}"
    );
    assert!(!err.contains("building"), "no build was started: {err}");
    // Not a timing assertion on the product: a build would take tens of seconds.
    assert!(t.elapsed().as_secs() < 20);
}

/// A path whose angles all lie within +-2 pi draws a warning, and still plans.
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
}

/// Every numeric option takes a negative value and answers with its own message (no clap tip).
#[test]
fn negative_numbers_get_our_messages() {
    let path = repo("data/paths/scenario1_flat_1800.csv");
    for (args, msg) in [
        (
            vec!["--max-joint-step", "-5"],
            "--max-joint-step -5: must be in (0, 360]",
        ),
        (vec!["--top", "-1"], "`-1` is not a whole number"),
        (
            vec!["--standoff", "-5"],
            "--standoff -5: must be a non-negative",
        ),
        (
            vec!["--grid", "-1,2,3"],
            "--grid -1,2,3: K and L must be whole numbers",
        ),
        (
            vec!["--radii", "-5,10"],
            "--radii -5,10: need 0 <= MIN <= MAX",
        ),
    ] {
        let mut all = vec!["plan", path.as_str(), "--no-map"];
        all.extend(&args);
        let out = basepos(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(msg) && !err.contains("-- -"),
            "{args:?}: {err}"
        );
    }
    let out = basepos(&["map", "validate", "x.bpmap", "--samples", "-3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("`-3` is not a whole number"));
    let out = basepos(&["map", "build", "--out", "/tmp/x.bpmap", "--cell-mm", "-3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cell size -3 mm"));
}

/// The cached map is built on first use and reused after (a robot with narrow joint ranges has
/// a map that builds in a moment).
#[test]
fn plan_builds_and_caches_the_map_on_first_use() {
    let robot = std::fs::read_to_string(repo("data/robots/irb5500.toml")).unwrap();
    let narrow = robot
        .replacen("q2 = [-65.0, 150.0]", "q2 = [20.0, 40.0]", 1)
        .replacen("q3 = [-70.0, 70.0]", "q3 = [-10.0, 10.0]", 1);
    assert_ne!(narrow, robot);
    let robot_file = tmp("narrow.toml", &narrow);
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
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(String::from_utf8_lossy(&first.stderr).contains("building it once"));
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 1);
    let second = run();
    assert!(second.status.success());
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

/// Point clouds and point-and-normal paths from the command line: a `.pcd` is a target set in
/// metres; the binary and ASCII clouds plan alike; a path without an ellipse axis needs a
/// round or symmetric spray; `--units m` scales a CSV.
#[test]
fn pcd_targets_and_normal_paths() {
    let map = small_map();
    let run = |file: &str, extra: &[&str]| {
        let mut args = vec![
            "plan", file, "--map", &map, "--format", "json", "--grid", "5,10,8",
        ];
        args.extend(extra);
        basepos(&args)
    };
    let ascii = json(&run(
        &repo("data/paths/blade_two_faces.pcd"),
        &["--spray", "round"],
    ));
    let binary = json(&run(
        &repo("data/paths/blade_two_faces_binary.pcd"),
        &["--spray", "round"],
    ));
    assert_eq!(ascii["best"]["index"], binary["best"]["index"]);
    assert_eq!(ascii["counts"], binary["counts"]);
    assert_eq!(ascii["best"]["joints_deg"].as_array().unwrap().len(), 144);
    assert_eq!(ascii["weights"][1], 0.0);
    let out = run(&repo("data/paths/blade_two_faces.pcd"), &[]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no ellipse axis") && err.contains("--spray round"),
        "{err}"
    );
    let out = basepos(&[
        "check",
        &repo("data/paths/blade_two_faces.pcd"),
        "--spray",
        "round",
        "--map",
        &map,
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["runs"].as_array().unwrap().len(), 0);

    // The same cloud in millimetres, said so.
    let text = std::fs::read_to_string(repo("data/paths/raster_strokes_along.csv")).unwrap();
    let mut metres = String::new();
    for l in text.lines() {
        let v: Vec<&str> = l.split(',').collect();
        match v[0].parse::<f64>() {
            Ok(_) => {
                let xyz: Vec<String> = v[..3]
                    .iter()
                    .map(|c| (c.parse::<f64>().unwrap() / 1000.0).to_string())
                    .collect();
                metres.push_str(&format!("{},{}\n", xyz.join(","), v[3..].join(",")));
            }
            Err(_) => metres.push_str(&format!("{l}\n")),
        }
    }
    let f = tmp("metres.csv", &metres);
    let mm = json(&run(&repo("data/paths/raster_strokes_along.csv"), &[]));
    let m = json(&run(&f, &["--units", "m"]));
    assert_eq!(mm["best"]["index"], m["best"]["index"]);
    let out = run(&f, &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--units m"));
}

/// `cover`: the 3.2 m x 2.4 m panel in 2 stations (minimal by the lower bound), scenario 4 in
/// at most 4; every written patch file, planned again, is feasible with the base cover
/// reported; with --overlap 0 the patches cover every pose exactly once.
#[test]
fn cover_cuts_into_few_stations_whose_files_plan_alike() {
    let map = small_map();
    for (file, most) in [
        ("data/paths/panel_3200x2400.csv", 2),
        ("data/paths/scenario4_flat_3500.csv", 4),
    ] {
        let dir = test_dir().join(format!("cover_{most}"));
        let _ = std::fs::remove_dir_all(&dir);
        let out = basepos(&[
            "cover",
            &repo(file),
            "--map",
            &map,
            "--format",
            "json",
            "--out-dir",
            dir.to_str().unwrap(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let stations = v["stations"].as_array().unwrap();
        assert!(stations.len() <= most && stations.len() >= 2, "{file}: {v}");
        assert_eq!(v["count"].as_u64().unwrap() as usize, stations.len());
        let lb = v["lower_bound"].as_u64().unwrap() as usize;
        assert!(lb >= 1 && lb <= stations.len());
        assert_eq!(v["minimal"], lb == stations.len());
        assert!(v["uncovered"].as_array().unwrap().is_empty());
        let mut seen: Vec<u64> = stations
            .iter()
            .flat_map(|s| {
                s["poses"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|p| p.as_u64().unwrap())
            })
            .collect();
        seen.sort_unstable();
        let n = seen.len() as u64;
        assert_eq!(
            seen,
            (0..n).collect::<Vec<_>>(),
            "{file}: each pose exactly once"
        );
        for s in stations {
            let path = s["path_file"].as_str().unwrap();
            let again = json(&basepos(&["plan", path, "--map", &map, "--format", "json"]));
            assert_eq!(again["best"]["index"], s["base"]["index"], "{path}");
            assert_eq!(
                again["best"]["position_mm"], s["base"]["position_mm"],
                "{path}"
            );
            assert!(std::path::Path::new(&path.replace(".csv", ".plan.json")).exists());
            let module = std::fs::read_to_string(path.replace(".csv", ".mod")).unwrap();
            assert!(module.starts_with("MODULE Station") && module.contains("MoveL p0002"));
        }
    }
    // With an overlap, poses near a cut belong to both sides.
    let out = basepos(&[
        "cover",
        &repo("data/paths/panel_3200x2400.csv"),
        "--map",
        &map,
        "--format",
        "json",
        "--overlap",
        "100",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let total: usize = v["stations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["poses"].as_array().unwrap().len())
        .sum();
    assert!(total > 330, "{v}");
    let out = basepos(&[
        "cover",
        &repo("data/paths/panel_3200x2400.csv"),
        "--overlap",
        "-1",
    ]);
    assert_eq!(out.status.code(), Some(2));
}

/// `cover` of a target set: the two-face blade is covered; its count is compared with the
/// lower bound.
#[test]
fn cover_of_a_target_set() {
    let map = small_map();
    let out = basepos(&[
        "cover",
        &repo("data/paths/blade_two_faces.pcd"),
        "--spray",
        "round",
        "--map",
        &map,
        "--format",
        "json",
        "--grid",
        "5,10,8",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["uncovered"].as_array().unwrap().is_empty(), "{v}");
    let count = v["count"].as_u64().unwrap();
    assert!(count >= v["lower_bound"].as_u64().unwrap());
    assert_eq!(v["minimal"], count == v["lower_bound"].as_u64().unwrap());
    let poses: usize = v["stations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["poses"].as_array().unwrap().len())
        .sum();
    assert_eq!(poses, 144);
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
    let far = json(&basepos(&[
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

/// Gun speed in `plan`: the best base's, the top entries' and the naive base's (when
/// feasible), `--rank-by speed`, the `t_s` column, and a RAPID module against its golden file.
#[test]
fn plan_reports_gun_speed_and_writes_rapid() {
    let dir = test_dir().join("speed");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let joints = dir.join("j.csv");
    let module = dir.join("p.mod");
    let f = "../../data/paths/raster_strokes_along.csv";
    let v = json(&basepos(&[
        "plan",
        f,
        "--no-map",
        "--format",
        "json",
        "--top",
        "3",
        "--speed",
        "800",
        "--joints-out",
        joints.to_str().unwrap(),
        "--rapid",
        module.to_str().unwrap(),
    ]));
    let s = &v["best"]["speed"];
    assert_eq!(s["programmed_mm_s"], 800.0);
    let (mean, min) = (
        s["mean_mm_s"].as_f64().unwrap(),
        s["min_mm_s"].as_f64().unwrap(),
    );
    assert!(
        mean > 0.0 && mean <= 800.0 + 1e-9 && min <= 800.0 + 1e-9,
        "{s}"
    );
    assert!(
        s["transition_s"].as_f64().unwrap() > 0.0,
        "8 strokes have 7 transitions"
    );
    assert!(v["axis_limits"].as_str().unwrap().starts_with("stand-in"));
    for r in v["ranking"].as_array().unwrap() {
        assert!(r["speed"]["std_mm_s"].as_f64().is_some());
    }
    let csv = std::fs::read_to_string(&joints).unwrap();
    let times: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(times.len(), 184);
    assert!(times.windows(2).all(|w| w[1] > w[0]));
    let by_speed = json(&basepos(&[
        "plan",
        f,
        "--no-map",
        "--grid",
        "4,8,6",
        "--format",
        "json",
        "--top",
        "50",
        "--rank-by",
        "speed",
        "--speed",
        "800",
    ]));
    let stds: Vec<f64> = by_speed["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["speed"]["std_mm_s"].as_f64().unwrap())
        .collect();
    assert!(stds.windows(2).all(|w| w[0] <= w[1]), "{stds:?}");
    // The module against its golden file (BASEPOS_BLESS=1 writes it afresh).
    let text = std::fs::read_to_string(&module).unwrap();
    // The header names the command as typed, temporary paths included: checked here, and kept
    // out of the golden file.
    let (head, text) = text.split_once('\n').unwrap();
    let (written_by, rest) = text.split_once('\n').unwrap();
    assert!(written_by.starts_with(
        "  ! Written by: basepos plan ../../data/paths/raster_strokes_along.csv --no-map"
    ));
    assert!(written_by.ends_with(&format!("--rapid {}", module.display())));
    let text = format!("{head}\n{rest}");
    let golden = repo("tests/golden/raster_strokes_along.mod");
    if std::env::var_os("BASEPOS_BLESS").is_some() {
        std::fs::write(&golden, &text).unwrap();
    }
    assert_eq!(
        text,
        std::fs::read_to_string(&golden).unwrap(),
        "the RAPID module changed"
    );
    // Each stroke starts where the arm stands (jStart, or the joint move to its first pose):
    // no zero-length move to it.
    assert_eq!(text.matches("MoveL ").count(), 184 - 8);
    assert_eq!(text.matches("MoveJ ").count(), 7);
    assert!(text.starts_with("MODULE BasePos\n") && text.ends_with("ENDMODULE\n"));
}

/// The README's collision example: the plate, the car body and the booth wall.
#[test]
fn plan_with_part_and_obstacle_meshes() {
    seed_default_map();
    let args = |format: &'static str| {
        vec![
            "plan".to_string(),
            repo("data/paths/scenario1_flat_1800.csv"),
            "--part".into(),
            repo("data/parts/scenario1_plate.stl"),
            "--part".into(),
            repo("data/parts/car_body_box.stl"),
            "--obstacle".into(),
            repo("data/parts/booth_wall.stl"),
            "--all".into(),
            "--format".into(),
            format.into(),
        ]
    };
    let run = |format| {
        let a = args(format);
        basepos(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let v = json(&run("json"));
    let c = v["best"]["clearance_mm"].as_f64().unwrap();
    assert!((19.5..300.0).contains(&c), "{c}");
    assert_eq!(v["best"]["clearance_at"]["solid"], "gun");
    assert_eq!(
        v["best"]["clearance_at"]["object"],
        "part scenario1_plate.stl"
    );
    assert!(v["mesh_load_ms"].as_f64().is_some());
    let collided: Vec<&serde_json::Value> = v["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["status"] == "collision")
        .collect();
    assert_eq!(
        collided.len() as u64,
        v["counts"]["collision"].as_u64().unwrap()
    );
    assert!(
        collided
            .iter()
            .any(|c| c["failure"]["object"] == "obstacle booth_wall.stl"
                && c["failure"]["pose"].is_u64())
    );
    let text = run("text");
    assert!(text.status.success());
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("clearance ") && text.contains("gun to part scenario1_plate.stl"));
    assert!(text.contains("collision: lower_arm within the clearance of obstacle booth_wall.stl"));
}

#[test]
fn a_base_inside_a_closed_box_is_refused_by_its_pedestal() {
    let box_obj = tmp(
        "box.obj",
        "v -2500 -700 900\nv -1000 -700 900\nv -1000 1200 900\nv -2500 1200 900\n\
         v -2500 -700 2200\nv -1000 -700 2200\nv -1000 1200 2200\nv -2500 1200 2200\n\
         f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n",
    );
    let v = json(&basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--base",
        "-1504.5,326.1,1173.6",
        "--part",
        &box_obj,
        "--format",
        "json",
    ]));
    assert_eq!(v["feasible"], false);
    assert_eq!(v["failure"]["reason"], "collision");
    assert_eq!(v["failure"]["solid"], "pedestal");
    assert_eq!(v["failure"]["object"], "part box.obj");
    assert!(v["failure"]["pose"].is_null());
}

#[test]
fn bad_meshes_name_the_file_and_the_problem() {
    let cases: &[(&str, &str, &str)] = &[
        ("empty.obj", "# nothing\n", "the mesh has no triangles"),
        (
            "flat.obj",
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
            "degenerate",
        ),
        (
            "nan.obj",
            "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n",
            "not a finite number",
        ),
        (
            "tiny.obj",
            "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n",
            "add --mesh-units m",
        ),
        ("junk.stl", "this is no mesh", "not a readable STL file"),
        ("part.step", "ISO-10303-21;", "unknown mesh format"),
    ];
    for (name, text, expect) in cases {
        let file = tmp(name, text);
        let out = basepos(&[
            "plan",
            &repo("data/paths/scenario1_flat_1800.csv"),
            "--no-map",
            "--part",
            &file,
        ]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(name) && err.contains(expect), "{name}: {err}");
    }
    let missing = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--obstacle",
        "nosuch.stl",
    ]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("nosuch.stl"));
}

/// `cover` and `check` honour collisions: the stations of scenario 4 among its plate and the
/// booth wall, planned again with the same solids, keep their bases and their clearance.
#[test]
fn cover_and_check_among_meshes() {
    let map = small_map();
    let (plate, wall) = (
        repo("data/parts/scenario4_plate.stl"),
        repo("data/parts/booth_wall.stl"),
    );
    let meshes = ["--part", plate.as_str(), "--obstacle", wall.as_str()];
    let dir = test_dir().join("cover_meshes");
    let _ = std::fs::remove_dir_all(&dir);
    let path = repo("data/paths/scenario4_flat_3500.csv");
    let mut args = vec!["cover", path.as_str(), "--map", &map, "--format", "json"];
    args.extend(meshes);
    args.extend(["--out-dir", dir.to_str().unwrap()]);
    let out = basepos(&args);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for s in v["stations"].as_array().unwrap() {
        let file = s["path_file"].as_str().unwrap();
        let header = std::fs::read_to_string(file).unwrap();
        assert!(
            header.contains("--part") && header.contains("--obstacle"),
            "{file}"
        );
        let mut again = vec!["plan", file, "--map", &map, "--format", "json"];
        again.extend(meshes);
        let p = json(&basepos(&again));
        assert_eq!(p["best"]["position_mm"], s["base"]["position_mm"], "{file}");
        assert!(p["best"]["clearance_mm"].as_f64().unwrap() >= 19.5);
    }
    let mut check = vec!["check", path.as_str(), "--map", &map, "--format", "json"];
    check.extend(meshes);
    let c: serde_json::Value = serde_json::from_slice(&basepos(&check).stdout).unwrap();
    assert_eq!(c["feasible"], false);
    assert!(!c["runs"].as_array().unwrap().is_empty());
}

/// The report's script holds the drawn scene as JSON between `const DATA = ` and `//END DATA`.
fn report_data(html: &str) -> serde_json::Value {
    let start = html.find("const DATA = ").expect("data") + "const DATA = ".len();
    let end = html[start..].find(";\n//END DATA").expect("end of data") + start;
    serde_json::from_str(&html[start..end]).expect("JSON")
}

/// Parses the report as XML (it is polyglot XHTML) and returns its SVG plots' classes.
fn report_svgs(html: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse_with_options(
        html,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .expect("the report parses as XML");
    let svgs: Vec<roxmltree::Node> = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "svg")
        .collect();
    for svg in &svgs {
        // Each SVG on its own is a well-formed document too.
        roxmltree::Document::parse(&html[svg.range()]).expect("an SVG parses alone");
    }
    // Nothing is fetched: no src or href outside the page.
    assert!(
        doc.descendants()
            .all(|n| n.attribute("src").is_none() && n.attribute("href").is_none())
    );
    assert!(!html.contains("https://") && !html.contains("http://cdn"));
    svgs.iter()
        .map(|s| s.attribute("class").unwrap_or("").to_string())
        .collect()
}

#[test]
fn plan_report_holds_the_candidates_the_joints_and_the_meshes() {
    seed_default_map();
    let file = test_dir().join("plan-report.html");
    let plan = repo("data/paths/scenario1_flat_1800.csv");
    let (plate, wall) = (
        repo("data/parts/scenario1_plate.stl"),
        repo("data/parts/booth_wall.stl"),
    );
    let v = json(&basepos(&[
        "plan",
        &plan,
        "--part",
        &plate,
        "--obstacle",
        &wall,
        "--format",
        "json",
        "--report",
        file.to_str().unwrap(),
    ]));
    let html = std::fs::read_to_string(&file).unwrap();
    assert!(html.len() < 3_000_000);
    let classes = report_svgs(&html);
    assert!(classes.iter().any(|c| c == "plot joints"), "{classes:?}");
    assert!(classes.iter().any(|c| c == "plot speed"));
    assert!(classes.iter().any(|c| c == "plot criteria"));
    let doc = roxmltree::Document::parse_with_options(
        &html,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .unwrap();
    // Six joint curves for the best track, 66 points each.
    let joints: Vec<roxmltree::Node> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("joint"))
        .collect();
    assert_eq!(joints.len(), 6);
    for j in &joints {
        let d = j.attribute("d").unwrap();
        assert_eq!(d.matches(',').count(), 66);
        assert_eq!(d.matches('M').count(), 1, "one unbroken curve");
    }
    // The counts table and the drawn candidates agree with the JSON answer.
    let data = report_data(&html);
    let statuses: Vec<&str> = data["statuses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    let drawn = data["candidates"].as_array().unwrap();
    assert_eq!(
        drawn.len() as u64,
        v["counts"]["distinct"].as_u64().unwrap()
    );
    for (status, key) in [
        ("pruned", "pruned_by_map"),
        ("feasible", "feasible"),
        ("collision", "collision"),
    ] {
        let k = statuses.iter().position(|s| *s == status).unwrap() as f64;
        let n = drawn.iter().filter(|c| c[3].as_f64() == Some(k)).count() as u64;
        assert_eq!(n, v["counts"][key].as_u64().unwrap(), "{status}");
        let row = doc
            .descendants()
            .find(|n| n.attribute("data-status") == Some(status))
            .unwrap();
        let cell = row.children().filter(|c| c.is_element()).nth(1).unwrap();
        assert_eq!(cell.text().unwrap(), n.to_string(), "{status}");
    }
    assert_eq!(data["meshes"].as_array().unwrap().len(), 2);
    assert_eq!(data["tracks"][0]["chain"].as_array().unwrap().len(), 66);
    assert!(html.contains("clearance along the best track"));
    assert!(html.contains(&format!("--report {}", file.display())));
}

#[test]
fn cover_and_check_reports_hold_their_stations() {
    let map = small_map();
    let file = test_dir().join("cover-report.html");
    let path = repo("data/paths/scenario4_flat_3500.csv");
    let out = basepos(&[
        "cover",
        &path,
        "--map",
        &map,
        "--format",
        "json",
        "--report",
        file.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let html = std::fs::read_to_string(&file).unwrap();
    report_svgs(&html);
    let data = report_data(&html);
    let n = v["stations"].as_array().unwrap().len();
    assert_eq!(data["stations"].as_array().unwrap().len(), n);
    assert_eq!(data["route"].as_array().unwrap().len(), n);
    assert_eq!(html.matches("<tr class=\"station\">").count(), n);
    // One curve per joint and station.
    assert_eq!(html.matches("class=\"joint\"").count(), 6 * n);
    let file = test_dir().join("check-report.html");
    let out = basepos(&[
        "check",
        &path,
        "--map",
        &map,
        "--format",
        "json",
        "--report",
        file.to_str().unwrap(),
    ]);
    let c: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let html = std::fs::read_to_string(&file).unwrap();
    report_svgs(&html);
    let runs = c["runs"].as_array().unwrap().len();
    assert_eq!(
        report_data(&html)["stations"].as_array().unwrap().len(),
        runs
    );
    let bad = basepos(&["plan", &path, "--base", "0,0,0", "--report", "x.html"]);
    assert_eq!(bad.status.code(), Some(2));
}

/// A mesh as another tool exported it (tests/meshes/README.md): metres, and a few zero-area
/// triangles, which are left out with a note instead of refusing the file.
#[test]
fn a_cad_export_with_zero_area_triangles_loads() {
    let mesh = repo("tests/meshes/crb15000_link_1.stl");
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--no-map",
        "--top",
        "0",
        "--mesh-units",
        "m",
        "--obstacle",
        &mesh,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("4 of 862 triangles have zero area and are left out"),
        "{err}"
    );
    // Read in millimetres it is too small to be a part: the message says which unit to try.
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--no-map",
        "--obstacle",
        &mesh,
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--mesh-units m"));
}
