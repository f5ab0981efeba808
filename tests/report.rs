//! End-to-end tests of the HTML report of `plan`, `check` and `cover`.

use crate::util::*;

/// The report's script holds the drawn scene as JSON between `const DATA = ` and `//END DATA`.
fn report_data(html: &str) -> serde_json::Value {
    let start = html.find("const DATA = ").expect("data") + "const DATA = ".len();
    let end = html[start..].find(";\n//END DATA").expect("end of data") + start;
    serde_json::from_str(&html[start..end]).expect("JSON")
}

/// Parses the report as XML (it is polyglot XHTML) and returns its SVG plots' classes.
fn report_svgs(html: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse_with_options(
        html,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .expect("the report parses as XML");
    let svgs: Vec<roxmltree::Node> = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "svg")
        .collect();
    for svg in &svgs {
        // Each SVG on its own is a well-formed document too.
        roxmltree::Document::parse(&html[svg.range()]).expect("an SVG parses alone");
    }
    // Nothing is fetched: no src or href outside the page.
    assert!(
        doc.descendants()
            .all(|n| n.attribute("src").is_none() && n.attribute("href").is_none())
    );
    assert!(!html.contains("https://") && !html.contains("http://cdn"));
    svgs.iter()
        .map(|s| s.attribute("class").unwrap_or("").to_string())
        .collect()
}

