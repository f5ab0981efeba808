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
//!
//! With a run-up, each stroke is extended by that length before its first pose and after its
//! last (straight on, the pose's orientation kept, the gun off), so that the gun can reach its
//! speed before it paints; an extension the arm cannot reach is cut where IK loses it.
//!
//! The figures describe one basis, the painted length at speed: the painted length less its
//! ramps (from a stroke's first pose until the speed first reaches what the limits allow, and
//! after it last does). The ramps are reported apart, with their length and time. A path that
//! never reaches speed is all ramp; its figures then describe the whole painted length.

use std::ops::Range;

use basepos_kinematics::{AxisLimits, Data, Joints, Pose, Robot};
use nalgebra::UnitQuaternion;

use crate::track::Track;

/// What the gun does along a track from one base.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    /// The programmed speed, mm/s.
    pub programmed_mm_s: f64,
    /// Painted length at speed over its time, mm/s.
    pub mean_mm_s: f64,
    /// Time-weighted standard deviation of the speed at speed, mm/s.
    pub std_mm_s: f64,
    /// Smallest speed at speed, mm/s.
    pub min_mm_s: f64,
    /// Share of the painted length at speed below 95 % of the programmed speed.
    pub slow_share: f64,
    /// Painted length in the strokes' start and stop ramps, mm.
    pub ramp_mm: f64,
    /// Time in those ramps, s.
    pub ramp_s: f64,
    /// Painting time (the painted length, ramps included), s.
    pub time_s: f64,
    /// Time of the run-ups before and after the strokes, s.
    pub run_up_s: f64,
    /// Time of the transitions between strokes, s.
    pub transition_s: f64,
    /// The axis (1-based) that slows the gun most (by time below 95 % of the programmed
    /// speed, at speed); `None` when the programmed speed is kept.
    pub limiting_axis: Option<usize>,
    /// Time at each path pose from the first stroke's start, s (run-ups and transitions
    /// included).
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

/// The samples of one stroke: arc length (from the stroke's first pose, negative in the
/// run-up before it) and joints, the sample of each path pose, and the painted samples'
/// range.
#[derive(Debug, Clone, PartialEq)]
pub struct StrokeSamples {
    /// The samples in order.
    pub samples: Vec<Sample>,
    /// Index of each path pose's sample.
    pub at_pose: Vec<usize>,
}

/// The sampled path that the parameterisation of one stroke runs on (without run-up), and the
/// index of each path pose's sample: for cross-checks with other TOPP implementations
/// (`tools/`).
pub fn stroke_samples(
    model: &Robot,
    track: &Track,
    stroke: &Range<usize>,
) -> (Vec<Sample>, Vec<usize>) {
    let s = sample_stroke(model, track, stroke, 0.0, &mut Data::default());
    (s.samples, s.at_pose)
}

/// Sample count of a straight move of `length_mm`.
fn sample_count(length_mm: f64) -> usize {
    ((length_mm / SAMPLE_MM).ceil() as usize).clamp(2, 16)
}

/// The run-up of `run_up_mm` straight on from the TCP pose of `q` along `direction`, tracked
/// by IK from `q`: samples at distances `1/m .. 1` of it, cut where IK loses the line.
fn run_up(
    model: &Robot,
    q: &Joints,
    direction: &nalgebra::Vector3<f64>,
    run_up_mm: f64,
    data: &mut Data,
) -> Vec<(f64, Joints)> {
    let tool_inv = model.tool().inverse();
    let start = model.tcp(q);
    let m = sample_count(run_up_mm);
    let mut out = Vec::with_capacity(m);
    let mut prev = *q;
    for k in 1..=m {
        let d = run_up_mm * k as f64 / m as f64;
        let tcp = Pose::from_parts(
            (start.translation.vector + direction * d).into(),
            start.rotation,
        );
        match model.ik_track(&(tcp * tool_inv), &prev, data) {
            Some(next) if model.admissible(&next) && (next - prev).amax() < 0.5 => {
                out.push((d, next));
                prev = next;
            }
            _ => break,
        }
    }
    out
}

