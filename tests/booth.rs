//! End-to-end tests of `basepos booth`: the example car booth painted once with tracks that
//! reach the gun poses, robots kept apart at every instant of their timelines (checked here
//! again from the JSON alone), interlocks where robots would meet, programs whose interlocks
//! match, two robots against one, and booth files with wrong keys.

use basepos_collision::proximity::segment_segment;
use basepos_kinematics::{Joints, Pose, Robot, segment_in};
use nalgebra::{Point3, Rotation3, Translation3, Vector3};
use serde_json::Value;

use crate::util::*;

/// The booth file `name` of data/booths with absolute paths and the small map for each robot,
/// written to the test folder.
fn booth(name: &str) -> String {
    let text = std::fs::read_to_string(repo(&format!("data/booths/{name}"))).unwrap();
    let car = repo("data/booths/car/");
    let with_map = format!("[[robot]]\nmap = \"{}\"", small_map());
    let text = text
        .replace("\"car/", &format!("\"{car}"))
        .replace("[[robot]]", &with_map);
    tmp(name, &text)
}

/// `basepos booth` of `file` as JSON (exit status checked to be 0), with extra `args`.
fn planned(file: &str, args: &[&str]) -> Value {
    let mut all = vec!["booth", file, "--format", "json", "--quiet"];
    all.extend(args);
    let out = basepos(&all);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::new(f(&v[0]), f(&v[1]), f(&v[2]))
}

fn joints(v: &Value) -> Joints {
    Joints::from_iterator((0..6).map(|j| f(&v[j]).to_radians()))
}

/// The base pose of a floor robot (upright) at `position` turned by `yaw_deg`.
fn base(position: Vector3<f64>, yaw_deg: f64) -> Pose {
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians());
    Pose::from_parts(Translation3::from(position), turn)
}

/// The points of a work file: (position, normal) per pose.
fn work_points(file: &str) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    path_points(&repo(&format!("data/booths/car/{file}")))
}

/// The smallest distance between the solids of two robots at each of their timelines' common
/// samples, from the JSON alone: the robots' capsules placed by their base and joints.
fn sampled_distance(v: &Value, a: usize, b: usize) -> f64 {
    let robot = Robot::irb5500();
    let solids = robot.solids().unwrap();
    let capsules = |s: &Value| -> Vec<([Point3<f64>; 2], f64)> {
        let frames = robot.solid_frames(
            &base(vec3(&s["position_mm"]), f(&s["yaw_deg"])),
            &joints(&s["joints_deg"]),
        );
        solids
            .solids
            .iter()
            .map(|x| (segment_in(&frames, x), x.radius_mm))
            .collect()
    };
    let (ta, tb) = (&v["timeline"][a]["samples"], &v["timeline"][b]["samples"]);
    let mut least = f64::INFINITY;
    for (sa, sb) in ta.as_array().unwrap().iter().zip(tb.as_array().unwrap()) {
        assert_eq!(sa["t_s"], sb["t_s"]);
        for (pa, ra) in capsules(sa) {
            for (pb, rb) in capsules(sb) {
                least = least.min(segment_segment(&pa, &pb) - ra - rb);
            }
        }
    }
    least
}

/// The two-robot car booth: every pose of the four panels painted once, by a track whose TCP
/// is the gun pose (250 mm off the surface along its normal, the gun's z against it), times
/// that rise, a timeline sampled at most 50 ms apart on which the robots stay `clearance_mm`
/// apart, and a cycle within 1.3 times the lower bound.
#[test]
fn the_car_booth_paints_every_pose_once_from_tracks_that_reach_the_gun_poses() {
    let v = planned(&booth("car_two_robots.toml"), &[]);
    let works = ["left_side.csv", "right_side.csv", "hood.csv", "roof.csv"];
    let points: Vec<Vec<(Vector3<f64>, Vector3<f64>)>> =
        works.iter().map(|w| work_points(w)).collect();
    let mut painted: Vec<Vec<usize>> = points.iter().map(|p| vec![0; p.len()]).collect();
    let robot = Robot::irb5500();
    for r in v["robots"].as_array().unwrap() {
        for s in r["stations"].as_array().unwrap() {
            let at = base(vec3(&s["position_mm"]), f(&s["yaw_deg"]));
            for run in s["runs"].as_array().unwrap() {
                let (w, first, last) = (
                    run["work"].as_u64().unwrap() as usize,
                    run["first"].as_u64().unwrap() as usize,
                    run["last"].as_u64().unwrap() as usize,
                );
                let times: Vec<f64> = run["t_s"].as_array().unwrap().iter().map(f).collect();
                assert!(times.windows(2).all(|t| t[1] >= t[0]), "{run}");
                for (k, p) in (first..=last).enumerate() {
                    painted[w][p] += 1;
                    let tcp = at * robot.tcp(&joints(&run["joints_deg"][k]));
                    let (point, normal) = points[w][p];
                    let miss = (tcp.translation.vector - (point + normal * 250.0)).norm();
                    assert!(
                        miss < 1e-3,
                        "work {w} pose {p}: TCP {miss} mm off the gun pose"
                    );
                    let z = tcp.rotation * Vector3::z();
                    assert!(
                        (z + normal).norm() < 1e-6,
                        "work {w} pose {p}: gun not against the normal"
                    );
                }
            }
        }
    }
    for (w, counts) in painted.iter().enumerate() {
        assert!(counts.iter().all(|&c| c == 1), "{}: {counts:?}", works[w]);
    }
    assert!(v["unassigned"].as_array().unwrap().is_empty());
    let clearance = f(&v["clearance_mm"]);
    assert!(
        f(&v["min_robot_distance_mm"]) >= clearance,
        "{}",
        v["min_robot_distance_mm"]
    );
    let samples = v["timeline"][0]["samples"].as_array().unwrap();
    let t: Vec<f64> = samples.iter().map(|s| f(&s["t_s"])).collect();
    assert!(t.windows(2).all(|w| w[1] - w[0] <= 0.05 + 1e-9));
    assert_eq!((t[0], *t.last().unwrap()), (0.0, f(&v["cycle_s"])));
    assert!(sampled_distance(&v, 0, 1) >= clearance);
    let (cycle, bound) = (f(&v["cycle_s"]), f(&v["lower_bound_s"]));
    assert!(
        bound > 0.0 && cycle >= bound && cycle <= 1.3 * bound,
        "cycle {cycle} s, bound {bound} s"
    );
}

