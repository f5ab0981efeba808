//! End-to-end tests of where and how the robot stands: candidate sets, base yaw,
//! and stations that plan again.

use crate::util::*;
use basepos_kinematics::{Joints, Robot};
use nalgebra::Vector3;

/// The gun positions of a path file with columns x,y,z,nx,ny,nz,...: surface point plus the
/// standoff along the normal.
fn gun_positions(file: &str, standoff: f64) -> Vec<Vector3<f64>> {
    let text = std::fs::read_to_string(file).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            Vector3::new(v[0], v[1], v[2]) + Vector3::new(v[3], v[4], v[5]) * standoff
        })
        .collect()
}

/// The wall facing +x: at yaw 0 the best base stands off to the side and paints at a grazing
/// angle; `--yaw face` puts it in front of the wall, turned about 180 degrees, with a track
/// that forward kinematics of the turned robot confirms, pose by pose; `--base X,Y,Z,YAW`
/// scores it the same.
#[test]
fn a_turned_robot_stands_in_front_of_the_wall() {
    let map = small_map();
    let wall = repo("data/paths/wall_facing_x_1200x1000.csv");
    let plan = |extra: &[&str]| {
        let mut args = vec!["plan", wall.as_str(), "--map", &map, "--format", "json"];
        args.extend(extra);
        json(&basepos(&args))
    };
    let grazing = plan(&[]);
    assert_eq!(grazing["best"]["yaw_deg"], 0.0);
    let faced = plan(&["--yaw", "face"]);
    let best = &faced["best"];
    let p: Vec<f64> = (0..3)
        .map(|k| best["position_mm"][k].as_f64().unwrap())
        .collect();
    let yaw = best["yaw_deg"].as_f64().unwrap();
    assert!(p[0] > 1000.0, "in front of the wall (x > 0): {best}");
    assert!(
        (yaw.abs() - 180.0).abs() <= 15.0,
        "turned toward the wall: {yaw}"
    );
    // FK of the turned robot puts the TCP on every gun position.
    let model = Robot::irb5500().with_base_yaw(yaw);
    let base = basepos_kinematics::Pose::from_parts(
        nalgebra::Translation3::new(p[0], p[1], p[2]),
        *model.mount(),
    );
    let guns = gun_positions(&wall, 250.0);
    let track = best["joints_deg"].as_array().unwrap();
    assert_eq!(track.len(), guns.len());
    for (q, g) in track.iter().zip(&guns) {
        let q: Vec<f64> = (0..6)
            .map(|j| q[j].as_f64().unwrap().to_radians())
            .collect();
        let q = Joints::new(q[0], q[1], q[2], q[3], q[4], q[5]);
        let tcp = (base * model.tcp(&q)).translation.vector;
        assert!((tcp - g).norm() < 1e-3, "{tcp} vs {g}");
    }
    let base_arg = format!("--base={},{},{},{yaw}", p[0], p[1], p[2]);
    let given = json(&basepos(&[
        "plan", &wall, "--no-map", &base_arg, "--format", "json",
    ]));
    assert_eq!(given["feasible"], true);
    assert_eq!(given["yaw_deg"], yaw);
    let xi = |v: &serde_json::Value| -> Vec<f64> {
        (0..3).map(|k| v["xi"][k].as_f64().unwrap()).collect()
    };
    let (a, b) = (xi(&given), xi(best));
    assert!(
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9),
        "{a:?} vs {b:?}"
    );
    // A range of yaws tries every candidate at each.
    let range = plan(&["--yaw=-180,180,45", "--grid", "4,8,6"]);
    assert_eq!(range["counts"]["distinct"], 8 * 231);
    let text =
        String::from_utf8_lossy(&basepos(&["plan", &wall, "--map", &map, "--yaw", "face"]).stdout)
            .into_owned();
    assert!(
        text.lines()
            .next()
            .unwrap()
            .contains(&format!("yaw {yaw} deg")),
        "{text}"
    );
}

/// The hood on a floor platform: no cone candidate lies in it (and the text says what to do),
/// a 250 mm box grid over the platform finds floor bases, the best one is confirmed by
/// `--base`, `check` agrees and `cover` leaves no pose uncovered.
#[test]
fn a_box_grid_finds_floor_bases_for_the_hood() {
    let map = small_map();
    let hood = repo("data/paths/hood_1400x1150.csv");
    let floor = "--platform=-4000,4000,-2000,5000,0,600";
    let o = basepos(&["plan", &hood, floor, "--map", &map]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("none feasible among the 4221 candidates of the cone grid")
            && text.contains("--candidates box:STEP_MM"),
        "{text}"
    );
    let boxed = ["--candidates", "box:250"];
    let mut args = vec![
        "plan",
        hood.as_str(),
        floor,
        "--map",
        &map,
        "--format",
        "json",
    ];
    args.extend(boxed);
    let v = json(&basepos(&args));
    assert_eq!(v["counts"]["distinct"], 33 * 29 * 3);
    let best = &v["best"];
    assert!(
        v["counts"]["feasible"].as_u64().unwrap() > 10,
        "{}",
        v["counts"]
    );
    let p = &best["position_mm"];
    assert!(p[2].as_f64().unwrap() <= 600.0);
    let base_arg = format!("--base={},{},{}", p[0], p[1], p[2]);
    let given = json(&basepos(&[
        "plan", &hood, "--no-map", &base_arg, "--format", "json",
    ]));
    assert_eq!(given["feasible"], true);
    let mut check = vec!["check", hood.as_str(), floor, "--map", &map];
    check.extend(boxed);
    assert_eq!(basepos(&check).status.code(), Some(0));
    let mut cover = vec![
        "cover",
        hood.as_str(),
        floor,
        "--map",
        &map,
        "--format",
        "json",
    ];
    cover.extend(boxed);
    let c: serde_json::Value = serde_json::from_slice(&basepos(&cover).stdout).unwrap();
    assert!(c["uncovered"].as_array().unwrap().is_empty(), "{c}");
}

