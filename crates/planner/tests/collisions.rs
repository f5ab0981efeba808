//! Collisions with the part, the cell and the robot itself (method section 13), checked
//! against an independent brute force: points sampled on every capsule's axis, at configurations
//! sampled along the joint-linear motion, measured to every triangle.

use std::sync::Arc;

use basepos_collision::{
    Cell, Mesh, MeshFormat, MeshUnits, Object, Other, Role, SWEEP_TOLERANCE_MM, Scene, read_mesh,
};
use basepos_kinematics::{Joints, Robot};
use basepos_planner::plan::evaluate_base;
use basepos_planner::{PlanSettings, Reason, Status, SurfacePoint, parse_path, plan};
use nalgebra::{Point3, Vector3};

fn data(path: &str) -> String {
    format!("{}/../../data/{path}", env!("CARGO_MANIFEST_DIR"))
}

fn scenario1() -> Vec<SurfacePoint> {
    parse_path(&std::fs::read_to_string(data("paths/scenario1_flat_1800.csv")).unwrap()).unwrap()
}

fn part_file(name: &str) -> Mesh {
    let bytes = std::fs::read(data(&format!("parts/{name}"))).unwrap();
    read_mesh(&bytes, MeshFormat::Stl, MeshUnits::Millimetres).unwrap()
}

fn cell(model: &Robot, objects: Vec<(&str, Role, Mesh)>) -> Arc<Cell> {
    let scene = Scene {
        objects: objects
            .into_iter()
            .map(|(n, r, m)| Object::new(n.into(), r, m).unwrap())
            .collect(),
    };
    Arc::new(Cell::new(model, scene, 20.0).unwrap())
}

fn settings(cell: Option<Arc<Cell>>) -> PlanSettings {
    PlanSettings {
        cell,
        ..PlanSettings::default()
    }
}

