//! End-to-end tests of collisions with the part and the cell's meshes.

use crate::util::*;

/// The README's collision example: the plate, the car body and the booth wall.
#[test]
fn plan_with_part_and_obstacle_meshes() {
    seed_default_map();
    let args = |format: &'static str| {
        vec![
            "plan".to_string(),
            repo("data/paths/scenario1_flat_1800.csv"),
            "--part".into(),
            repo("data/parts/scenario1_plate.stl"),
            "--part".into(),
            repo("data/parts/car_body_box.stl"),
            "--obstacle".into(),
            repo("data/parts/booth_wall.stl"),
            "--all".into(),
            "--format".into(),
            format.into(),
        ]
    };
    let run = |format| {
        let a = args(format);
        basepos(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let v = json(&run("json"));
    let c = v["best"]["clearance_mm"].as_f64().unwrap();
    assert!((19.5..300.0).contains(&c), "{c}");
    assert_eq!(v["best"]["clearance_at"]["solid"], "gun");
    assert_eq!(
        v["best"]["clearance_at"]["object"],
        "part scenario1_plate.stl"
    );
    assert!(v["mesh_load_ms"].as_f64().is_some());
    let collided: Vec<&serde_json::Value> = v["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["status"] == "collision")
        .collect();
    assert_eq!(
        collided.len() as u64,
        v["counts"]["collision"].as_u64().unwrap()
    );
    assert!(
        collided
            .iter()
            .any(|c| c["failure"]["object"] == "obstacle booth_wall.stl"
                && c["failure"]["pose"].is_u64())
    );
    let text = run("text");
    assert!(text.status.success());
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("clearance ") && text.contains("gun to part scenario1_plate.stl"));
    assert!(text.contains("collision: lower_arm within the clearance of obstacle booth_wall.stl"));
}

#[test]
fn a_base_inside_a_closed_box_is_refused_by_its_pedestal() {
    let box_obj = tmp(
        "box.obj",
        "v -2500 -700 900\nv -1000 -700 900\nv -1000 1200 900\nv -2500 1200 900\n\
         v -2500 -700 2200\nv -1000 -700 2200\nv -1000 1200 2200\nv -2500 1200 2200\n\
         f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n",
    );
    let v = json_infeasible(&basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--base",
        "-1504.5,326.1,1173.6",
        "--part",
        &box_obj,
        "--format",
        "json",
    ]));
    assert_eq!(v["feasible"], false);
    assert_eq!(v["failure"]["reason"], "collision");
    assert_eq!(v["failure"]["solid"], "pedestal");
    assert_eq!(v["failure"]["object"], "part box.obj");
    assert!(v["failure"]["pose"].is_null());
}

#[test]
fn bad_meshes_name_the_file_and_the_problem() {
    let cases: &[(&str, &str, &str)] = &[
        ("empty.obj", "# nothing\n", "the mesh has no triangles"),
        (
            "flat.obj",
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
            "degenerate",
        ),
        (
            "nan.obj",
            "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n",
            "not a finite number",
        ),
        (
            "tiny.obj",
            "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n",
            "add --mesh-units m",
        ),
        ("junk.stl", "this is no mesh", "not a readable STL file"),
        ("part.step", "ISO-10303-21;", "unknown mesh format"),
    ];
    for (name, text, expect) in cases {
        let file = tmp(name, text);
        let out = basepos(&[
            "plan",
            &repo("data/paths/scenario1_flat_1800.csv"),
            "--no-map",
            "--part",
            &file,
        ]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(name) && err.contains(expect), "{name}: {err}");
    }
    let missing = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--obstacle",
        "nosuch.stl",
    ]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("nosuch.stl"));
}

/// `cover` and `check` honour collisions: the stations of scenario 4 among its plate and the
/// booth wall, planned again with the same solids, keep their bases and their clearance.
#[test]
fn cover_and_check_among_meshes() {
    let map = small_map();
    let (plate, wall) = (
        repo("data/parts/scenario4_plate.stl"),
        repo("data/parts/booth_wall.stl"),
    );
    let meshes = ["--part", plate.as_str(), "--obstacle", wall.as_str()];
    let dir = test_dir().join("cover_meshes");
    let _ = std::fs::remove_dir_all(&dir);
    let path = repo("data/paths/scenario4_flat_3500.csv");
    let mut args = vec!["cover", path.as_str(), "--map", &map, "--format", "json"];
    args.extend(meshes);
    args.extend(["--out-dir", dir.to_str().unwrap()]);
    let out = basepos(&args);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for s in v["stations"].as_array().unwrap() {
        let file = s["path_file"].as_str().unwrap();
        let header = std::fs::read_to_string(file).unwrap();
        assert!(
            header.contains("--part") && header.contains("--obstacle"),
            "{file}"
        );
        let mut again = vec!["plan", file, "--map", &map, "--format", "json"];
        again.extend(meshes);
        let p = json(&basepos(&again));
        assert_eq!(p["best"]["position_mm"], s["base"]["position_mm"], "{file}");
        assert!(p["best"]["clearance_mm"].as_f64().unwrap() >= 19.5);
    }
    let mut check = vec!["check", path.as_str(), "--map", &map, "--format", "json"];
    check.extend(meshes);
    let c: serde_json::Value = serde_json::from_slice(&basepos(&check).stdout).unwrap();
    assert_eq!(c["feasible"], false);
    assert!(!c["runs"].as_array().unwrap().is_empty());
}

/// A mesh as another tool exported it (tests/meshes/README.md): metres, and a few zero-area
/// triangles, which are left out with a note instead of refusing the file.
#[test]
fn a_cad_export_with_zero_area_triangles_loads() {
    let mesh = repo("tests/meshes/crb15000_link_1.stl");
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--no-map",
        "--top",
        "0",
        "--mesh-units",
        "m",
        "--obstacle",
        &mesh,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("4 of 862 triangles have zero area and are left out"),
        "{err}"
    );
    // Read in millimetres it is too small to be a part: the message says which unit to try.
    let out = basepos(&[
        "plan",
        &repo("data/paths/scenario1_flat_1800.csv"),
        "--no-map",
        "--obstacle",
        &mesh,
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--mesh-units m"));
}

/// A part mesh in metres read as millimetres (1,000 times too small) and a part that lies far
/// from its path are said not to fit, naming the file and the numbers; the plan goes on. The
/// bundled plate under its own path gives no warning.
#[test]
fn a_part_that_does_not_fit_its_path_is_warned_of() {
    let path = repo("data/paths/scenario1_flat_1800.csv");
    let run = |part: &str| {
        let o = basepos(&["plan", &path, "--no-map", "--grid", "2,4,3", "--part", part]);
        assert!(answered(&o), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let fits = run(&repo("data/parts/scenario1_plate.stl"));
    assert!(!fits.contains("warning"), "{fits}");
    let metres = tmp(
        "plate_in_m.obj",
        "v -0.9 -0.6 0\nv 0.9 -0.6 0\nv 0.9 0.6 0\nv -0.9 0.6 0\nf 1 2 3\nf 1 3 4\n",
    );
    let err = run(&metres);
    assert!(
        err.contains("warning: part plate_in_m.obj")
            && err.contains("times smaller than the path")
            && err.contains("--mesh-units m"),
        "{err}"
    );
    let far = run(&repo("data/parts/booth_wall.stl"));
    assert!(
        far.contains("warning: part booth_wall.stl: its bounding box is 1200 mm from the path"),
        "{far}"
    );
}