/// A 6 m floor rail beside a car side: `plan` and `cover` keep to the rail, and the cover's
/// stations follow it.
#[test]
fn stations_on_a_rail_follow_it() {
    let map = small_map();
    let side = repo("data/paths/car_side_4500x1000.csv");
    let rail = "--candidates=rail:-3000,-1500,0,3000,-1500,0,100";
    let out = basepos(&[
        "cover", &side, rail, "--yaw", "face", "--map", &map, "--format", "json",
    ]);
    let c: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let stations = c["stations"].as_array().unwrap();
    assert!(stations.len() >= 2, "{c}");
    assert!(c["uncovered"].as_array().unwrap().is_empty(), "{c}");
    let xs: Vec<f64> = stations
        .iter()
        .map(|s| {
            let p = &s["base"]["position_mm"];
            assert_eq!(
                (p[1].as_f64(), p[2].as_f64()),
                (Some(-1500.0), Some(0.0)),
                "on the rail"
            );
            p[0].as_f64().unwrap()
        })
        .collect();
    assert!(
        xs.windows(2).all(|w| w[0] < w[1]),
        "ordered along the rail: {xs:?}"
    );
    let v = json_answer(&basepos(&[
        "plan", &side, rail, "--yaw", "90", "--map", &map, "--format", "json",
    ]));
    assert_eq!(v["counts"]["distinct"], 61);
}

