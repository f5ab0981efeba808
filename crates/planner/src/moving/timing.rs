//! The timing of a moving pass at the gun's programmed speed (docs/moving.md): the gun moves
//! between consecutive poses at the programmed speed relative to the part, slowed wherever an
//! axis, the rail as a seventh, would pass its speed or acceleration. At pose resolution: along
//! step `j` (TCP length `h_j` on the part) each axis moves `dq_j`, linear in the arc length, so
//! the path speed `v` keeps `v |dq_j| / h_j <= qdot_max` and the path acceleration `a` keeps
//! `a |dq_j| / h_j <= qddot_max`; a forward pass at the largest acceleration and a backward
//! pass at the largest deceleration over `x = v^2` at the poses, as [`crate::speed`] does within
//! its samples, give `dt_j = 2 h_j / (v_{j-1} + v_j)`. The corners at poses are taken as
//! rounded by a zone, as for the joints; the rail's change of speed across a pose,
//! `(vr_{j+1} - vr_j) / ((dt_j + dt_{j+1}) / 2)`, is then held within its acceleration by
//! slowing the gun around that pose. Each stroke starts and ends at rest; between strokes the
//! arm and the rail each move at their limits, the slower deciding.

use std::ops::Range;

use basepos_kinematics::{AxisLimits, Joints};

use super::rail::RailMotion;
use crate::speed::{SpeedProfile, joint_move_s};

/// Sweeps of the rail's acceleration hold before the timing gives up and reports what is left.
const ACCEL_SWEEPS: usize = 200;

/// A step at this share of the largest speed the axes allow along it is at speed.
const AT_SPEED: f64 = 0.999;

/// What the timing is given: per pose the joints, the rail position and the TCP's distance
/// from the previous pose on the part.
pub struct TimingInput<'a> {
    /// Joints per pose, rad.
    pub joints: &'a [Joints],
    /// Rail position per pose, mm (`None` without a rail); with a conveyor along the rail, less
    /// the conveyor's travel `c t` (the rail's motion relative to the part, which the gun's
    /// path sets; the conveyor's share is a constant speed, with no acceleration).
    pub rail_mm: Option<&'a [f64]>,
    /// TCP distance from the previous pose on the part, mm (the first pose's is 0).
    pub step_mm: &'a [f64],
    /// Strokes.
    pub strokes: &'a [Range<usize>],
    /// The axes' limits.
    pub axes: &'a AxisLimits,
    /// The rail's limits, with a rail.
    pub rail: Option<&'a RailMotion>,
    /// The programmed gun speed, mm/s.
    pub programmed_mm_s: f64,
    /// The conveyor's speed along the rail, mm/s (0 without one): the rail moves at it
    /// besides its motion relative to the part, within its speed.
    pub conveyor_along_mm_s: f64,
}

/// The timed pass.
#[derive(Debug, Clone, PartialEq)]
pub struct Timed {
    /// The gun speed figures, as a plan's.
    pub speed: SpeedProfile,
    /// Rail speed at each pose (the mean of its two steps'), mm/s; empty without a rail.
    pub rail_speed_mm_s: Vec<f64>,
    /// The largest rail speed, mm/s (0 without a rail).
    pub rail_peak_speed_mm_s: f64,
    /// The largest rail acceleration (within steps and across poses), mm/s^2.
    pub rail_peak_accel_mm_s2: f64,
    /// Per pose, what bounded the step ending there.
    pub limit: Vec<StepBound>,
}

/// What bounds one step: its largest path speed and the axis that sets it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepBound {
    /// The axis (1-based, 7 the rail) that bounds the step's speed or, where the rail's
    /// acceleration slowed the gun, 7; `None` when the programmed speed does.
    pub axis: Option<usize>,
    /// The largest path speed the axes' speeds allow along the step, mm/s.
    pub speed_mm_s: f64,
}

