//! End-to-end tests of bad input: every error names the file, line or option and exits 2.

use crate::util::*;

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
    // An answer (exit 1: none of so small a grid is feasible), not an error.
    assert!(
        out.status.code().is_some_and(|c| c <= 1),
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

/// `--base -1165 -250 1546` (the values as separate words) got clap's "use -- -2" tip, which
/// the docs say never appears; it gets our message with the `=` form of the user's values.
#[test]
fn negative_values_as_separate_words_get_the_equals_form() {
    let path = repo("data/paths/scenario1_flat_1800.csv");
    let o = basepos(&["plan", &path, "--no-map", "--base", "-1165", "-250", "1546"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("-- -"), "{err}");
    assert!(err.contains("as --base=-1165,-250,1546"), "{err}");
}

/// Files that are no regular files (a FIFO, `/dev/zero`) are refused at once, named as what
/// they are, where they blocked forever or grew to the memory limit; XML given as a robot
/// file is said to be XML; absurd numbers read as typed; a full standard error never aborts;
/// a batch folder without path files is passed over, and its FIFO gets an error row.
#[test]
fn inputs_that_are_no_files_and_outputs_that_cannot_be_written() {
    let dir = test_dir().join("not_files");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    std::fs::create_dir_all(dir.join("paths")).unwrap();
    let fifo = dir.join("paths").join("fifo.csv");
    mkfifo(&fifo);
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let xml = tmp(
        "robot.xml",
        "<?xml version=\"1.0\"?>\n<robot name=\"r\"/>\n",
    );
    let f = fifo.to_str().unwrap();
    let cases: [(Vec<&str>, &str); 4] = [
        (
            vec!["plan", f, "--no-map"],
            "fifo.csv: is a FIFO (a named pipe), not a regular file",
        ),
        (
            vec!["plan", &scenario, "--no-map", "--robot", "/dev/zero"],
            "/dev/zero: is a device, not a regular file",
        ),
        (
            vec!["plan", &scenario, "--no-map", "--robot", &xml],
            "is XML, not a robot file (TOML)",
        ),
        (
            vec!["plan", &scenario, "--no-map", "--speed", "1e308"],
            "--speed 1e308: must be a positive number of mm/s, at most 10000",
        ),
    ];
    for (args, want) in cases {
        let o = basepos(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_basepos"))
        .args(["plan", "no_such_path.csv"])
        .stderr(full)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "an error, not an abort");
    let (empty, paths) = (dir.join("empty"), dir.join("paths"));
    let o = basepos(&[
        "plan",
        empty.to_str().unwrap(),
        paths.to_str().unwrap(),
        &scenario,
        "--no-map",
        "--grid",
        "2,4,3",
        "--format",
        "jsonl",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("empty: no .csv or .pcd path file in this folder"),
        "{err}"
    );
    let rows: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert!(
        rows[0]["error"].as_str().unwrap().contains("is a FIFO"),
        "{rows:?}"
    );
}
