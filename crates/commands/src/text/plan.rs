//! What `basepos plan` prints for people: the best base and its criteria, the weights, the
//! counts, the ranking, the naive base, the timings and, with `--all`, every candidate.

use basepos_collision::{Cell, Clearance};
use basepos_planner::plan::diagnosis::RULES;
use basepos_planner::plan::{Assessed, CandidateResult, Diagnosis, NextStep, Plan};
use basepos_planner::speed::SpeedProfile;
use basepos_planner::track::Rule;
use basepos_planner::{Failure, Margins, Reason};
use basepos_report::names;

use crate::output::name_of;
use crate::segment::Segment;

/// `plan`'s whole text answer.
pub fn plan_text(p: &Plan, top: usize, all: bool, seg: &Segment) -> String {
    let cell = seg.settings.cell.as_deref();
    let mut s = best_text(p, cell, &seg.settings.candidates.describe());
    if let Some(d) = Diagnosis::of(p.results()) {
        s.push_str(&diagnosis_text(&d, &seg.settings.candidates.describe()));
    }
    let moves = basepos_planner::plan::strokes_of(&seg.points)
        .iter()
        .any(|r| r.len() > 1);
    let is_path = seg.settings.track.order == basepos_planner::Order::Path;
    if let (Some(_), Some(_), true, false) = (p.best(), seg.model.axes(), is_path, moves) {
        put!(
            s,
            "gun speed: none (no stroke has two poses to move between)"
        );
    }
    match p.normalisation() {
        Some(n) => put!(s, "weights  {}", numbered("w", &n.weights)),
        None => put!(s, "weights  none (no feasible candidate)"),
    }
    let c = &p.counts;
    put!(
        s,
        "candidates {} ({} distinct): outside platform {}, pruned by map {}, IK checked {}, {}feasible {}",
        c.candidates,
        c.distinct,
        c.outside_platform,
        c.pruned,
        c.ik_checked,
        cell.map_or(String::new(), |_| format!("collision {}, ", c.collision)),
        c.feasible
    );
    if c.collision > 0 {
        put!(
            s,
            "the collisions took {} candidates: the criteria's maxima and the CRITIC weights are those of the {} that remain",
            c.collision,
            c.feasible
        );
    }
    for (rank, b) in p.ranked().take(top).enumerate() {
        let pos = b.candidate.position_mm;
        put!(
            s,
            "  #{:<3} {:>9.1} {:>9.1} {:>9.1} mm{}  xi* {:.4}",
            rank + 1,
            pos.x,
            pos.y,
            pos.z,
            yaw_text(b.candidate.yaw_deg),
            b.feasible.xi_star
        );
    }
    s.push_str(&naive_text(&p.naive));
    s.push_str(&timing_text(p, seg));
    if all {
        put!(
            s,
            "every candidate (index, position mm, status, first failure):"
        );
        for r in p.results() {
            s.push_str(&candidate_line(r, cell));
        }
    }
    s
}

/// The margins line: the closest approach to each joint's limits, the wrist's to a singular
/// value, the largest step, and the gun speed's shortfall.
pub fn margins_text(m: &Margins, speed: Option<&SpeedProfile>) -> String {
    let limits: Vec<String> = m
        .joint_limit_deg
        .iter()
        .enumerate()
        .map(|(j, d)| format!("q{} {d:.1}", j + 1))
        .collect();
    let mut s = format!(
        "margins deg: to the limits {}; wrist {:.1} (at least {:.0}); largest step {:.1}",
        limits.join(" "),
        m.wrist_deg,
        m.wrist_margin_deg,
        m.max_step_deg
    );
    if let Some(sp) = speed {
        let short = (sp.programmed_mm_s - sp.min_mm_s).max(0.0);
        s.push_str(&format!("; gun speed short by {short:.1} mm/s at most"));
    }
    s
}

