//! `basepos plan`: the best base position for a path segment (method sections 2, 4-7 and 10).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use basepos_kinematics::Model;
use basepos_kinematics::pose::rotation_from_ypr;
use basepos_planner::plan::{CandidateResult, Plan};
use basepos_planner::{
    ConeGridSpec, PlanSettings, PlatformBox, Prefilter, SurfacePoint, TrackSettings, parse_path,
    plan,
};
use clap::{Args, ValueEnum};
use nalgebra::Vector3;
use serde_json::{Value, json};

use crate::map_cmd::map_for;
use crate::robot_cmd::load_robot;
use crate::{Format, Outcome};

/// How the robot hangs on its carriage.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Mount {
    /// Standing, F1 axes as F0's.
    Upright,
    /// Hanging from the rail carriage: F1 turned 180 degrees about x.
    Inverted,
}

/// Options shared by `plan` and `check`.
#[derive(Args)]
pub struct SegmentArgs {
    /// Path segment: CSV with x,y,z,yaw,pitch,roll (mm, degrees, cell frame F0) or
    /// x,y,z,qw,qx,qy,qz; see docs/path-format.md.
    pub path: PathBuf,
    /// Gun standoff d_gun, mm.
    #[arg(
        long,
        default_value_t = 250.0,
        value_name = "MM",
        allow_negative_numbers = true
    )]
    pub standoff: f64,
    /// Cone grid K,L,Q.
    #[arg(long, default_value = "10,20,20", value_name = "K,L,Q")]
    pub grid: String,
    /// Cone radii MIN,MAX, mm.
    #[arg(
        long,
        default_value = "600,3000",
        value_name = "MIN,MAX",
        allow_hyphen_values = true
    )]
    pub radii: String,
    /// Platform motion range in F0, mm.
    #[arg(
        long,
        value_name = "XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX",
        allow_hyphen_values = true
    )]
    pub platform: Option<String>,
    /// Robot mount (default: the robot file's).
    #[arg(long, value_enum)]
    pub mount: Option<Mount>,
    /// Largest joint change between consecutive poses, degrees.
    #[arg(long, default_value_t = 30.0, value_name = "DEG")]
    pub max_joint_step: f64,
    /// Robot file (TOML); the bundled IRB 5500 when omitted.
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Reachability map file (default: the cached map of the robot, built on first use).
    #[arg(long, value_name = "FILE")]
    pub map: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
}

/// `basepos plan` options.
#[derive(Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub segment: SegmentArgs,
    /// Plain search without the reachability map.
    #[arg(long, conflicts_with = "map")]
    pub no_map: bool,
    /// How many ranked entries to print.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
    /// Also list every candidate with its status.
    #[arg(long)]
    pub all: bool,
    /// Write the best track here (CSV, one row per pose, degrees).
    #[arg(long, value_name = "FILE")]
    pub joints_out: Option<PathBuf>,
}

fn numbers<const N: usize>(text: &str, option: &str) -> Result<[f64; N]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        bail!(
            "--{option} {text}: expected {N} comma-separated numbers, found {}",
            parts.len()
        );
    }
    let mut out = [0.0f64; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse()
            .map_err(|_| anyhow::anyhow!("--{option} {text}: `{p}` is not a number"))?;
        if !o.is_finite() {
            bail!("--{option} {text}: `{p}` is not a finite number");
        }
    }
    Ok(out)
}

/// Everything a segment command needs: robot, path points and planner settings.
pub struct Segment {
    /// The robot with the asked mount.
    pub model: Model,
    /// The path points.
    pub points: Vec<SurfacePoint>,
    /// Planner settings.
    pub settings: PlanSettings,
}