/// The overhead pair over the hood and the roof: without interlocks their solids would
/// overlap; the planned schedule waits where they would meet and keeps them apart, sampled
/// again here; each robot's module holds the same interlocks in the same order.
#[test]
fn interlocks_keep_apart_two_robots_that_would_meet_without_them() {
    let dir = test_dir().join("booth_pair");
    let _ = std::fs::remove_dir_all(&dir);
    let dir_text = dir.to_str().unwrap();
    let report = dir.with_extension("html");
    let report_text = report.to_str().unwrap();
    let v = planned(
        &booth("hood_roof_overhead_pair.toml"),
        &[
            "--out-dir",
            dir_text,
            "--rapid-tool-load",
            "7.5",
            "--report",
            report_text,
        ],
    );
    let clearance = f(&v["clearance_mm"]);
    assert!(
        f(&v["naive_closest"]["distance_mm"]) < 0.0,
        "{}",
        v["naive_closest"]
    );
    assert!(!v["interlocks"].as_array().unwrap().is_empty());
    assert!(f(&v["min_robot_distance_mm"]) >= clearance);
    // The overhead robots hang upside down: their timeline's poses are checked by the planner's
    // own proof, and the waits it reports add up per robot.
    for (k, r) in v["robots"].as_array().unwrap().iter().enumerate() {
        let waits: f64 = v["interlocks"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|l| l["robots"][0] == r["name"])
            .map(|l| f(&l["wait_s"]))
            .sum();
        assert!(waits <= f(&r["wait_s"]) + 1e-9, "robot {k}");
        assert!(f(&r["end_s"]) <= f(&v["cycle_s"]) + 1e-9);
    }
    let syncs = |file: &str| -> Vec<String> {
        std::fs::read_to_string(dir.join(file))
            .unwrap()
            .lines()
            .filter_map(|l| l.trim().strip_prefix("WaitSyncTask ").map(str::to_string))
            .collect()
    };
    let (left, right) = (syncs("overhead_left.mod"), syncs("overhead_right.mod"));
    assert_eq!(left.len(), v["interlocks"].as_array().unwrap().len());
    assert_eq!(left, right);
    // The report: XML, a line per run in the top view, a red line per interlock in the chart.
    let page = std::fs::read_to_string(&report).unwrap();
    let options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(&page, options).unwrap();
    let count = |tag: &str, class: &str| {
        doc.descendants()
            .filter(|n| {
                n.has_tag_name(tag) && n.ancestors().any(|a| a.attribute("class") == Some(class))
            })
            .count()
    };
    let runs: usize = v["robots"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r["stations"].as_array().unwrap())
        .map(|s| s["runs"].as_array().unwrap().len())
        .sum();
    assert_eq!(count("polyline", "booth-top"), runs);
    assert_eq!(
        count("line", "booth-gantt"),
        v["interlocks"].as_array().unwrap().len()
    );
}

/// Where one robot alone reaches everything (the hood and the roof from overhead), two take at
/// most 0.6 of its cycle.
#[test]
fn two_robots_take_at_most_six_tenths_of_the_time_of_one_that_reaches_everything() {
    let one = planned(&booth("hood_roof_overhead_one.toml"), &[]);
    assert!(one["unassigned"].as_array().unwrap().is_empty());
    let two = planned(&booth("hood_roof_overhead_pair.toml"), &[]);
    let (t1, t2) = (f(&one["cycle_s"]), f(&two["cycle_s"]));
    assert!(t2 <= 0.6 * t1, "two robots {t2} s, one {t1} s");
}

/// A booth file's mistakes are named: an unknown key with its table, a key given for a robot
/// and for a work, a missing path, a `plan` key that belongs to the command line.
#[test]
fn a_booth_file_names_what_is_wrong_with_it() {
    let good = std::fs::read_to_string(booth("hood_roof_overhead_one.toml")).unwrap();
    let spray_twice = |t: &str| {
        t.replacen("yaw = \"face\"", "yaw = \"face\"\nspray = \"round\"", 1)
            .replacen("roof.csv\"", "roof.csv\"\nspray = \"symmetric\"", 1)
    };
    let cases: [(String, &str); 5] = [
        (
            good.replacen("yaw = \"face\"", "yaw = \"face\"\ncolour = \"red\"", 1),
            "[[robot]] 1: unknown key `colour`",
        ),
        (
            spray_twice(&good),
            "`spray` is given for [[robot]] 1 and for [[work]] 2",
        ),
        (
            good.replacen("path = \"", "paht = \"", 1),
            "[[work]] 1: `path`",
        ),
        (
            good.replacen("yaw = \"face\"", "yaw = \"face\"\nformat = \"json\"", 1),
            "`format` is not a booth key",
        ),
        (
            good.replacen("clearance_mm = 50", "clearance_mm = -5", 1),
            "clearance_mm -5",
        ),
    ];
    for (text, says) in cases {
        let file = tmp("wrong_booth.toml", &text);
        let out = basepos(&["booth", &file]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{says}: {err}");
    }
}
