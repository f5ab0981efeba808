//! End-to-end tests of `basepos plan A B DIR ...` many segments in one process.

use crate::util::*;

/// Without its timings, a plan's JSON.
fn untimed(mut v: serde_json::Value) -> serde_json::Value {
    let o = v.as_object_mut().unwrap();
    o.remove("timing_ms");
    o.remove("path");
    v
}

/// A folder and a file in one batch: one JSON line per segment in order (the folder's files
/// sorted), each equal to `plan` of that file alone; a bad file gets its error in its place,
/// the others are still planned, and the exit status says a file was bad.
#[test]
fn a_batch_answers_each_segment_as_plan_alone_would() {
    let map = small_map();
    let dir = test_dir().join("batch");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["scenario2_right_1800.csv", "scenario3_left_1800.csv"] {
        std::fs::copy(repo(&format!("data/paths/{f}")), dir.join(f)).unwrap();
    }
    std::fs::write(dir.join("zz_bad.csv"), "x,y\n1,2\n").unwrap();
    let s1 = repo("data/paths/scenario1_flat_1800.csv");
    let d = dir.to_str().unwrap();
    let out = basepos(&[
        "plan", &s1, d, "--map", &map, "--format", "jsonl", "--top", "3",
    ]);
    assert_eq!(out.status.code(), Some(2), "a bad file: exit 2");
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 4, "{text}");
    let names: Vec<&str> = lines.iter().map(|l| l["path"].as_str().unwrap()).collect();
    assert!(names[1].ends_with("scenario2_right_1800.csv") && names[3].ends_with("zz_bad.csv"));
    assert!(
        lines[3]["error"]
            .as_str()
            .unwrap()
            .contains("missing column `z`")
    );
    for (line, file) in lines.iter().zip([
        s1.clone(),
        dir.join("scenario2_right_1800.csv").display().to_string(),
        dir.join("scenario3_left_1800.csv").display().to_string(),
    ]) {
        let alone = json(&basepos(&[
            "plan", &file, "--map", &map, "--format", "json", "--top", "3",
        ]));
        assert_eq!(untimed(line.clone()), untimed(alone), "{file}");
    }
    let text = basepos(&["plan", &s1, &s1, "--map", &map, "--top", "1"]);
    let text = String::from_utf8_lossy(&text.stdout);
    assert_eq!(text.matches("== ").count(), 2, "{text}");
    let o = basepos(&["plan", &s1, d, "--rapid", "x.mod"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("one path at a time"));
}

/// Progress: on a terminal (here a pseudo-terminal made by `script`), a long stage shows its
/// bar on standard error (with the delay set to 0 for the test); a line every 10 % when
/// standard error is not a terminal, and nothing with `--quiet`.
#[test]
fn a_bar_on_a_terminal_and_lines_in_a_log() {
    let door = repo("data/paths/door_panel_1200x800.csv");
    let bin = env!("CARGO_BIN_EXE_basepos");
    let plan = format!("{bin} plan {door} --grid 4,8,6 --no-map");
    let in_terminal = |extra: &str| {
        let o = std::process::Command::new("script")
            .args(["-qec", &format!("{plan}{extra}"), "/dev/null"])
            .env("BASEPOS_PROGRESS_AFTER_MS", "0")
            .output()
            .expect("`script` (util-linux) makes a terminal");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    assert!(in_terminal("").contains("IK tracks of the candidates"));
    assert!(!in_terminal(" --quiet").contains("IK tracks"));
    let piped = basepos_with(
        &["plan", &door, "--grid", "4,8,6", "--no-map"],
        &[("BASEPOS_PROGRESS_AFTER_MS", "0")],
    );
    assert!(piped.status.success());
    // Off a terminal (a log, CI): a line every 10 %, no bar.
    let log = String::from_utf8_lossy(&piped.stderr);
    assert!(log.contains("IK tracks of the candidates: 10 % ("), "{log}");
    assert!(
        log.contains("IK tracks of the candidates: 100 % ("),
        "{log}"
    );
    assert!(!log.contains('\r') && !log.contains('\u{1b}'), "{log}");
}
