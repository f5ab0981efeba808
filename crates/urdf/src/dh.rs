//! A URDF chain as the coupled-wrist kernel's modified-DH rows (Craig's convention, method
//! section 3): `T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(offset_i + q_i) TransZ(d_i)`,
//! found from the joint axes as lines in the base frame at the zero configuration. Frame i's z
//! is axis i, its x the common normal from axis i to axis i+1, its origin that normal's foot.
//!
//! The kernel's rows 1 to 4 have twists 0, -90, 0 and -90 degrees. The normal's sign is free
//! and picks -90 over +90. An axis whose twist would be 180 (an antiparallel axis 3, a
//! downward axis 1) turns the other way: that joint's values are the negatives of the URDF's,
//! and [`DhArm::signs`] says so.

use basepos_kinematics::pose::Pose;
use basepos_kinematics::{DhRow, SixthRow};
use nalgebra::{Matrix3, Point3, Rotation3, Translation3, Unit, Vector3};

use crate::ImportError;
use crate::chain::{ArmChain, AxisLine};
use crate::tree::Tree;

/// The chain as the kernel's rows 1, 2, 3, 4, 5, 5b and the flange.
#[derive(Debug, Clone)]
pub struct DhArm {
    /// Rows 1, 2, 3, 4, 5 and 5b.
    pub rows: [DhRow; 6],
    /// Frame 5b to the flange at q6 = 0; joint 6 turns about its z.
    pub flange: Pose,
    /// The URDF's flange link in that flange frame: the identity when the link lies on axis
    /// 6, else a small constant offset (a CAD export's rounded angles).
    pub flange_link: Pose,
    /// For each axis, +1 if it turns as the URDF's joint does, -1 if the other way.
    pub signs: [f64; 6],
    /// The robot's base frame F1 in the URDF base link's frame (the identity unless axis 1 is
    /// not the base link's z axis).
    pub base_in_link: Pose,
    /// What the sixth row is: the coupled wrist's row 5b, or a spherical wrist's fixed row 6.
    pub sixth: SixthRow,
}

/// Distances below this (mm) count as zero; directions closer than this (rad) as parallel.
const EPS: f64 = 1e-9;

/// A DH frame: origin on its axis, x along the normal to the next axis, z along the axis; and
/// where that normal meets the next axis.
#[derive(Debug, Clone, Copy)]
struct Frame {
    origin: Point3<f64>,
    x: Unit<Vector3<f64>>,
    z: Unit<Vector3<f64>>,
    next_foot: Point3<f64>,
}

/// The feet of the common normal of two lines, or `None` when they are parallel.
fn normal_feet(a: &AxisLine, b: &AxisLine) -> Option<(Point3<f64>, Point3<f64>)> {
    let (u, v) = (a.direction.into_inner(), b.direction.into_inner());
    let w = a.point - b.point;
    let uv = u.dot(&v);
    let denom = 1.0 - uv * uv;
    if denom < 1e-14 {
        return None;
    }
    let s = (uv * v.dot(&w) - u.dot(&w)) / denom;
    let t = v.dot(&w) + s * uv;
    Some((a.point + u * s, b.point + v * t))
}

/// Signed angle from `from` to `to` about `axis` (all unit, both perpendicular to `axis`).
fn angle_about(from: &Vector3<f64>, to: &Vector3<f64>, axis: &Vector3<f64>) -> f64 {
    from.cross(to).dot(axis).atan2(from.dot(to))
}

/// Frame on `line` (direction `z`) toward `next` (direction `z_next`), its origin at `arrival`
/// when the two are parallel; `twist` asks for a twist of -90 degrees to the next axis.
fn frame_on(
    line: &AxisLine,
    z: Unit<Vector3<f64>>,
    next: &AxisLine,
    z_next: &Vector3<f64>,
    arrival: Point3<f64>,
    minus_quarter: bool,
) -> Result<Frame, String> {
    let (origin, next_foot) = match normal_feet(line, next) {
        Some(feet) => feet,
        None => {
            let d = next.direction.into_inner();
            (arrival, next.point + d * d.dot(&(arrival - next.point)))
        }
    };
    let gap = next_foot - origin;
    let x = if gap.norm() > EPS {
        Unit::new_normalize(gap)
    } else {
        Unit::try_new(z.cross(z_next), 1e-12).ok_or("two consecutive axes are the same line")?
    };
    let x = if minus_quarter && angle_about(&z, z_next, &x) > 0.0 {
        -x
    } else {
        x
    };
    Ok(Frame {
        origin,
        x,
        z,
        next_foot,
    })
}

/// Which wrist kernel the chain's moving joints fit.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Wrist {
    /// Axes 1 to 5, 5b (a mimic of 5) and 6; `row5b_sign` is the sign of axis 5b's z when
    /// axis 5 keeps the URDF's direction.
    Coupled { row5b_sign: f64 },
    /// Six axes, 4, 5 and 6 meeting in one point (checked when the model is assembled).
    Spherical,
}