/// The largest path speed along a step and its largest path acceleration, with the axis
/// (1-based, 7 the rail) that bounds the speed.
fn step_bounds(input: &TimingInput, j: usize, h: f64) -> (f64, f64, Option<usize>) {
    let dq = input.joints[j] - input.joints[j - 1];
    let (mut v, mut a, mut axis) = (input.programmed_mm_s, f64::INFINITY, None);
    let mut bound = |d: f64, vmax: f64, amax: f64, ax: usize| {
        if d.abs() > 1e-12 {
            let vs = vmax * h / d.abs();
            if vs < v {
                (v, axis) = (vs, Some(ax));
            }
            a = a.min(amax * h / d.abs());
        }
    };
    for k in 0..6 {
        bound(
            dq[k],
            input.axes.speed_rad_s[k],
            input.axes.accel_rad_s2[k],
            k + 1,
        );
    }
    if let (Some(r), Some(rail)) = (input.rail_mm, input.rail) {
        // Half the rail's acceleration along the step, half across the poses (corner_x_max);
        // its speed is `rho v + c`: what the conveyor's speed `c` leaves of it, that way.
        let d = r[j] - r[j - 1];
        let spare = rail.speed_mm_s - input.conveyor_along_mm_s * d.signum();
        bound(d, spare.max(1e-6), rail.accel_mm_s2 / 2.0, 7);
    }
    (v, a, axis)
}

/// The largest `x = v^2` at pose `i` inside a stroke at which the rail's change of speed
/// across the pose, from `rho_i v` to `rho_{i+1} v` (`rho` the rail's millimetres per
/// millimetre of the gun's), over the time around it, `(h_i + h_{i+1}) / (2 v)`, keeps half the
/// rail's acceleration: `x <= A (h_i + h_{i+1}) / (4 |rho_{i+1} - rho_i|)`.
fn corner_x_max(input: &TimingInput, i: usize) -> f64 {
    let (Some(r), Some(rail)) = (input.rail_mm, input.rail) else {
        return f64::INFINITY;
    };
    let h = input.step_mm;
    let rho = |j: usize| (r[j] - r[j - 1]) / h[j].max(1e-9);
    let turn = (rho(i + 1) - rho(i)).abs();
    if turn < 1e-12 {
        return f64::INFINITY;
    }
    rail.accel_mm_s2 * (h[i] + h[i + 1]) / (4.0 * turn)
}

/// The step times of one stroke (`dt[j]` for its steps) by the forward and backward passes.
fn stroke_times(
    input: &TimingInput,
    stroke: &Range<usize>,
    dt: &mut [f64],
    limit: &mut [StepBound],
) {
    let h = input.step_mm;
    let steps: Vec<(f64, f64, Option<usize>)> = (stroke.start + 1..stroke.end)
        .map(|j| step_bounds(input, j, h[j].max(1e-9)))
        .collect();
    let n = stroke.len();
    let mut x = vec![0.0f64; n];
    for p in 1..n - 1 {
        let corner = corner_x_max(input, stroke.start + p);
        x[p] = steps[p - 1].0.min(steps[p].0).powi(2).min(corner);
    }
    for p in 1..n {
        let (_, a, _) = steps[p - 1];
        x[p] = x[p].min(x[p - 1] + 2.0 * a * h[stroke.start + p]);
    }
    for p in (0..n - 1).rev() {
        let (_, a, _) = steps[p];
        x[p] = x[p].min(x[p + 1] + 2.0 * a * h[stroke.start + p + 1]);
    }
    for p in 1..n {
        let j = stroke.start + p;
        let v = x[p - 1].sqrt() + x[p].sqrt();
        dt[j] = if v > 0.0 { 2.0 * h[j] / v } else { 0.0 };
        limit[j] = StepBound {
            axis: steps[p - 1].2,
            speed_mm_s: steps[p - 1].0,
        };
    }
}

/// Rest-to-rest time of one axis moving `d` at speed `v` and acceleration `a`.
fn axis_move_s(d: f64, v: f64, a: f64) -> f64 {
    let d = d.abs();
    if d <= v * v / a {
        2.0 * (d / a).sqrt()
    } else {
        d / v + v / a
    }
}

/// The rail's mean speed over step `j` (ending at pose `j`), mm/s.
fn rail_step_speed(r: &[f64], dt: &[f64], j: usize) -> f64 {
    if dt[j] > 0.0 {
        (r[j] - r[j - 1]) / dt[j]
    } else {
        0.0
    }
}

/// The rail's acceleration at pose `i` of `stroke`: the change of its mean speed between the
/// steps ending and starting there over half their time, from rest before the stroke's first
/// step and to rest after its last.
fn rail_accel(r: &[f64], dt: &[f64], stroke: &Range<usize>, i: usize) -> f64 {
    let before = (i > stroke.start).then(|| (rail_step_speed(r, dt, i), dt[i]));
    let after = (i + 1 < stroke.end).then(|| (rail_step_speed(r, dt, i + 1), dt[i + 1]));
    let (v0, t0) = before.unwrap_or((0.0, 0.0));
    let (v1, t1) = after.unwrap_or((0.0, 0.0));
    if t0 + t1 > 0.0 {
        (v1 - v0).abs() / ((t0 + t1) / 2.0)
    } else {
        0.0
    }
}

