//! Paths as generators write them (`data/paths/`, written by `tools/gen-paths`): strokes whose
//! ellipse axis follows the travel, points with normals only, symmetric and round sprays, a
//! point cloud of both faces of a blade read in metres, and the bounded cut.

use basepos_kinematics::pose::pose_from_xyz_ypr;
use basepos_kinematics::{Pose, Robot};
use basepos_planner::check::{Cut, MAX_RUNS, Verdict, check};
use basepos_planner::pcd::read_pcd;
use basepos_planner::plan::{Plan, Status};
use basepos_planner::{
    ConeGridSpec, Order, PlanSettings, Reason, Spray, SurfacePoint, TrackSettings, Units,
    gun_poses, plan, read_path,
};
use nalgebra::{Translation3, Vector3};

fn data(name: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(format!(
        "{}/../../data/paths/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
}

fn csv(name: &str) -> Vec<SurfacePoint> {
    read_path(
        &std::fs::read_to_string(data(name)).unwrap(),
        Units::Millimetres,
    )
    .unwrap()
    .points
}

fn settings(spray: Spray, order: Order) -> PlanSettings {
    PlanSettings {
        track: TrackSettings {
            spray,
            order,
            ..TrackSettings::default()
        },
        ..PlanSettings::default()
    }
}

/// Every pose's TCP, by FK from `base`, has the gun pose's position and axis (the roll may be
/// free).
fn assert_reaches(
    model: &Robot,
    base_mm: &Vector3<f64>,
    joints: &[basepos_kinematics::Joints],
    points: &[SurfacePoint],
) {
    let guns = gun_poses(points, 250.0);
    assert_eq!(joints.len(), guns.len());
    let base = Pose::from_parts(Translation3::from(*base_mm), *model.mount());
    for (q, g) in joints.iter().zip(&guns) {
        assert!(model.admissible(q));
        let tcp = base * model.tcp(q);
        assert!((tcp.translation.vector - g.0.translation.vector).norm() < 1e-3);
        let (za, zb) = (tcp.rotation * Vector3::z(), g.0.rotation * Vector3::z());
        assert!((za - zb).norm() < 1e-6);
    }
}

fn feasible(p: &Plan) -> Vec<[usize; 3]> {
    p.results()
        .iter()
        .filter(|r| r.outcome.status() == Status::Feasible)
        .map(|r| r.candidate.index)
        .collect()
}

/// The same points with the axis along the travel (flipping at every stroke) or constant: with
/// a symmetric spray the two are one path.
#[test]
fn symmetric_spray_makes_a_flipping_axis_harmless() {
    let model = Robot::irb5500();
    let s = settings(Spray::Symmetric, Order::Path);
    let travel = plan(&model, &csv("raster_strokes_travel.csv"), &s, None);
    let along = plan(&model, &csv("raster_strokes_along.csv"), &s, None);
    assert!(!feasible(&travel).is_empty());
    assert_eq!(feasible(&travel), feasible(&along));
    let (a, b) = (travel.best().unwrap(), along.best().unwrap());
    assert_eq!(a.candidate.index, b.candidate.index);
    assert!((a.feasible.xi_star - b.feasible.xi_star).abs() < 1e-9);
}

/// Read as one stroke (no stroke ids), a path whose axis flips at every pass end is feasible
/// from no base with a fixed spray (joint 6 would have to turn half a turn at once), as before
/// strokes and sprays existed; with stroke ids the turn happens in the free transition.
#[test]
fn fixed_spray_on_a_flipping_axis_needs_strokes() {
    let model = Robot::irb5500();
    let s = settings(Spray::Fixed, Order::Path);
    let with_strokes = csv("raster_strokes_travel.csv");
    let one_stroke: Vec<SurfacePoint> = with_strokes
        .iter()
        .map(|p| SurfacePoint { stroke: 0, ..*p })
        .collect();
    let p = plan(&model, &one_stroke, &s, None);
    assert_eq!(p.counts.feasible, 0);
    // The candidates that got furthest broke on joint 6's step at a pass end.
    assert!(p.results().iter().any(|r| {
        r.outcome
            .failure()
            .is_some_and(|f| f.reason == Reason::JointStep(5) && f.pose % 23 == 0)
    }));
    assert!(plan(&model, &with_strokes, &s, None).counts.feasible > 0);
}

/// Points with normals only: a round spray is the natural reading; with the tool on the flange
/// axis joint 6 is then free and the wind-up xi3 is 0.
#[test]
fn round_spray_frees_joint_6() {
    let model = Robot::irb5500();
    let points = csv("raster_strokes_normals.csv");
    let p = plan(&model, &points, &settings(Spray::Round, Order::Path), None);
    let best = p.best().expect("feasible");
    let track = &best.feasible.track;
    assert_eq!(track.xi[2], 0.0);
    for q in &track.joints {
        assert!((q[3] + q[5]).abs() < 1e-12);
    }
    // Position and gun axis of every pose are met (the roll is free).
    assert_reaches(&model, &best.candidate.position_mm, &track.joints, &points);
}

/// A tool off the flange axis: the free roll moves the flange; the round spray still plans,
/// without the map (which cannot speak for a free roll of such a tool).
#[test]
fn round_spray_with_a_tool_off_the_flange_axis() {
    let model = Robot::irb5500().with_tool(pose_from_xyz_ypr([60.0, 0.0, 240.0], [0.0, 0.3, 0.0]));
    assert!(!model.tool_along_flange_axis());
    let mut s = settings(Spray::Round, Order::Path);
    s.grid = ConeGridSpec {
        k: 4,
        l: 8,
        q: 6,
        ..s.grid
    };
    let points = csv("raster_strokes_normals.csv");
    let p = plan(&model, &points, &s, None);
    let best = p.best().expect("feasible");
    let track = &best.feasible.track;
    assert_reaches(&model, &best.candidate.position_mm, &track.joints, &points);
}

/// Both faces of a blade as a PCD target set in metres: a feasible base, and each target's
/// configuration verified by FK; ASCII and binary clouds plan alike.
#[test]
fn two_face_blade_target_set_in_metres() {
    let model = Robot::irb5500();
    let read = |name: &str| read_pcd(&std::fs::read(data(name)).unwrap(), Units::Metres).unwrap();
    let (ascii, binary) = (
        read("blade_two_faces.pcd"),
        read("blade_two_faces_binary.pcd"),
    );
    assert_eq!(ascii.points.len(), 144);
    let normals = |f: &basepos_planner::PathFile| -> Vec<Vector3<f64>> {
        f.points
            .iter()
            .map(|p| p.frame.rotation * Vector3::z())
            .collect()
    };
    assert!(
        normals(&ascii).iter().any(|n| n.y > 0.5) && normals(&ascii).iter().any(|n| n.y < -0.5)
    );
    let s = settings(Spray::Round, Order::Targets);
    let p = plan(&model, &ascii.points, &s, None);
    let q = plan(&model, &binary.points, &s, None);
    assert_eq!(feasible(&p), feasible(&q));
    let best = p.best().expect("a base reaches both faces");
    let track = &best.feasible.track;
    assert_eq!(track.xi[1], 0.0, "a target set has no joint motion");
    assert_eq!(p.normalisation().unwrap().weights[1], 0.0);
    assert_reaches(
        &model,
        &best.candidate.position_mm,
        &track.joints,
        &ascii.points,
    );
    // A target set's check gives coverage and no cut.
    let mut far = ascii.points.clone();
    far.push(SurfacePoint {
        frame: pose_from_xyz_ypr([9000.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
        ..far[0]
    });
    let c = check(&model, &far, &s, None);
    let Verdict::Infeasible { coverage, cut, .. } = &c.verdict else {
        panic!("feasible: {c:?}");
    };
    assert!(coverage.is_some() && *cut == Cut::Unordered);
}

/// Strokes: continuity and xi2 apply within strokes; the configuration is kept across the
/// transition.
#[test]
fn strokes_are_continuous_within_and_free_between() {
    let model = Robot::irb5500();
    let points = csv("raster_strokes_along.csv");
    assert_eq!(points.last().unwrap().stroke, 7);
    let p = plan(&model, &points, &PlanSettings::default(), None);
    let track = &p.best().expect("feasible").feasible.track;
    let step = 30f64.to_radians();
    for (a, b) in points.windows(2).zip(track.joints.windows(2)) {
        if a[0].stroke == a[1].stroke {
            assert!((b[1] - b[0]).amax() <= step + 1e-12);
        }
    }
    // xi2 counts the steps within strokes only.
    let strokes: Vec<std::ops::Range<usize>> = (0..8).map(|k| k * 23..(k + 1) * 23).collect();
    let view = |strokes| basepos_planner::criteria::TrackView {
        model: &model,
        joints: &track.joints,
        strokes,
    };
    let xi = basepos_planner::Xi::of(&view(&strokes));
    assert!((xi[1] - track.xi[1]).abs() < 1e-15);
    let one_stroke = 0..track.joints.len();
    let whole = basepos_planner::Xi::of(&view(std::slice::from_ref(&one_stroke)));
    assert!(whole[1] > xi[1], "the transitions would add motion");
}

/// A path whose axis flips at every pose: every run is one pose; the cut stops after
/// `MAX_RUNS` runs, each saying it ends on joint 6's step.
#[test]
fn the_cut_is_bounded_when_every_run_is_one_pose() {
    let model = Robot::irb5500();
    let base: Vec<SurfacePoint> = csv("raster_strokes_along.csv");
    let flipping: Vec<SurfacePoint> = base
        .iter()
        .take(MAX_RUNS + 6)
        .enumerate()
        .map(|(i, p)| {
            let half =
                nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
            let r = if i % 2 == 1 {
                p.frame.rotation * half
            } else {
                p.frame.rotation
            };
            SurfacePoint {
                frame: Pose::from_parts(p.frame.translation, r),
                stroke: 0,
                ..*p
            }
        })
        .collect();
    let mut s = PlanSettings::default();
    s.grid = ConeGridSpec {
        k: 3,
        l: 6,
        q: 4,
        ..s.grid
    };
    let c = check(&model, &flipping, &s, None);
    let Verdict::Infeasible {
        cut: Cut::Runs { runs, complete },
        ..
    } = &c.verdict
    else {
        panic!("{c:?}");
    };
    assert_eq!(runs.len(), MAX_RUNS);
    assert!(!complete);
    assert!(
        runs.iter()
            .enumerate()
            .all(|(i, r)| r.first == i && r.last == i)
    );
    assert!(runs.iter().all(|r| {
        r.ends_because
            .is_some_and(|f| f.reason == Reason::JointStep(5))
    }));
}
