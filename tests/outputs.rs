//! End-to-end tests of the outputs: a closed standard output, and the track file written safely.

use std::process::Command;

use crate::util::*;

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

/// `--joints-out -` puts the track on standard output and the answer on standard error, so
/// that each stream holds one output.
#[test]
fn joints_to_standard_output_move_the_answer_to_standard_error() {
    let map = small_map();
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let o = basepos(&["plan", &scenario, "--map", &map, "--joints-out", "-"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("t_s,pose,q1,q2,q3,q4,q5,q6"));
    assert!(
        lines.all(|l| l.split(',').all(|v| v.parse::<f64>().is_ok())),
        "{out}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("best base (robot frame origin, F1)"));
}

/// Every writing option is checked before any work: a report, a module or a track
/// into a folder that does not exist is refused at once, naming the option.
#[test]
fn output_targets_are_checked_before_any_work() {
    let map = small_map();
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let bad = test_dir().join("no_such_folder").join("out");
    let bad = bad.to_str().unwrap();
    for (command, option) in [
        ("plan", "--report"),
        ("plan", "--rapid"),
        ("plan", "--joints-out"),
        ("check", "--report"),
        ("cover", "--report"),
    ] {
        let o = basepos(&[command, &scenario, "--map", &map, option, bad]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{command} {option}: {err}");
        assert!(
            err.contains(option) && err.contains("does not exist"),
            "{err}"
        );
        assert!(
            o.stdout.is_empty(),
            "{command} {option}: no answer was worked out"
        );
    }
}

/// `plan --refine` writes the base it names: the joints file and the RAPID module hold the
/// refined base's track, not the grid's best.
#[test]
fn refine_writes_the_refined_base() {
    let map = small_map();
    let (joints, module) = (
        test_dir().join("refined.csv"),
        test_dir().join("refined.mod"),
    );
    let v = json(&basepos(&[
        "plan",
        &repo("data/paths/wall_facing_x_1200x1000.csv"),
        "--yaw",
        "face",
        "--refine",
        "--map",
        &map,
        "--joints-out",
        joints.to_str().unwrap(),
        "--rapid",
        module.to_str().unwrap(),
        "--rapid-base",
        "wobj",
        "--rapid-tool-load",
        "7.5",
        "--format",
        "json",
    ]));
    let refined = &v["refined"];
    assert_ne!(refined["position_mm"], v["best"]["position_mm"]);
    let rows = refined["joints_deg"].as_array().unwrap();
    let csv = std::fs::read_to_string(&joints).unwrap();
    let lines: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(lines.len(), rows.len());
    for (line, row) in lines.iter().zip(rows) {
        let q: Vec<f64> = line
            .split(',')
            .skip(2)
            .map(|f| f.parse().unwrap())
            .collect();
        for k in 0..6 {
            assert!((q[k] - row[k].as_f64().unwrap()).abs() < 1e-5, "{line}");
        }
    }
    let text = std::fs::read_to_string(&module).unwrap();
    let p: Vec<String> = (0..3)
        .map(|k| format!("{:.2}", refined["position_mm"][k].as_f64().unwrap()))
        .collect();
    assert!(text.contains(&format!("[{}]", p.join(","))), "{text}");
    let first: Vec<String> = (0..6)
        .map(|k| format!("{:.4}", rows[0][k].as_f64().unwrap()))
        .collect();
    assert!(text.contains(&format!("jStart := [[{}]", first.join(","))));
}

/// Each file written is said on standard error ("wrote FILE"), not with `--quiet`; off a
/// terminal (a log, CI), a long stage says every tenth it passes, the first map build too.
#[test]
fn files_written_are_said_and_progress_reaches_a_log() {
    let robot_file = narrow_robot("narrow_progress.toml");
    let cache = test_dir().join("progress_cache");
    let _ = std::fs::remove_dir_all(&cache);
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let env = [
        ("BASEPOS_MAP_DIR", cache.to_str().unwrap()),
        ("BASEPOS_PROGRESS_AFTER_MS", "0"),
    ];
    let o = basepos_with(
        &["plan", &scenario, "--robot", &robot_file, "--grid", "2,4,3"],
        &env,
    );
    let first = String::from_utf8_lossy(&o.stderr);
    for want in [
        "building reachability map: 10 % (",
        "building reachability map: 100 % (",
    ] {
        assert!(first.contains(want), "{want}: {first}");
    }
    let joints = test_dir().join("progress_joints.csv");
    let plan = |quiet: &[&str]| {
        let mut args = vec![
            "plan",
            &scenario,
            "--no-map",
            "--joints-out",
            joints.to_str().unwrap(),
        ];
        args.extend(quiet);
        let o = basepos(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let said = plan(&[]);
    let want = format!("wrote {} (--joints-out, ", joints.display());
    assert!(said.contains(&want), "{said}");
    let quiet = plan(&["--quiet"]);
    assert!(quiet.is_empty(), "{quiet}");
}
