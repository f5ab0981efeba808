//! End-to-end tests of `basepos cover`: stations of paths and target sets, and their files.

use crate::util::*;

/// `cover`: the 3.2 m x 2.4 m panel in 2 stations (minimal by the lower bound), scenario 4 in
/// at most 4; every written patch file, planned again, is feasible with the base cover
/// reported; with --overlap 0 the patches cover every pose exactly once. Station programs
/// are written when the tool load is known, and said not to be otherwise.
#[test]
fn cover_cuts_into_few_stations_whose_files_plan_alike() {
    let map = small_map();
    for (file, most, load) in [
        ("data/paths/panel_3200x2400.csv", 2, Some("6.5")),
        ("data/paths/scenario4_flat_3500.csv", 4, None),
    ] {
        let dir = test_dir().join(format!("cover_{most}"));
        let _ = std::fs::remove_dir_all(&dir);
        let dir_text = dir.to_str().unwrap();
        let file = repo(file);
        let mut args = vec!["cover", &file, "--map", &map, "--format", "json"];
        args.extend(["--out-dir", dir_text]);
        args.extend(load.iter().flat_map(|l| ["--rapid-tool-load", l]));
        let out = basepos(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(load.is_none(), err.contains("no station programs"), "{err}");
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
            let module = std::fs::read_to_string(path.replace(".csv", ".mod"));
            let Some(load) = load else {
                assert!(module.is_err(), "no load, no program");
                continue;
            };
            let module = module.unwrap();
            assert!(
                module.starts_with("MODULE Station")
                    && module.contains("TriggL p0001, vPaint, gunOnStart")
                    && module.contains(&format!("[{load}00,[0.0,0.0,0.0]")),
                "{module}"
            );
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

/// `--target-spacing`: near-duplicate targets are merged only when asked, and the
/// merge is said: 10 clusters of 4 targets a few mm apart are covered as 10 targets; a path
/// is refused (its poses are its order).
#[test]
fn near_duplicate_targets_merge_when_asked_and_it_is_said() {
    let map = small_map();
    let mut text = String::from("x,y,z,nx,ny,nz\n");
    for c in 0..10 {
        for d in 0..4 {
            text.push_str(&format!("{},{},800,0,0,1\n", -900 + 200 * c + d, 100 + d));
        }
    }
    let file = tmp("clusters.csv", &text);
    let args = [
        "cover",
        &file,
        "--targets",
        "--spray",
        "round",
        "--map",
        &map,
        "--format",
        "json",
    ];
    let plain = json(&basepos(&args));
    let count = |v: &serde_json::Value| -> usize {
        v["stations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["poses"].as_array().unwrap().len())
            .sum()
    };
    assert_eq!(count(&plain), 40);
    let mut merged = args.to_vec();
    merged.extend(["--target-spacing", "20"]);
    let o = basepos(&merged);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("40 targets of") && err.contains("merged to 10"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(count(&v), 10);
    let path = repo("data/paths/scenario1_flat_1800.csv");
    let o = basepos(&["plan", &path, "--no-map", "--target-spacing", "20"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("a path's poses are its order"));
}

/// A carriage moves its robot along the rail; it cannot turn it: with `--yaw face` or a yaw
/// range every station of a rail cover stands at one yaw, and each station's `track` program
/// carries that turn as the robot's base frame on the carriage.
#[test]
fn a_rail_keeps_its_robots_yaw() {
    let map = small_map();
    // A long rail, and one shorter than the part: the patches' own centres lie beyond its ends,
    // yet the whole rail keeps the one yaw that faces the whole part.
    let cases = [
        ("rail:-3000,-1500,0,3000,-1500,0,100", "face"),
        ("rail:-3000,-1500,0,3000,-1500,0,100", "60,120,30"),
        ("rail:-1000,-1500,0,1000,-1500,0,100", "face"),
    ];
    for (k, (set, yaw)) in cases.iter().enumerate() {
        let rail = &format!("--candidates={set}");
        let dir = test_dir().join(format!("rail-yaw-{k}"));
        let out = basepos(&[
            "cover",
            &repo("data/paths/car_side_4500x1000.csv"),
            rail,
            "--yaw",
            yaw,
            "--map",
            &map,
            "--out-dir",
            dir.to_str().unwrap(),
            "--rapid-tool-load",
            "7.5",
            "--format",
            "json",
        ]);
        assert!(out.status.code().is_some_and(|c| c <= 1), "{yaw}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let stations = v["stations"].as_array().unwrap();
        assert!(stations.len() >= 2, "{yaw}: {v}");
        let yaws: Vec<f64> = stations
            .iter()
            .map(|s| s["base"]["yaw_deg"].as_f64().unwrap())
            .collect();
        assert!(yaws.iter().all(|y| *y == yaws[0]), "{yaw}: {yaws:?}");
        // The car side faces -y from y = 0: facing it from the rail at y = -1500 is 90 deg.
        if *yaw == "face" {
            assert_eq!(yaws[0], 90.0, "{set}");
        }
        for n in 1..=stations.len() {
            let module = std::fs::read_to_string(dir.join(format!("station_{n:02}.mod"))).unwrap();
            assert!(module.contains("x y z in the rail axes eax_a eax_b eax_c"));
            assert!(
                module.contains(&format!("F1's x axis heading {:.3} deg about z", yaws[0])),
                "{module}"
            );
        }
    }
}
