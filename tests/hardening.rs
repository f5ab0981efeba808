//! End-to-end tests of the hardening battery: crashes, hangs and injections found by
//! trying the binary as a user or an attacker would. Each test failed before its fix.

use crate::util::*;

/// A flat floor (z = 0) in front of the part: no cone candidate lies on it.
const FLOOR: &str = "--platform=-5000,5000,-3000,-300,0,0";

/// A door-panel raster 1.2 m wide, 0.8 m high, facing -y: 9 strokes of 31 points (279 poses).
fn door_panel() -> String {
    let mut rows = String::from("x,y,z,nx,ny,nz,ax,ay,az,stroke\n");
    for s in 0..9 {
        let z = 500 + 100 * s;
        let mut xs: Vec<i32> = (0..31).map(|i| -600 + 40 * i).collect();
        if s % 2 == 1 {
            xs.reverse();
        }
        for x in xs {
            rows.push_str(&format!("{x},0,{z},0,-1,0,1,0,0,{s}\n"));
        }
    }
    tmp("door_panel_279.csv", &rows)
}

/// `check` with a platform that holds no candidate answered with a panic.
#[test]
fn check_with_no_candidate_on_the_platform_says_so() {
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let map = small_map();
    let o = basepos(&["check", &scenario, FLOOR, "--map", &map]);
    let err = String::from_utf8_lossy(&o.stderr);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("internal error"), "{err}");
    assert!(
        text.contains("no candidate of the cone grid lies in the platform")
            && text.contains("widen the platform"),
        "{text}"
    );
    let o = basepos(&["check", &scenario, FLOOR, "--map", &map, "--format", "json"]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["feasible"], false);
    assert!(v["coverage"].is_null());
}

