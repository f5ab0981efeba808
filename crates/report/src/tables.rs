//! The answer's tables on the report page: a plan's ranked candidates and clearance, a check's
//! runs, a cover's stations.

use basepos_planner::plan::Status;

use crate::{Answer, Report, StationView, escape, names, status_name};

pub(crate) fn answer_tables(r: &Report) -> String {
    let mut s = String::from("<section id=\"answer\">\n");
    match &r.answer {
        Answer::Plan { plan, .. } => {
            s.push_str("<h2>Candidates</h2>\n<table class=\"counts\">\n<tr><th>status</th><th>candidates</th></tr>\n");
            for st in Status::ALL {
                let n = plan
                    .results()
                    .iter()
                    .filter(|c| c.outcome.status() == st)
                    .count();
                s.push_str(&format!(
                    "<tr data-status=\"{0}\"><td>{0}</td><td>{n}</td></tr>\n",
                    status_name(st)
                ));
            }
            s.push_str(&format!(
                "<tr><td>distinct</td><td>{}</td></tr>\n</table>\n",
                plan.results().len()
            ));
            if let Some(c) = plan.best_clearance {
                let (solid, object) = r.cell.map_or((String::new(), String::new()), |cell| {
                    let n = names::contact(cell, &c.contact());
                    (n.solid, n.other)
                });
                s.push_str(&format!(
                    "<p class=\"clearance\">Smallest clearance along the best track: {:.1} mm, {} to {}, near pose {}.</p>\n",
                    c.distance_mm,
                    escape(&solid),
                    escape(&object),
                    c.pose
                ));
            }
        }
        Answer::Check(check) => {
            s.push_str(&format!(
                "<h2>Check</h2>\n<p class=\"verdict\">{}</p>\n",
                if check.feasible() {
                    "feasible: one base paints the whole segment"
                } else {
                    "infeasible from one base"
                }
            ));
            s.push_str(&stations_table(&r.answer.stations(r.points.len())));
        }
        Answer::Cover(cover) => {
            s.push_str(&format!(
                "<h2>Cover</h2>\n<p>{} station(s), lower bound {}, platform travel {:.0} mm; {} pose(s) uncovered.</p>\n",
                cover.stations.len(),
                cover.lower_bound,
                cover.travel_mm,
                cover.uncovered.len()
            ));
            s.push_str(&stations_table(&r.answer.stations(r.points.len())));
        }
    }
    s.push_str("</section>\n");
    s
}

fn stations_table(list: &[StationView]) -> String {
    let mut s = String::from(
        "<table class=\"stations\">\n<tr><th>station</th><th>poses</th><th>base x, y, z (mm)</th><th>xi*</th></tr>\n",
    );
    for st in list {
        let (first, last) = (
            st.poses.first().copied().unwrap_or(0),
            st.poses.last().copied().unwrap_or(0),
        );
        s.push_str(&format!(
            "<tr class=\"station\"><td>{}</td><td>{} ({first}..{last})</td><td>{:.1}, {:.1}, {:.1}</td><td>{}</td></tr>\n",
            escape(&st.label),
            st.poses.len(),
            st.base_mm.x,
            st.base_mm.y,
            st.base_mm.z,
            st.xi_star.map_or("-".into(), |x| format!("{x:.4}"))
        ));
    }
    s.push_str("</table>\n");
    s
}
