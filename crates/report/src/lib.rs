//! One self-contained HTML file that shows a plan, a check or a cover (docs/report.md): a 3-D
//! view of the path, the meshes, the candidates and the robot (a canvas drawn by a few hundred
//! lines of our own JavaScript, no library, no network), the joints and the gun speed along
//! the path (inline SVG), the criteria of the best candidates, and the text summary with the
//! command that made it. The file is polyglot XHTML: it parses as HTML and as XML.
//!
//! Libraries do not write files: [`render`] returns the text.

#![forbid(unsafe_code)]

mod booth;
pub mod names;
mod palette;
mod plot;
mod tables;
mod view;

pub use booth::{BoothReport, render_booth};
pub use palette::{PALETTE, Palette};
use tables::answer_tables;
use view::{DefaultView, view_section};

use basepos_collision::{Cell, Scene};
use basepos_kinematics::segment_in;
use basepos_kinematics::{Pose, Robot};
use basepos_planner::candidates::CandidateSet;
use basepos_planner::check::{SegmentCheck, Verdict};
use basepos_planner::cover::Cover;
use basepos_planner::plan::{Plan, Refined, Status};
use basepos_planner::{SurfacePoint, Track, gun_poses};
use nalgebra::{Translation3, Vector3};
use serde::Serialize;

/// Most mesh triangles the 3-D view draws; larger meshes are thinned evenly (and say so).
pub const MAX_DRAWN_TRIANGLES: usize = 30_000;

/// A base with the track painted from it (a plan's best, a run of a check, a cover station).
#[derive(Debug, Clone)]
pub(crate) struct StationView {
    /// Label in the view and the tables.
    pub label: String,
    /// The poses it paints (indices into the segment).
    pub poses: Vec<usize>,
    /// The base position in F0, mm.
    pub base_mm: Vector3<f64>,
    /// The base yaw about F0's z axis, degrees.
    pub yaw_deg: f64,
    /// Its track over `poses`, when known.
    pub track: Option<Track>,
    /// Its xi* within its own plan.
    pub xi_star: Option<f64>,
    /// On a pass painted on the move: the base at each pose, seen from the part, mm.
    pub moving_bases_mm: Option<Vec<Vector3<f64>>>,
}

/// What the report shows: the planner's answer as it came.
pub enum Answer<'a> {
    /// `basepos plan`: the candidates, the best and naive bases (with their gun speed), the
    /// criteria.
    Plan {
        /// The plan.
        plan: &'a Plan,
        /// How many ranked candidates the criteria view shows.
        top: usize,
        /// The refined base (`plan --refine`): shown, plotted and drawn instead of the grid's
        /// best, as the files written are its.
        refined: Option<&'a Refined>,
    },
    /// `basepos check`: the verdict and the runs.
    Check(&'a SegmentCheck),
    /// `basepos cover`: the stations and the platform route.
    Cover(&'a Cover),
}

impl Answer<'_> {
    /// The command's name.
    fn kind(&self) -> &'static str {
        match self {
            Answer::Plan { .. } => "plan",
            Answer::Check(_) => "check",
            Answer::Cover(_) => "cover",
        }
    }

    /// The bases of the answer with their tracks: the best, the check's base or runs, the
    /// cover's stations; `n` poses in the segment.
    fn stations(&self, n: usize) -> Vec<StationView> {
        match self {
            Answer::Plan {
                refined: Some(r), ..
            } => vec![StationView {
                label: "refined".into(),
                poses: (0..n).collect(),
                base_mm: r.position_mm,
                yaw_deg: r.yaw_deg,
                track: Some(r.track.clone()),
                xi_star: Some(r.xi_star),
                moving_bases_mm: None,
            }],
            Answer::Plan { plan, .. } => plan
                .best()
                .map(|b| StationView {
                    label: "best".into(),
                    poses: (0..n).collect(),
                    base_mm: b.candidate.position_mm,
                    yaw_deg: b.candidate.yaw_deg,
                    track: Some(b.feasible.track.clone()),
                    xi_star: Some(b.feasible.xi_star),
                    moving_bases_mm: b.feasible.motion.as_ref().map(|m| {
                        let offsets = m.part_offset_mm.as_ref();
                        let at = |i: usize| offsets.map_or(m.base_mm[i], |o| m.base_mm[i] - o[i]);
                        (0..m.base_mm.len()).map(at).collect()
                    }),
                })
                .into_iter()
                .collect(),
            Answer::Check(check) => match &check.verdict {
                Verdict::Feasible { witness, track } => vec![StationView {
                    label: "the base".into(),
                    poses: (0..n).collect(),
                    base_mm: witness.position_mm,
                    yaw_deg: witness.yaw_deg,
                    track: Some(track.clone()),
                    xi_star: None,
                    moving_bases_mm: None,
                }],
                Verdict::Infeasible { .. } => check
                    .runs()
                    .iter()
                    .enumerate()
                    .map(|(k, r)| StationView {
                        label: format!("run {}", k + 1),
                        poses: (r.first..=r.last).collect(),
                        base_mm: r.best.position_mm,
                        yaw_deg: r.best.yaw_deg,
                        track: Some(r.track.clone()),
                        xi_star: Some(r.xi_star),
                        moving_bases_mm: None,
                    })
                    .collect(),
            },
            Answer::Cover(cover) => cover
                .stations
                .iter()
                .enumerate()
                .map(|(k, s)| StationView {
                    label: format!("station {}", k + 1),
                    poses: s.poses.clone(),
                    base_mm: s.base.position_mm,
                    yaw_deg: s.base.yaw_deg,
                    track: s.track.clone(),
                    xi_star: s.xi_star,
                    moving_bases_mm: None,
                })
                .collect(),
        }
    }
}