/// A target set's station whose base came from the cover's pool says so in its command
/// (`--base`), and that command, and its plan.json, find the station's base feasible.
#[test]
fn every_station_command_gives_its_base() {
    let map = small_map();
    let mut text = String::from("x,y,z,nx,ny,nz\n");
    // 80 targets spread over a 3 m x 2 m plane (a fixed pseudo-random sequence).
    let mut r: u64 = 1;
    let mut next = || {
        r = r
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (r >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..80 {
        let (x, y) = (-1500.0 + 3000.0 * next(), -1000.0 + 2000.0 * next());
        text.push_str(&format!("{x:.1},{y:.1},800,0,0,1\n"));
    }
    let file = tmp("targets80.csv", &text);
    let dir = test_dir().join("targets80");
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let args = [
        "cover",
        &file,
        "--targets",
        "--spray",
        "round",
        "--map",
        &map,
        "--out-dir",
        d,
    ];
    let out = basepos(&args);
    assert!(
        out.status.code().is_some_and(|c| c <= 1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut pooled = 0;
    for entry in std::fs::read_dir(&dir).unwrap().flatten() {
        let path = entry.path();
        if path.extension().is_none_or(|e| e != "csv") {
            continue;
        }
        let csv = std::fs::read_to_string(&path).unwrap();
        let line = csv
            .lines()
            .find(|l| l.starts_with("# Plan it with: basepos "))
            .unwrap();
        let words: Vec<&str> = line["# Plan it with: basepos ".len()..]
            .split(' ')
            .collect();
        let mut words: Vec<&str> = words.into_iter().filter(|w| !w.is_empty()).collect();
        words.extend(["--map", &map, "--format", "json"]);
        let again = json(&basepos(&words));
        let plan_json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(path.with_extension("plan.json")).unwrap(),
        )
        .unwrap();
        if line.contains("--base=") {
            pooled += 1;
            assert_eq!(again["feasible"], true, "{line}");
            assert_eq!(plan_json["feasible"], true);
        } else {
            assert!(!again["best"].is_null(), "{line}");
            assert_eq!(
                again["best"]["position_mm"],
                plan_json["best"]["position_mm"]
            );
        }
    }
    assert!(pooled >= 1, "the case has a pool station");
}

/// The wall planned from a file of bases `rows` written to `name`: the file and the answer.
fn plan_listed(name: &str, rows: &str) -> (String, serde_json::Value) {
    let wall = repo("data/paths/wall_facing_x_1200x1000.csv");
    let bases = tmp(name, rows);
    let v = json_answer(&basepos(&[
        "plan",
        &wall,
        "--no-map",
        "--candidates",
        &bases,
        "--format",
        "json",
    ]));
    (bases, v)
}

/// Files of bases: rows with a yaw column are planned at their own yaw; bad files and options
/// are refused before any work, naming the line or the option.
#[test]
fn listed_bases_and_bad_sets() {
    let wall = repo("data/paths/wall_facing_x_1200x1000.csv");
    let (bases, v) = plan_listed(
        "bases.csv",
        "x,y,z,yaw_deg\n2739,0,705.8,180\n2739,0,705.8,0\n",
    );
    assert_eq!(v["counts"]["distinct"], 2);
    assert_eq!(v["best"]["yaw_deg"], 180.0);
    assert_eq!(v["best"]["index"], serde_json::json!([0, 0, 0]));
    for (args, needle) in [
        (vec!["--candidates", "box:250"], "give --platform"),
        (
            vec!["--candidates", "box:0", "--platform=0,1,0,1,0,1"],
            "positive",
        ),
        (vec!["--candidates=rail:0,0,0,1,1"], "7 comma-separated"),
        (vec!["--candidates", "nosuchset"], "nor a file of bases"),
        (vec!["--yaw", "0,10"], "MIN,MAX,STEP"),
        (
            vec![
                "--candidates",
                "box:1",
                "--platform=0,10000,0,10000,0,10000",
            ],
            "larger step",
        ),
    ] {
        let mut a = vec!["plan", wall.as_str(), "--no-map"];
        a.extend(args.iter().copied());
        let o = basepos(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let bad = tmp("bad_bases.csv", "x,y,z\n1,2,3\n4,5\n");
    let o = basepos(&["plan", &wall, "--no-map", "--candidates", &bad]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("line 3: 2 values"));
    // A turned base on the track: the yaw is the robot's base frame on its carriage.
    let m = test_dir().join("turned.mod");
    let o = basepos(&[
        "plan",
        &wall,
        "--no-map",
        "--yaw",
        "face",
        "--rapid",
        m.to_str().unwrap(),
        "--rapid-tool-load",
        "5",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let module = std::fs::read_to_string(&m).unwrap();
    assert!(
        module.contains("F1's x axis heading 180.000 deg about z; its base frame relative to the rail's carriage"),
        "{module}"
    );
    assert!(
        module.contains("is [[0.000,0.000,0.000],[0.0000000,0.0000000,0.0000000,1.0000000]]"),
        "{module}"
    );
    // In the work object, the turned base's frame: the user frame is its inverse.
    let o = basepos(&[
        "plan",
        &wall,
        "--no-map",
        "--candidates",
        &bases,
        "--rapid",
        m.to_str().unwrap(),
        "--rapid-tool-load",
        "5",
        "--rapid-base",
        "wobj",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let module = std::fs::read_to_string(&m).unwrap();
    assert!(
        module.contains("F1's x axis heading 180.000 deg"),
        "{module}"
    );
    assert!(
        module.contains(
            "wCell := [FALSE,TRUE,\"\",[[2739.000,0.000,-705.800],[0.0000000,0.0000000,0.0000000,"
        ),
        "{module}"
    );
}

/// `--refine` on scenario 1: the refined xi* is at most the grid best's, and `plan --base` at
/// the refined base, scored against the same grid, finds it feasible with the same criteria
/// and the same xi*.
#[test]
fn a_refined_base_scores_again_the_same() {
    let map = small_map();
    let s1 = repo("data/paths/scenario1_flat_1800.csv");
    let v = json(&basepos(&[
        "plan", &s1, "--map", &map, "--refine", "--format", "json",
    ]));
    let r = &v["refined"];
    let (refined, best) = (
        r["xi_star"].as_f64().unwrap(),
        v["best"]["xi_star"].as_f64().unwrap(),
    );
    assert!(refined <= best, "{refined} > {best}");
    assert!(r["evaluations"].as_u64().unwrap() > 0);
    let p = &r["position_mm"];
    let base = format!("--base={},{},{},{}", p[0], p[1], p[2], r["yaw_deg"]);
    let again = json(&basepos(&[
        "plan", &s1, "--map", &map, &base, "--grid", "10,20,20", "--format", "json",
    ]));
    assert_eq!(again["feasible"], true);
    assert!(
        (again["xi_star"].as_f64().unwrap() - refined).abs() < 1e-9,
        "{again}"
    );
    assert_eq!(again["weights"], v["weights"]);
    for k in 0..3 {
        let (a, b) = (
            again["xi"][k].as_f64().unwrap(),
            r["xi"][k].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-9);
    }
}

/// A base listed several times is one candidate (the first row's): "3 (1 distinct)".
#[test]
fn a_base_listed_twice_is_one_candidate() {
    let (_, v) = plan_listed(
        "same_bases.csv",
        "x,y,z,yaw_deg\n2739,0,705.8,180\n2739,0,705.8,180\n2739,0,705.8,180\n",
    );
    assert_eq!(v["counts"]["candidates"], 3);
    assert_eq!(v["counts"]["distinct"], 1);
    assert_eq!(v["best"]["index"], serde_json::json!([0, 0, 0]));
}
