//! End-to-end tests of `basepos map`: build, info, validate, query, and maps that are damaged, foreign or interrupted.

use std::process::Command;

use crate::util::*;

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
