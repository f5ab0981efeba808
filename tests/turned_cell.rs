//! Metamorphic tests of a turned cell: the path, its normals and ellipse axes, the part and
//! obstacle meshes and every base turned about z together, each base's yaw plus the turn, give
//! every base the same verdict, failing pose, contact and criteria (docs/collision.md, "A
//! turned base"). Run for `plan`, `check` and `cover`, with the bundled robot's capsules and
//! with an imported robot's convex hulls, by a quarter turn and by an odd angle.

use crate::util::*;
use serde_json::Value;

/// The bundled hood raster: 16 strokes of 19 points, with normals and ellipse axes.
const HOOD: &str = "data/paths/hood_1400x1150.csv";

/// A point turned by `deg` about z.
fn turn(p: [f64; 3], deg: f64) -> [f64; 3] {
    let (s, c) = deg.to_radians().sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]
}

/// The hood's path file turned by `deg`: points, normals and axes (columns
/// `x,y,z,nx,ny,nz,ax,ay,az,stroke`).
fn turned_hood(deg: f64) -> String {
    let text = std::fs::read_to_string(repo(HOOD)).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with('#') || line.starts_with('x') || line.trim().is_empty() {
            out.push_str(line);
            out.push('\n');
            continue;
        }
        let v: Vec<f64> = line.split(',').map(|f| f.parse().unwrap()).collect();
        let mut row: Vec<String> = Vec::new();
        for k in 0..3 {
            let t = turn([v[3 * k], v[3 * k + 1], v[3 * k + 2]], deg);
            row.extend(t.iter().map(|x| format!("{x}")));
        }
        row.push(format!("{}", v[9]));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// The hood's points by stroke, each stroke sorted along x.
fn hood_grid() -> Vec<Vec<[f64; 3]>> {
    let text = std::fs::read_to_string(repo(HOOD)).unwrap();
    let mut strokes: Vec<Vec<[f64; 3]>> = Vec::new();
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
    {
        let v: Vec<f64> = line.split(',').map(|f| f.parse().unwrap()).collect();
        let s = v[9] as usize;
        if strokes.len() <= s {
            strokes.resize(s + 1, Vec::new());
        }
        strokes[s].push([v[0], v[1], v[2]]);
    }
    for s in &mut strokes {
        s.sort_by(|a, b| a[0].total_cmp(&b[0]));
    }
    strokes
}

/// The hood itself as a part: an OBJ surface through its path points, 5 mm below them, turned
/// by `deg`.
fn hood_part_obj(deg: f64) -> String {
    let grid = hood_grid();
    let cols = grid[0].len();
    let mut out = String::new();
    for p in grid.iter().flatten() {
        let t = turn([p[0], p[1], p[2] - 5.0], deg);
        out.push_str(&format!("v {} {} {}\n", t[0], t[1], t[2]));
    }
    for r in 0..grid.len() - 1 {
        for c in 0..cols - 1 {
            let i = r * cols + c + 1;
            out.push_str(&format!("f {} {} {}\n", i, i + 1, i + cols + 1));
            out.push_str(&format!("f {} {} {}\n", i, i + cols + 1, i + cols));
        }
    }
    out
}

/// A wall 50 mm thick and 1.6 m high across the robot's way to the hood from +y, turned.
fn wall_obj(deg: f64) -> String {
    let (lo, hi) = ([-1500.0, 800.0, 0.0], [1500.0, 850.0, 1600.0]);
    let mut out = String::new();
    for &(x, y, z) in &[
        (lo[0], lo[1], lo[2]),
        (hi[0], lo[1], lo[2]),
        (hi[0], hi[1], lo[2]),
        (lo[0], hi[1], lo[2]),
        (lo[0], lo[1], hi[2]),
        (hi[0], lo[1], hi[2]),
        (hi[0], hi[1], hi[2]),
        (lo[0], hi[1], hi[2]),
    ] {
        let t = turn([x, y, z], deg);
        out.push_str(&format!("v {} {} {}\n", t[0], t[1], t[2]));
    }
    out.push_str("f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
    out
}

/// The bases around the hood: three rings at z 500 mm, each base facing the hood's centre and
/// turned 40 degrees off it, and the wall case (0, 1800, 500) at yaw -90; all turned by `deg`.
fn bases_csv(deg: f64) -> String {
    let mut out = String::from("x,y,z,yaw_deg\n");
    let mut push = |p: [f64; 3], yaw: f64| {
        let t = turn(p, deg);
        let yaw = (yaw + deg + 180.0).rem_euclid(360.0) - 180.0;
        out.push_str(&format!("{},{},{},{yaw}\n", t[0], t[1], t[2]));
    };
    push([0.0, 1800.0, 500.0], -90.0);
    for r in [1500.0, 1900.0, 2300.0] {
        for k in 0..12 {
            let a = f64::from(k) * 30.0 + 15.0;
            let p = [r * a.to_radians().cos(), r * a.to_radians().sin(), 500.0];
            for off in [0.0, 40.0] {
                push(p, a + 180.0 + off);
            }
        }
    }
    out
}

/// The files of the cell turned by `deg`, written in a folder `tag`: path, part, wall, bases
/// (the same names in every folder, as the answers name the meshes).
fn cell_files(tag: &str, deg: f64) -> [String; 4] {
    let dir = test_dir().join(tag);
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    [
        write("hood.csv", turned_hood(deg)),
        write("hood.obj", hood_part_obj(deg)),
        write("wall.obj", wall_obj(deg)),
        write("bases.csv", bases_csv(deg)),
    ]
}

/// Runs `command` on the cell turned by `deg`, with `robot` (empty for the bundled one) and
/// `extra` options, and returns its JSON answer.
fn run(command: &str, tag: &str, deg: f64, robot: &[&str], extra: &[&str]) -> Value {
    let [path, part, wall, bases] = cell_files(&format!("{tag}-{deg}"), deg);
    let mut args = vec![
        command,
        path.as_str(),
        "--candidates",
        bases.as_str(),
        "--part",
        part.as_str(),
        "--obstacle",
        wall.as_str(),
        "--format",
        "json",
    ];
    args.extend_from_slice(robot);
    args.extend_from_slice(extra);
    let out = basepos(&args);
    assert!(
        out.status.code().is_some_and(|c| c <= 1),
        "{command} {tag}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

fn close(a: &Value, b: &Value, tol: f64, what: &str) {
    let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
    assert!((a - b).abs() <= tol, "{what}: {a} against {b}");
}

/// `turned`'s position is `plain`'s turned by `deg`, and its yaw is `plain`'s plus `deg`.
fn same_base_turned(plain: &Value, turned: &Value, deg: f64, what: &str) {
    let p: Vec<f64> = (0..3)
        .map(|k| plain["position_mm"][k].as_f64().unwrap())
        .collect();
    let t = turn([p[0], p[1], p[2]], deg);
    for (k, &want) in t.iter().enumerate() {
        close(&turned["position_mm"][k], &want.into(), 1e-6, what);
    }
    let dyaw = turned["yaw_deg"].as_f64().unwrap() - plain["yaw_deg"].as_f64().unwrap() - deg;
    assert!(
        (dyaw / 360.0 - (dyaw / 360.0).round()).abs() < 1e-9,
        "{what}: yaw"
    );
}

/// Every candidate's status, failing pose, joint, solid and object, and criteria.
fn same_candidates(plain: &Value, turned: &Value, deg: f64, tag: &str) {
    let (a, b) = (
        plain["candidates"].as_array().unwrap(),
        turned["candidates"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (i, (a, b)) in a.iter().zip(b).enumerate() {
        let what = format!("{tag} turned {deg}: candidate {i}");
        same_base_turned(a, b, deg, &what);
        assert_eq!(a["status"], b["status"], "{what}");
        assert_eq!(a["failure"], b["failure"], "{what}");
        if a["status"] == "feasible" {
            for k in 0..3 {
                close(&a["xi"][k], &b["xi"][k], 1e-7, &what);
            }
            close(&a["xi_star"], &b["xi_star"], 1e-7, &what);
        }
    }
    assert_eq!(plain["counts"], turned["counts"], "{tag} turned {deg}");
}

/// The robots of the test: the bundled one (capsules) and the IRB 5500-22 imported from its
/// URDF with its CAD links' convex hulls.
fn robots() -> Vec<(&'static str, Vec<String>)> {
    let hulls = test_dir().join("irb5500-22-hulls.toml");
    let out = basepos(&[
        "robot",
        "import",
        &repo("data/robots/urdf/IRB5500-22_v1/IRB5500-22.urdf"),
        "--robot-overlay",
        &repo("data/robots/urdf/IRB5500-22_v1/irb5500-22_overlay.toml"),
        "--out",
        hulls.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    vec![
        ("capsules", Vec::new()),
        (
            "hulls",
            vec!["--robot".into(), hulls.to_string_lossy().into_owned()],
        ),
    ]
}

const TURNS_DEG: [f64; 2] = [90.0, 37.3];

#[test]
fn a_plan_of_a_turned_cell_turns_with_it() {
    for (tag, robot) in robots() {
        let robot: Vec<&str> = robot.iter().map(String::as_str).collect();
        let plain = run("plan", tag, 0.0, &robot, &["--no-map", "--all"]);
        // The case must hold every kind of answer, or the comparison proves little.
        let statuses: Vec<&str> = plain["candidates"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["status"].as_str().unwrap())
            .collect();
        for kind in ["feasible", "collision", "infeasible"] {
            assert!(
                statuses.contains(&kind),
                "{tag}: no {kind} base: {statuses:?}"
            );
        }
        for deg in TURNS_DEG {
            let turned = run("plan", tag, deg, &robot, &["--no-map", "--all"]);
            same_candidates(&plain, &turned, deg, tag);
            let (a, b) = (&plain["best"], &turned["best"]);
            assert_eq!(a["index"], b["index"], "{tag} turned {deg}");
            assert_eq!(a["clearance_at"], b["clearance_at"], "{tag} turned {deg}");
            let c = a["clearance_mm"].as_f64().unwrap();
            close(&a["clearance_mm"], &b["clearance_mm"], 0.05 * c + 2.0, tag);
            let rows = a["joints_deg"].as_array().unwrap();
            for (ra, rb) in rows.iter().zip(b["joints_deg"].as_array().unwrap()) {
                for k in 0..6 {
                    close(&ra[k], &rb[k], 1e-6, "joints");
                }
            }
        }
    }
}

/// The wall case: the robot at (0, 1800, 500) mm turned to -90 degrees faces the hood across
/// the wall, and its lower arm meets the wall; the same cell turned by 90 degrees, the robot
/// at yaw 0, meets it with the same solid at the same pose.
#[test]
fn the_turned_robot_meets_the_wall_between_it_and_the_hood() {
    for deg in [0.0, 90.0] {
        let [path, part, wall, _] = cell_files(&format!("wall-{deg}"), deg);
        let b = turn([0.0, 1800.0, 500.0], deg);
        let base = format!("{},{},{},{}", b[0], b[1], b[2], -90.0 + deg);
        let v = json_infeasible(&basepos(&[
            "plan",
            &path,
            "--base",
            &base,
            "--part",
            &part,
            "--obstacle",
            &wall,
            "--format",
            "json",
        ]));
        assert_eq!(v["feasible"], false, "turned {deg}: {}", v["failure"]);
        assert_eq!(v["failure"]["reason"], "collision", "turned {deg}");
        assert_eq!(v["failure"]["solid"], "lower_arm", "turned {deg}");
        assert_eq!(v["failure"]["object"], "obstacle wall.obj", "turned {deg}");
        assert_eq!(v["failure"]["pose"], 37, "turned {deg}");
    }
}

#[test]
fn a_check_and_a_cover_of_a_turned_cell_turn_with_it() {
    let map = small_map();
    for (tag, robot) in robots() {
        let mut robot: Vec<&str> = robot.iter().map(String::as_str).collect();
        if tag == "capsules" {
            robot.extend(["--map", map.as_str()]);
        }
        let check = run("check", tag, 0.0, &robot, &[]);
        let cover = run("cover", tag, 0.0, &robot, &[]);
        for deg in TURNS_DEG {
            let what = format!("{tag} turned {deg}");
            let t = run("check", tag, deg, &robot, &[]);
            assert_eq!(check["feasible"], t["feasible"], "{what}");
            same_base_turned(&check["witness"], &t["witness"], deg, &what);
            assert_eq!(check["witness"]["index"], t["witness"]["index"], "{what}");
            let t = run("cover", tag, deg, &robot, &[]);
            assert_eq!(cover["count"], t["count"], "{what}");
            let (a, b) = (
                cover["stations"].as_array().unwrap(),
                t["stations"].as_array().unwrap(),
            );
            for (a, b) in a.iter().zip(b) {
                assert_eq!(a["poses"], b["poses"], "{what}");
                assert_eq!(a["base"]["index"], b["base"]["index"], "{what}");
                same_base_turned(&a["base"], &b["base"], deg, &what);
                close(&a["base"]["xi_star"], &b["base"]["xi_star"], 1e-7, &what);
            }
        }
    }
}
