//! End-to-end tests of the gun speed and the RAPID module.

use crate::util::*;

/// Gun speed in `plan`: the best base's, the top entries' and the naive base's (when
/// feasible), `--rank-by speed`, the `t_s` column, and the RAPID module of a stroke raster planned
/// with its part and the booth wall against its golden file.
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
        "--rapid-tool-load",
        "7.5,0,0,120",
        "--part",
        "../../data/parts/scenario1_plate.stl",
        "--obstacle",
        "../../data/parts/booth_wall.stl",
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
    assert!(stds.len() >= 5, "a ranking to order: {stds:?}");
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
    assert!(written_by.ends_with(&format!(
        "--rapid {} --rapid-tool-load 7.5,0,0,120 --part ../../data/parts/scenario1_plate.stl --obstacle ../../data/parts/booth_wall.stl",
        module.display()
    )));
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
    // 8 strokes of 23 poses: the arm stands at each stroke's first pose; the gun goes on as
    // the first painting move starts and off at the last pose (two TriggL per stroke).
    assert_eq!(text.matches("TriggL ").count(), 16);
    assert_eq!(text.matches("MoveL ").count(), 184 - 8 * 3);
    assert_eq!(text.matches("gunOnStart, z1").count(), 8);
    assert_eq!(text.matches("gunOff, fine").count(), 8);
    assert_eq!(text.matches("MoveJ ").count(), 7);
    assert!(text.starts_with("MODULE BasePos\n") && text.ends_with("ENDMODULE\n"));
}

/// A program declares the tool's load: `--rapid` without one (the bundled robot file gives
/// none) is refused before any work, saying how to give it; the robot file's `[tool]
/// load_kg`/`cog_mm` are used when given, and `--rapid-tool-load` overrides them.
#[test]
fn the_tool_load_is_declared_never_guessed() {
    let path = repo("data/paths/raster_strokes_along.csv");
    let dir = test_dir().join("tool_load");
    std::fs::create_dir_all(&dir).unwrap();
    let module = dir.join("m.mod");
    let module = module.to_str().unwrap();
    let o = basepos(&["plan", &path, "--no-map", "--rapid", module]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("load_kg") && err.contains("--rapid-tool-load"),
        "{err}"
    );
    assert!(o.stdout.is_empty(), "refused before any work");
    let bundled = std::fs::read_to_string(repo("data/robots/irb5500.toml")).unwrap();
    let tcp = "translation_mm = [0.0, 0.0, 250.0]";
    let robot = dir.join("gun.toml");
    let loaded = bundled.replacen(
        tcp,
        &format!("{tcp}\nload_kg = 8.25\ncog_mm = [0.0, 10.0, 90.0]"),
        1,
    );
    std::fs::write(&robot, loaded).unwrap();
    let robot = robot.to_str().unwrap();
    let plan = [
        "plan", &path, "--no-map", "--robot", robot, "--rapid", module,
    ];
    assert!(basepos(&plan).status.success());
    let text = std::fs::read_to_string(module).unwrap();
    assert!(
        text.contains("[8.250,[0.0,10.0,90.0],[1,0,0,0],0,0,0]];"),
        "{text}"
    );
    assert!(text.contains("! Tool load from the robot file's [tool]: 8.250 kg"));
    let mut over = plan.to_vec();
    over.extend(["--rapid-tool-load", "4"]);
    assert!(basepos(&over).status.success());
    let text = std::fs::read_to_string(module).unwrap();
    assert!(
        text.contains("[4.000,[0.0,0.0,0.0],[1,0,0,0],0,0,0]];"),
        "{text}"
    );
    let o = basepos(&[
        "plan",
        &path,
        "--no-map",
        "--rapid",
        module,
        "--rapid-tool-load",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not in (0, 1000] kg"));
}

/// The bundled hood with a hole across strokes 6-9 (their points 3-15 of 19 removed): each of
/// those strokes jumps 1,089 mm.
fn hood_with_a_hole() -> String {
    let hood = std::fs::read_to_string(repo("data/paths/hood_1400x1150.csv")).unwrap();
    let kept: Vec<&str> = hood
        .lines()
        .filter(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let (Some(x), Some(stroke)) = (
                f[0].parse::<f64>().ok(),
                f.get(9).and_then(|s| s.parse::<usize>().ok()),
            ) else {
                return true;
            };
            let k = ((x + 700.0) / (1400.0 / 18.0)).round() as usize;
            !((6..=9).contains(&stroke) && (3..=15).contains(&k))
        })
        .collect();
    tmp("hood_hole.csv", &(kept.join("\n") + "\n"))
}

/// A stroke that jumps across a hole is split there and said so; its RAPID module switches
/// the gun off before the jump and moves across it without painting. `--max-gap` beyond the
/// jump keeps the stroke whole.
#[test]
fn a_stroke_that_jumps_a_hole_is_split_with_the_gun_off_across_it() {
    let hood = hood_with_a_hole();
    let module = test_dir().join("hole.mod");
    let o = basepos(&[
        "plan",
        &hood,
        "--no-map",
        "--grid",
        "4,8,8",
        "--rapid",
        module.to_str().unwrap(),
        "--rapid-tool-load",
        "5",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    for (stroke, lines) in [(6, "120 and 121"), (9, "138 and 139")] {
        let want = format!("stroke {stroke} jumps 1089 mm between lines {lines}");
        assert!(err.contains(&want), "{want}: {err}");
    }
    assert!(err.contains("the gun off across the gap"), "{err}");
    let rapid = std::fs::read_to_string(&module).unwrap();
    // The first split stroke (file stroke 6) is planned strokes 6 and 7: poses 114-116 and
    // 117-119. The gun goes off at 116; the joint move across the hole paints nothing.
    let at = rapid
        .find("! Stroke 6: poses 114 to 116")
        .expect("stroke 6 split");
    let tail = &rapid[at..];
    let next = tail
        .find("! Stroke 7: poses 117 to 119")
        .expect("stroke 7 after it");
    assert!(
        tail[..next].contains("TriggL p0116, vPaint, gunOff"),
        "{rapid}"
    );
    assert!(tail[next..].contains("MoveJ p0117"), "{rapid}");
    let whole = basepos(&[
        "plan",
        &hood,
        "--no-map",
        "--grid",
        "4,8,8",
        "--max-gap",
        "1200",
    ]);
    assert!(answered(&whole));
    assert!(!String::from_utf8_lossy(&whole.stderr).contains("jumps"));
}