/// The samples of one stroke of `track` (poses `stroke`): the TCP between two poses moves on
/// the straight line and slerp between their FK poses (the base only translates, so the
/// joints alone decide the motion), tracked by IK; with `run_up_mm`, the run-ups before and
/// after it.
fn sample_stroke(
    model: &Robot,
    track: &Track,
    stroke: &Range<usize>,
    run_up_mm: f64,
    data: &mut Data,
) -> StrokeSamples {
    let tool_inv = model.tool().inverse();
    let (first, last) = (track.joints[stroke.start], track.joints[stroke.end - 1]);
    let tcp = |q: &Joints| model.tcp(q).translation.vector;
    let direction = |a: &Joints, b: &Joints| (tcp(b) - tcp(a)).try_normalize(1e-9);
    let mut samples = Vec::new();
    let runs_up = run_up_mm > 0.0 && stroke.len() > 1;
    if runs_up && let Some(d) = direction(&track.joints[stroke.start + 1], &first) {
        for (s, q) in run_up(model, &first, &d, run_up_mm, data).into_iter().rev() {
            samples.push(Sample { s_mm: -s, q });
        }
    }
    samples.push(Sample {
        s_mm: 0.0,
        q: first,
    });
    // Index of each pose's sample.
    let mut at_pose = vec![samples.len() - 1];
    for i in stroke.start..stroke.end - 1 {
        let (qa, qb) = (track.joints[i], track.joints[i + 1]);
        let (a, b) = (model.tcp(&qa), model.tcp(&qb));
        let length = (b.translation.vector - a.translation.vector).norm();
        let m = sample_count(length);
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
    if runs_up && let Some(d) = direction(&track.joints[stroke.end - 2], &last) {
        let end = samples.last().expect("a sample").s_mm;
        for (s, q) in run_up(model, &last, &d, run_up_mm, data) {
            samples.push(Sample { s_mm: end + s, q });
        }
    }
    StrokeSamples { samples, at_pose }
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

/// The speed and acceleration bounds at every sample of a stroke.
fn stroke_bounds(st: &StrokeSamples, axes: &AxisLimits, v2: f64) -> Vec<Bounds> {
    let (samples, n) = (&st.samples, st.samples.len());
    // Derivatives by arc length (central differences on the uneven grid).
    let ds = |a: usize, b: usize| (samples[b].s_mm - samples[a].s_mm).max(1e-9);
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let d1 = (samples[b].q - samples[a].q) / ds(a, b);
            // At a path pose the straight steps meet at a corner, which the program rounds
            // with a zone (z1): no second derivative is taken across it.
            let d2 = if i == 0 || i == n - 1 || st.at_pose.binary_search(&i).is_ok() {
                Joints::zeros()
            } else {
                let (h1, h2) = (ds(i - 1, i), ds(i, i + 1));
                ((samples[i + 1].q - samples[i].q) / h2 - (samples[i].q - samples[i - 1].q) / h1)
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
        .collect()
}

/// x = (ds/dt)^2 at each sample: a forward pass from rest at the largest acceleration, a
/// backward pass from rest at the largest deceleration.
fn phase_plane(samples: &[Sample], bounds: &[Bounds], axes: &AxisLimits) -> Vec<f64> {
    let n = samples.len();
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
    x
}

/// A sum that is +0 when empty (an empty `f64` sum is -0, which prints as "-0").
fn total(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0, |a, b| a + b)
}

/// One sampled interval of the painted length.
#[derive(Debug, Clone, Copy)]
struct Interval {
    length_mm: f64,
    dt_s: f64,
    /// Within the speed ramps of its stroke.
    ramp: bool,
    /// The joint that bounds it most (by speed or acceleration).
    limiting: usize,
}

/// The sums over a whole track's strokes.
#[derive(Default)]
struct Totals {
    intervals: Vec<Interval>,
    trace: Vec<[f64; 2]>,
    painted_mm: f64,
    run_up_s: f64,
}

impl Totals {
    /// Adds one parameterised stroke (its samples, bounds and x); returns the time of each
    /// sample from `clock`.
    fn add_stroke(
        &mut self,
        st: &StrokeSamples,
        bounds: &[Bounds],
        x: &[f64],
        axes: &AxisLimits,
        clock: f64,
    ) -> Vec<f64> {
        let n = st.samples.len();
        let (p0, p1) = (st.at_pose[0], *st.at_pose.last().expect("a pose"));
        let at_limit = |i: usize| x[i] >= bounds[i].x_max * (1.0 - 1e-9) && x[i] > 0.0;
        let first = (0..n).find(|&i| at_limit(i));
        let last = (0..n).rev().find(|&i| at_limit(i));
        let mut t_at = vec![clock; n];
        for i in 0..n - 1 {
            let h = st.samples[i + 1].s_mm - st.samples[i].s_mm;
            let (va, vb) = (x[i].max(0.0).sqrt(), x[i + 1].max(0.0).sqrt());
            let dt = if va + vb > 0.0 {
                2.0 * h / (va + vb)
            } else {
                0.0
            };
            t_at[i + 1] = t_at[i] + dt;
            if i < p0 || i >= p1 {
                self.run_up_s += dt;
                continue;
            }
            if dt > 0.0 {
                self.painted_mm += h;
                self.trace.push([self.painted_mm, h / dt]);
                let at_speed = first.zip(last).is_some_and(|(f, l)| i >= f && i < l);
                self.intervals.push(Interval {
                    length_mm: h,
                    dt_s: dt,
                    ramp: !at_speed,
                    limiting: limiting_joint(&bounds[i + 1], axes),
                });
            }
        }
        t_at
    }

    /// The profile's figures over the painted length at speed (all of it when nothing is at
    /// speed), and the ramps.
    fn profile(
        self,
        programmed_mm_s: f64,
        transition_s: f64,
        pose_times_s: Vec<f64>,
    ) -> SpeedProfile {
        let ramps = self.intervals.iter().filter(|i| i.ramp);
        let (ramp_mm, ramp_s) = ramps.fold((0.0, 0.0), |(l, t), i| (l + i.length_mm, t + i.dt_s));
        let at_speed: Vec<&Interval> = self.intervals.iter().filter(|i| !i.ramp).collect();
        let basis: Vec<&Interval> = if at_speed.is_empty() {
            self.intervals.iter().collect()
        } else {
            at_speed
        };
        let length = total(basis.iter().map(|i| i.length_mm));
        let time = total(basis.iter().map(|i| i.dt_s));
        let speed = |i: &Interval| i.length_mm / i.dt_s;
        let mean = if time > 0.0 { length / time } else { 0.0 };
        let var =
            total(basis.iter().map(|i| (speed(i) - mean).powi(2) * i.dt_s)) / time.max(1e-300);
        let slow = |i: &&&Interval| speed(i) < 0.95 * programmed_mm_s;
        let slow_length = total(basis.iter().filter(slow).map(|i| i.length_mm));
        let mut slow_time = [0.0f64; 6];
        for i in basis.iter().filter(slow) {
            slow_time[i.limiting] += i.dt_s;
        }
        let (axis, slowest) = slow_time
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("six axes");
        let min = basis.iter().map(|i| speed(i)).fold(f64::INFINITY, f64::min);
        SpeedProfile {
            programmed_mm_s,
            mean_mm_s: mean,
            std_mm_s: var.sqrt(),
            min_mm_s: if min.is_finite() { min } else { mean },
            slow_share: if length > 0.0 {
                slow_length / length
            } else {
                0.0
            },
            ramp_mm,
            ramp_s,
            time_s: total(self.intervals.iter().map(|i| i.dt_s)),
            run_up_s: self.run_up_s,
            transition_s,
            limiting_axis: (*slowest > 0.0).then_some(axis + 1),
            pose_times_s,
            trace: self.trace,
        }
    }
}

/// The gun's speed along `track` (of a segment with `strokes`) at programmed speed
/// `programmed_mm_s`, with a run-up of `run_up_mm` before and after each stroke; `None` when
/// the robot file gives no axis limits, or when no stroke has two poses to move between.
pub fn simulate(
    model: &Robot,
    strokes: &[Range<usize>],
    track: &Track,
    programmed_mm_s: f64,
    run_up_mm: f64,
) -> Option<SpeedProfile> {
    let axes = model.axes()?;
    if strokes.iter().all(|s| s.len() < 2) {
        return None;
    }
    let v2 = programmed_mm_s * programmed_mm_s;
    let mut data = Data::default();
    let mut totals = Totals::default();
    let mut pose_times = vec![0.0; track.joints.len()];
    let (mut clock, mut transition) = (0.0, 0.0);
    for (k, stroke) in strokes.iter().enumerate() {
        if k > 0 {
            let (a, b) = (&track.joints[stroke.start - 1], &track.joints[stroke.start]);
            let t = joint_move_s(axes, a, b);
            transition += t;
            clock += t;
        }
        pose_times[stroke.start] = clock;
        if stroke.len() < 2 {
            continue;
        }
        let st = sample_stroke(model, track, stroke, run_up_mm, &mut data);
        let bounds = stroke_bounds(&st, axes, v2);
        let x = phase_plane(&st.samples, &bounds, axes);
        let t_at = totals.add_stroke(&st, &bounds, &x, axes, clock);
        clock = *t_at.last().expect("samples");
        for (p, &si) in st.at_pose.iter().enumerate() {
            pose_times[stroke.start + p] = t_at[si];
        }
    }
    Some(totals.profile(programmed_mm_s, transition, pose_times))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The gun on a horizontal circle around axis 1, turning with the radius: only axis 1
    /// moves, so away from the ends the speed is min(programmed, r * omega1).
    fn circle(model: &Robot, poses: usize, degrees: f64) -> (Track, f64) {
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
                xi: crate::criteria::Xi::from_values(vec![0.0; crate::CRITERIA.len()]),
            },
            r,
        )
    }

    #[test]
    fn axis_1_alone_sets_the_speed_on_a_circle() {
        let model = Robot::irb5500();
        let axes = model.axes().unwrap().clone();
        let (track, r) = circle(&model, 61, 120.0);
        let whole = 0..61;
        let strokes = std::slice::from_ref(&whole);
        let omega = axes.speed_rad_s[0];
        for programmed in [200.0, 3000.0, 20_000.0] {
            let s = simulate(&model, strokes, &track, programmed, 0.0).unwrap();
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
        let model = Robot::irb5500();
        let (track, _) = circle(&model, 31, 60.0);
        let s = simulate(&model, std::slice::from_ref(&(0..31)), &track, 50.0, 0.0).unwrap();
        assert!((s.min_mm_s - 50.0).abs() < 1e-6, "{}", s.min_mm_s);
        assert_eq!(s.limiting_axis, None);
        assert!(s.mean_mm_s <= 50.0 + 1e-9);
        assert!(s.pose_times_s.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn ramps_are_apart_and_a_run_up_takes_them_off_the_painted_length() {
        let model = Robot::irb5500();
        let (track, _) = circle(&model, 31, 60.0);
        let one = std::slice::from_ref(&(0..31));
        let plain = simulate(&model, one, &track, 500.0, 0.0).unwrap();
        // From rest: some painted length is ramp, and the four figures leave it out.
        assert!(plain.ramp_mm > 1.0 && plain.ramp_s > 0.0, "{plain:?}");
        assert!(plain.min_mm_s >= 0.95 * 500.0 - 1e-6 || plain.slow_share > 0.0);
        assert_eq!(plain.run_up_s, 0.0);
        let run = simulate(&model, one, &track, 500.0, 300.0).unwrap();
        // The run-up reaches the speed before the first pose: no ramp on the painted length.
        assert!(run.ramp_mm < 1e-9, "{}", run.ramp_mm);
        assert!(run.run_up_s > 0.0);
        assert!((run.min_mm_s - 500.0).abs() < 1e-6, "{}", run.min_mm_s);
        assert_eq!(run.slow_share, 0.0);
        assert!(run.time_s < plain.time_s);
    }

    #[test]
    fn joint_moves_take_the_slowest_axis_time() {
        let model = Robot::irb5500();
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
