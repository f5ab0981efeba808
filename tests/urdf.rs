//! End-to-end tests of URDF robots (docs/urdf.md): `basepos robot import`, `--robot FILE.urdf`
//! on the public ROS-Industrial IRB 5400 and IRB 2400, and the errors of broken URDFs.

use crate::util::*;
use nalgebra::{Isometry3, Rotation3, Translation3, Unit, Vector3};

const IRB5400: &str = "data/robots/urdf/abb_irb5400_support/urdf/irb5400.urdf";
const IRB2400: &str = "data/robots/urdf/abb_irb2400_support/urdf/irb2400.urdf";
const SCENARIO1: &str = "data/paths/scenario1_flat_1800.csv";
const UR5: &str = "data/robots/urdf/ur_description/urdf/ur5.urdf";

fn three(s: Option<&str>) -> [f64; 3] {
    let v: Vec<f64> = s
        .unwrap_or("0 0 0")
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    [v[0], v[1], v[2]]
}

/// The URDF's joints on the way to `tool0`, parsed here with roxmltree (none of the planner's
/// code): origin (mm), axis, and the joint it mimics with its multiplier.
struct UrdfJoint {
    origin: Isometry3<f64>,
    axis: Option<Unit<Vector3<f64>>>,
    name: String,
    mimic: Option<(String, f64)>,
}

fn urdf_chain(text: &str) -> Vec<UrdfJoint> {
    let doc = roxmltree::Document::parse(text).unwrap();
    let joints: Vec<_> = doc
        .descendants()
        // A <transmission> names joints too: only the robot's own children are joints.
        .filter(|n| n.has_tag_name("joint") && n.parent().is_some_and(|p| p.has_tag_name("robot")))
        .collect();
    // The link a joint's <child> or <parent> names.
    let end = |j: &roxmltree::Node, tag: &str| {
        j.children()
            .find(|c| c.has_tag_name(tag))
            .unwrap()
            .attribute("link")
            .unwrap()
            .to_string()
    };
    let child = |j: &roxmltree::Node| end(j, "child");
    let parent = |j: &roxmltree::Node| end(j, "parent");
    let mut chain = Vec::new();
    let mut link = "tool0".to_string();
    while let Some(j) = joints.iter().find(|j| child(j) == link) {
        let origin = j.children().find(|c| c.has_tag_name("origin"));
        let [x, y, z] = three(origin.and_then(|o| o.attribute("xyz")));
        let [r, p, w] = three(origin.and_then(|o| o.attribute("rpy")));
        let moving = j.attribute("type") != Some("fixed");
        let axis = j
            .children()
            .find(|c| c.has_tag_name("axis"))
            .map(|a| three(a.attribute("xyz")));
        let mimic = j.children().find(|c| c.has_tag_name("mimic")).map(|m| {
            (
                m.attribute("joint").unwrap().to_string(),
                m.attribute("multiplier")
                    .map_or(1.0, |v| v.parse().unwrap()),
            )
        });
        chain.push(UrdfJoint {
            origin: Isometry3::from_parts(
                Translation3::new(x * 1000.0, y * 1000.0, z * 1000.0),
                Rotation3::from_euler_angles(r, p, w).into(),
            ),
            axis: moving
                .then(|| Unit::new_normalize(Vector3::from(axis.unwrap_or([1.0, 0.0, 0.0])))),
            name: j.attribute("name").unwrap().to_string(),
            mimic,
        });
        link = parent(j);
    }
    chain.reverse();
    chain
}

/// tool0 in base_link (mm) for the six axes' values `q_deg`, from the URDF's own origins.
fn urdf_fk(chain: &[UrdfJoint], q_deg: &[f64]) -> Isometry3<f64> {
    let names: Vec<&str> = chain
        .iter()
        .filter(|j| j.axis.is_some() && j.mimic.is_none())
        .map(|j| j.name.as_str())
        .collect();
    let value = |j: &UrdfJoint| match &j.mimic {
        Some((leader, k)) => {
            k * q_deg[names.iter().position(|n| n == leader).unwrap()].to_radians()
        }
        None => q_deg[names.iter().position(|n| *n == j.name).unwrap()].to_radians(),
    };
    chain
        .iter()
        .fold(Isometry3::identity(), |t, j| match j.axis {
            Some(axis) => {
                t * j.origin
                    * Isometry3::from_parts(
                        Translation3::identity(),
                        Rotation3::from_axis_angle(&axis, value(j)).into(),
                    )
            }
            None => t * j.origin,
        })
}