/// Reads and checks the options and files of a segment command.
pub fn load_segment(a: &SegmentArgs) -> Result<Segment> {
    let [k, l, q] = numbers::<3>(&a.grid, "grid")?;
    if [k, l, q]
        .iter()
        .any(|v| v.fract() != 0.0 || *v < 0.0 || *v > 1000.0)
        || l < 1.0
        || k < 1.0
    {
        bail!(
            "--grid {}: K and L must be whole numbers from 1 to 1000, Q from 0 to 1000",
            a.grid
        );
    }
    let [r_min, r_max] = numbers::<2>(&a.radii, "radii")?;
    if r_min < 0.0 || r_max < r_min {
        bail!("--radii {}: need 0 <= MIN <= MAX", a.radii);
    }
    let platform = match &a.platform {
        None => None,
        Some(text) => {
            let v = numbers::<6>(text, "platform")?;
            if v[0] > v[1] || v[2] > v[3] || v[4] > v[5] {
                bail!("--platform {text}: each minimum must not exceed its maximum");
            }
            Some(PlatformBox {
                min_mm: Vector3::new(v[0], v[2], v[4]),
                max_mm: Vector3::new(v[1], v[3], v[5]),
            })
        }
    };
    if !a.standoff.is_finite() || a.standoff < 0.0 {
        bail!(
            "--standoff {}: must be a non-negative number of mm",
            a.standoff
        );
    }
    if !(a.max_joint_step > 0.0 && a.max_joint_step <= 360.0) {
        bail!(
            "--max-joint-step {}: must be in (0, 360] degrees",
            a.max_joint_step
        );
    }
    let mut model = load_robot(a.robot.as_deref())?;
    if let Some(m) = a.mount {
        let roll = if m == Mount::Inverted {
            std::f64::consts::PI
        } else {
            0.0
        };
        model = model.with_mount(rotation_from_ypr(0.0, 0.0, roll));
    }
    let text = std::fs::read_to_string(&a.path).with_context(|| a.path.display().to_string())?;
    let points = parse_path(&text).map_err(|e| path_error(&a.path, &e))?;
    let settings = PlanSettings {
        standoff_mm: a.standoff,
        grid: ConeGridSpec {
            k: k as usize,
            l: l as usize,
            q: q as usize,
            r_min_mm: r_min,
            r_max_mm: r_max,
        },
        platform,
        track: TrackSettings {
            max_joint_step_rad: a.max_joint_step.to_radians(),
        },
    };
    Ok(Segment {
        model,
        points,
        settings,
    })
}

/// `file:line: problem`, or `file: problem` for the file as a whole.
pub fn path_error(file: &Path, e: &basepos_planner::PathError) -> anyhow::Error {
    if e.line > 0 {
        anyhow::anyhow!("{}:{e}", file.display())
    } else {
        anyhow::anyhow!("{}: {e}", file.display())
    }
}

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn entry_json(r: &CandidateResult) -> Value {
    json!({
        "position_mm": v3(&r.candidate.position_mm),
        "index": r.candidate.index,
        "xi": r.track.as_ref().map(|t| t.xi),
        "xi_star": r.xi_star,
    })
}

fn joints_deg(r: &CandidateResult) -> Vec<Vec<f64>> {
    r.track.as_ref().map_or_else(Vec::new, |t| {
        t.joints
            .iter()
            .map(|q| q.iter().map(|v| v.to_degrees()).collect())
            .collect()
    })
}

/// The plan as the JSON object of method section 10.
pub fn plan_json(p: &Plan, top: usize, all: bool) -> Value {
    let best = p.best().map(|b| {
        let mut e = entry_json(b);
        e["joints_deg"] = json!(joints_deg(b));
        e
    });
    let c = &p.counts;
    let mut out = json!({
        "best": best,
        "weights": p.weights,
        "counts": {
            "candidates": c.candidates, "distinct": c.distinct, "outside_platform": c.outside_platform,
            "pruned_by_map": c.pruned, "ik_checked": c.ik_checked, "feasible": c.feasible,
        },
        "ranking": p.ranking.iter().take(top).map(|&i| entry_json(&p.results[i])).collect::<Vec<_>>(),
        "naive": {
            "position_mm": v3(&p.naive.position_mm),
            "feasible": p.naive.track.is_some(),
            "xi": p.naive.track.as_ref().map(|t| t.xi),
            "xi_star": p.naive.xi_star,
            "better_candidates": p.naive.better_candidates,
        },
        "timing_ms": {
            "setup": p.timing.setup, "prune": p.timing.prune, "ik": p.timing.ik,
            "rank": p.timing.rank, "total": p.timing.total,
        },
    });
    if all {
        out["candidates"] = p
            .results
            .iter()
            .map(|r| {
                let mut e = json!({"index": r.candidate.index, "position_mm": v3(&r.candidate.position_mm), "status": r.status.name()});
                if let Some(t) = &r.track {
                    e["xi"] = json!(t.xi);
                    e["xi_star"] = json!(r.xi_star);
                }
                e
            })
            .collect();
    }
    out
}

