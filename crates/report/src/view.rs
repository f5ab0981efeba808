//! The report's 3-D view section: its controls, its legend for each command, and the view it
//! opens with (`DefaultView`, drawn by `view.js`).

use basepos_planner::plan::Status;
use nalgebra::Vector3;
use serde::Serialize;

use crate::palette::PALETTE;
use crate::{Drawn, escape, xyz};

/// The view a report opens with: it looks at the painted side of the path, along the mean
/// spray direction, and fits the path, the bases and the robot (not the obstacles, which may
/// be far larger than the answer).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub(crate) struct DefaultView {
    /// Centre of the fitted box, F0 mm.
    centre: [f64; 3],
    /// Largest side of the fitted box, mm (at least 1000).
    extent_mm: f64,
    /// Unit direction the camera looks along: the mean spray direction (gun to surface).
    look: [f64; 3],
}

impl DefaultView {
    /// The view of `poses` (gun positions and spray directions), `bases` and the robot's
    /// frame origins `robot`.
    pub(crate) fn fit(poses: &[[f64; 6]], bases: &[[f64; 3]], robot: &[[f64; 3]]) -> DefaultView {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let points = poses.iter().map(|p| [p[0], p[1], p[2]]);
        for p in points
            .chain(bases.iter().copied())
            .chain(robot.iter().copied())
        {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if !lo[0].is_finite() {
            (lo, hi) = ([0.0; 3], [0.0; 3]);
        }
        let mean: Vector3<f64> = poses.iter().map(|p| Vector3::new(p[3], p[4], p[5])).sum();
        let look = mean.try_normalize(1e-9).unwrap_or(Vector3::y());
        DefaultView {
            centre: [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k])),
            extent_mm: (0..3).map(|k| hi[k] - lo[k]).fold(1000.0, f64::max),
            look: xyz(&look),
        }
    }
}

pub(crate) fn view_section(scene: &Drawn) -> String {
    let mut s = String::from(
        "<section id=\"view-section\">\n<h2>3-D view</h2>\n<div class=\"controls\">\
         <button data-view=\"painted\">painted side</button> <button data-view=\"front\">front</button> \
         <button data-view=\"side\">side</button> <button data-view=\"top\">top</button> \
         <label><input type=\"checkbox\" data-show=\"meshes\" checked=\"checked\"/> meshes</label> ",
    );
    if let Some(c) = &scene.candidates {
        let feasible = Status::ALL.iter().position(|s| *s == Status::Feasible);
        let n = c.iter().filter(|c| Some(c[3] as usize) == feasible).count();
        s.push_str(&format!(
            "<label><input type=\"checkbox\" data-show=\"candidates\" checked=\"checked\"/> feasible candidates ({n})</label> \
             <label><input type=\"checkbox\" data-show=\"others\"/> other candidates ({})</label> ",
            c.len() - n
        ));
    }
    s.push_str(
        "<label><input type=\"checkbox\" data-show=\"robot\" checked=\"checked\"/> robot</label> \
         <select id=\"track\"></select> \
         <input type=\"range\" id=\"pose\" min=\"0\" max=\"0\" value=\"0\"/> <span id=\"pose-label\"></span>\
         </div>\n<canvas id=\"view\" width=\"1100\" height=\"700\"></canvas>\n<p class=\"hint\">",
    );
    s.push_str(&legend(scene));
    for m in &scene.meshes {
        if m.drawn < m.triangles {
            s.push_str(&format!(
                " {} is drawn with {} of its {} triangles.",
                escape(&m.name),
                m.drawn,
                m.triangles
            ));
        }
    }
    s.push_str(
        " Drag to orbit, shift-drag or right-drag to pan, wheel to zoom; the view opens from the \
         painted side, fitted to the path, the bases and the robot.</p>\n</section>\n",
    );
    s
}

/// The 3-D view's legend, for the command that made the report.
fn legend(scene: &Drawn) -> String {
    let path = "The path: gun positions (dots) in stroke order (thin black lines), with the gun \
                axes to the surface (grey). The part is blue, obstacles see-through brown. \
                A ring marks a base: the robot frame's origin F1 (docs/method.md); a turned \
                base's robot is drawn turned. Dotted purple: the candidates' region (a box \
                grid's box, a rail).";
    let mut s = String::from(path);
    match scene.kind {
        "plan" => {
            let st = &PALETTE.statuses;
            s.push_str(&format!(
                " Blue ring: the best base; grey ring: the paper's naive base; orange: the robot's \
                 solids at the chosen pose of the best track. <span class=\"swatch\" style=\"background:{}\"></span> \
                 feasible candidates (green: small xi*, the better; yellow: large). Other \
                 candidates, when shown:",
                st.feasible
            ));
            for (name, colour) in [
                ("pruned by the map", st.pruned),
                ("outside the platform", st.outside_platform),
                ("infeasible", st.infeasible),
                ("collision", st.collision),
            ] {
                s.push_str(&format!(
                    " <span class=\"swatch\" style=\"background:{colour}\"></span> {name}"
                ));
            }
            s.push('.');
        }
        "check" => s.push_str(
            " Each run's gun positions and ring share a colour (one ring when one base paints the \
             whole segment); orange: the robot's solids at the chosen pose.",
        ),
        _ => s.push_str(
            " Each station's gun positions and ring share a colour; dashed: the platform's route \
             between the stations; orange: the robot's solids at the chosen pose.",
        ),
    }
    s
}
