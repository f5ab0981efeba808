//! End-to-end tests of painting on the move (`plan --moving`, `cover --moving`, `--conveyor`):
//! every pose of a pass reached by FK from the base at its own rail position (checked here from
//! the JSON alone), the rail within its speed and acceleration, the files that carry the rail
//! (joints CSV, RAPID), a conveyor at zero speed answering as `plan`, the tracking window of a
//! hood on a conveyor, a slow rail cut into passes, a cell moved as a whole, and bad options.

use basepos_collision::proximity::segment_box_distance;
use basepos_kinematics::{Joints, Pose, Robot, segment_in};
use nalgebra::{Rotation3, Translation3, Vector3};
use serde_json::Value;

use crate::util::*;

const SIDE: &str = "data/paths/car_side_4500x1000.csv";
const HOOD: &str = "data/paths/hood_1400x1150.csv";
const RAIL: &str = "--candidates=rail:-3000,-1500,0,3000,-1500,0,100";

/// `basepos` with `args` and `--format json`: its answer, the exit status checked to be `code`
/// (0 feasible, 1 infeasible).
fn answer(args: &[&str], code: i32) -> Value {
    let mut all = args.to_vec();
    all.extend(["--format", "json"]);
    let out = basepos(&all);
    match code {
        0 => json(&out),
        _ => json_infeasible(&out),
    }
}

/// `COMMAND` (`plan` or `cover`) of the car side on its rail at yaw `face`, with `extra`.
fn side(command: &str, extra: &[&str], code: i32) -> Value {
    let side = repo(SIDE);
    let mut args = vec![command, side.as_str(), RAIL, "--yaw", "face"];
    args.extend(extra);
    answer(&args, code)
}

/// `plan --moving` of the car side on its rail at yaw `face`, with `extra` options.
fn side_pass(extra: &[&str], code: i32) -> Value {
    side("plan", &[&["--moving"], extra].concat(), code)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::new(f(&v[0]), f(&v[1]), f(&v[2]))
}

/// Checks every pose of `best` against `file`'s points: the TCP by FK of the upright robot at
/// the pose's own base (less the part's offset on a conveyor), turned by the candidate's yaw,
/// lies 250 mm off the point along its normal and looks back along it.
fn every_pose_reached(best: &Value, file: &str) {
    let robot = Robot::irb5500();
    let yaw = f(&best["yaw_deg"]).to_radians();
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
    let pts = path_points(&repo(file));
    assert_eq!(best["joints_deg"].as_array().unwrap().len(), pts.len());
    for (i, (point, normal)) in pts.iter().enumerate() {
        let mut b = vec3(&best["base_mm"][i]);
        if !best["part_offset_mm"].is_null() {
            // The part has moved: its point is where the path file says plus the offset.
            b -= vec3(&best["part_offset_mm"][i]);
        }
        let q = Joints::from_iterator((0..6).map(|j| f(&best["joints_deg"][i][j]).to_radians()));
        let tcp = Pose::from_parts(Translation3::from(b), turn) * robot.tcp(&q);
        let miss = (tcp.translation.vector - (point + normal * 250.0)).norm();
        assert!(
            miss < 1e-3,
            "pose {i}: the TCP misses its gun pose by {miss} mm"
        );
        let z = tcp.rotation * Vector3::z();
        assert!(
            (z + normal).norm() < 1e-6,
            "pose {i}: the gun does not look along -n"
        );
    }
}

