//! The report's 2-D plots as inline SVG: the joints along the path with their limits and the
//! wrist margin (method sections 6-7), the gun speed against the programmed speed (section 12),
//! and the criteria of the best candidates with the CRITIC weights (section 7).

use basepos_kinematics::Robot;
use basepos_planner::plan::Plan;
use basepos_planner::speed::SpeedProfile;

use basepos_planner::CRITERIA;

use crate::StationView;
use crate::palette::PALETTE;

const W: f64 = 1100.0;

/// A linear map from `[lo, hi]` onto `[a, b]`.
fn scale(lo: f64, hi: f64, a: f64, b: f64) -> impl Fn(f64) -> f64 {
    let span = if hi > lo { hi - lo } else { 1.0 };
    move |v| a + (v - lo) / span * (b - a)
}

/// Round tick values covering `[lo, hi]`: steps of 1, 2 or 5 times a power of ten, about
/// `n` of them.
fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if hi <= lo || !lo.is_finite() || !hi.is_finite() {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let power = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * power)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * power);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick's label: as many decimals as its step needs.
fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let text = format!("{v:.decimals$}");
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// A vertical scale on the left edge `left` of a plot spanning `[left, right_x]`: labelled
/// ticks from `lo` to `hi` with light grid lines.
fn y_scale(lo: f64, hi: f64, y: &impl Fn(f64) -> f64, left: f64, right_x: f64) -> String {
    let t = ticks(lo, hi, 5);
    let step = if t.len() > 1 { t[1] - t[0] } else { 1.0 };
    t.iter()
        .map(|&v| {
            let yv = y(v);
            format!(
                "<line class=\"grid\" x1=\"{left}\" x2=\"{right_x:.1}\" y1=\"{yv:.1}\" y2=\"{yv:.1}\" stroke=\"#e4e4e4\"/>\
                 <text class=\"tick\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>\n",
                left - 4.0,
                yv + 4.0,
                tick_label(v, step)
            )
        })
        .collect()
}

/// A horizontal scale under a plot at `bottom`: labelled ticks from `lo` to `hi`.
fn x_scale(lo: f64, hi: f64, x: &impl Fn(f64) -> f64, bottom: f64) -> String {
    let t = ticks(lo, hi, 8);
    let step = if t.len() > 1 { t[1] - t[0] } else { 1.0 };
    t.iter()
        .map(|&v| {
            let xv = x(v);
            format!(
                "<line x1=\"{xv:.1}\" x2=\"{xv:.1}\" y1=\"{bottom:.1}\" y2=\"{:.1}\" stroke=\"#999\"/>\
                 <text class=\"tick\" x=\"{xv:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n",
                bottom + 4.0,
                bottom + 15.0,
                tick_label(v, step)
            )
        })
        .collect()
}