/// `basepos robot import URDF --out OUT`, and the file it wrote.
fn import(urdf: &str, out: &std::path::Path) -> String {
    let o = basepos(&[
        "robot",
        "import",
        &repo(urdf),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out).unwrap()
}

/// Plans `path` with the URDF robot `urdf` (and `extra` options), and checks every pose of the
/// best track against the gun pose by an FK written here from the URDF's own joint origins.
fn tracks_meet_the_gun_poses(urdf: &str, path: &str, extra: &[&str]) {
    let joints = test_dir().join(format!("{}_joints.csv", path.replace('/', "_")));
    let (path_file, robot) = (repo(path), repo(urdf));
    let mut args = vec![
        "plan",
        &path_file,
        "--robot",
        &robot,
        "--no-map",
        "--format",
        "json",
        "--joints-out",
        joints.to_str().unwrap(),
    ];
    args.extend(extra);
    let plan = json(&basepos(&args));
    let base: Vec<f64> = plan["best"]["position_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let base = Isometry3::translation(base[0], base[1], base[2]);
    let chain = urdf_chain(&std::fs::read_to_string(repo(urdf)).unwrap());
    let track = std::fs::read_to_string(&joints).unwrap();
    let path = std::fs::read_to_string(path_file).unwrap();
    let poses: Vec<Vec<f64>> = path
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let rows: Vec<Vec<f64>> = track
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), poses.len());
    for (row, p) in rows.iter().zip(&poses) {
        // The gun pose of method section 2: 250 mm out along the normal, z turned inward.
        let surface =
            Rotation3::from_euler_angles(p[5].to_radians(), p[4].to_radians(), p[3].to_radians());
        let gun_at = Vector3::new(p[0], p[1], p[2]) + surface * Vector3::z() * 250.0;
        let gun_rot =
            surface * Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let tcp = base * urdf_fk(&chain, &row[2..8]) * Isometry3::translation(0.0, 0.0, 250.0);
        assert!(
            (tcp.translation.vector - gun_at).norm() < 1e-3,
            "pose {}",
            row[1]
        );
        assert!(
            (tcp.rotation.to_rotation_matrix().matrix() - gun_rot.matrix()).amax() < 1e-6,
            "pose {}",
            row[1]
        );
    }
}

#[test]
fn the_irb5400_tracks_meet_the_gun_poses_by_the_urdfs_own_kinematics() {
    tracks_meet_the_gun_poses(IRB5400, SCENARIO1, &[]);
}