/// What a rule is called in the diagnosis.
fn rule_words(rule: Rule) -> &'static str {
    match rule {
        Rule::Reach => "no IK solution within the limits",
        Rule::Prefilter => "pruned by the map",
        Rule::JointLimit => "joint limits",
        Rule::WristMargin => "wrist margin",
        Rule::JointStep => "joint step",
        Rule::Configuration => "configuration change between strokes",
        Rule::Collision => "collision",
        Rule::RailSpeed => "rail speed",
    }
}

/// Why nothing is feasible and what to try (`set`: the candidate set's name).
pub fn diagnosis_text(d: &Diagnosis, set: &str) -> String {
    let mut s = String::new();
    let rules: Vec<String> = RULES
        .iter()
        .map(|&r| (r, d.count(r)))
        .filter(|(_, n)| *n > 0)
        .map(|(r, n)| format!("{} {n}", rule_words(r)))
        .collect();
    put!(
        s,
        "why none: of the {} candidates of {set}, outside the platform {}{}{}",
        d.candidates,
        d.outside_platform,
        if rules.is_empty() { "" } else { ", " },
        rules.join(", ")
    );
    if let Some((pose, n)) = d.worst_pose {
        put!(
            s,
            "the pose that stopped the most candidates: pose {pose} ({n} of them)"
        );
    }
    for step in &d.next {
        put!(s, "to try: {}", next_step_words(*step, set));
    }
    s
}

/// A next step in words.
fn next_step_words(step: NextStep, set: &str) -> String {
    match step {
        NextStep::BasesOnThePlatform => format!(
            "every candidate of {set} lies outside the platform: a floor platform needs floor bases, \
             `--candidates box:STEP_MM` (a lattice filling --platform) or a rail or file of bases \
             (docs/method.md section 14); or score a base you choose with --base X,Y,Z[,YAW]"
        ),
        NextStep::WiderPlatform => {
            "part of the set lies outside the platform: a wider --platform, or a set within it"
                .into()
        }
        NextStep::CheckAndCover => {
            "the segment may be too large for one base: `basepos check` says \
             whether it is and how to cut it, `basepos cover` gives the fewest stations"
                .into()
        }
        NextStep::MountOrYaw => "the joints' limits and the wrist decide: try `--mount inverted`, \
             a turned base (`--yaw face` or a range), or `--spray symmetric`"
            .into(),
        NextStep::OtherCandidates => "another candidate set: `--candidates box:STEP_MM`, \
             `rail:...` or a file of bases, or wider `--radii` (docs/method.md section 14)"
            .into(),
        NextStep::Collisions => {
            "the meshes block the bases: `--all` names which solid meets which \
             object at which pose"
                .into()
        }
    }
}

/// `xi1 0.1234  xi2 ...`: values with 1-based numbered names.
fn numbered(prefix: &str, values: &[f64]) -> String {
    values
        .iter()
        .enumerate()
        .map(|(t, v)| format!("{prefix}{} {v:.4}", t + 1))
        .collect::<Vec<_>>()
        .join("  ")
}

/// `--refine`'s line: the refined base against the grid's best, or why there is none.
pub fn refined_text(p: &Plan, r: Option<&basepos_planner::plan::Refined>, ms: f64) -> String {
    let mut s = String::new();
    let (Some(r), Some(best)) = (r, p.best()) else {
        put!(
            s,
            "refined base: none (no feasible candidate to start from, or a listed set)"
        );
        return s;
    };
    let q = r.position_mm;
    put!(
        s,
        "refined base: {:.1} {:.1} {:.1} mm{}  xi* {:.4} (the grid's best {:.4}, {:.2} % lower), from [{},{},{}], {} evaluations, {ms:.1} ms",
        q.x,
        q.y,
        q.z,
        yaw_text(r.yaw_deg),
        r.xi_star,
        best.feasible.xi_star,
        100.0 * (best.feasible.xi_star - r.xi_star) / best.feasible.xi_star.abs().max(1e-12),
        r.from_index[0],
        r.from_index[1],
        r.from_index[2],
        r.evaluations
    );
    put!(s, "refined criteria {}", numbered("xi", r.xi.values()));
    put!(
        s,
        "the refined base is the one planned: --rapid, --joints-out and --report hold its track"
    );
    s
}