fn points(xy: impl Iterator<Item = (f64, f64)>) -> String {
    xy.map(|(x, y)| format!("{x:.1},{y:.1}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// q1..q6 (degrees) along the poses for every station's track, one panel per joint, with the
/// joint limits (when within view) and, for q5, the wrist-margin bands around the singular
/// values.
pub fn joints(model: &Robot, poses: usize, tracks: &[StationView]) -> String {
    let (ph, gap, left, right) = (120.0, 26.0, 60.0, 20.0);
    let h = 6.0 * (ph + gap) + 30.0;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot joints\" width=\"{W}\" height=\"{h}\" \
         viewBox=\"0 0 {W} {h}\">\n<text x=\"{left}\" y=\"12\">Joints along the path (degrees, \
         against the pose number), with their limits (dashed) and for q5 the wrist margin (shaded)</text>\n"
    );
    let x = scale(0.0, poses.saturating_sub(1).max(1) as f64, left, W - right);
    for (j, limit) in model.limits().iter().enumerate() {
        let top = 20.0 + j as f64 * (ph + gap);
        let (lim_lo, lim_hi) = (limit.min.to_degrees(), limit.max.to_degrees());
        let (lo, hi) = joint_range(tracks, j, lim_lo, lim_hi);
        let y = scale(lo, hi, top + ph, top);
        s.push_str(&format!(
            "<g class=\"joint-panel\" data-joint=\"{0}\">\n<rect x=\"{left}\" y=\"{top}\" width=\"{1}\" \
             height=\"{ph}\" fill=\"none\" stroke=\"#999\"/>\n<text x=\"4\" y=\"{2}\">q{0}</text>\n",
            j + 1,
            W - left - right,
            top + ph / 2.0,
        ));
        s.push_str(&y_scale(lo, hi, &y, left, W - right));
        if j == 5 {
            s.push_str(&x_scale(0.0, poses.saturating_sub(1) as f64, &x, top + ph));
        }
        if j == 4 {
            s.push_str(&wrist_bands(model, lo, hi, &y, left, right));
        }
        for (v, name) in [(lim_lo, "min"), (lim_hi, "max")] {
            if v >= lo && v <= hi {
                let (x2, yv) = (W - right, y(v));
                s.push_str(&format!(
                    "<line class=\"limit\" x1=\"{left}\" x2=\"{x2:.1}\" y1=\"{yv:.1}\" y2=\"{yv:.1}\" stroke=\"#c00\" stroke-dasharray=\"5,4\"/>\n"
                ));
            } else {
                s.push_str(&format!(
                    "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" fill=\"#c00\">{name} limit {v:.0} off scale</text>\n",
                    W - right - 4.0,
                    if name == "min" { top + ph - 4.0 } else { top + 12.0 }
                ));
            }
        }
        s.push_str(&joint_curves(tracks, j, &x, &y));
        s.push_str("</g>\n");
    }
    s.push_str("</svg>\n");
    s
}

/// The degrees a joint's panel shows: its values, padded, with the limits within 90 degrees
/// of them (farther ones are named instead).
fn joint_range(tracks: &[StationView], j: usize, lim_lo: f64, lim_hi: f64) -> (f64, f64) {
    let values = tracks
        .iter()
        .filter_map(|t| t.track.as_ref())
        .flat_map(|t| t.joints.iter().map(move |q| q[j].to_degrees()));
    let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        (lo, hi) = (lim_lo, lim_hi);
    }
    if lim_lo >= lo - 90.0 {
        lo = lo.min(lim_lo);
    }
    if lim_hi <= hi + 90.0 {
        hi = hi.max(lim_hi);
    }
    let pad = 0.05 * (hi - lo).max(1.0);
    (lo - pad, hi + pad)
}

/// The wrist-margin bands of q5 within `[lo, hi]` degrees.
fn wrist_bands(
    model: &Robot,
    lo: f64,
    hi: f64,
    y: &impl Fn(f64) -> f64,
    left: f64,
    right: f64,
) -> String {
    let wrist = model.wrist();
    let mut s = String::new();
    for sv in &wrist.singular_q5 {
        let base = sv.to_degrees();
        let m = wrist.margin.to_degrees();
        let mut k = ((lo - base) / 360.0).floor() - 1.0;
        while base + 360.0 * k - m <= hi {
            let (a, b) = (base + 360.0 * k - m, base + 360.0 * k + m);
            let (a, b) = (a.max(lo), b.min(hi));
            if b > a {
                s.push_str(&format!(
                    "<rect class=\"wrist-margin\" x=\"{left}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{}\"/>\n",
                    y(b),
                    W - left - right,
                    y(a) - y(b),
                    PALETTE.wrist_margin
                ));
            }
            k += 1.0;
        }
    }
    s
}

/// One curve of joint `j` per station, broken where its poses are not consecutive (a
/// station's patch may take several pieces of the path).
fn joint_curves(
    tracks: &[StationView],
    j: usize,
    x: &impl Fn(f64) -> f64,
    y: &impl Fn(f64) -> f64,
) -> String {
    let mut s = String::new();
    for (k, t) in tracks.iter().enumerate() {
        let Some(track) = &t.track else { continue };
        let mut d = String::new();
        for (n, (&i, q)) in t.poses.iter().zip(&track.joints).enumerate() {
            let jump = n == 0 || t.poses[n - 1] + 1 != i;
            d.push_str(&format!(
                "{}{:.1},{:.1} ",
                if jump { "M" } else { "L" },
                x(i as f64),
                y(q[j].to_degrees())
            ));
        }
        s.push_str(&format!(
            "<path class=\"joint\" data-joint=\"{}\" data-station=\"{k}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\" d=\"{}\"/>\n",
            j + 1,
            PALETTE.series[k % PALETTE.series.len()],
            d.trim_end()
        ));
    }
    s
}

/// The gun speed along the painted length for the best base and the naive one, against the
/// programmed speed.
pub fn speed(
    best: Option<&SpeedProfile>,
    naive: Option<&SpeedProfile>,
    naive_feasible: bool,
) -> String {
    let Some(b) = best else {
        return "<p class=\"no-speed\">No gun speed: no feasible base, or the robot file has no axis limits.</p>\n"
            .into();
    };
    let (h, left, right, top, bottom) = (300.0, 60.0, 20.0, 24.0, 34.0);
    let curves: Vec<(&str, &str, &SpeedProfile)> = [
        ("best", PALETTE.best, Some(b)),
        ("naive", PALETTE.naive, naive),
    ]
    .into_iter()
    .filter_map(|(n, c, p)| p.map(|p| (n, c, p)))
    .collect();
    let length = curves
        .iter()
        .filter_map(|c| c.2.trace.last().map(|t| t[0]))
        .fold(1.0, f64::max);
    let vmax = curves
        .iter()
        .flat_map(|c| c.2.trace.iter().map(|t| t[1]))
        .fold(b.programmed_mm_s, f64::max)
        * 1.1;
    let x = scale(0.0, length, left, W - right);
    let y = scale(0.0, vmax, h - bottom, top);
    let naive_note = if naive.is_some() {
        ", naive base (grey)"
    } else if naive_feasible {
        ""
    } else {
        "; the naive base is infeasible"
    };
    let (programmed, x2, yp) = (b.programmed_mm_s, W - right, y(b.programmed_mm_s));
    let (pw, phh, rx, bty) = (W - left - right, h - top - bottom, W - right, h - 2.0);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot speed\" width=\"{W}\" height=\"{h}\" viewBox=\"0 0 {W} {h}\">\n\
         <text x=\"{left}\" y=\"14\">Gun speed (mm/s) along the painted length (mm): best base (blue){naive_note}, programmed {programmed:.0} mm/s (dashed)</text>\n\
         <rect x=\"{left}\" y=\"{top}\" width=\"{pw}\" height=\"{phh}\" fill=\"none\" stroke=\"#999\"/>\n\
         <line class=\"programmed\" x1=\"{left}\" x2=\"{x2:.1}\" y1=\"{yp:.1}\" y2=\"{yp:.1}\" stroke=\"#c00\" stroke-dasharray=\"5,4\"/>\n\
         {}{}<text x=\"{rx:.1}\" y=\"{bty:.1}\" text-anchor=\"end\">mm</text>\n",
        y_scale(0.0, vmax, &y, left, W - right),
        x_scale(0.0, length, &x, h - bottom),
    );
    for (name, colour, p) in curves {
        s.push_str(&format!(
            "<polyline class=\"speed {name}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\" points=\"{}\"/>\n",
            points(p.trace.iter().map(|t| (x(t[0]), y(t[1]))))
        ));
    }
    s.push_str("</svg>\n");
    s
}