/// Everything a report needs.
pub struct Report<'a> {
    /// The command line that made it, as typed.
    pub command: String,
    /// The command's text answer.
    pub summary: String,
    /// The robot.
    pub model: &'a Robot,
    /// The segment's points.
    pub points: &'a [SurfacePoint],
    /// Gun standoff, mm.
    pub standoff_mm: f64,
    /// Strokes of the segment.
    pub strokes: &'a [std::ops::Range<usize>],
    /// The cell, when meshes were given.
    pub cell: Option<&'a Cell>,
    /// Where the candidates came from (its region is drawn).
    pub candidates: CandidateSet,
    /// The answer.
    pub answer: Answer<'a>,
}

#[derive(Serialize)]
pub(crate) struct Drawn {
    /// `plan`, `check` or `cover`.
    pub(crate) kind: &'static str,
    /// The default camera.
    pub(crate) view: DefaultView,
    palette: &'static Palette,
    poses: Vec<[f64; 6]>,
    standoff: f64,
    strokes: Vec<[usize; 2]>,
    pub(crate) meshes: Vec<DrawnMesh>,
    statuses: Vec<Status>,
    pub(crate) candidates: Option<Vec<[f64; 5]>>,
    pub(crate) bases: Vec<DrawnBase>,
    stations: Vec<DrawnStation>,
    route: Vec<[f64; 3]>,
    /// The candidate region's edges (a box grid's box, a rail), as pairs of points.
    region: Vec<[[f64; 3]; 2]>,
    tracks: Vec<DrawnTrack>,
    /// The robot's hulls: per solid (in the solids' order), its corners in its frame, flat
    /// (empty for a capsule).
    hulls: Vec<Vec<f32>>,
}

#[derive(Serialize)]
pub(crate) struct DrawnMesh {
    pub(crate) name: String,
    role: &'static str,
    pub(crate) triangles: usize,
    pub(crate) drawn: usize,
    tri: Vec<f32>,
}

#[derive(Serialize)]
struct DrawnBase {
    at: [f64; 3],
    kind: &'static str,
    label: String,
    station: usize,
}

#[derive(Serialize)]
struct DrawnStation {
    poses: Vec<usize>,
}

#[derive(Serialize)]
struct DrawnTrack {
    label: String,
    poses: Vec<usize>,
    /// Per pose, the chain's frame origins in F0, flat.
    chain: Vec<Vec<f32>>,
    /// Per pose, the solids as `[ax, ay, az, bx, by, bz, r]`, flat.
    capsules: Vec<Vec<f32>>,
    /// Per pose, each solid's frame in F0 as its rotation (by columns) and origin, 12 numbers
    /// a solid, flat: where its hull is drawn (empty when no solid has a hull).
    frames: Vec<Vec<f32>>,
}

/// The JSON name of a status (`feasible`, ...).
fn status_name(s: Status) -> String {
    serde_json::to_value(s)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}

fn xyz(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Text for XML and HTML alike: markup characters as entities, and control characters
/// (which XML does not allow) shown as `\u{..}`; line breaks stay.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' => out.push('\n'),
            c if c.is_control() => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
            c => out.push(c),
        }
    }
    out
}

fn meshes(scene: Option<&Scene>) -> Vec<DrawnMesh> {
    let Some(scene) = scene else {
        return Vec::new();
    };
    let total: usize = scene.objects.iter().map(|o| o.triangles).sum();
    let stride = total.div_ceil(MAX_DRAWN_TRIANGLES).max(1);
    scene
        .objects
        .iter()
        .map(|o| {
            let mut tri = Vec::new();
            let mut drawn = 0;
            for i in (0..o.triangles).step_by(stride) {
                for v in o.triangle(i as u32) {
                    tri.extend([v.x as f32, v.y as f32, v.z as f32]);
                }
                drawn += 1;
            }
            DrawnMesh {
                name: o.name.clone(),
                role: o.role.name(),
                triangles: o.triangles,
                drawn,
                tri,
            }
        })
        .collect()
}

