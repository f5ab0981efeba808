//! The booth's page (`basepos booth --report FILE.html`, docs/booth.md): a top view of the part
//! with each robot's runs in its colour and its stations, and a Gantt chart of the cycle, a row
//! per robot: painting, transitions, station moves, waits and the interlocks. Inline SVG in the
//! report's polyglot XHTML, no script.

use std::fmt::Write as _;

use basepos_booth::{ActivityKind, BoothPlan};
use basepos_planner::SurfacePoint;

use crate::{PALETTE, STYLE, escape};

/// What the booth's page shows.
pub struct BoothReport<'a> {
    /// The command that made it.
    pub command: String,
    /// The text answer.
    pub summary: String,
    /// The plan.
    pub plan: &'a BoothPlan,
    /// Each work's points, in `[[work]]` order.
    pub works: Vec<&'a [SurfacePoint]>,
}

/// A robot's colour.
fn colour(r: usize) -> &'static str {
    PALETTE.series[r % PALETTE.series.len()]
}

/// The top view: x to the right, y up, every run a polyline in its robot's colour, the
/// stations as dots, the poses nobody paints grey.
fn top_view(b: &BoothReport) -> String {
    let (w, h, m) = (900.0, 520.0, 30.0);
    let mut xy: Vec<[f64; 2]> = b
        .works
        .iter()
        .flat_map(|p| {
            p.iter()
                .map(|s| [s.frame.translation.x, s.frame.translation.y])
        })
        .collect();
    for r in &b.plan.robots {
        xy.extend(
            r.stations
                .iter()
                .map(|s| [s.position_mm.x, s.position_mm.y]),
        );
    }
    let lo = |k: usize| xy.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
    let hi = |k: usize| xy.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
    let (x0, y0) = (lo(0), lo(1));
    let scale = ((w - 2.0 * m) / (hi(0) - x0).max(1.0)).min((h - 2.0 * m) / (hi(1) - y0).max(1.0));
    let at = |x: f64, y: f64| (m + (x - x0) * scale, h - m - (y - y0) * scale);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" class=\"booth-top\">\n"
    );
    for (wk, pts) in b.plan.unassigned.iter().enumerate() {
        for &p in pts {
            let t = b.works[wk][p].frame.translation;
            let (x, y) = at(t.x, t.y);
            let _ = writeln!(
                s,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"2\" fill=\"#bbbbbb\"/>"
            );
        }
    }
    for (r, robot) in b.plan.robots.iter().enumerate() {
        for (k, st) in robot.stations.iter().enumerate() {
            for run in &st.runs {
                let line: Vec<String> = (run.first..=run.last)
                    .map(|p| {
                        let t = b.works[run.work][p].frame.translation;
                        let (x, y) = at(t.x, t.y);
                        format!("{x:.1},{y:.1}")
                    })
                    .collect();
                let _ = writeln!(
                    s,
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"/>",
                    line.join(" "),
                    colour(r)
                );
            }
            let (x, y) = at(st.position_mm.x, st.position_mm.y);
            let _ = writeln!(
                s,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"6\" fill=\"{}\"/><text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\">{} {}</text>",
                colour(r),
                x + 8.0,
                y - 8.0,
                escape(&robot.name),
                k + 1
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

/// The Gantt chart: a row per robot, time to the right.
fn gantt(b: &BoothReport) -> String {
    let (w, row, left) = (900.0, 34.0, 120.0);
    let n = b.plan.robots.len();
    let h = row * n as f64 + 40.0;
    let scale = (w - left - 20.0) / b.plan.cycle_s.max(1e-9);
    let x = |t: f64| left + t * scale;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" class=\"booth-gantt\">\n"
    );
    for (r, acts) in b.plan.schedule.robots.iter().enumerate() {
        let y = 10.0 + row * r as f64;
        let _ = writeln!(
            s,
            "<text x=\"4\" y=\"{:.1}\" font-size=\"12\">{}</text>",
            y + 18.0,
            escape(&b.plan.robots[r].name)
        );
        for a in acts {
            if a.start_s > a.arrival_s {
                let _ = writeln!(
                    s,
                    "<rect x=\"{:.2}\" y=\"{y:.1}\" width=\"{:.2}\" height=\"24\" fill=\"none\" stroke=\"#d62728\" stroke-dasharray=\"3,2\"><title>wait {:.2} s</title></rect>",
                    x(a.arrival_s),
                    (a.start_s - a.arrival_s) * scale,
                    a.start_s - a.arrival_s
                );
            }
            let (fill, what) = match a.kind {
                ActivityKind::Paint(_) => (colour(r), "paint"),
                ActivityKind::Transition => ("#cccccc", "transition"),
                ActivityKind::Move => ("#666666", "station move"),
            };
            let _ = writeln!(
                s,
                "<rect x=\"{:.2}\" y=\"{y:.1}\" width=\"{:.2}\" height=\"24\" fill=\"{fill}\"><title>{what} {:.2}-{:.2} s</title></rect>",
                x(a.start_s),
                ((a.end_s - a.start_s) * scale).max(0.5),
                a.start_s,
                a.end_s
            );
        }
    }
    for l in &b.plan.interlocks {
        let t = b.plan.schedule.robots[l.waits]
            .get(l.activities[0])
            .map_or(b.plan.cycle_s, |a| a.start_s);
        let (ya, yb) = (10.0 + row * l.waits as f64, 10.0 + row * l.leaves as f64);
        let _ = writeln!(
            s,
            "<line x1=\"{0:.2}\" x2=\"{0:.2}\" y1=\"{1:.1}\" y2=\"{2:.1}\" stroke=\"#d62728\" stroke-width=\"2\"><title>interlock {3}</title></line>",
            x(t),
            ya.min(yb),
            ya.max(yb) + 24.0,
            l.id
        );
    }
    let axis = h - 14.0;
    let step = [1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 60.0]
        .into_iter()
        .find(|st| b.plan.cycle_s / st <= 12.0)
        .unwrap_or(120.0);
    let mut t = 0.0;
    while t <= b.plan.cycle_s + 1e-9 {
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{axis:.1}\" font-size=\"10\">{t:.0} s</text>",
            x(t)
        );
        t += step;
    }
    s.push_str("</svg>\n");
    s
}

/// The booth's page.
pub fn render_booth(b: &BoothReport) -> String {
    let legend: Vec<String> = b
        .plan
        .robots
        .iter()
        .enumerate()
        .map(|(r, robot)| {
            format!(
                "<span style=\"color:{}\">{}</span>",
                colour(r),
                escape(&robot.name)
            )
        })
        .collect();
    format!(
        "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>basepos booth: {cmd}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n<h1>basepos booth</h1>\n<p class=\"command\"><code>{cmd}</code></p>\n<section id=\"top\">\n<h2>The robots at their stations (top view)</h2>\n<p>{legend}; grey: poses no robot paints.</p>\n{top}</section>\n<section id=\"gantt\">\n<h2>The cycle</h2>\n<p>A row per robot: painting in its colour, transitions light grey, station moves dark grey, waits dashed red, interlocks red lines.</p>\n{gantt}</section>\n<section id=\"summary\">\n<h2>Summary</h2>\n<pre>{summary}</pre>\n</section>\n</body>\n</html>\n",
        cmd = escape(&b.command),
        legend = legend.join(", "),
        top = top_view(b),
        gantt = gantt(b),
        summary = escape(&b.summary),
    )
}