/// `  yaw 180 deg` for a turned base, nothing at yaw 0.
pub fn yaw_text(yaw_deg: f64) -> String {
    if yaw_deg == 0.0 {
        String::new()
    } else {
        format!("  yaw {yaw_deg} deg")
    }
}

/// The best base, its criteria, gun speed and clearance.
fn best_text(p: &Plan, cell: Option<&Cell>, set: &str) -> String {
    let mut s = String::new();
    let Some(b) = p.best() else {
        put!(
            s,
            "best base (robot frame origin, F1): none feasible among the {} candidates of {set}",
            p.counts.distinct
        );
        return s;
    };
    let pos = b.candidate.position_mm;
    put!(
        s,
        "best base (robot frame origin, F1): {:.1} {:.1} {:.1} mm{}  xi* {:.4}",
        pos.x,
        pos.y,
        pos.z,
        yaw_text(b.candidate.yaw_deg),
        b.feasible.xi_star
    );
    put!(s, "xi* ranks the feasible bases: lower is better");
    put!(
        s,
        "criteria {}",
        numbered("xi", b.feasible.track.xi.values())
    );
    if let Some(sp) = &b.feasible.speed {
        put!(s, "{}", speed_text(sp));
    }
    if let Some(m) = &p.best_margins {
        put!(s, "{}", margins_text(m, b.feasible.speed.as_ref()));
    }
    if let (Some(c), Some(cell)) = (&p.best_clearance, cell) {
        put!(s, "{}", clearance_text(c, cell));
    }
    s
}

/// A track's smallest clearance, and between what.
fn clearance_text(c: &Clearance, cell: &Cell) -> String {
    let n = names::contact(cell, &c.contact());
    format!(
        "clearance {:.1} mm (at least {:.0} asked): {} to {}, near pose {}",
        c.distance_mm,
        cell.clearance_mm(),
        n.solid,
        n.other,
        c.pose
    )
}

/// The paper's naive base, its verdict and gun speed.
fn naive_text(n: &Assessed) -> String {
    let mut s = String::new();
    put!(
        s,
        "naive base (P'c + 2500 mm n) {:.1} {:.1} {:.1}: {}",
        n.position_mm.x,
        n.position_mm.y,
        n.position_mm.z,
        match (&n.track, n.score) {
            (Err(_), _) => "infeasible".to_string(),
            (Ok(_), Some(sc)) => format!(
                "feasible, xi* {:.4}, {} candidates better",
                sc.xi_star, sc.better_candidates
            ),
            (Ok(_), None) => "feasible".to_string(),
        }
    );
    if let Some(sp) = &n.speed {
        put!(s, "  naive {}", speed_text(sp));
    }
    s
}

/// Where the axis limits come from (when a speed was shown), the stage times and the meshes'.
fn timing_text(p: &Plan, seg: &Segment) -> String {
    let mut s = String::new();
    let shown = p.ranked().any(|b| b.feasible.speed.is_some()) || p.naive.speed.is_some();
    if let (Some(axes), true) = (seg.model.axes(), shown) {
        put!(s, "axis limits: {}", axes.source);
    }
    let t = &p.timing;
    put!(
        s,
        "timing ms: setup {:.1}  prune {:.1}  ik {:.1}  rank {:.1}  speed {:.1}  {}total {:.1}",
        t.setup,
        t.prune,
        t.ik,
        t.rank,
        t.speed,
        seg.settings
            .cell
            .as_ref()
            .map_or(String::new(), |_| format!("clearance {:.1}  ", t.clearance)),
        t.total
    );
    if let Some(ms) = seg.mesh_ms {
        put!(
            s,
            "meshes read and indexed in {ms:.1} ms (not in the total)"
        );
    }
    s
}