/// Each solid's hull corners in its frame, flat (empty for a capsule).
fn drawn_hulls(model: &Robot) -> Vec<Vec<f32>> {
    let solids = model.solids().map_or(&[][..], |s| &s.solids);
    solids
        .iter()
        .map(|s| {
            s.hull_mm
                .iter()
                .flat_map(|p| [p.x, p.y, p.z].map(|v| v as f32))
                .collect()
        })
        .collect()
}

fn drawn_track(model: &Robot, label: &str, s: &StationView) -> Option<DrawnTrack> {
    let track = s.track.as_ref()?;
    let model = &model.with_base_yaw(s.yaw_deg);
    let base = Pose::from_parts(Translation3::from(s.base_mm), *model.mount());
    let mut chain = Vec::with_capacity(track.joints.len());
    let mut capsules = Vec::with_capacity(track.joints.len());
    let mut solid_frames = Vec::with_capacity(track.joints.len());
    for (i, q) in track.joints.iter().enumerate() {
        let moved = s
            .moving_bases_mm
            .as_ref()
            .map(|b| Pose::from_parts(Translation3::from(b[i]), *model.mount()));
        let frames = model.solid_frames(moved.as_ref().unwrap_or(&base), q);
        chain.push(
            frames
                .chain
                .iter()
                .flat_map(|f| {
                    let t = f.translation.vector;
                    [t.x as f32, t.y as f32, t.z as f32]
                })
                .collect(),
        );
        let (mut c, mut f) = (Vec::new(), Vec::new());
        let solids = model.solids().map_or(&[][..], |s| &s.solids);
        let any_hull = solids.iter().any(|s| !s.hull_mm.is_empty());
        for solid in solids {
            let [a, b] = segment_in(&frames, solid);
            c.extend([a.x, a.y, a.z, b.x, b.y, b.z, solid.radius_mm].map(|v| v as f32));
            if any_hull {
                let frame = frames.of(solid);
                f.extend(frame.rotation.matrix().iter().map(|v| *v as f32));
                f.extend(frame.translation.vector.iter().map(|v| *v as f32));
            }
        }
        capsules.push(c);
        solid_frames.push(f);
    }
    Some(DrawnTrack {
        label: label.to_string(),
        poses: s.poses.clone(),
        chain,
        capsules,
        frames: solid_frames,
    })
}

/// The edges of a candidate set's region: a box grid's twelve box edges, a rail's one line;
/// none for the cone grid and a file.
fn region_edges(set: &CandidateSet) -> Vec<[[f64; 3]; 2]> {
    match set {
        CandidateSet::Lattice { region, .. } => {
            let (lo, hi) = (region.min_mm, region.max_mm);
            let corner = |m: usize| [0, 1, 2].map(|k| if m >> k & 1 == 1 { hi[k] } else { lo[k] });
            (0..8usize)
                .flat_map(|m| (0..3).map(move |k| (m, m | 1 << k)))
                .filter(|(a, b)| a != b)
                .map(|(a, b)| [corner(a), corner(b)])
                .collect()
        }
        CandidateSet::Rail { from_mm, to_mm, .. } => vec![[xyz(from_mm), xyz(to_mm)]],
        CandidateSet::Cone | CandidateSet::Listed(_) => Vec::new(),
    }
}

/// A plan's candidates as `[x, y, z, status, xi* over the largest (-1 if not feasible)]`.
fn drawn_candidates(plan: &Plan) -> Vec<[f64; 5]> {
    let max = plan
        .ranked()
        .map(|b| b.feasible.xi_star)
        .fold(0.0f64, f64::max)
        .max(1e-12);
    plan.results()
        .iter()
        .map(|c| {
            let p = c.candidate.position_mm;
            let st = c.outcome.status();
            let s = Status::ALL.iter().position(|s| *s == st).unwrap_or(0);
            let x = c.outcome.feasible().map_or(-1.0, |f| f.xi_star / max);
            [p.x, p.y, p.z, s as f64, x]
        })
        .collect()
}