/// The rail's speed and acceleration within the limits, its positions on the rail and the
/// bases on its line, the times increasing.
fn rail_within_limits(v: &Value, speed: f64, accel: f64) {
    let (best, pass) = (&v["best"], &v["moving"]["best"]);
    assert!(f(&pass["rail_peak_speed_mm_s"]) <= speed * (1.0 + 1e-9));
    assert!(f(&pass["rail_peak_accel_mm_s2"]) <= accel * (1.0 + 1e-9));
    let (from, to) = (
        vec3(&v["moving"]["rail"]["from_mm"]),
        vec3(&v["moving"]["rail"]["to_mm"]),
    );
    let u = (to - from).normalize();
    let length = (to - from).norm();
    let t = best["t_s"].as_array().unwrap();
    for i in 0..t.len() {
        let r = f(&best["rail_mm"][i]);
        assert!(
            (0.0..=length).contains(&r),
            "pose {i}: rail {r} mm off the rail"
        );
        let b = vec3(&best["base_mm"][i]);
        assert!(
            (b - (from + u * r)).norm() < 1e-6,
            "pose {i}: base off its rail position"
        );
        assert!(f(&pass["rail_speed_mm_s"][i]).abs() <= speed * (1.0 + 1e-9));
        if i > 0 {
            let dt = f(&t[i]) - f(&t[i - 1]);
            assert!(dt > 0.0, "pose {i}: time does not increase");
            // The rail's mean speed over each step, from the JSON alone.
            let dr = f(&best["rail_mm"][i]) - f(&best["rail_mm"][i - 1]);
            assert!(
                dr.abs() / dt <= speed * (1.0 + 1e-6),
                "pose {i}: {} mm/s",
                dr / dt
            );
        }
    }
}

#[test]
fn the_car_side_is_one_moving_pass_on_a_six_metre_rail_where_cover_needs_two_stations() {
    let map = small_map();
    let v = side_pass(&["--map", &map], 0);
    every_pose_reached(&v["best"], SIDE);
    rail_within_limits(&v, 1000.0, 1000.0);
    let pass = &v["moving"]["best"];
    assert!(f(&pass["rail_travel_mm"]) > 0.0, "the rail moves");
    assert_eq!(
        v["best"]["xi"].as_array().unwrap().len(),
        4,
        "the rail's travel ranks too"
    );
    let stations = side("cover", &["--map", &map], 1);
    assert_eq!(stations["count"], 2);
    // cover --moving agrees: one pass, which is the fewest.
    let passes = side("cover", &["--moving", "--map", &map], 0);
    assert_eq!(passes["count"], 1);
    assert_eq!(passes["lower_bound"], 1);
    assert_eq!(passes["minimal"], true);
}

#[test]
fn the_rail_keeps_a_lower_speed_and_acceleration_given_on_the_command_line() {
    let v = side_pass(
        &["--rail-speed", "400", "--rail-accel", "300", "--no-map"],
        0,
    );
    every_pose_reached(&v["best"], SIDE);
    rail_within_limits(&v, 400.0, 300.0);
    assert_eq!(v["moving"]["rail"]["speed_limit_mm_s"], 400.0);
    // The gun takes longer to reach its speed where the rail starts it, and the pass is
    // longer than with the robot file's rail.
    let fast = side_pass(&["--no-map"], 0);
    let ramp = |v: &Value| f(&v["best"]["speed"]["ramp_s"]);
    assert!(ramp(&v) > ramp(&fast), "{} vs {}", ramp(&v), ramp(&fast));
    let duration = |v: &Value| f(&v["moving"]["best"]["duration_s"]);
    assert!(duration(&v) > duration(&fast));
}

