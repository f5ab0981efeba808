//! Gun speed along the path (the paper's Fig. 5): how fast the controller can move the gun
//! from a base, given the axes' speed and acceleration limits (docs/method.md section 12).
//!
//! The gun moves between consecutive poses of a stroke in a straight line (position linear,
//! orientation slerp) at the programmed speed; the controller slows it wherever an axis would
//! pass its speed or acceleration limit. Each step is sampled (every 25 mm, 2 to 16 samples),
//! the joints tracked by IK at the samples, and the time-optimal parameterisation by arc length
//! found in the phase plane (x = ds/dt squared) by a forward pass at the largest acceleration
//! and a backward pass at the largest deceleration, as TOPP-RA's reachability passes do. Each
//! stroke starts from rest and stops at its end; between strokes the arm makes a joint move
//! whose time (each axis at its limits, the slowest axis decides) is reported apart. The
//! corners at the path poses are taken as rounded by a small zone (no second derivative across
//! them), as painting programs run them.

use std::ops::Range;

use basepos_kinematics::{AxisLimits, Data, Joints, Model, Pose};
use nalgebra::UnitQuaternion;

use crate::track::Track;

/// What the gun does along a track from one base.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    /// The programmed speed, mm/s.
    pub programmed_mm_s: f64,
    /// Painted length over painting time, mm/s.
    pub mean_mm_s: f64,
    /// Time-weighted standard deviation of the speed, mm/s.
    pub std_mm_s: f64,
    /// Smallest speed away from the strokes' start and stop ramps (from rest until the speed
    /// first reaches what the limits allow there, and after it last does), mm/s.
    pub min_mm_s: f64,
    /// Share of the painted length below 95 % of the programmed speed (ramps included).
    pub slow_share: f64,
    /// Painting time (strokes only, ramps included), s.
    pub time_s: f64,
    /// Time of the transitions between strokes, s.
    pub transition_s: f64,
    /// The axis (1-based) that slows the gun most (by time below 95 % of the programmed
    /// speed, ramps excluded); `None` when the programmed speed is kept.
    pub limiting_axis: Option<usize>,
    /// Time at each path pose from the first, s (transitions included).
    pub pose_times_s: Vec<f64>,
    /// The speed along the painted length: `[length painted so far, speed]` per sampled
    /// interval (mm, mm/s), strokes one after another.
    pub trace: Vec<[f64; 2]>,
}

/// Largest distance between samples along a step, mm.
const SAMPLE_MM: f64 = 25.0;

/// One sample along a stroke: arc length from the stroke's start (mm) and joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Arc length of the TCP from the stroke's start, mm.
    pub s_mm: f64,
    /// Joints there, radians.
    pub q: Joints,
}

/// The sampled path that the parameterisation of one stroke runs on, and the index of each
/// path pose's sample: for cross-checks with other TOPP implementations (`tools/`).
pub fn stroke_samples(
    model: &Model,
    track: &Track,
    stroke: &Range<usize>,
) -> (Vec<Sample>, Vec<usize>) {
    sample_stroke(model, track, stroke, &mut Data::default())
}

/// The samples of one stroke of `track` (poses `stroke`): the TCP between two poses moves on
/// the straight line and slerp between their FK poses (the base only translates, so the
/// joints alone decide the motion), tracked by IK.
fn sample_stroke(
    model: &Model,
    track: &Track,
    stroke: &Range<usize>,
    data: &mut Data,
) -> (Vec<Sample>, Vec<usize>) {
    let tool_inv = model.tool().inverse();
    let mut samples = vec![Sample {
        s_mm: 0.0,
        q: track.joints[stroke.start],
    }];
    // Index of each pose's sample.
    let mut at_pose = vec![0];
    for i in stroke.start..stroke.end - 1 {
        let (qa, qb) = (track.joints[i], track.joints[i + 1]);
        let (a, b) = (model.tcp(&qa), model.tcp(&qb));
        let length = (b.translation.vector - a.translation.vector).norm();
        let m = ((length / SAMPLE_MM).ceil() as usize).clamp(2, 16);
        let (ra, rb) = (
            UnitQuaternion::from_rotation_matrix(&a.rotation),
            UnitQuaternion::from_rotation_matrix(&b.rotation),
        );
        let start = samples.last().expect("a sample").s_mm;
        let mut prev = qa;
        for k in 1..=m {
            let f = k as f64 / m as f64;
            let q = if k == m {
                qb
            } else {
                let p = a.translation.vector.lerp(&b.translation.vector, f);
                let r = ra.slerp(&rb, f);
                let tcp = Pose::from_parts(p.into(), r.to_rotation_matrix());
                let guess = qa + (qb - qa) * f;
                model
                    .ik_track(&(tcp * tool_inv), &prev, data)
                    .filter(|q| (q - guess).amax() < 0.5)
                    .unwrap_or(guess)
            };
            samples.push(Sample {
                s_mm: start + length * f,
                q,
            });
            prev = q;
        }
        at_pose.push(samples.len() - 1);
    }
    (samples, at_pose)
}