/// One line of `--all`: index, position, status and why it failed (or its xi*).
fn candidate_line(r: &CandidateResult, cell: Option<&Cell>) -> String {
    let pos = r.candidate.position_mm;
    let [k, l, q] = r.candidate.index;
    let why = match (r.outcome.failure(), r.outcome.feasible()) {
        (Some(f), _) => failure_text(&f, cell),
        (None, Some(f)) => format!("xi* {:.4}", f.xi_star),
        (None, None) => String::new(),
    };
    format!(
        "  [{k:>2},{l:>2},{q:>2}] {:>9.1} {:>9.1} {:>9.1}{}  {:<16} {why}\n",
        pos.x,
        pos.y,
        pos.z,
        yaw_text(r.candidate.yaw_deg),
        name_of(&r.outcome.status())
    )
}

/// `pose N: <the rule broken>`, for people.
pub fn failure_text(f: &Failure, cell: Option<&Cell>) -> String {
    let rule = match f.reason {
        Reason::Reach => "no IK solution within the joint limits".to_string(),
        Reason::JointLimit(j) => format!("joint {} limit", j + 1),
        Reason::WristMargin => "wrist margin".to_string(),
        Reason::JointStep(j) => format!("joint {} step", j + 1),
        Reason::Prefilter => "rejected by the map".to_string(),
        Reason::RailSpeed => "the rail cannot get to a position that reaches it".to_string(),
        Reason::Configuration => {
            "no solution in the track's configuration at the stroke's start".to_string()
        }
        Reason::Collision(c) => match cell {
            Some(cell) => {
                let n = names::contact(cell, &c);
                if n.solid_is_static {
                    return format!(
                        "collision before IK: {} within the clearance of {}",
                        n.solid, n.other
                    );
                }
                format!("collision: {} within the clearance of {}", n.solid, n.other)
            }
            None => "collision".to_string(),
        },
    };
    format!("pose {}: {rule}", f.pose)
}

/// One line about a speed profile, for people.
pub fn speed_text(s: &SpeedProfile) -> String {
    format!(
        "gun speed at speed: mean {:.0} mm/s  std {:.1}  min {:.0}  below 95 % on {:.0} % of that length; \
         ramps {:.0} mm in {:.2} s; painting {:.2} s (+{:.2} s run-ups, +{:.2} s transitions){}",
        s.mean_mm_s,
        s.std_mm_s,
        s.min_mm_s,
        100.0 * s.slow_share,
        s.ramp_mm,
        s.ramp_s,
        s.time_s,
        s.run_up_s,
        s.transition_s,
        s.limiting_axis
            .map_or(String::new(), |a| format!("  limited by axis {a}"))
    )
}

/// `plan --base`'s text: feasible or why not, and its xi* against the grid.
pub fn given_base_text(
    given: &Assessed,
    yaw_deg: f64,
    grid: Option<&Plan>,
    cell: Option<&Cell>,
) -> String {
    let mut s = String::new();
    let p = given.position_mm;
    let yaw = yaw_text(yaw_deg);
    match &given.track {
        Ok(t) => put!(
            s,
            "base {:.1} {:.1} {:.1} mm{yaw}: feasible; criteria {}",
            p.x,
            p.y,
            p.z,
            numbered("xi", t.xi.values())
        ),
        Err(f) => put!(
            s,
            "base {:.1} {:.1} {:.1} mm{yaw}: infeasible ({})",
            p.x,
            p.y,
            p.z,
            failure_text(f, cell)
        ),
    }
    match (grid, given.score) {
        (Some(g), Some(sc)) => put!(
            s,
            "xi* {:.4} against the grid's {} feasible candidates ({} better)",
            sc.xi_star,
            g.counts.feasible,
            sc.better_candidates
        ),
        (Some(_), None) if given.track.is_ok() => {
            put!(
                s,
                "no xi*: the grid has no feasible candidate to normalise against"
            )
        }
        (None, _) if given.track.is_ok() => put!(
            s,
            "no xi*: xi* compares a base with a feasible set; give --grid K,L,Q or --candidates SET to score this base against that set's feasible bases"
        ),
        _ => {}
    }
    if let Some(m) = &given.margins {
        put!(s, "{}", margins_text(m, given.speed.as_ref()));
    }
    if let (Some(c), Some(cell)) = (&given.clearance, cell) {
        put!(s, "{}", clearance_text(c, cell));
    }
    s
}