/// Slows the gun around each pose at which the rail would pass its acceleration, until none
/// does (or [`ACCEL_SWEEPS`] sweeps).
fn hold_rail_accel(
    r: &[f64],
    dt: &mut [f64],
    limit: &mut [StepBound],
    strokes: &[Range<usize>],
    accel: f64,
) {
    for _ in 0..ACCEL_SWEEPS {
        let mut changed = false;
        for stroke in strokes.iter().filter(|s| s.len() > 1) {
            for i in stroke.clone() {
                let a = rail_accel(r, dt, stroke, i);
                if a > accel * (1.0 + 1e-9) {
                    let s = (a / accel).sqrt() * 1.001;
                    if i > stroke.start {
                        dt[i] *= s;
                        limit[i].axis = Some(7);
                    }
                    if i + 1 < stroke.end {
                        dt[i + 1] *= s;
                        limit[i + 1].axis = Some(7);
                    }
                    changed = true;
                }
            }
        }
        if !changed {
            return;
        }
    }
}

/// The pass's timing.
pub fn time_pass(input: &TimingInput) -> Timed {
    let n = input.joints.len();
    let mut dt = vec![0.0; n];
    let mut limit = vec![StepBound::default(); n];
    for (k, stroke) in input.strokes.iter().enumerate() {
        if k > 0 {
            let j = stroke.start;
            let mut t = joint_move_s(input.axes, &input.joints[j - 1], &input.joints[j]);
            if let (Some(r), Some(rail)) = (input.rail_mm, input.rail) {
                // Rest to rest relative to the part, within what the conveyor leaves.
                let spare = (rail.speed_mm_s - input.conveyor_along_mm_s.abs()).max(1e-6);
                t = t.max(axis_move_s(r[j] - r[j - 1], spare, rail.accel_mm_s2));
            }
            dt[j] = t;
        }
        if stroke.len() > 1 {
            stroke_times(input, stroke, &mut dt, &mut limit);
        }
    }
    if let (Some(r), Some(rail)) = (input.rail_mm, input.rail) {
        hold_rail_accel(r, &mut dt, &mut limit, input.strokes, rail.accel_mm_s2);
    }
    let mut t = vec![0.0; n];
    for i in 1..n {
        t[i] = t[i - 1] + dt[i];
    }
    time_given(input, &t, limit)
}

/// The figures of the pass painted at the times `t_s` (each no earlier than [`time_pass`]
/// allows), `limit` the axis that bounded each step.
pub fn time_given(input: &TimingInput, t_s: &[f64], limit: Vec<StepBound>) -> Timed {
    let n = t_s.len();
    let dt: Vec<f64> = (0..n)
        .map(|i| if i == 0 { 0.0 } else { t_s[i] - t_s[i - 1] })
        .collect();
    let transition_s = input
        .strokes
        .iter()
        .skip(1)
        .map(|s| dt[s.start])
        .sum::<f64>()
        + 0.0;
    let speed = profile_of(input, &dt, &limit, t_s.to_vec(), transition_s);
    rail_figures(input, &dt, speed, limit)
}