/// The speed and acceleration bounds at one sample.
struct Bounds {
    /// dq/ds per joint.
    d1: Joints,
    /// d2q/ds2 per joint.
    d2: Joints,
    /// Largest x = (ds/dt)^2 allowed by the speeds and the programmed speed.
    x_max: f64,
}

/// The interval of path accelerations u = d2s/dt2 that keeps every joint within its
/// acceleration at x = (ds/dt)^2: `a_j u + b_j x` in [-A_j, A_j].
fn accel_interval(b: &Bounds, axes: &AxisLimits, x: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for j in 0..6 {
        let (a, c, lim) = (b.d1[j], b.d2[j] * x, axes.accel_rad_s2[j]);
        if a.abs() < 1e-12 {
            continue;
        }
        let (u1, u2) = ((-lim - c) / a, (lim - c) / a);
        lo = lo.max(u1.min(u2));
        hi = hi.min(u1.max(u2));
    }
    (lo, hi)
}

/// The joint that bounds the speed at a sample most tightly (by its speed or acceleration).
fn limiting_joint(b: &Bounds, axes: &AxisLimits) -> usize {
    let rate = |j: usize| {
        let v = if b.d1[j].abs() > 1e-12 {
            axes.speed_rad_s[j] / b.d1[j].abs()
        } else {
            f64::INFINITY
        };
        let a = if b.d2[j].abs() > 1e-12 {
            (axes.accel_rad_s2[j] / b.d2[j].abs()).sqrt()
        } else {
            f64::INFINITY
        };
        v.min(a)
    };
    (0..6)
        .min_by(|&i, &j| rate(i).total_cmp(&rate(j)))
        .expect("six joints")
}

/// Time of a joint move from `a` to `b` with each axis at its speed and acceleration limits
/// (the slowest axis decides), s.
pub fn joint_move_s(axes: &AxisLimits, a: &Joints, b: &Joints) -> f64 {
    (0..6)
        .map(|j| {
            let (d, v, acc) = (
                (b[j] - a[j]).abs(),
                axes.speed_rad_s[j],
                axes.accel_rad_s2[j],
            );
            if d <= v * v / acc {
                2.0 * (d / acc).sqrt()
            } else {
                d / v + v / acc
            }
        })
        .fold(0.0, f64::max)
}