fn scene_of(r: &Report) -> Drawn {
    let guns = gun_poses(r.points, r.standoff_mm);
    let poses = guns
        .iter()
        .map(|g| {
            let t = g.0.translation.vector;
            let z = g.0.rotation * Vector3::z();
            [t.x, t.y, t.z, z.x, z.y, z.z]
        })
        .collect();
    let mut d = Drawn {
        kind: r.answer.kind(),
        view: DefaultView::fit(&[], &[], &[]),
        palette: &PALETTE,
        poses,
        standoff: r.standoff_mm,
        strokes: r.strokes.iter().map(|s| [s.start, s.end]).collect(),
        meshes: meshes(r.cell.map(|c| c.scene())),
        statuses: Status::ALL.to_vec(),
        candidates: None,
        bases: Vec::new(),
        stations: Vec::new(),
        route: Vec::new(),
        tracks: Vec::new(),
        region: region_edges(&r.candidates),
        hulls: drawn_hulls(r.model),
    };
    let stations = r.answer.stations(r.points.len());
    match &r.answer {
        Answer::Plan { plan, .. } => {
            d.candidates = Some(drawn_candidates(plan));
            for s in &stations {
                d.bases.push(DrawnBase {
                    at: xyz(&s.base_mm),
                    kind: "best",
                    label: s.label.clone(),
                    station: 0,
                });
                d.tracks
                    .extend(drawn_track(r.model, &format!("{} base", s.label), s));
            }
            d.bases.push(DrawnBase {
                at: xyz(&plan.naive.position_mm),
                kind: "naive",
                label: "naive".into(),
                station: 0,
            });
        }
        Answer::Check(_) | Answer::Cover(_) => {
            for (k, s) in stations.iter().enumerate() {
                d.bases.push(DrawnBase {
                    at: xyz(&s.base_mm),
                    kind: "station",
                    label: s.label.clone(),
                    station: k,
                });
                d.stations.push(DrawnStation {
                    poses: s.poses.clone(),
                });
                d.tracks.extend(drawn_track(r.model, &s.label, s));
            }
            if matches!(r.answer, Answer::Cover(_)) {
                d.route = stations.iter().map(|s| xyz(&s.base_mm)).collect();
            }
        }
    }
    let bases: Vec<[f64; 3]> = d.bases.iter().map(|b| b.at).collect();
    let robot: Vec<[f64; 3]> =
        d.tracks
            .first()
            .and_then(|t| t.chain.first())
            .map_or(Vec::new(), |c| {
                c.chunks(3)
                    .map(|p| [p[0], p[1], p[2]].map(f64::from))
                    .collect()
            });
    d.view = DefaultView::fit(&d.poses, &bases, &robot);
    d
}

/// JSON that may sit inside a `<script>` and a CDATA section: no `</` and no `]]>` (both can
/// only occur within strings, where `\/` and `\u003e` mean the same).
fn script_safe_json<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v)
        .expect("the scene serialises")
        .replace("</", "<\\/")
        .replace("]]>", "]]\\u003e")
}

const STYLE: &str = include_str!("style.css");
const VIEW_JS: &str = include_str!("view.js");

/// The HTML text of the report.
pub fn render(r: &Report) -> String {
    let kind = r.answer.kind();
    let scene = scene_of(r);
    let mut body = String::new();
    body.push_str(&format!(
        "<h1>basepos {kind}</h1>\n<p class=\"command\"><code>{}</code></p>\n",
        escape(&r.command)
    ));
    body.push_str(&view_section(&scene));
    body.push_str(&answer_tables(r));
    body.push_str("<section id=\"plots\">\n<h2>Along the path</h2>\n");
    let tracks = r.answer.stations(r.points.len());
    if tracks.iter().all(|t| t.track.is_none()) {
        body.push_str("<p>No feasible track: nothing to plot.</p>\n");
    }
    body.push_str(&plot::joints(r.model, r.points.len(), &tracks));
    if let Answer::Plan { plan, top, refined } = &r.answer {
        let speed = match refined {
            Some(r) => r.speed.as_ref(),
            None => plan.best().and_then(|b| b.feasible.speed.as_ref()),
        };
        body.push_str(&plot::speed(
            speed,
            plan.naive.speed.as_ref(),
            plan.naive.track.is_ok(),
        ));
        if let Some(m) = plan.best().and_then(|b| b.feasible.motion.as_deref()) {
            body.push_str(&plot::rail(m));
        }
        body.push_str(&plot::criteria(plan, *top));
    }
    body.push_str("</section>\n");
    body.push_str(&format!(
        "<section id=\"summary\">\n<h2>Summary</h2>\n<pre>{}</pre>\n</section>\n",
        escape(&r.summary)
    ));
    format!(
        "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n\
         <meta charset=\"utf-8\"/>\n<title>basepos {kind}: {}</title>\n<style>\n{STYLE}</style>\n\
         </head>\n<body>\n{body}<script>//<![CDATA[\nconst DATA = {};\n//END DATA\n{VIEW_JS}//]]></script>\n\
         </body>\n</html>\n",
        escape(&r.command),
        script_safe_json(&scene),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_json_cannot_end_its_script_or_cdata() {
        let v = serde_json::json!({"name": "a</script>]]>b", "n": [1.5, 2]});
        let s = script_safe_json(&v);
        assert!(!s.contains("</") && !s.contains("]]>"), "{s}");
        let back: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(back, v);
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
    }
}