/// Distance from `p` to triangle `t`, by its own means: the plane's foot when inside,
/// otherwise the nearest edge.
fn point_triangle(p: &Point3<f64>, t: &[Point3<f64>; 3]) -> f64 {
    let n = (t[1] - t[0]).cross(&(t[2] - t[0])).normalize();
    let foot = p - n * n.dot(&(p - t[0]));
    let inside = (0..3).all(|k| {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        (b - a).cross(&(foot - a)).dot(&n) >= 0.0
    });
    if inside {
        return (p - foot).norm();
    }
    (0..3)
        .map(|k| {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let s = ((p - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            (a + (b - a) * s - p).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The smallest distance, by brute force, from any robot solid's surface to any triangle of
/// `meshes`, over configurations sampled `per_step` times along each joint-linear step of
/// `joints` (poses included), with 10 points on each capsule's axis.
fn brute_clearance(
    model: &Robot,
    cell: &Cell,
    base: &Vector3<f64>,
    joints: &[Joints],
    meshes: &[Mesh],
    per_step: usize,
) -> f64 {
    let triangles: Vec<[Point3<f64>; 3]> = meshes
        .iter()
        .flat_map(|m| {
            m.triangles
                .iter()
                .map(|t| t.map(|i| Point3::from(m.vertices[i as usize])))
        })
        .collect();
    let mut configs = vec![joints[0]];
    for w in joints.windows(2) {
        configs.extend((1..=per_step).map(|k| w[0] + (w[1] - w[0]) * (k as f64 / per_step as f64)));
    }
    let mut lowest = f64::INFINITY;
    for q in &configs {
        for c in cell.capsules(model, base, q) {
            for k in 0..10 {
                let p = c.ends[0] + (c.ends[1] - c.ends[0]) * (k as f64 / 9.0);
                for t in &triangles {
                    lowest = lowest.min(point_triangle(&p, t) - c.radius_mm);
                }
            }
        }
    }
    lowest
}

#[test]
fn a_base_inside_a_box_part_is_refused_before_ik() {
    let model = Robot::irb5500();
    let points = scenario1();
    let base = Vector3::new(-1504.5, 326.1, 1173.6);
    let around = Mesh::cuboid([-2500.0, -700.0, 900.0], [-1000.0, 1200.0, 2200.0]);
    let cell = cell(&model, vec![("box", Role::Part, around)]);
    let err = evaluate_base(&model, &points, &settings(Some(cell.clone())), &base, None)
        .track
        .unwrap_err();
    let Reason::Collision(contact) = err.reason else {
        panic!("{err:?}");
    };
    assert!(
        cell.solids().solids[contact.solid].is_static(),
        "{contact:?}"
    );
    assert_eq!(contact.other, Other::Object(0));
    // Without the box that base is feasible.
    assert!(
        evaluate_base(&model, &points, &settings(None), &base, None)
            .track
            .is_ok()
    );
}

#[test]
fn a_wall_in_the_arms_way_forces_another_base_that_keeps_the_clearance() {
    let model = Robot::irb5500();
    let points = scenario1();
    let plate = part_file("scenario1_plate.stl");
    let with_plate = cell(&model, vec![("plate", Role::Part, plate.clone())]);
    let first = plan(&model, &points, &settings(Some(with_plate.clone())), None);
    let b1 = first.best().expect("feasible with the plate");
    let track = &b1.feasible.track;
    // A 400 mm block around the elbow at the middle pose: in that track's way.
    let mid = track.joints[track.joints.len() / 2];
    let elbow = with_plate
        .solids()
        .solids
        .iter()
        .position(|s| s.name == "elbow")
        .unwrap();
    let at = with_plate.capsules(&model, &b1.candidate.position_mm, &mid)[elbow].ends[0];
    let wall = Mesh::cuboid(
        [at.x - 200.0, at.y - 200.0, at.z - 200.0],
        [at.x + 200.0, at.y + 200.0, at.z + 200.0],
    );
    let both = cell(
        &model,
        vec![
            ("plate", Role::Part, plate.clone()),
            ("wall", Role::Obstacle, wall.clone()),
        ],
    );
    let second = plan(&model, &points, &settings(Some(both.clone())), None);
    let old = second
        .results()
        .iter()
        .find(|r| r.candidate.index == b1.candidate.index)
        .unwrap();
    assert_eq!(old.outcome.status(), Status::Collision);
    let b2 = second.best().expect("another base is feasible");
    assert_ne!(b2.candidate.index, b1.candidate.index);
    let joints = &b2.feasible.track.joints;
    let brute = brute_clearance(
        &model,
        &both,
        &b2.candidate.position_mm,
        joints,
        &[plate, wall],
        4,
    );
    assert!(brute >= 20.0 - SWEEP_TOLERANCE_MM, "{brute}");
    let reported = second.best_clearance.expect("measured");
    assert!(reported.distance_mm >= 20.0 - SWEEP_TOLERANCE_MM);
    // The branch and bound is within its tolerance of the true smallest distance, which the
    // sampling can only overestimate.
    assert!(
        reported.distance_mm <= brute + basepos_collision::clearance_tolerance_mm(brute) + 1e-6,
        "{} vs {brute}",
        reported.distance_mm
    );
}

#[test]
fn scenario1_with_its_plate_a_car_body_and_a_booth_wall() {
    let model = Robot::irb5500();
    let points = scenario1();
    let open = plan(&model, &points, &settings(None), None);
    let meshes = [
        ("scenario1_plate.stl", Role::Part),
        ("car_body_box.stl", Role::Part),
        ("booth_wall.stl", Role::Obstacle),
    ];
    let cell = cell(
        &model,
        meshes.iter().map(|(f, r)| (*f, *r, part_file(f))).collect(),
    );
    let closed = plan(&model, &points, &settings(Some(cell.clone())), None);
    let mut removed = Vec::new();
    let mut pedestal = 0;
    for (a, b) in open.results().iter().zip(closed.results()) {
        assert_eq!(a.candidate.index, b.candidate.index);
        match (a.outcome.status(), b.outcome.status()) {
            (Status::Feasible, Status::Collision) => {
                // Every base that lost its track did so at a contact with the wall: the lower
                // bases, whose lower arm or forearm swings back towards it.
                let Some(Reason::Collision(c)) = b.outcome.failure().map(|f| f.reason) else {
                    panic!("{:?}", b.outcome);
                };
                assert_eq!(c.other, Other::Object(2), "{:?}", b.candidate.index);
                assert!(
                    a.candidate.position_mm.z < 1000.0,
                    "{:?}",
                    b.candidate.index
                );
                removed.push(b.candidate.index);
            }
            // The pedestal is checked before IK: a base that IK would refuse anyway is reported
            // by its pedestal's contact.
            (Status::Infeasible, Status::Collision) => {
                let Some(Reason::Collision(c)) = b.outcome.failure().map(|f| f.reason) else {
                    panic!("{:?}", b.outcome);
                };
                assert!(cell.solids().solids[c.solid].is_static());
                pedestal += 1;
            }
            (x, y) => assert_eq!(x, y, "{:?}", a.candidate.index),
        }
    }
    assert_eq!(open.counts.feasible, 12);
    assert_eq!(removed.len(), 5, "{removed:?}");
    assert_eq!(closed.counts.feasible, 7);
    assert_eq!(closed.counts.collision, 5 + pedestal);
    // The best base stays; its clearance is the gun's to the plate.
    let (b_open, b_closed) = (open.best().unwrap(), closed.best().unwrap());
    assert_eq!(b_open.candidate.index, b_closed.candidate.index);
    let c = closed.best_clearance.unwrap();
    assert_eq!(cell.solids().solids[c.solid].name, "gun");
    assert_eq!(c.object, 0);
    assert!((c.distance_mm - 246.1).abs() < 0.1, "{}", c.distance_mm);
}

#[test]
fn self_collision_is_found_along_a_track() {
    let model = Robot::irb5500();
    let cell = cell(&model, vec![]);
    let base = Vector3::zeros();
    // Scan the arm and wrist for a configuration within the limits where a self pair touches.
    let l = model.limits();
    let mut found = None;
    'scan: for i in 0..=20 {
        for j in 0..=20 {
            for k in 0..=12 {
                let q2 = l[1].min + (l[1].max - l[1].min) * i as f64 / 20.0;
                let q3 = l[2].min + (l[2].max - l[2].min) * j as f64 / 20.0;
                let q5 = l[4].min + (l[4].max - l[4].min) * k as f64 / 12.0;
                let q = Joints::new(0.0, q2, q3, 0.0, q5, 0.0);
                let caps = cell.capsules(&model, &base, &q);
                if let Some(&[a, b]) = cell
                    .solids()
                    .self_pairs
                    .iter()
                    .find(|[a, b]| caps[*a].distance_to(&caps[*b]) == 0.0)
                {
                    found = Some((q, a, b));
                    break 'scan;
                }
            }
        }
    }
    let (q, a, b) = found.expect("some self pair can touch within the limits");
    let start = Joints::zeros();
    let caps = cell.capsules(&model, &base, &start);
    assert!(
        cell.solids()
            .self_pairs
            .iter()
            .all(|[x, y]| caps[*x].distance_to(&caps[*y]) > 0.0)
    );
    let (pose, contact) = cell
        .track_contact(&model, &base, &[start, q], true)
        .expect("the move into the fold collides");
    assert!(pose <= 1);
    assert!(
        matches!(contact.other, Other::Solid(_)),
        "{contact:?} ({a}, {b})"
    );
    assert!(
        cell.track_contact(&model, &base, &[start, start], true)
            .is_none()
    );
}