/// The rail's position (mm) and speed (mm/s) over the time of a pass painted on the move;
/// nothing without a rail.
pub fn rail(m: &basepos_planner::moving::PassMotion) -> String {
    let Some(r) = &m.rail else {
        return String::new();
    };
    let (h, left, right, top, bottom) = (300.0, 60.0, 20.0, 24.0, 34.0);
    let duration = m.t_s.last().copied().unwrap_or(0.0).max(1e-9);
    let (lo, hi) = r
        .rail_mm
        .iter()
        .fold((0.0f64, 1.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    let vmax = r.speed_limit_mm_s;
    let x = scale(0.0, duration, left, W - right);
    let y = scale(lo, hi, h - bottom, top);
    let ys = scale(-vmax, vmax, h - bottom, top);
    let (pw, phh, rx, bty) = (W - left - right, h - top - bottom, W - right, h - 2.0);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot rail\" width=\"{W}\" height=\"{h}\" viewBox=\"0 0 {W} {h}\">\n\
         <text x=\"{left}\" y=\"14\">Rail position (mm, blue, left scale) and speed (grey, from -{vmax:.0} to {vmax:.0} mm/s) over time (s); peak {:.0} mm/s, {:.0} mm/s^2</text>\n\
         <rect x=\"{left}\" y=\"{top}\" width=\"{pw}\" height=\"{phh}\" fill=\"none\" stroke=\"#999\"/>\n\
         {}{}<text x=\"{rx:.1}\" y=\"{bty:.1}\" text-anchor=\"end\">s</text>\n",
        r.peak_speed_mm_s,
        r.peak_accel_mm_s2,
        y_scale(lo, hi, &y, left, W - right),
        x_scale(0.0, duration, &x, h - bottom),
    );
    let curve = |class: &str, colour: &str, v: &[f64], yv: &dyn Fn(f64) -> f64| {
        format!(
            "<polyline class=\"{class}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\" points=\"{}\"/>\n",
            points(m.t_s.iter().zip(v).map(|(t, v)| (x(*t), yv(*v))))
        )
    };
    s.push_str(&curve("rail-speed", "#999", &r.speed_mm_s, &ys));
    s.push_str(&curve("rail-position", PALETTE.best, &r.rail_mm, &y));
    s.push_str("</svg>\n");
    s
}

/// Grouped bars of every criterion (each over the feasible set's largest) and xi* for the
/// `top` ranked candidates, with the CRITIC weights.
pub fn criteria(plan: &Plan, top: usize) -> String {
    let Some(norm) = plan.normalisation() else {
        return "<p class=\"no-criteria\">No feasible candidate: no criteria.</p>\n".into();
    };
    let ranked: Vec<_> = plan.ranked().take(top.max(1)).collect();
    let names: Vec<&str> = CRITERIA.iter().map(|c| c.name()).chain(["xi*"]).collect();
    let (h, left, top_m, bottom) = (280.0, 60.0, 30.0, 40.0);
    let group = (W - left - 20.0) / ranked.len() as f64;
    let bar = group / (names.len() + 1) as f64;
    let y = scale(0.0, 1.0, h - bottom, top_m);
    let weights: Vec<String> = norm
        .weights
        .iter()
        .enumerate()
        .map(|(t, w)| format!("w{} {w:.3}", t + 1))
        .collect();
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot criteria\" width=\"{W}\" height=\"{h}\" viewBox=\"0 0 {W} {h}\">\n\
         <text x=\"{left}\" y=\"14\">The {} best candidates (#1 is the best base): {} (each over the feasible set's largest) and xi*, \
         lower is better; CRITIC weights {}</text>\n",
        ranked.len(),
        names[..names.len() - 1].join(", "),
        weights.join(", ")
    );
    s.push_str(&y_scale(0.0, 1.0, &y, left, W - 20.0));
    for (g, r) in ranked.iter().enumerate() {
        let xi = &r.feasible.track.xi;
        let values = (0..CRITERIA.len())
            .map(|t| xi[t] / norm.maxima[t].max(1e-300))
            .chain([r.feasible.xi_star]);
        for (k, v) in values.enumerate() {
            let x0 = left + g as f64 * group + k as f64 * bar;
            s.push_str(&format!(
                "<rect class=\"bar\" data-rank=\"{}\" data-criterion=\"{}\" x=\"{x0:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{}\"/>\n",
                g + 1,
                names[k],
                y(v),
                bar * 0.9,
                (h - bottom) - y(v),
                criterion_colour(k, names.len())
            ));
        }
        s.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">#{}</text>\n",
            left + g as f64 * group + names.len() as f64 * bar / 2.0,
            h - bottom + 14.0,
            g + 1,
        ));
    }
    let legend: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(k, n)| format!("{n} {}", PALETTE.name_of(criterion_colour(k, names.len()))))
        .collect();
    s.push_str(&format!(
        "<text x=\"{left}\" y=\"{:.1}\">{}</text>\n</svg>\n",
        h - 6.0,
        legend.join(", ")
    ));
    s
}

/// The colour of bar `k` of `n` (the last, xi*, in ink).
fn criterion_colour(k: usize, n: usize) -> &'static str {
    if k + 1 == n {
        PALETTE.ink
    } else {
        PALETTE.series[k % PALETTE.series.len()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(
            ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        assert_eq!(ticks(0.0, 1.0, 4), vec![0.0, 0.5, 1.0]);
        assert_eq!(
            ticks(-104.0, 104.0, 5),
            vec![-100.0, -50.0, 0.0, 50.0, 100.0]
        );
        assert_eq!(ticks(0.0, 183.0, 8), vec![0.0, 50.0, 100.0, 150.0]);
        assert_eq!(ticks(5.0, 5.0, 4), vec![5.0]);
        assert_eq!(tick_label(0.6000000000000001, 0.2), "0.6");
        assert_eq!(tick_label(-0.0, 0.5), "0.0");
        assert_eq!(tick_label(150.0, 50.0), "150");
    }
}