#[test]
fn plan_report_holds_the_candidates_the_joints_and_the_meshes() {
    seed_default_map();
    let file = test_dir().join("plan-report.html");
    let plan = repo("data/paths/scenario1_flat_1800.csv");
    let (plate, wall) = (
        repo("data/parts/scenario1_plate.stl"),
        repo("data/parts/booth_wall.stl"),
    );
    let v = json(&basepos(&[
        "plan",
        &plan,
        "--part",
        &plate,
        "--obstacle",
        &wall,
        "--format",
        "json",
        "--report",
        file.to_str().unwrap(),
    ]));
    let html = std::fs::read_to_string(&file).unwrap();
    assert!(html.len() < 3_000_000);
    let classes = report_svgs(&html);
    assert!(classes.iter().any(|c| c == "plot joints"), "{classes:?}");
    assert!(classes.iter().any(|c| c == "plot speed"));
    assert!(classes.iter().any(|c| c == "plot criteria"));
    let doc = roxmltree::Document::parse_with_options(
        &html,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .unwrap();
    // Six joint curves for the best track, 66 points each.
    let joints: Vec<roxmltree::Node> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("joint"))
        .collect();
    assert_eq!(joints.len(), 6);
    for j in &joints {
        let d = j.attribute("d").unwrap();
        assert_eq!(d.matches(',').count(), 66);
        assert_eq!(d.matches('M').count(), 1, "one unbroken curve");
    }
    // The counts table and the drawn candidates agree with the JSON answer.
    let data = report_data(&html);
    let statuses: Vec<&str> = data["statuses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    let drawn = data["candidates"].as_array().unwrap();
    assert_eq!(
        drawn.len() as u64,
        v["counts"]["distinct"].as_u64().unwrap()
    );
    for (status, key) in [
        ("pruned", "pruned_by_map"),
        ("feasible", "feasible"),
        ("collision", "collision"),
    ] {
        let k = statuses.iter().position(|s| *s == status).unwrap() as f64;
        let n = drawn.iter().filter(|c| c[3].as_f64() == Some(k)).count() as u64;
        assert_eq!(n, v["counts"][key].as_u64().unwrap(), "{status}");
        let row = doc
            .descendants()
            .find(|n| n.attribute("data-status") == Some(status))
            .unwrap();
        let cell = row.children().filter(|c| c.is_element()).nth(1).unwrap();
        assert_eq!(cell.text().unwrap(), n.to_string(), "{status}");
    }
    assert_eq!(data["meshes"].as_array().unwrap().len(), 2);
    assert_eq!(data["tracks"][0]["chain"].as_array().unwrap().len(), 66);
    assert!(html.contains("clearance along the best track"));
    assert!(html.contains(&format!("--report {}", file.display())));
}

#[test]
fn cover_and_check_reports_hold_their_stations() {
    let map = small_map();
    let file = test_dir().join("cover-report.html");
    let path = repo("data/paths/scenario4_flat_3500.csv");
    let out = basepos(&[
        "cover",
        &path,
        "--map",
        &map,
        "--format",
        "json",
        "--report",
        file.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let html = std::fs::read_to_string(&file).unwrap();
    report_svgs(&html);
    let data = report_data(&html);
    let n = v["stations"].as_array().unwrap().len();
    assert_eq!(data["stations"].as_array().unwrap().len(), n);
    assert_eq!(data["route"].as_array().unwrap().len(), n);
    assert_eq!(html.matches("<tr class=\"station\">").count(), n);
    assert!(html.contains("Each station's gun positions and ring share a colour"));
    // One curve per joint and station.
    assert_eq!(html.matches("class=\"joint\"").count(), 6 * n);
    let file = test_dir().join("check-report.html");
    let out = basepos(&[
        "check",
        &path,
        "--map",
        &map,
        "--format",
        "json",
        "--report",
        file.to_str().unwrap(),
    ]);
    let c: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let html = std::fs::read_to_string(&file).unwrap();
    report_svgs(&html);
    let runs = c["runs"].as_array().unwrap().len();
    assert_eq!(
        report_data(&html)["stations"].as_array().unwrap().len(),
        runs
    );
    let bad = basepos(&["plan", &path, "--base", "0,0,0", "--report", "x.html"]);
    assert_eq!(bad.status.code(), Some(2));
}

/// The default 3-D view of a vertical door panel with its part and a booth wall
/// looks at the painted face (along the spray, +y for a face toward -y), is fitted to the
/// path, the bases and the robot rather than the 10 m wall, shows the feasible candidates only
/// (the rest behind an unticked box), has a legend of its own command, and every plot has
/// a labelled scale.
#[test]
fn the_default_view_shows_the_painted_face_the_part_and_the_best_base() {
    let file = test_dir().join("door-report.html");
    let out = basepos(&[
        "plan",
        &repo("data/paths/door_panel_1200x800.csv"),
        "--part",
        &repo("data/parts/door_panel.stl"),
        "--obstacle",
        &repo("data/parts/door_booth_wall.stl"),
        "--grid",
        "4,8,6",
        "--no-map",
        "--report",
        file.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(&file).unwrap();
    let data = report_data(&html);
    assert_eq!(data["kind"], "plan");
    let look: Vec<f64> = data["view"]["look"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(
        look[1] > 0.99,
        "looks along the spray, at the face: {look:?}"
    );
    let extent = data["view"]["extent_mm"].as_f64().unwrap();
    assert!(
        extent < 4000.0,
        "fitted to the answer, not the 10 m wall: {extent}"
    );
    let best = &data["bases"].as_array().unwrap()[0];
    assert_eq!(best["kind"], "best");
    let centre = &data["view"]["centre"];
    for k in 0..3 {
        let d = best["at"][k].as_f64().unwrap() - centre[k].as_f64().unwrap();
        assert!(d.abs() <= extent / 2.0 + 1e-6, "the best base is in view");
    }
    assert!(
        html.contains("data-show=\"candidates\" checked=\"checked\"/> feasible candidates (30)")
    );
    assert!(
        html.contains("<input type=\"checkbox\" data-show=\"others\"/> other candidates (201)")
    );
    let hint = html.split("<p class=\"hint\">").nth(1).unwrap();
    let hint = hint.split("</p>").next().unwrap();
    assert!(
        hint.contains("Blue ring: the best base") && !hint.contains("station"),
        "{hint}"
    );
    for class in ["plot joints", "plot speed", "plot criteria"] {
        let start = html.find(&format!("class=\"{class}\"")).unwrap();
        let end = html[start..].find("</svg>").unwrap() + start;
        let ticks = html[start..end].matches("class=\"tick\"").count();
        assert!(ticks >= 3, "{class}: {ticks} ticks");
    }
}