#[test]
fn a_one_way_rail_never_turns_back_on_a_conveyor_or_along_the_car_side() {
    let v = answer(
        &[
            "plan",
            &repo(HOOD),
            "--candidates=rail:-1800,-6000,0,-1800,12000,0,100",
            "--yaw",
            "face",
            "--moving",
            "--rail-monotone",
            "--conveyor",
            "0,100,0",
            "--map",
            &small_map(),
        ],
        0,
    );
    every_pose_reached(&v["best"], HOOD);
    let r: Vec<f64> = v["best"]["rail_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let one_way = |r: &[f64]| {
        r.windows(2).all(|w| w[1] >= w[0] - 1e-9) || r.windows(2).all(|w| w[1] <= w[0] + 1e-9)
    };
    assert!(one_way(&r), "the rail turns back");
    assert_eq!(v["moving"]["rail"]["monotone"], true);
    // The car side one way along its rail: the profile's first tracks break (a wrist turn in
    // the last stroke), and the profile searched again around the break is painted.
    let side = side_pass(&["--rail-monotone", "--no-map"], 0);
    every_pose_reached(&side["best"], SIDE);
    let r: Vec<f64> = side["best"]["rail_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    assert!(one_way(&r), "the rail turns back");
}

#[test]
fn a_moving_pass_writes_the_rail_in_the_joints_and_in_each_target() {
    let (csv, module) = (test_dir().join("moving.csv"), test_dir().join("moving.mod"));
    let v = side_pass(
        &[
            "--no-map",
            "--joints-out",
            csv.to_str().unwrap(),
            "--rapid",
            module.to_str().unwrap(),
            "--rapid-tool-load",
            "7.5",
        ],
        0,
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t_s,pose,q1,q2,q3,q4,q5,q6,rail_mm"));
    for (i, line) in lines.enumerate() {
        let cols: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        assert!(
            (cols[8] - f(&v["best"]["rail_mm"][i])).abs() < 1e-3,
            "pose {i}"
        );
    }
    // Each robtarget carries its own base in the rail's axes: x along the rail.
    let rapid = std::fs::read_to_string(&module).unwrap();
    for i in [0usize, 100, 459] {
        let name = format!("CONST robtarget p{i:04} :=");
        let line = rapid.lines().find(|l| l.contains(&name)).unwrap();
        let eax = line.rsplit("[").next().unwrap();
        let x: f64 = eax.split(',').next().unwrap().parse().unwrap();
        assert!((x - f(&v["best"]["base_mm"][i][0])).abs() < 0.01, "{line}");
    }
    assert!(rapid.contains("Painted on the move"));
}

#[test]
fn a_conveyor_at_zero_speed_answers_as_plan() {
    let map = small_map();
    let plan = answer(&["plan", &repo(HOOD), "--map", &map], 0);
    let still = answer(
        &["plan", &repo(HOOD), "--map", &map, "--conveyor", "0,0,0"],
        0,
    );
    for key in ["position_mm", "yaw_deg", "xi", "xi_star", "joints_deg"] {
        assert_eq!(plan["best"][key], still["best"][key], "{key}");
    }
    assert_eq!(plan["counts"], still["counts"]);
    assert_eq!(plan["weights"], still["weights"]);
    assert!(still["moving"]["best"]["tracking_window"].is_null());
}

#[test]
fn a_hood_on_a_conveyor_is_out_of_a_fixed_robots_reach_and_tracked_from_a_rail() {
    let map = small_map();
    for speed in ["0,100,0", "0,300,0"] {
        // A fixed robot: the part leaves its reach; the answer says where each pass broke.
        let fixed = answer(
            &["plan", &repo(HOOD), "--map", &map, "--conveyor", speed],
            1,
        );
        assert!(fixed["best"].is_null());
        assert!(!fixed["moving"]["breaks"].as_array().unwrap().is_empty());
        assert!(fixed["diagnosis"]["candidates"].as_u64().unwrap() > 0);
    }
    // A floor rail along the conveyor follows the part.
    let rail = "--candidates=rail:-1800,-6000,0,-1800,30000,0,100";
    for (speed, vy) in [("0,100,0", 100.0), ("0,300,0", 300.0)] {
        let v = answer(
            &[
                "plan",
                &repo(HOOD),
                rail,
                "--yaw",
                "face",
                "--moving",
                "--conveyor",
                speed,
                "--map",
                &map,
            ],
            0,
        );
        every_pose_reached(&v["best"], HOOD);
        rail_within_limits(&v, 1000.0, 1000.0);
        let window = &v["moving"]["best"]["tracking_window"];
        let end = vec3(&window["end_offset_mm"]);
        let duration = f(&window["duration_s"]);
        assert!((end - Vector3::new(0.0, vy * duration, 0.0)).norm() < 1e-6);
        assert!(f(&v["moving"]["best"]["part_gap_mm"]) < 0.5);
    }
}

#[test]
fn a_rail_too_slow_for_the_gun_cuts_the_car_side_into_passes_no_fewer_than_its_bound() {
    let v = side(
        "cover",
        &["--moving", "--rail-speed", "200", "--map", &small_map()],
        1,
    );
    let passes = v["passes"].as_array().unwrap();
    assert!(passes.len() >= 2);
    assert!(v["count"].as_u64().unwrap() >= v["lower_bound"].as_u64().unwrap());
    assert!(
        v["lower_bound"].as_u64().unwrap() >= 2,
        "one pass is proven impossible"
    );
    // Consecutive runs of poses, every pose once.
    let mut next = 0;
    for p in passes {
        assert_eq!(p["first"].as_u64().unwrap(), next);
        next = p["last"].as_u64().unwrap() + 1;
        assert!(f(&p["rail_peak_speed_mm_s"]) <= 200.0 * (1.0 + 1e-9));
    }
    assert_eq!(next, 460);
    assert!(v["unpainted_from"].is_null());
}

/// The path file `file` moved by `d` mm.
fn shifted(file: &str, d: Vector3<f64>) -> String {
    let text = std::fs::read_to_string(repo(file)).unwrap();
    let moved: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with('#') || l.starts_with('x') {
                return l.to_string();
            }
            let mut v: Vec<String> = l.split(',').map(String::from).collect();
            for k in 0..3 {
                let x: f64 = v[k].parse().unwrap();
                v[k] = format!("{:.3}", x + d[k]);
            }
            v.join(",")
        })
        .collect();
    tmp("shifted_side.csv", &(moved.join("\n") + "\n"))
}