/// The wrist of `chain`: six plain axes make a spherical wrist; seven with a mimic of axis 5
/// in sixth place a coupled one, whose row 5b must turn by -q5.
fn wrist_of(tree: &Tree, chain: &ArmChain) -> Result<Wrist, ImportError> {
    let moving = chain.moving(tree);
    if moving.len() == 6 && chain.followers.is_empty() {
        return Ok(Wrist::Spherical);
    }
    let f = chain.followers.first();
    let in_place = f.is_some_and(|f| {
        moving.len() == 7 && chain.followers.len() == 1 && moving[5] == f.joint && f.axis == 4
    });
    let Some(f) = f.filter(|_| in_place) else {
        return Err(ImportError::Kernel(format!(
            "the moving joints {} are neither a spherical wrist's six axes nor the coupled \
             wrist's axes 1, 2, 3, 4, 5, 5b (a mimic of 5) and 6",
            moving
                .iter()
                .map(|&j| tree.joints[j].name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    };
    if (f.multiplier.abs() - 1.0).abs() > 1e-12 {
        return Err(ImportError::Kernel(format!(
            "joint {} mimics joint {} with multiplier {}: the coupled wrist's row 5b turns by \
             exactly -q5 (multiplier 1 or -1)",
            tree.joints[f.joint].name, tree.joints[chain.axes[4]].name, f.multiplier
        )));
    }
    // theta5b = const + s5b * multiplier * q5 (s5 = 1) must be const - q5.
    Ok(Wrist::Coupled {
        row5b_sign: -f.multiplier.signum(),
    })
}

/// The signs of the axes' z (one per moving joint, in chain order) and of the six joints.
/// Axis 1 points up (the robot stands on F1), axis 3 along axis 2; the wrist kernel bends
/// each wrist axis less than a quarter turn from the one before at rest.
fn axis_signs(lines: &[AxisLine], wrist: Wrist, s6: f64) -> (Vec<f64>, [f64; 6]) {
    let d = |i: usize| lines[i].direction.into_inner();
    let s1 = if d(0).dot(&Vector3::z()) < 0.0 {
        -1.0
    } else {
        1.0
    };
    let s3 = d(1).dot(&d(2)).signum();
    match wrist {
        Wrist::Coupled { row5b_sign } => {
            // Axis 5b's sign is tied to axis 5's by the mimic.
            let s5 = (row5b_sign * s6 * d(5).dot(&d(6))).signum();
            let s4 = d(3).dot(&(d(4) * s5)).signum();
            (
                vec![s1, 1.0, s3, s4, s5, s5 * row5b_sign, s6],
                [s1, 1.0, s3, s4, s5, s6],
            )
        }
        Wrist::Spherical => {
            let s4 = d(3).dot(&(d(5) * s6)).signum();
            (vec![s1, 1.0, s3, s4, 1.0, s6], [s1, 1.0, s3, s4, 1.0, s6])
        }
    }
}

/// F1: the base link's frame when axis 1 is its z axis; else on axis 1 level with the base
/// link's origin, its x the base link's x squared to the axis (row 1 is then a turn and the
/// shoulder height).
fn base_frame(axis1: &AxisLine, frame1: &Frame) -> Frame {
    let d = axis1.direction.into_inner();
    let p = axis1.point;
    if d.cross(&Vector3::z()).norm() < EPS && Vector3::new(p.x, p.y, 0.0).norm() < 1e-6 {
        let o = Point3::origin();
        return Frame {
            origin: o,
            x: Vector3::x_axis(),
            z: Vector3::z_axis(),
            next_foot: o,
        };
    }
    let z1 = frame1.z;
    let squared = |v: Vector3<f64>| Unit::try_new(v - z1.into_inner() * z1.dot(&v), 1e-6);
    let x = squared(Vector3::x())
        .or_else(|| squared(Vector3::y()))
        .unwrap_or(frame1.x);
    let origin = p - z1.into_inner() * z1.dot(&p.coords);
    Frame {
        origin,
        x,
        z: z1,
        next_foot: origin,
    }
}

/// The modified-DH row from frame `previous` to frame `f`.
fn row_between(previous: &Frame, f: &Frame) -> DhRow {
    DhRow {
        alpha: angle_about(&previous.z, &f.z, &previous.x),
        a_mm: (previous.next_foot - previous.origin).dot(&previous.x),
        d_mm: (f.origin - previous.next_foot).dot(&f.z),
        offset: angle_about(&previous.x, &f.x, &f.z),
    }
}

impl DhArm {
    /// The rows of `chain`, or why it fits no wrist kernel.
    pub fn new(tree: &Tree, chain: &ArmChain) -> Result<DhArm, ImportError> {
        let wrist = wrist_of(tree, chain)?;
        let lines: Vec<AxisLine> = chain
            .axis_lines(tree, &[0.0; 6])
            .into_iter()
            .map(|(_, l)| l)
            .collect();
        let flange = chain.flange(tree, &[0.0; 6]);
        let kernel = |m: String| ImportError::Kernel(m);
        let last = lines.len() - 1;
        let (on_axis, s6) = flange_on_axis6(&lines[last], &flange).map_err(kernel)?;
        let (row_signs, signs) = axis_signs(&lines, wrist, s6);
        let z: Vec<Unit<Vector3<f64>>> = (0..lines.len())
            .map(|i| Unit::new_unchecked(lines[i].direction.into_inner() * row_signs[i]))
            .collect();
        let mut frames = Vec::with_capacity(7);
        let mut arrival = lines[0].point;
        for i in 0..last {
            let f = frame_on(
                &lines[i],
                z[i],
                &lines[i + 1],
                &z[i + 1],
                arrival,
                i == 0 || i == 2,
            )
            .map_err(|e| kernel(format!("axes {} and {}: {e}", i + 1, i + 2)))?;
            arrival = f.next_foot;
            frames.push(f);
        }
        if wrist == Wrist::Spherical {
            // Row 6 is fixed: frame 6 on axis 6 where the normal from axis 5 meets it.
            let x = frames[4].x;
            frames.push(Frame {
                origin: arrival,
                x,
                z: z[5],
                next_foot: arrival,
            });
        }
        let base = base_frame(&lines[0], &frames[0]);
        let mut rows = [DhRow {
            alpha: 0.0,
            a_mm: 0.0,
            d_mm: 0.0,
            offset: 0.0,
        }; 6];
        let mut previous = base;
        for (row, f) in rows.iter_mut().zip(&frames) {
            *row = row_between(&previous, f);
            previous = *f;
        }
        Ok(DhArm {
            rows,
            flange: frame_pose(&frames[5]).inverse() * on_axis,
            flange_link: on_axis.inverse() * flange,
            signs,
            base_in_link: frame_pose(&base),
            sixth: match wrist {
                Wrist::Spherical => SixthRow::Axis6,
                Wrist::Coupled { .. } => SixthRow::CoupledRow5b,
            },
        })
    }
}

/// The frame as a pose in the base link's frame.
fn frame_pose(f: &Frame) -> Pose {
    let y = f.z.cross(&f.x);
    let m = Matrix3::from_columns(&[f.x.into_inner(), y, f.z.into_inner()]);
    Pose::from_parts(
        Translation3::from(f.origin.coords),
        Rotation3::from_matrix_unchecked(m),
    )
}

/// Largest tilt of the flange link's z axis from axis 6 accepted, degrees: more is not a
/// flange but another link.
pub const MAX_FLANGE_TILT_DEG: f64 = 5.0;

/// The flange frame on axis 6 nearest the URDF's flange link (z along the axis, the side
/// the link's z points to; origin the link origin's foot on the axis; x the link's x, squared),
/// and the sign of the axis.
fn flange_on_axis6(axis6: &AxisLine, flange: &Pose) -> Result<(Pose, f64), String> {
    let dir = axis6.direction.into_inner();
    let flange_z = flange.rotation * Vector3::z();
    let tilt = dir.cross(&flange_z).norm().asin().to_degrees();
    if tilt > MAX_FLANGE_TILT_DEG {
        return Err(format!(
            "the flange link's z axis is {tilt:.2} degrees from axis 6: name the link on the \
             last axis with --flange-link"
        ));
    }
    let sign = dir.dot(&flange_z).signum();
    let z = Unit::new_normalize(dir * sign);
    let x_link = flange.rotation * Vector3::x();
    let x = Unit::try_new(x_link - z.into_inner() * z.dot(&x_link), 1e-9)
        .ok_or("the flange link's x axis lies along axis 6")?;
    let off = flange.translation.vector - axis6.point.coords;
    let origin = axis6.point + dir * dir.dot(&off);
    Ok((
        frame_pose(&Frame {
            origin,
            x,
            z,
            next_foot: origin,
        }),
        sign,
    ))
}

/// The DH lengths of a chain of axis lines that no kernel needs to fit (a CAD export's
/// partial chain, for comparison): for each pair of consecutive axes, their twist (radians,
/// unsigned), the length of their common normal (mm), and the distance along the second axis
/// from this normal's foot to the next normal's (mm; the last is 0). Parallel axes take the
/// normal through the previous foot.
pub fn line_lengths(lines: &[AxisLine]) -> Vec<(f64, f64, f64)> {
    let mut out: Vec<(f64, f64, f64)> = Vec::new();
    let mut arrival = lines.first().map_or(Point3::origin(), |l| l.point);
    let mut feet = Vec::new();
    for pair in lines.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let (on_a, on_b) = normal_feet(a, b).unwrap_or_else(|| {
            let d = b.direction.into_inner();
            (arrival, b.point + d * d.dot(&(arrival - b.point)))
        });
        let twist = a.direction.dot(&b.direction).clamp(-1.0, 1.0).acos();
        out.push((twist, (on_b - on_a).norm(), 0.0));
        feet.push((on_a, on_b));
        arrival = on_b;
    }
    for i in 1..feet.len() {
        let dir = lines[i].direction.into_inner();
        out[i - 1].2 = (feet[i].0 - feet[i - 1].1).dot(&dir).abs();
    }
    out
}