#[test]
fn the_ur5_plans_as_a_general_chain_whose_tracks_meet_the_gun_poses() {
    // The UR5's wrist is offset (axes 4, 5, 6 do not meet): no closed-form kernel fits, and
    // every IK branch comes from numerical multi-start.
    let o = fk_zero(&repo(UR5), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let file = import(UR5, &test_dir().join("ur5.toml"));
    let model = basepos_kinematics::Robot::from_toml(&file).unwrap();
    assert!(matches!(
        model.topology(),
        basepos_kinematics::Topology::General(_)
    ));
    tracks_meet_the_gun_poses(
        UR5,
        "data/paths/small_plate_300x200.csv",
        &["--radii", "200,900"],
    );
}

#[test]
fn an_imported_robot_file_plans_as_its_urdf_does() {
    let out = test_dir().join("irb5400.toml");
    let file = import(IRB5400, &out);
    assert!(file.contains("#   q1 = joint1") && file.contains("row 5b = joint5b (mimic of joint5"));
    let plan = |robot: &str| {
        let v = json(&basepos(&[
            "plan",
            &repo(SCENARIO1),
            "--robot",
            robot,
            "--no-map",
            "--format",
            "json",
        ]));
        (v["best"].clone(), v["counts"].clone(), v["ranking"].clone())
    };
    let (from_file, from_urdf) = (plan(out.to_str().unwrap()), plan(&repo(IRB5400)));
    assert_eq!(from_file, from_urdf);
    assert!(from_urdf.1["feasible"].as_u64().unwrap() >= 1);
}

#[test]
fn the_irb2400_plans_with_its_spherical_wrist() {
    let v = json(&basepos(&[
        "plan",
        &repo("data/paths/door_panel_1200x800.csv"),
        "--robot",
        &repo(IRB2400),
        "--no-map",
        "--format",
        "json",
    ]));
    assert!(
        v["counts"]["feasible"].as_u64().unwrap() > 100,
        "{}",
        v["counts"]
    );
}

#[test]
fn broken_urdfs_exit_2_and_say_what_is_wrong() {
    let good = std::fs::read_to_string(repo(IRB5400)).unwrap();
    let broken = |name: &str, from: &str, to: &str| {
        assert!(good.contains(from), "{from}");
        tmp(name, &good.replacen(from, to, 1))
    };
    let cases = [
        (
            broken(
                "loop.urdf",
                "<child link=\"link_2\"/>",
                "<child link=\"link_1\"/>",
            ),
            "child of two joints",
        ),
        (
            broken(
                "roots.urdf",
                "<link name=\"base\"/>",
                "<link name=\"base\"/><link name=\"stray\"/>",
            ),
            "two roots",
        ),
        (
            broken(
                "missing.urdf",
                "<child link=\"link_3\"/>",
                "<child link=\"link_33\"/>",
            ),
            "\"link_33\" is not declared",
        ),
        (
            broken(
                "mimic.urdf",
                "<mimic joint=\"joint5\"",
                "<mimic joint=\"joint55\"",
            ),
            "mimics joint \"joint55\"",
        ),
        (
            broken(
                "five.urdf",
                "name=\"joint2\" type=\"revolute\"",
                "name=\"joint2\" type=\"fixed\"",
            ),
            "5 independent moving joints",
        ),
        (
            broken(
                "seven.urdf",
                "<mimic joint=\"joint5\" multiplier=\"-1.0\" offset=\"0\"/>",
                "",
            ),
            "[mimic] joint5b",
        ),
        (
            broken("nan.urdf", "xyz=\"0 0 1.200\"", "xyz=\"0 NaN 1.200\""),
            "not a finite number",
        ),
        (
            test_dir()
                .join("absent.urdf")
                .to_string_lossy()
                .into_owned(),
            "absent.urdf",
        ),
        (
            tmp(
                "macro.urdf",
                "<robot name=\"r\"><xacro:include filename=\"x\"/></robot>",
            ),
            "expand it first",
        ),
    ];
    for (file, want) in cases {
        let o = basepos(&["plan", &repo(SCENARIO1), "--robot", &file, "--no-map"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{file}: {err}");
        assert!(err.contains(want) && err.contains(&file), "{file}: {err}");
    }
    let o = basepos(&[
        "robot",
        "fk",
        "0",
        "0",
        "0",
        "0",
        "0",
        "0",
        "--robot-overlay",
        "x.toml",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn link_meshes_become_capsules_that_plans_among_parts_check() {
    let out = test_dir().join("irb5400_meshes.toml");
    let file = import(IRB5400, &out);
    // One capsule per link with collision geometry, in the frame it rides in.
    for (link, frame) in [
        ("base_link", "base"),
        ("link_1", "1"),
        ("link_3", "3"),
        ("link_5b", "5b"),
        ("link_6", "flange"),
    ] {
        assert!(
            file.contains(&format!("name = \"{link}\"\nframe = \"{frame}\"")),
            "{link}"
        );
    }
    assert!(
        file.contains("[\"link_1\", \"link_3\"]") && !file.contains("[\"link_1\", \"link_2\"]")
    );
    let wall = repo("data/parts/booth_wall.stl");
    let with_meshes = scenario1_counts(&["--obstacle", &wall, "--robot", out.to_str().unwrap()]);
    assert!(
        with_meshes["collision"].as_u64().unwrap() > 0,
        "{with_meshes}"
    );
    // Without meshes the robot has no solids, which a plan among parts needs.
    let o = basepos(&[
        "plan",
        &repo(SCENARIO1),
        "--no-map",
        "--robot",
        &repo(IRB5400),
        "--no-robot-meshes",
        "--part",
        &repo("data/parts/scenario1_plate.stl"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no collision solids"));
}

#[test]
fn link_meshes_become_hulls_that_the_capsules_bound_and_collide_less() {
    // By default each link's solid is the convex hull of its meshes, bounded by its capsule;
    // `--robot-capsules` keeps the capsules alone.
    let hulls = import(IRB5400, &test_dir().join("irb5400_hulls.toml"));
    assert!(
        hulls.matches("hull_mm = [").count() >= 5,
        "{}",
        &hulls[..2000]
    );
    let caps_file = test_dir().join("irb5400_capsules.toml");
    let o = basepos(&[
        "robot",
        "import",
        &repo(IRB5400),
        "--robot-capsules",
        "--out",
        caps_file.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !std::fs::read_to_string(&caps_file)
            .unwrap()
            .contains("hull_mm")
    );
    // Scenario 1 beside its plate and the booth wall: the hulls keep clear where their
    // bounding capsules do not (the base link's capsule is much fatter than its hull).
    let (plate, wall, robot) = (
        repo("data/parts/scenario1_plate.stl"),
        repo("data/parts/booth_wall.stl"),
        repo(IRB5400),
    );
    let collisions = |extra: &[&str]| {
        let mut args = vec!["--part", &plate, "--obstacle", &wall, "--robot", &robot];
        args.extend(extra);
        scenario1_counts(&args)["collision"].as_u64().unwrap()
    };
    let (hull, capsule) = (collisions(&[]), collisions(&["--robot-capsules"]));
    assert!(
        hull > 0 && hull < capsule,
        "hulls {hull}, capsules {capsule}"
    );
    // The report draws the hulls: their corners once, each solid's frame at every pose.
    let report = test_dir().join("irb5400_hulls.html");
    let o = basepos(&[
        "plan",
        &repo(SCENARIO1),
        "--no-map",
        "--robot",
        &robot,
        "--part",
        &plate,
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(&report).unwrap();
    let first_corner = |key: &str| {
        html.find(key)
            .and_then(|i| html[i + key.len()..].chars().next())
            .is_some_and(|c| c != ']')
    };
    assert!(first_corner("\"hulls\":[[") && first_corner("\"frames\":[["));
}

/// The counts of `basepos plan` of scenario 1 without the map, with `extra` options.
fn scenario1_counts(extra: &[&str]) -> serde_json::Value {
    let path = repo(SCENARIO1);
    let mut args = vec!["plan", &path, "--no-map", "--format", "json"];
    args.extend(extra);
    json_answer(&basepos(&args))["counts"].clone()
}

/// `basepos robot fk 0 0 0 0 0 0 --robot URDF EXTRA...`.
fn fk_zero(urdf: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["robot", "fk", "0", "0", "0", "0", "0", "0", "--robot", urdf];
    args.extend(extra);
    basepos(&args)
}

#[test]
fn a_missing_or_unreadable_link_mesh_is_an_error_with_the_way_out() {
    // The URDF copied away from its package folder: package:// resolves nowhere.
    let text = std::fs::read_to_string(repo(IRB5400)).unwrap();
    let lone = tmp("lone_irb5400.urdf", &text);
    let o = fk_zero(&lone, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for want in ["link base_link", "--urdf-packages", "--no-robot-meshes"] {
        assert!(err.contains(want), "{err}");
    }
    // Found again through --urdf-packages, or skipped with --no-robot-meshes.
    let packages = repo("data/robots/urdf");
    let o = fk_zero(&lone, &["--urdf-packages", &packages]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(fk_zero(&lone, &["--no-robot-meshes"]).status.success());
    let dae = tmp(
        "dae_irb5400.urdf",
        &text.replace("collision/base_link.stl", "collision/base_link.dae"),
    );
    let o = fk_zero(&dae, &["--urdf-packages", &packages]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("only STL and OBJ"), "{err}");
}

#[test]
fn a_flange_link_off_the_last_axis_or_short_of_it_is_refused() {
    let urdf = repo(IRB5400);
    for (link, want) in [
        ("link_6", "90.00 degrees from axis 6"),
        ("link_4", "4 independent moving joints"),
        ("link_9", "no link \"link_9\""),
    ] {
        let o = fk_zero(&urdf, &["--flange-link", link]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "{link}: {err}");
    }
    assert!(fk_zero(&urdf, &["--flange-link", "tool0"]).status.success());
}

#[test]
fn the_irb6640s_balancing_cylinder_turns_with_axis_2_and_can_meet_the_booth_wall() {
    // ROS-Industrial's IRB 6640: a balancing cylinder on link_1 and its piston on link_2, each
    // on a <mimic> of joint_2 off the chain, become solids on side joints.
    let urdf = "data/robots/urdf/abb_irb6640_support/urdf/irb6640_185_280.urdf";
    let toml = import(urdf, &test_dir().join("irb6640.toml"));
    for (name, frame, multiplier) in [
        ("link_cylinder", "1", "-0.25"),
        ("link_piston", "2", "-1.25"),
    ] {
        let at = toml.find(&format!("name = \"{name}\"")).unwrap();
        let solid = &toml[at..at + 600];
        assert!(solid.contains(&format!("frame = \"{frame}\"")), "{solid}");
        assert!(
            solid.contains(&format!("axis = 2, multiplier = {multiplier}")),
            "{solid}"
        );
    }
    assert!(!toml.contains("left out"), "{toml}");
    // Three bases beside the door, in front of its booth wall: at the first two the cylinder,
    // which swings out behind the shoulder as axis 2 moves, comes within the clearance of the wall.
    let bases = tmp(
        "irb6640_bases.csv",
        "x,y,z\n0,-2050,1175\n262.80990126758786,-1909.3164121998313,1175\n-1058.0134541264517,-1706.2305898749055,1175\n",
    );
    let (path, robot) = (repo("data/paths/door_panel_1200x800.csv"), repo(urdf));
    let (part, wall) = (
        repo("data/parts/door_panel.stl"),
        repo("data/parts/door_booth_wall.stl"),
    );
    let plan = json(&basepos(&[
        "plan",
        &path,
        "--robot",
        &robot,
        "--no-map",
        "--part",
        &part,
        "--obstacle",
        &wall,
        "--candidates",
        &bases,
        "--all",
        "--format",
        "json",
    ]));
    let candidates = plan["candidates"].as_array().unwrap();
    let solid = |k: usize| {
        candidates[k]["failure"]["solid"]
            .as_str()
            .unwrap_or("")
            .to_string()
    };
    assert_eq!(solid(0), "link_cylinder", "{}", candidates[0]);
    assert_eq!(solid(1), "link_cylinder", "{}", candidates[1]);
    assert_eq!(candidates[2]["status"], "feasible", "{}", candidates[2]);
}

/// A joint name with a line break and a TOML key in it (`joint_1&#10;ik = "numeric"`) stays in
/// its comment: the imported robot file has no `ik` key, and reads back as the same robot.
#[test]
fn names_from_a_urdf_cannot_add_keys_to_the_robot_file() {
    let text = std::fs::read_to_string(repo(IRB2400))
        .unwrap()
        .replace("\"joint_1\"", "\"joint_1&#10;ik = &quot;numeric&quot;\"");
    let urdf = tmp("injected_irb2400.urdf", &text);
    let out = test_dir().join("injected_irb2400.toml");
    let o = basepos(&[
        "robot",
        "import",
        &urdf,
        "--no-robot-meshes",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let robot = std::fs::read_to_string(&out).unwrap();
    assert!(
        robot.contains("#   q1 = joint_1\\nik = \"numeric\""),
        "{robot}"
    );
    assert!(!robot.lines().any(|l| l.starts_with("ik")), "{robot}");
    let fk = fk_zero(out.to_str().unwrap(), &[]);
    assert!(
        fk.status.success(),
        "{}",
        String::from_utf8_lossy(&fk.stderr)
    );
}

/// A `package://` mesh name that leaves its package (`..`) is refused, naming it; a mesh that
/// is a FIFO is named as one, not as missing.
#[test]
fn a_package_mesh_stays_in_its_package_and_a_fifo_is_named() {
    let text = std::fs::read_to_string(repo(IRB2400)).unwrap().replacen(
        "package://abb_irb2400_support/meshes/irb2400/collision/link_1.stl",
        "package://abb_irb2400_support/../../../../etc/passwd.stl",
        1,
    );
    let dir = repo("data/robots/urdf/abb_irb2400_support/urdf");
    let escaping = format!("{dir}/.escaping_{}.urdf", std::process::id());
    std::fs::write(&escaping, &text).unwrap();
    let o = fk_zero(&escaping, &[]);
    let _ = std::fs::remove_file(&escaping);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("leaves its package"), "{err}");
    let fifo_dir = test_dir().join("fifo_mesh");
    let _ = std::fs::remove_dir_all(&fifo_dir);
    std::fs::create_dir_all(&fifo_dir).unwrap();
    let fifo = fifo_dir.join("link.stl");
    mkfifo(&fifo);
    let urdf = std::fs::read_to_string(repo(IRB2400)).unwrap().replacen(
        "package://abb_irb2400_support/meshes/irb2400/collision/link_1.stl",
        &format!("file://{}", fifo.display()),
        1,
    );
    let f = tmp("fifo_mesh.urdf", &urdf);
    let packages = repo("data/robots/urdf");
    let o = fk_zero(&f, &["--urdf-packages", &packages]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("is a FIFO (a named pipe), not a regular file"),
        "{err}"
    );
}