/// The rail's speed per pose and its peaks, with the gun's figures `speed`.
fn rail_figures(
    input: &TimingInput,
    dt: &[f64],
    speed: SpeedProfile,
    limit: Vec<StepBound>,
) -> Timed {
    let (Some(r), Some(rail)) = (input.rail_mm, input.rail) else {
        return Timed {
            speed,
            rail_speed_mm_s: Vec::new(),
            rail_peak_speed_mm_s: 0.0,
            rail_peak_accel_mm_s2: 0.0,
            limit,
        };
    };
    let (n, c) = (r.len(), input.conveyor_along_mm_s);
    // The step ending at pose j paints unless j starts a stroke (the strokes cover the poses).
    let mut starts = vec![false; n];
    for s in input.strokes {
        starts[s.start] = true;
    }
    let step_v = |j: usize| match j > 0 && j < n && !starts[j] {
        true => rail_step_speed(r, dt, j) + c,
        false => c,
    };
    let rail_speed_mm_s: Vec<f64> = (0..n).map(|i| (step_v(i) + step_v(i + 1)) / 2.0).collect();
    let mut peak_v = (1..n).map(|j| step_v(j).abs()).fold(0.0, f64::max);
    let mut peak_a = 0.0f64;
    for stroke in input.strokes.iter().filter(|s| s.len() > 1) {
        for i in stroke.clone() {
            peak_a = peak_a.max(rail_accel(r, dt, stroke, i));
        }
    }
    // Transitions move the rail rest to rest at its limits.
    for s in input.strokes.iter().skip(1) {
        let d = (r[s.start] - r[s.start - 1]).abs();
        if d > 0.0 {
            let spare = rail.speed_mm_s - c.abs();
            peak_v = peak_v.max(c.abs() + spare.min((d * rail.accel_mm_s2).sqrt()));
            peak_a = peak_a.max(rail.accel_mm_s2);
        }
    }
    Timed {
        speed,
        rail_speed_mm_s,
        rail_peak_speed_mm_s: peak_v,
        rail_peak_accel_mm_s2: peak_a,
        limit,
    }
}

/// The gun-speed figures of a pass timed by `dt` (the axis bounding each step in `limit`).
fn profile_of(
    input: &TimingInput,
    dt: &[f64],
    limit: &[StepBound],
    pose_times_s: Vec<f64>,
    transition_s: f64,
) -> SpeedProfile {
    let prog = input.programmed_mm_s;
    let h = input.step_mm;
    let mut trace = Vec::new();
    let (mut painted, mut time, mut ramp_mm, mut ramp_s) = (0.0, 0.0, 0.0, 0.0);
    let mut at_speed: Vec<(f64, f64, Option<usize>)> = Vec::new();
    for stroke in input.strokes {
        let steps: Vec<usize> = (stroke.start + 1..stroke.end).collect();
        let v = |j: usize| h[j] / dt[j].max(1e-12);
        // At speed: as fast as the axes' speeds allow along the step.
        let full = |j: &usize| v(*j) >= AT_SPEED * limit[*j].speed_mm_s;
        let first = steps.iter().position(full);
        let last = steps.iter().rposition(full);
        for (p, &j) in steps.iter().enumerate() {
            painted += h[j];
            time += dt[j];
            trace.push([painted, v(j)]);
            let ramp = first.is_none_or(|f| p < f) || last.is_none_or(|l| p > l);
            if ramp {
                (ramp_mm, ramp_s) = (ramp_mm + h[j], ramp_s + dt[j]);
            } else {
                at_speed.push((h[j], dt[j], limit[j].axis));
            }
        }
    }
    if at_speed.is_empty() {
        at_speed = input
            .strokes
            .iter()
            .flat_map(|s| s.start + 1..s.end)
            .map(|j| (h[j], dt[j], limit[j].axis))
            .collect();
    }
    let at = AtSpeed::of(&at_speed, prog);
    SpeedProfile {
        programmed_mm_s: prog,
        mean_mm_s: at.mean_mm_s,
        std_mm_s: at.std_mm_s,
        min_mm_s: at.min_mm_s,
        slow_share: at.slow_share,
        ramp_mm,
        ramp_s,
        time_s: time,
        run_up_s: 0.0,
        transition_s,
        limiting_axis: at.limiting_axis,
        pose_times_s,
        trace,
    }
}

/// The figures of the steps at speed, each `(length mm, time s, bounding axis)`.
struct AtSpeed {
    mean_mm_s: f64,
    std_mm_s: f64,
    min_mm_s: f64,
    slow_share: f64,
    limiting_axis: Option<usize>,
}