#[test]
fn a_cell_moved_as_a_whole_moves_the_pass_with_it() {
    let d = Vector3::new(1250.0, -400.0, 0.0);
    let v = side_pass(&["--no-map"], 0);
    let rail = format!(
        "--candidates=rail:{},{},0,{},{},0,100",
        -3000.0 + d.x,
        -1500.0 + d.y,
        3000.0 + d.x,
        -1500.0 + d.y
    );
    let path = shifted(SIDE, d);
    let w = answer(
        &[
            "plan", &path, &rail, "--yaw", "face", "--moving", "--no-map",
        ],
        0,
    );
    assert_eq!(v["best"]["rail_mm"], w["best"]["rail_mm"]);
    assert_eq!(v["best"]["yaw_deg"], w["best"]["yaw_deg"]);
    for i in 0..460 {
        let (a, b) = (
            vec3(&v["best"]["base_mm"][i]),
            vec3(&w["best"]["base_mm"][i]),
        );
        assert!((b - a - d).norm() < 1e-6, "pose {i}");
        for j in 0..6 {
            let (x, y) = (
                f(&v["best"]["joints_deg"][i][j]),
                f(&w["best"]["joints_deg"][i][j]),
            );
            assert!((x - y).abs() < 1e-6, "pose {i} joint {j}: {x} vs {y}");
        }
    }
}