/// `cover` of a door panel on a floor platform ran for 14 minutes (the patch search
/// tried both ends of every cut at every level, exponential in the patches); the memo of
/// regions makes it a few seconds. The test bounds the work, not the time: it would not end.
#[test]
fn cover_on_a_floor_platform_ends() {
    let door = door_panel();
    let map = small_map();
    let o = basepos(&["cover", &door, FLOOR, "--map", &map, "--format", "json"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let covered: usize = v["stations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["poses"].as_array().unwrap().len())
        .sum();
    let uncovered = v["uncovered"].as_array().unwrap().len();
    assert_eq!(covered + uncovered, 279, "{v}");
}

/// The name that tried to inject code: newlines, then RAPID's module and procedure words.
const EVIL: &str = "a\nENDMODULE\nMODULE evil\nPROC main()\nx.csv";

/// A path file or folder whose name holds newlines added lines of code to the
/// RAPID module and split the station CSV's header comment.
#[test]
fn names_with_newlines_reach_no_written_file_raw() {
    let dir = test_dir().join("inject");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(EVIL);
    std::fs::copy(repo("data/paths/raster_strokes_along.csv"), &path).unwrap();
    let (path, module) = (path.to_str().unwrap(), dir.join("r.mod"));
    let o = basepos(&[
        "plan",
        path,
        "--no-map",
        "--rapid",
        module.to_str().unwrap(),
        "--rapid-tool-load",
        "5",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&module).unwrap();
    let starting = |w: &str| {
        text.lines()
            .filter(|l| l.trim_start().starts_with(w))
            .count()
    };
    assert_eq!(
        (starting("MODULE"), starting("ENDMODULE")),
        (1, 1),
        "{text}"
    );
    assert!(!text.lines().any(|l| l == "x.csv"));
    assert!(text.contains("! Written by: basepos plan $'"), "{text}");
    // Every line is a comment, a declaration, a move or a module or procedure bracket.
    let known = [
        "!",
        "MODULE ",
        "ENDMODULE",
        "PERS ",
        "CONST ",
        "VAR triggdata ",
        "PROC main()",
        "ENDPROC",
        "Move",
        "TriggL ",
        "TriggIO ",
    ];
    for line in text.lines() {
        assert!(
            known.iter().any(|k| line.trim_start().starts_with(k)),
            "{line}"
        );
    }
    assert_eq!(starting("PROC main()"), 1);

    let out_dir = dir.join("out\nx,y\n1,2");
    let map = small_map();
    let o = basepos(&[
        "cover",
        path,
        "--map",
        &map,
        "--out-dir",
        out_dir.to_str().unwrap(),
        "--rapid-tool-load",
        "5",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = std::fs::read_to_string(out_dir.join("station_01.csv")).unwrap();
    let comments = csv.lines().take_while(|l| l.starts_with('#')).count();
    assert_eq!(comments, 2, "{csv}");
    assert!(csv.lines().nth(2).unwrap().starts_with("x,y,z,"), "{csv}");
    let module = std::fs::read_to_string(out_dir.join("station_01.mod")).unwrap();
    let procs = module
        .lines()
        .filter(|l| l.trim_start().starts_with("PROC "))
        .count();
    assert_eq!(procs, 1, "{module}");
    // The station file plans again, as its header says.
    let station = out_dir.join("station_01.csv");
    let o = basepos(&["plan", station.to_str().unwrap(), "--no-map"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Control bytes of a name or value are escaped in every message.
#[test]
fn messages_escape_control_bytes() {
    let o = basepos(&["plan", "x\u{1b}[31m\u{7f}.csv", "--no-map"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("x\\x1b[31m\\x7f.csv"), "{err}");
    assert!(!err.contains('\u{1b}'), "{err}");
    let bad = tmp("esc.csv", "x,y,z,yaw,pitch,roll\n1,2,\u{1b}[2J,0,0,0\n");
    let o = basepos(&["plan", &bad, "--no-map"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains('\u{1b}') && err.contains("\\x1b[2J"), "{err}");
    // A mesh whose name holds a terminal escape reaches the answer (its clearance line) only
    // escaped.
    let dir = test_dir().join("escape_names");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = dir.join("wall\u{1b}[2J.obj");
    std::fs::write(
        &mesh,
        "v 3000 -3000 0\nv 3100 -3000 0\nv 3100 3000 0\nv 3000 3000 0\nf 1 2 3\nf 1 3 4\n",
    )
    .unwrap();
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let o = basepos(&[
        "plan",
        &scenario,
        "--no-map",
        "--obstacle",
        mesh.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("obstacle wall\\x1b[2J.obj"), "{out}");
    assert!(!out.contains('\u{1b}'), "{out}");
}

/// The pose that rejected a map-pruned candidate changed between runs with 2 threads
/// (each thread's hint); the output is now the same for any thread count.
#[test]
fn plan_all_is_the_same_for_any_thread_count() {
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let map = small_map();
    let args = [
        "plan", &scenario, "--all", "--map", &map, "--format", "json",
    ];
    let untimed = |threads: &str| {
        let mut v = json(&basepos_with(&args, &[("RAYON_NUM_THREADS", threads)]));
        v.as_object_mut().unwrap().remove("timing_ms");
        v
    };
    let one = untimed("1");
    let pruned = one["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["status"] == "pruned")
        .count();
    assert!(pruned > 1000, "{pruned}");
    for threads in ["2", "3", "7"] {
        assert!(untimed(threads) == one, "{threads} threads differ from one");
    }
}

/// The bundled robot file with its first `a_mm = 1300.0` (row 3, the upper arm) replaced.
fn robot_with_upper_arm(a_mm: &str) -> String {
    let text = std::fs::read_to_string(repo("data/robots/irb5500.toml")).unwrap();
    assert!(text.contains("a_mm = 1300.0"));
    let text = text.replacen("a_mm = 1300.0", &format!("a_mm = {a_mm}"), 1);
    tmp(&format!("robot_{a_mm}.toml"), &text)
}

/// Absurd link lengths panicked ("capacity overflow") or aborted on allocations
/// of up to 3.9 TB; the robot file now refuses links over 100 m, and the map build refuses a
/// grid over its memory bound, before anything is allocated.
#[test]
fn absurd_link_lengths_are_refused_before_any_allocation() {
    let out = test_dir().join("absurd.bpmap");
    let out = out.to_str().unwrap();
    for a_mm in ["1e308", "1e6", "1e9"] {
        let robot = robot_with_upper_arm(a_mm);
        let o = basepos(&["map", "build", "--robot", &robot, "--out", out]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{a_mm}: {err}");
        assert!(err.contains("dh[2].a_mm") && err.contains("100 m"), "{err}");
        let o = basepos(&[
            "robot", "fk", "0", "0", "0", "0", "0", "0", "--robot", &robot,
        ]);
        assert_eq!(o.status.code(), Some(2), "{a_mm}");
    }
    let robot = robot_with_upper_arm("20000");
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    for args in [
        vec!["map", "build", "--robot", &robot, "--out", out],
        vec!["plan", &scenario, "--robot", &robot],
    ] {
        let o = basepos(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("GB") && err.contains("--cell-mm"), "{err}");
    }
    assert!(!std::path::Path::new(out).exists());
}

/// `--grid 1000,1000,1000` (inside the range each number may take) aborted after
/// 6.35 GB; it is refused before any work, with the memory it would need.
#[test]
fn a_huge_grid_is_refused_with_its_memory() {
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let o = basepos(&["plan", &scenario, "--no-map", "--grid", "1000,1000,1000"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("1001001001 distinct candidates") && err.contains("GB"),
        "{err}"
    );
    // Absurd finite values.
    for bad in [["--standoff", "1e308"], ["--radii", "0,1e308"]] {
        let o = basepos(&["plan", &scenario, "--no-map", bad[0], bad[1]]);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
    }
    let o = basepos(&["plan", &scenario, "--no-map", "--platform=0,1e308,0,1,0,1"]);
    assert_eq!(o.status.code(), Some(2));
}

/// Four first runs at once on an empty cache each built the map; now one builds under
/// a lock, and the others wait for it and use its map.
#[test]
fn first_runs_at_once_build_the_map_once() {
    let robot_file = narrow_robot("narrow_at_once.toml");
    let cache = test_dir().join("at_once_cache");
    let _ = std::fs::remove_dir_all(&cache);
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let runs: Vec<_> = (0..4)
        .map(|_| {
            std::process::Command::new(env!("CARGO_BIN_EXE_basepos"))
                .args(["plan", &scenario, "--robot", &robot_file, "--grid", "2,4,3"])
                .env("BASEPOS_MAP_DIR", &cache)
                .stderr(std::process::Stdio::piped())
                .stdout(std::process::Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    let errs: Vec<String> = runs
        .into_iter()
        .map(|c| {
            let o = c.wait_with_output().unwrap();
            assert!(answered(&o));
            String::from_utf8_lossy(&o.stderr).into_owned()
        })
        .collect();
    let builders = errs
        .iter()
        .filter(|e| e.contains("building it once"))
        .count();
    assert_eq!(builders, 1, "{errs:?}");
    let mut names: Vec<String> = std::fs::read_dir(&cache)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names.len(),
        2,
        "the map and its lock, no temporary: {names:?}"
    );
    assert_eq!(format!("{}.lock", names[0]), names[1]);
}

/// The map cache is the tool's own file: a link planted at its place (to a file the user can
/// write) is replaced by the map, never written through; a lock file left empty or holding a
/// stranger's text does not make the next run wait.
#[test]
fn a_link_planted_in_the_map_cache_is_replaced_not_followed() {
    let robot_file = narrow_robot("narrow_planted.toml");
    let cache = test_dir().join("planted_cache");
    let _ = std::fs::remove_dir_all(&cache);
    std::fs::create_dir_all(&cache).unwrap();
    let env = [("BASEPOS_MAP_DIR", cache.to_str().unwrap())];
    let where_ = basepos_with(&["map", "path", "--robot", &robot_file], &env);
    let map = String::from_utf8_lossy(&where_.stdout).trim().to_string();
    let victim = test_dir().join("victim_notes.txt");
    std::fs::write(&victim, "the user's notes").unwrap();
    std::os::unix::fs::symlink(&victim, &map).unwrap();
    std::fs::write(format!("{map}.lock"), "").unwrap();
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let o = basepos_with(
        &["plan", &scenario, "--robot", &robot_file, "--grid", "2,4,3"],
        &env,
    );
    assert!(answered(&o), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(&victim).unwrap(),
        "the user's notes"
    );
    let meta = std::fs::symlink_metadata(&map).unwrap();
    assert!(
        meta.is_file() && meta.len() > 1000,
        "the map replaced the link"
    );
}

/// A map build killed while it wrote left its hidden temporary forever; the next write
/// of the same file removes the temporaries of processes that are gone (and Ctrl-C removes
/// its own: `basepos_outfile::remove_pending`).
#[test]
fn a_dead_writers_temporary_is_removed_by_the_next_build() {
    let dir = test_dir().join("stale_tmp");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let stale = dir.join(".m.bpmap.4294967295.tmp");
    std::fs::write(&stale, vec![0u8; 1 << 20]).unwrap();
    let other = dir.join(".other.bpmap.4294967295.tmp");
    std::fs::write(&other, b"not ours").unwrap();
    let out = dir.join("m.bpmap");
    let o = build_small_map(out.to_str().unwrap());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!stale.exists() && out.exists());
    assert!(other.exists(), "another file's temporary is left alone");
}

/// `cover --out-dir` wrote five files before it met a read-only one, left
/// the stale files of an earlier, larger cover, and found a regular file in the way only after
/// the whole computation. Now the set is written whole or not at all, the files an earlier
/// cover listed in its manifest and this one does not write are removed (others never, even
/// one that starts as a station file does), and a file as the folder is refused before any
/// work.
#[test]
fn cover_out_dir_is_all_or_nothing() {
    let map = small_map();
    let panel = repo("data/paths/panel_3200x2400.csv");
    let dir = test_dir().join("all_or_nothing");
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let cover = |extra: &[&str]| {
        let mut args = vec![
            "cover",
            panel.as_str(),
            "--map",
            map.as_str(),
            "--out-dir",
            d,
            "--rapid-tool-load",
            "5",
        ];
        args.extend(extra);
        basepos(&args)
    };
    assert_eq!(cover(&[]).status.code(), Some(1));
    let first = std::fs::read_dir(&dir).unwrap().count();
    assert!(first >= 6, "{first}");
    // An earlier, larger cover's extra station (in its manifest), and files of someone else
    // with such names, one of them even starting as a station file does: only the listed one
    // goes.
    let manifest = dir.join("cover-files.txt");
    let listed = std::fs::read_to_string(&manifest).unwrap();
    assert!(
        listed.contains("station_01.csv\nstation_01.plan.json\n"),
        "{listed}"
    );
    std::fs::write(&manifest, listed + "station_07.csv\n").unwrap();
    std::fs::write(dir.join("station_07.csv"), "# Station 7 of 7, old\n").unwrap();
    std::fs::write(dir.join("station_08.csv"), "my notes\n").unwrap();
    std::fs::write(dir.join("station_09.csv"), "# Station 9, my own\n").unwrap();
    let o = cover(&[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(!dir.join("station_07.csv").exists());
    assert!(dir.join("station_08.csv").exists(), "not ours: kept");
    assert!(dir.join("station_09.csv").exists(), "not listed: kept");
    assert!(
        !std::fs::read_to_string(&manifest)
            .unwrap()
            .contains("station_07")
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("station_07.csv"));
    // A read-only station file: refused before anything is written.
    let module = dir.join("station_02.mod");
    let before = std::fs::read(dir.join("station_01.csv")).unwrap();
    std::fs::write(
        dir.join("station_01.csv"),
        b"# Station 1 of 2, to be replaced\n",
    )
    .unwrap();
    let mut perms = std::fs::metadata(&module).unwrap().permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(&module, perms).unwrap();
    let o = cover(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("station_02.mod: is read-only"));
    let untouched = std::fs::read(dir.join("station_01.csv")).unwrap();
    assert_eq!(untouched, b"# Station 1 of 2, to be replaced\n");
    assert_ne!(untouched, before);
    // A regular file as the folder: refused before the work, with the reason.
    let file = tmp("not_a_folder", "x");
    let o = basepos(&["cover", &panel, "--map", &map, "--out-dir", &file]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is a file, not a folder"));
    // A missing folder for an output file is refused, not made.
    let scenario = repo("data/paths/scenario1_flat_1800.csv");
    let missing = test_dir().join("nodir").join("x.csv");
    let o = basepos(&[
        "plan",
        &scenario,
        "--map",
        &map,
        "--joints-out",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("does not exist; create it first"));
}

/// A 10 M-line CSV was read whole, memory growing without bound; more than
/// `MAX_POSES` poses are refused as they are read, with the line.
#[test]
fn more_poses_than_the_limit_are_refused_with_the_line() {
    let mut csv = String::from("x,y,z,nx,ny,nz\n");
    for i in 0..200_001 {
        csv.push_str(&format!("{},{},0,0,0,1\n", i % 1000, i / 1000));
    }
    let file = tmp("too_many.csv", &csv);
    let o = basepos(&["plan", &file, "--no-map", "--spray", "round"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("too_many.csv:200002: more than 200000 poses"),
        "{err}"
    );
}