/// The gun's speed along `track` (of a segment with `strokes`) at programmed speed
/// `programmed_mm_s`; `None` when the robot file gives no axis limits.
pub fn simulate(
    model: &Model,
    strokes: &[Range<usize>],
    track: &Track,
    programmed_mm_s: f64,
) -> Option<SpeedProfile> {
    let axes = model.axes()?;
    let v2 = programmed_mm_s * programmed_mm_s;
    let mut data = Data::default();
    let (mut length, mut time, mut slow_length) = (0.0, 0.0, 0.0);
    // Interval speeds and durations (for the mean and deviation), and the interior minimum.
    let mut intervals: Vec<(f64, f64)> = Vec::new();
    let mut min_speed = f64::INFINITY;
    let mut slow_time = [0.0f64; 6];
    let mut pose_times = vec![0.0; track.joints.len()];
    let mut clock = 0.0;
    let mut transition = 0.0;
    let mut trace = Vec::new();
    for (k, stroke) in strokes.iter().enumerate() {
        if k > 0 {
            let t = joint_move_s(
                axes,
                &track.joints[stroke.start - 1],
                &track.joints[stroke.start],
            );
            transition += t;
            clock += t;
        }
        pose_times[stroke.start] = clock;
        if stroke.len() < 2 {
            continue;
        }
        let (samples, at_pose) = sample_stroke(model, track, stroke, &mut data);
        let n = samples.len();
        // Derivatives by arc length (central differences on the uneven grid).
        let ds = |a: usize, b: usize| (samples[b].s_mm - samples[a].s_mm).max(1e-9);
        let bounds: Vec<Bounds> = (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                let d1 = (samples[b].q - samples[a].q) / ds(a, b);
                // At a path pose the straight steps meet at a corner, which the program rounds
                // with a zone (z1): no second derivative is taken across it.
                let d2 = if i == 0 || i == n - 1 || at_pose.binary_search(&i).is_ok() {
                    Joints::zeros()
                } else {
                    let (h1, h2) = (ds(i - 1, i), ds(i, i + 1));
                    ((samples[i + 1].q - samples[i].q) / h2
                        - (samples[i].q - samples[i - 1].q) / h1)
                        * (2.0 / (h1 + h2))
                };
                let mut x_max = v2;
                for j in 0..6 {
                    if d1[j].abs() > 1e-12 {
                        x_max = x_max.min((axes.speed_rad_s[j] / d1[j].abs()).powi(2));
                    }
                }
                let mut b = Bounds { d1, d2, x_max };
                // Lower x until some acceleration is admissible there (the set is an interval
                // [0, x*] since each bound is linear in x).
                let (lo, hi) = accel_interval(&b, axes, b.x_max);
                if lo > hi {
                    let (mut ok, mut bad) = (0.0, b.x_max);
                    for _ in 0..60 {
                        let mid = 0.5 * (ok + bad);
                        let (l, h) = accel_interval(&b, axes, mid);
                        if l <= h { ok = mid } else { bad = mid }
                    }
                    b.x_max = ok;
                }
                b
            })
            .collect();
        // Forward pass from rest at the largest acceleration, backward from rest at the largest
        // deceleration.
        let mut x = vec![0.0; n];
        for i in 0..n - 1 {
            let (_, hi) = accel_interval(&bounds[i], axes, x[i]);
            let h = samples[i + 1].s_mm - samples[i].s_mm;
            x[i + 1] = (x[i] + 2.0 * h * hi.max(0.0)).min(bounds[i + 1].x_max);
        }
        x[n - 1] = 0.0;
        for i in (0..n - 1).rev() {
            let (lo, _) = accel_interval(&bounds[i + 1], axes, x[i + 1]);
            let h = samples[i + 1].s_mm - samples[i].s_mm;
            x[i] = x[i].min(x[i + 1] - 2.0 * h * lo.min(0.0));
        }
        // The ramps: from rest until the speed first reaches its limit curve, and after it last
        // does, to the stop.
        let at_limit = |i: usize| x[i] >= bounds[i].x_max * (1.0 - 1e-9) && x[i] > 0.0;
        let first = (0..n).find(|&i| at_limit(i));
        let last = (0..n).rev().find(|&i| at_limit(i));
        let mut t_at = vec![clock; n];
        for i in 0..n - 1 {
            let h = samples[i + 1].s_mm - samples[i].s_mm;
            let (va, vb) = (x[i].max(0.0).sqrt(), x[i + 1].max(0.0).sqrt());
            let dt = if va + vb > 0.0 {
                2.0 * h / (va + vb)
            } else {
                0.0
            };
            t_at[i + 1] = t_at[i] + dt;
            if dt > 0.0 {
                let v = h / dt;
                intervals.push((v, dt));
                length += h;
                trace.push([length, v]);
                time += dt;
                if v < 0.95 * programmed_mm_s {
                    slow_length += h;
                }
                let interior = first.zip(last).is_some_and(|(f, l)| i >= f && i < l);
                if interior {
                    min_speed = min_speed.min(v);
                    if v < 0.95 * programmed_mm_s {
                        slow_time[limiting_joint(&bounds[i + 1], axes)] += dt;
                    }
                }
            }
        }
        clock = t_at[n - 1];
        for (p, &si) in at_pose.iter().enumerate() {
            pose_times[stroke.start + p] = t_at[si];
        }
    }
    let mean = if time > 0.0 { length / time } else { 0.0 };
    let var = intervals
        .iter()
        .map(|(v, dt)| (v - mean).powi(2) * dt)
        .sum::<f64>()
        / time.max(1e-300);
    let (axis, slow) = slow_time
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .expect("six axes");
    Some(SpeedProfile {
        programmed_mm_s,
        mean_mm_s: mean,
        std_mm_s: var.sqrt(),
        min_mm_s: if min_speed.is_finite() {
            min_speed
        } else {
            mean
        },
        slow_share: if length > 0.0 {
            slow_length / length
        } else {
            0.0
        },
        time_s: time,
        transition_s: transition,
        limiting_axis: (*slow > 0.0).then_some(axis + 1),
        pose_times_s: pose_times,
        trace,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The gun on a horizontal circle around axis 1, turning with the radius: only axis 1
    /// moves, so away from the ends the speed is min(programmed, r * omega1).
    fn circle(model: &Model, poses: usize, degrees: f64) -> (Track, f64) {
        // The wrist close to axis 1 (r about 0.6 m), where axis 1's speed binds before the small
        // accelerations of axes 2 and 3 that the straight steps between circle points need.
        let q0 = Joints::new(0.0, -0.45, 0.9, 0.4, 1.9, -0.3);
        let joints: Vec<Joints> = (0..poses)
            .map(|i| {
                let mut q = q0;
                q[0] = (-0.5 * degrees + degrees * i as f64 / (poses - 1) as f64).to_radians();
                q
            })
            .collect();
        let p = model.tcp(&q0).translation.vector;
        let r = (p.x * p.x + p.y * p.y).sqrt();
        (
            Track {
                joints,
                xi: crate::criteria::Xi::from_values(vec![0.0; 3]),
            },
            r,
        )
    }

    #[test]
    fn axis_1_alone_sets_the_speed_on_a_circle() {
        let model = Model::irb5500();
        let axes = model.axes().unwrap().clone();
        let (track, r) = circle(&model, 61, 120.0);
        let whole = 0..61;
        let strokes = std::slice::from_ref(&whole);
        let omega = axes.speed_rad_s[0];
        for programmed in [200.0, 3000.0, 20_000.0] {
            let s = simulate(&model, strokes, &track, programmed).unwrap();
            let expected = programmed.min(r * omega);
            // Away from the ends (where it accelerates and stops), the speed is the expected one.
            assert!(
                (s.min_mm_s - expected).abs() <= 0.005 * expected,
                "{programmed}: {} vs {expected}",
                s.min_mm_s
            );
            if programmed > r * omega {
                assert_eq!(s.limiting_axis, Some(1));
            }
        }
    }

    #[test]
    fn a_slow_programmed_speed_is_never_reduced() {
        let model = Model::irb5500();
        let (track, _) = circle(&model, 31, 60.0);
        let s = simulate(&model, std::slice::from_ref(&(0..31)), &track, 50.0).unwrap();
        assert!((s.min_mm_s - 50.0).abs() < 1e-6, "{}", s.min_mm_s);
        assert_eq!(s.limiting_axis, None);
        assert!(s.mean_mm_s <= 50.0 + 1e-9);
        assert!(s.pose_times_s.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn joint_moves_take_the_slowest_axis_time() {
        let model = Model::irb5500();
        let axes = model.axes().unwrap();
        let a = Joints::zeros();
        let mut b = a;
        b[3] = 3.0; // far: speed limited
        let t = joint_move_s(axes, &a, &b);
        let (v, acc) = (axes.speed_rad_s[3], axes.accel_rad_s2[3]);
        assert!((t - (3.0 / v + v / acc)).abs() < 1e-12);
        b[3] = 0.01; // near: acceleration limited
        assert!((joint_move_s(axes, &a, &b) - 2.0 * (0.01 / acc).sqrt()).abs() < 1e-12);
    }
}