#[test]
fn moving_options_that_cannot_be_are_refused_with_what_is_wrong() {
    let map = small_map();
    let side = repo(SIDE);
    for (args, says) in [
        (
            vec!["plan", &side, "--moving"][..].to_vec(),
            "--moving drives a rail",
        ),
        (
            vec!["plan", &side, RAIL, "--moving", "--rail-speed", "-5"],
            "--rail-speed -5",
        ),
        (
            vec!["plan", &side, RAIL, "--moving", "--rail-accel", "nan"],
            "--rail-accel",
        ),
        (vec!["plan", &side, "--conveyor", "1,2"], "--conveyor 1,2"),
        (
            vec!["plan", &side, "--conveyor", "1,x,3"],
            "`x` is not a number",
        ),
        (
            vec!["plan", &side, RAIL, "--moving", "--base", "0,0,0"],
            "without --base",
        ),
        (vec!["plan", &side, "--rail-speed", "100"], "--moving"),
        (
            vec!["plan", &side, &side, RAIL, "--moving"],
            "one path at a time",
        ),
        (
            vec!["cover", &side, "--conveyor", "0,100,0"],
            "give --moving",
        ),
        (
            vec![
                "plan",
                &side,
                RAIL,
                "--moving",
                "--rapid",
                "-",
                "--rapid-base",
                "wobj",
                "--rapid-tool-load",
                "7.5",
                "--no-map",
            ],
            "--rapid-base track",
        ),
    ] {
        // Without the bundled robot's map: the answer must not wait for it to be built.
        let mut args = args.clone();
        if args[0] == "plan" && !args.contains(&"--no-map") {
            args.push("--no-map");
        }
        if args[0] == "cover" {
            args.extend(["--map", map.as_str()]);
        }
        let out = basepos(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// An ASCII STL of the box `[lo, hi]`, written to the test folder.
fn box_stl(name: &str, lo: [f64; 3], hi: [f64; 3]) -> String {
    let p =
        |i: usize, j: usize, k: usize| [[lo[0], hi[0]][i], [lo[1], hi[1]][j], [lo[2], hi[2]][k]];
    let quads = [
        [p(0, 0, 0), p(0, 1, 0), p(1, 1, 0), p(1, 0, 0)],
        [p(0, 0, 1), p(1, 0, 1), p(1, 1, 1), p(0, 1, 1)],
        [p(0, 0, 0), p(1, 0, 0), p(1, 0, 1), p(0, 0, 1)],
        [p(0, 1, 0), p(0, 1, 1), p(1, 1, 1), p(1, 1, 0)],
        [p(0, 0, 0), p(0, 0, 1), p(0, 1, 1), p(0, 1, 0)],
        [p(1, 0, 0), p(1, 1, 0), p(1, 1, 1), p(1, 0, 1)],
    ];
    let mut text = String::from("solid box\n");
    for q in quads {
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            text.push_str(" facet normal 0 0 0\n  outer loop\n");
            for v in t {
                text.push_str(&format!("   vertex {} {} {}\n", v[0], v[1], v[2]));
            }
            text.push_str("  endloop\n endfacet\n");
        }
    }
    tmp(name, &(text + "endsolid box\n"))
}

#[test]
fn a_moving_pass_among_meshes_keeps_the_clearance_all_along_its_motion() {
    // A curb along the car side, between the rail and the part: it changes the track.
    let (lo, hi) = ([-3000.0, -700.0, 0.0], [3000.0, -550.0, 200.0]);
    let curb = box_stl("curb.stl", lo, hi);
    let args = [
        "plan",
        &repo(SIDE),
        RAIL,
        "--yaw",
        "face",
        "--moving",
        "--no-map",
        "--clearance",
        "20",
    ];
    let free = answer(&args, 0);
    let mut with = args.to_vec();
    with.extend(["--obstacle", &curb]);
    let v = answer(&with, 0);
    assert_ne!(
        free["best"]["joints_deg"], v["best"]["joints_deg"],
        "the curb changes nothing"
    );
    every_pose_reached(&v["best"], SIDE);
    // From the JSON alone: every solid at 11 instants of every step (the joints and the base
    // moving linearly together) keeps 20 mm from the curb, less the sweep's tolerance.
    let robot = Robot::irb5500();
    let solids = &robot.solids().unwrap().solids;
    let turn =
        Rotation3::from_axis_angle(&Vector3::z_axis(), f(&v["best"]["yaw_deg"]).to_radians());
    let (lo, hi) = (Vector3::from(lo), Vector3::from(hi));
    let q = |i: usize| {
        Joints::from_iterator((0..6).map(|j| f(&v["best"]["joints_deg"][i][j]).to_radians()))
    };
    let b = |i: usize| vec3(&v["best"]["base_mm"][i]);
    let mut least = f64::INFINITY;
    for i in 0..459 {
        for k in 0..=10 {
            let s = k as f64 / 10.0;
            let (qs, bs) = (q(i) + (q(i + 1) - q(i)) * s, b(i) + (b(i + 1) - b(i)) * s);
            let frames = robot.solid_frames(&Pose::from_parts(Translation3::from(bs), turn), &qs);
            for solid in solids {
                let ends = segment_in(&frames, solid);
                least = least.min(segment_box_distance(&ends, &lo, &hi) - solid.radius_mm);
            }
        }
    }
    assert!(
        least >= 20.0 - 0.5,
        "a solid comes {least} mm from the curb"
    );
}