impl AtSpeed {
    fn of(at_speed: &[(f64, f64, Option<usize>)], prog: f64) -> AtSpeed {
        let (len, secs): (f64, f64) = at_speed
            .iter()
            .fold((0.0, 0.0), |(l, s), a| (l + a.0, s + a.1));
        let mean = if secs > 0.0 { len / secs } else { 0.0 };
        let speed = |(l, s, _): &(f64, f64, Option<usize>)| l / s.max(1e-12);
        let var = at_speed
            .iter()
            .map(|a| a.1 * (speed(a) - mean).powi(2))
            .sum::<f64>()
            / secs.max(1e-12);
        let slow = |a: &&(f64, f64, Option<usize>)| speed(a) < 0.95 * prog;
        let slow_len: f64 = at_speed.iter().filter(slow).map(|a| a.0).sum::<f64>() + 0.0;
        let mut by_axis = [0.0f64; 8];
        for a in at_speed.iter().filter(slow) {
            if let Some(ax) = a.2 {
                by_axis[ax] += a.1;
            }
        }
        AtSpeed {
            mean_mm_s: mean,
            std_mm_s: var.sqrt(),
            min_mm_s: at_speed
                .iter()
                .map(speed)
                .fold(f64::INFINITY, f64::min)
                .min(prog),
            slow_share: if len > 0.0 { slow_len / len } else { 0.0 },
            limiting_axis: (1..8)
                .filter(|&k| by_axis[k] > 0.0)
                .max_by(|&a, &b| by_axis[a].total_cmp(&by_axis[b])),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes() -> AxisLimits {
        AxisLimits {
            speed_rad_s: [2.0; 6],
            accel_rad_s2: [8.0; 6],
            source: "test".into(),
            rail_speed_mm_s: None,
            rail_accel_mm_s2: None,
        }
    }

    fn rail(speed: f64, accel: f64) -> RailMotion {
        RailMotion {
            from_mm: Default::default(),
            to_mm: nalgebra::Vector3::new(10_000.0, 0.0, 0.0),
            step_mm: 50.0,
            speed_mm_s: speed,
            accel_mm_s2: accel,
            monotone: false,
        }
    }

    /// A straight stroke of `n` poses 25 mm apart whose rail follows the gun one to one, the
    /// joints still.
    fn following(n: usize) -> (Vec<Joints>, Vec<f64>, Vec<f64>) {
        let joints = vec![Joints::zeros(); n];
        let r: Vec<f64> = (0..n).map(|i| 25.0 * i as f64).collect();
        let mut h = vec![25.0; n];
        h[0] = 0.0;
        (joints, r, h)
    }

    /// The timing of one stroke of `joints` with the rail at `r` and the gun's steps `h`, at a
    /// programmed 500 mm/s.
    fn one_stroke(joints: &[Joints], r: &[f64], h: &[f64], rail: RailMotion) -> Timed {
        let strokes: Vec<Range<usize>> = std::iter::once(0..joints.len()).collect();
        time_pass(&TimingInput {
            joints,
            rail_mm: Some(r),
            step_mm: h,
            strokes: &strokes,
            axes: &axes(),
            rail: Some(&rail),
            programmed_mm_s: 500.0,
            conveyor_along_mm_s: 0.0,
        })
    }

    #[test]
    fn a_rail_slower_than_the_gun_sets_its_speed_and_keeps_its_limits() {
        let (joints, r, h) = following(200);
        let timed = one_stroke(&joints, &r, &h, rail(300.0, 1000.0));
        assert!(
            (timed.speed.mean_mm_s - 300.0).abs() < 1e-6,
            "{:?}",
            timed.speed.mean_mm_s
        );
        assert_eq!(timed.speed.limiting_axis, Some(7));
        assert!(timed.rail_peak_speed_mm_s <= 300.0 + 1e-6);
        assert!(timed.rail_peak_accel_mm_s2 <= 1000.0 * (1.0 + 1e-6));
        // From rest to 300 mm/s at half the rail's 1000 mm/s^2 (the other half is kept for its
        // turns) takes 90 mm each way; the rest at speed: L / v + v / a.
        let expected = 199.0 * 25.0 / 300.0 + 300.0 / 500.0;
        assert!(
            (timed.speed.pose_times_s[199] - expected).abs() < 0.05,
            "{}",
            timed.speed.pose_times_s[199]
        );
    }

    #[test]
    fn a_rail_that_turns_back_slows_the_gun_at_the_turn() {
        let (joints, mut r, h) = following(100);
        for (i, x) in r.iter_mut().enumerate() {
            *x = if i < 50 {
                25.0 * i as f64
            } else {
                25.0 * (98 - i) as f64
            };
        }
        let timed = one_stroke(&joints, &r, &h, rail(1000.0, 500.0));
        assert!(
            timed.rail_peak_accel_mm_s2 <= 500.0 * 1.001,
            "{}",
            timed.rail_peak_accel_mm_s2
        );
        assert!(timed.speed.min_mm_s < 100.0, "{}", timed.speed.min_mm_s);
    }
}