fn plan_text(p: &Plan, top: usize) -> String {
    let mut s = String::new();
    let c = &p.counts;
    match p.best() {
        None => s.push_str("best base position: none feasible\n"),
        Some(b) => {
            let t = b.track.as_ref().expect("feasible");
            let pos = b.candidate.position_mm;
            s.push_str(&format!(
                "best base position: {:.1} {:.1} {:.1} mm  index {:?}  xi* {:.4}\n",
                pos.x,
                pos.y,
                pos.z,
                b.candidate.index,
                b.xi_star.unwrap_or(0.0)
            ));
            s.push_str(&format!(
                "criteria xi1 {:.4}  xi2 {:.4}  xi3 {:.4}\n",
                t.xi[0], t.xi[1], t.xi[2]
            ));
        }
    }
    s.push_str(&format!(
        "weights  w1 {:.4}  w2 {:.4}  w3 {:.4}\n",
        p.weights[0], p.weights[1], p.weights[2]
    ));
    s.push_str(&format!(
        "candidates {} ({} distinct): outside platform {}, pruned by map {}, IK checked {}, feasible {}\n",
        c.candidates, c.distinct, c.outside_platform, c.pruned, c.ik_checked, c.feasible
    ));
    for (rank, &i) in p.ranking.iter().take(top).enumerate() {
        let r = &p.results[i];
        let pos = r.candidate.position_mm;
        s.push_str(&format!(
            "  #{:<3} {:>9.1} {:>9.1} {:>9.1} mm  index {:?}  xi* {:.4}\n",
            rank + 1,
            pos.x,
            pos.y,
            pos.z,
            r.candidate.index,
            r.xi_star.unwrap_or(0.0)
        ));
    }
    let n = &p.naive;
    s.push_str(&format!(
        "naive base (P'c + 2500 mm n) {:.1} {:.1} {:.1}: {}\n",
        n.position_mm.x,
        n.position_mm.y,
        n.position_mm.z,
        match (n.track.is_some(), n.xi_star, n.better_candidates) {
            (false, _, _) => "infeasible".to_string(),
            (true, Some(x), Some(b)) => format!("feasible, xi* {x:.4}, {b} candidates better"),
            (true, _, _) => "feasible".to_string(),
        }
    ));
    let t = &p.timing;
    s.push_str(&format!(
        "timing ms: setup {:.1}  prune {:.1}  ik {:.1}  rank {:.1}  total {:.1}\n",
        t.setup, t.prune, t.ik, t.rank, t.total
    ));
    s
}

/// Writes `text` to `path` through a temporary file and a rename.
pub fn write_atomically(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_file_name(format!(
        ".{}.tmp",
        path.file_name().and_then(|f| f.to_str()).unwrap_or("out")
    ));
    let mut f = std::fs::File::create(&tmp).with_context(|| tmp.display().to_string())?;
    f.write_all(text.as_bytes())
        .and_then(|_| f.sync_all())
        .with_context(|| tmp.display().to_string())?;
    std::fs::rename(&tmp, path).with_context(|| path.display().to_string())
}

/// Runs `basepos plan`.
pub fn run(a: PlanArgs) -> Result<Outcome> {
    let seg = load_segment(&a.segment)?;
    let map = if a.no_map {
        None
    } else {
        Some(map_for(&seg.model, a.segment.map.as_deref())?)
    };
    let allows = map
        .as_ref()
        .map(|m| move |p: &basepos_kinematics::Pose| m.allows(p));
    let p = plan(
        &seg.model,
        &seg.points,
        &seg.settings,
        allows.as_ref().map(|f| f as &dyn Prefilter),
    );
    if let Some(out) = &a.joints_out {
        let mut csv = String::from("pose,q1,q2,q3,q4,q5,q6\n");
        if let Some(b) = p.best() {
            for (i, row) in joints_deg(b).iter().enumerate() {
                let v: Vec<String> = row.iter().map(|x| format!("{x:.6}")).collect();
                csv.push_str(&format!("{i},{}\n", v.join(",")));
            }
        }
        write_atomically(out, &csv)?;
    }
    match a.segment.format {
        Format::Json => say!("{}", plan_json(&p, a.top, a.all)),
        Format::Text => crate::emit(&plan_text(&p, a.top)),
    }
    Ok(Outcome::Done)
}
