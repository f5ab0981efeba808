//! End-to-end tests of the path formats: point clouds (PCD) and points with normals.

use crate::util::*;

/// Point clouds and point-and-normal paths from the command line: a `.pcd` is a target set in
/// metres; the binary and ASCII clouds plan alike; a path without an ellipse axis needs a
/// round or symmetric spray; `--units m` scales a CSV.
#[test]
fn pcd_targets_and_normal_paths() {
    let map = small_map();
    let run = |file: &str, extra: &[&str]| {
        let mut args = vec![
            "plan", file, "--map", &map, "--format", "json", "--grid", "5,10,8",
        ];
        args.extend(extra);
        basepos(&args)
    };
    let ascii = json(&run(
        &repo("data/paths/blade_two_faces.pcd"),
        &["--spray", "round"],
    ));
    let binary = json(&run(
        &repo("data/paths/blade_two_faces_binary.pcd"),
        &["--spray", "round"],
    ));
    assert_eq!(ascii["best"]["index"], binary["best"]["index"]);
    assert_eq!(ascii["counts"], binary["counts"]);
    assert_eq!(ascii["best"]["joints_deg"].as_array().unwrap().len(), 144);
    assert_eq!(ascii["weights"][1], 0.0);
    let out = run(&repo("data/paths/blade_two_faces.pcd"), &[]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no ellipse axis") && err.contains("--spray round"),
        "{err}"
    );
    let out = basepos(&[
        "check",
        &repo("data/paths/blade_two_faces.pcd"),
        "--spray",
        "round",
        "--map",
        &map,
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["runs"].as_array().unwrap().len(), 0);

    // The same cloud in millimetres, said so.
    let text = std::fs::read_to_string(repo("data/paths/raster_strokes_along.csv")).unwrap();
    let mut metres = String::new();
    for l in text.lines() {
        let v: Vec<&str> = l.split(',').collect();
        match v[0].parse::<f64>() {
            Ok(_) => {
                let xyz: Vec<String> = v[..3]
                    .iter()
                    .map(|c| (c.parse::<f64>().unwrap() / 1000.0).to_string())
                    .collect();
                metres.push_str(&format!("{},{}\n", xyz.join(","), v[3..].join(",")));
            }
            Err(_) => metres.push_str(&format!("{l}\n")),
        }
    }
    let f = tmp("metres.csv", &metres);
    let mm = json(&run(&repo("data/paths/raster_strokes_along.csv"), &[]));
    let m = json(&run(&f, &["--units", "m"]));
    assert_eq!(mm["best"]["index"], m["best"]["index"]);
    let out = run(&f, &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--units m"));
}
