//! `basepos cover`: the fewest base stations for a surface too large for one base, with a path
//! for each (docs/method.md section 11). Exit status as `check`'s: 0 when one station paints
//! everything, 1 when it takes more (or some poses cannot be painted at all).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use basepos_kinematics::Pose;
use basepos_outfile::escape::shell_word;
use basepos_planner::cover::{CoverSettings, Station, cover};
use basepos_planner::{Order, Prefilter, SurfacePoint, plan};
use clap::Args;
use serde::Serialize;

use crate::map_cmd::map_for;
use crate::output::{Base, PlanOut, Speeds, to_json};
use crate::segment::{SegmentArgs, SpeedArg, load_segment};
use crate::{Format, Outcome};

#[cfg(test)]
use schemars::JsonSchema;

/// `basepos cover` options.
#[derive(Args)]
pub struct CoverArgs {
    #[command(flatten)]
    pub segment: SegmentArgs,
    /// Poses within this distance of a cut (mm) belong to both sides, for spray overlap.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "MM",
        allow_negative_numbers = true
    )]
    pub overlap: f64,
    /// Write each station's path (a CSV that `plan` reads), its `plan` JSON and, for a path, its
    /// RAPID module here.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    #[command(flatten)]
    pub speed: SpeedArg,
}

/// A station's base.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct StationBase {
    #[serde(flatten)]
    base: Base,
    /// Its xi* in the station's own plan (`null` for a target-set station whose own plan finds
    /// no base: the base is then the pool base that reaches its targets).
    xi_star: Option<f64>,
}

/// One station of `cover`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct StationOut {
    /// The poses it paints: 0-based indices into the input, in input order.
    poses: Vec<usize>,
    /// Its base.
    base: StationBase,
    /// Its path file under `--out-dir` (`null` without).
    path_file: Option<String>,
}

/// Wall time of `cover`, milliseconds.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CoverTiming {
    /// Everything but writing the files.
    pub total: f64,
}

/// `basepos cover --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct CoverOut {
    /// Stations in visiting order (the least platform travel).
    stations: Vec<StationOut>,
    /// Number of stations.
    count: usize,
    /// A lower bound on the number of stations: poses that no base of the candidate pool
    /// reaches together, by the map.
    lower_bound: usize,
    /// Whether `count` equals `lower_bound` (then it is minimal over the pool).
    minimal: bool,
    /// Poses no station paints (0-based).
    uncovered: Vec<usize>,
    /// Platform travel through the stations in order, mm.
    travel_mm: f64,
    /// Wall time, ms.
    timing_ms: CoverTiming,
}

/// The columns of a patch file and how each point's row is written.
enum Rows<'a> {
    /// A CSV input: its header, the index of its stroke column (if any), its lines.
    Csv {
        header: String,
        stroke_column: Option<usize>,
        lines: Vec<&'a str>,
    },
    /// A point cloud: rows `x,y,z,nx,ny,nz` in mm.
    Cloud,
}

impl Rows<'_> {
    fn header(&self) -> String {
        match self {
            Rows::Csv {
                header,
                stroke_column: Some(_),
                ..
            } => header.clone(),
            Rows::Csv { header, .. } => format!("{header},stroke"),
            Rows::Cloud => "x,y,z,nx,ny,nz".into(),
        }
    }

    fn row(&self, p: &SurfacePoint) -> String {
        match self {
            Rows::Csv {
                stroke_column,
                lines,
                ..
            } => {
                let fields: Vec<&str> =
                    lines[p.line - 1].trim().split(',').map(str::trim).collect();
                let stroke = p.stroke.to_string();
                match stroke_column {
                    Some(k) => fields
                        .iter()
                        .enumerate()
                        .map(|(i, f)| if i == *k { stroke.as_str() } else { f })
                        .collect::<Vec<_>>()
                        .join(","),
                    None => format!("{},{stroke}", fields.join(",")),
                }
            }
            Rows::Cloud => {
                let t = p.frame.translation.vector;
                let n = p.frame.rotation * nalgebra::Vector3::z();
                format!("{},{},{},{},{},{}", t.x, t.y, t.z, n.x, n.y, n.z)
            }
        }
    }
}

/// The option words that reproduce the segment settings for `plan` on a station's file.
fn plan_options(a: &SegmentArgs, targets: bool) -> String {
    let mut o = format!(
        "--standoff {} --grid {} --radii {} --max-joint-step {} --spray {}",
        a.standoff,
        shell_word(a.grid_text().as_ref()),
        shell_word(a.radii.as_ref()),
        a.max_joint_step,
        format!("{:?}", a.spray).to_lowercase()
    );
    if let Some(p) = &a.platform {
        o.push_str(&format!(
            " {}",
            shell_word(format!("--platform={p}").as_ref())
        ));
    }
    if let Some(m) = a.mount {
        o.push_str(&format!(" --mount {}", format!("{m:?}").to_lowercase()));
    }
    if targets {
        o.push_str(" --targets");
    }
    // The collision check, so that the station is planned among the same solids.
    for (flag, files) in [("--part", &a.part), ("--obstacle", &a.obstacle)] {
        for f in files.iter() {
            o.push_str(&format!(" {flag} {}", shell_word(f.as_os_str())));
        }
    }
    if !(a.part.is_empty() && a.obstacle.is_empty()) || a.self_collision {
        o.push_str(&format!(
            " --clearance {} --mesh-units {}",
            a.clearance,
            format!("{:?}", a.mesh_units).to_lowercase()
        ));
    }
    if a.self_collision {
        o.push_str(" --self-collision");
    }
    o
}

/// Runs `basepos cover`.
pub fn run(a: CoverArgs) -> Result<Outcome> {
    if !(a.overlap.is_finite() && a.overlap >= 0.0) {
        bail!(
            "--overlap {}: must be a non-negative number of mm",
            a.overlap
        );
    }
    let seg = load_segment(&a.segment)?;
    let map = map_for(&seg.model, a.segment.map.as_deref())?;
    let allows = |p: &Pose| map.allows(p);
    let found = cover(
        &seg.model,
        &seg.points,
        &seg.settings,
        &CoverSettings {
            overlap_mm: a.overlap,
        },
        Some(&allows),
    );
    let targets = seg.settings.track.order == Order::Targets;
    let files = match &a.out_dir {
        None => vec![None; found.stations.len()],
        Some(dir) => write_stations(dir, &a, &seg, &found.stations, targets, &allows)?
            .into_iter()
            .map(Some)
            .collect(),
    };
    let out = CoverOut {
        stations: found
            .stations
            .iter()
            .zip(&files)
            .map(|(s, f)| StationOut {
                poses: s.poses.clone(),
                base: StationBase {
                    base: Base::from(&s.base),
                    xi_star: s.xi_star.is_finite().then_some(s.xi_star),
                },
                path_file: f.as_ref().map(|p| p.display().to_string()),
            })
            .collect(),
        count: found.stations.len(),
        lower_bound: found.lower_bound,
        minimal: found.lower_bound == found.stations.len(),
        uncovered: found.uncovered.clone(),
        travel_mm: found.travel_mm,
        timing_ms: CoverTiming {
            total: found.timing_ms,
        },
    };
    let mut t = String::new();
    put!(
        t,
        "{} station(s) for {} poses ({}; lower bound {}), platform travel {:.0} mm ({:.0} ms)",
        out.count,
        seg.points.len(),
        if out.minimal {
            "minimal"
        } else {
            "not proven minimal"
        },
        out.lower_bound,
        out.travel_mm,
        found.timing_ms
    );
    for (k, (s, f)) in found.stations.iter().zip(&files).enumerate() {
        let p = s.base.position_mm;
        put!(
            t,
            "  station {:>2}: {:>4} poses  base {:.1} {:.1} {:.1} mm  index {:?}  xi* {}{}",
            k + 1,
            s.poses.len(),
            p.x,
            p.y,
            p.z,
            s.base.index,
            if s.xi_star.is_finite() {
                format!("{:.4}", s.xi_star)
            } else {
                "-".into()
            },
            f.as_ref()
                .map_or(String::new(), |f| format!("  {}", f.display()))
        );
    }
    if !found.uncovered.is_empty() {
        put!(
            t,
            "  {} poses cannot be painted from any base: {:?}",
            found.uncovered.len(),
            found.uncovered
        );
    }
    if let Some(path) = &a.segment.report {
        let stations = found
            .stations
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let xi = s.xi_star.is_finite().then_some(s.xi_star);
                let label = format!("station {}", k + 1);
                let (poses, base) = (s.poses.clone(), s.base.position_mm);
                crate::report::station(&seg, label, poses, &s.points, base, xi)
            })
            .collect();
        let answer = basepos_report::Answer::Cover {
            cover: &found,
            stations,
        };
        crate::report::write(path, &seg, t.clone(), answer)?;
    }
    match a.segment.format {
        Format::Json => say!("{}", to_json(&out)),
        Format::Text => crate::emit(&t),
    }
    Ok(if found.stations.len() == 1 && found.uncovered.is_empty() {
        Outcome::Done
    } else {
        Outcome::Infeasible
    })
}

/// Writes `station_NN.csv` (the station's path, which `plan` reads with the same options) and
/// `station_NN.plan.json` (that plan) for each station; returns the path files.
fn write_stations(
    dir: &Path,
    cover_args: &CoverArgs,
    seg: &crate::segment::Segment,
    stations: &[Station],
    targets: bool,
    prefilter: &dyn Prefilter,
) -> Result<Vec<PathBuf>> {
    let args = &cover_args.segment;
    let text;
    let rows = if seg.is_pcd {
        Rows::Cloud
    } else {
        text =
            std::fs::read_to_string(&args.path).with_context(|| args.path.display().to_string())?;
        let lines: Vec<&str> = text.lines().collect();
        let header = lines
            .iter()
            .map(|l| l.trim().trim_start_matches('\u{feff}'))
            .find(|l| !l.is_empty() && !l.starts_with('#'))
            .unwrap_or_default()
            .to_string();
        let stroke_column = header
            .split(',')
            .position(|h| h.trim().eq_ignore_ascii_case("stroke"));
        Rows::Csv {
            header,
            stroke_column,
            lines,
        }
    };
    // A cloud's stations are written in mm, the CSV default; a CSV's keep the unit asked.
    let units = match args.units {
        Some(u) if !seg.is_pcd => format!(" --units {}", format!("{u:?}").to_lowercase()),
        _ => String::new(),
    };
    let options = plan_options(args, targets || seg.is_pcd) + &units;
    let command = crate::command_line();
    let mut files = Vec::new();
    for (k, s) in stations.iter().enumerate() {
        let file = dir.join(format!("station_{:02}.csv", k + 1));
        let mut csv = format!(
            "# Station {} of {}, {} poses of the input, written by: {command}\n# Plan it with: basepos plan {} {options}\n{}\n",
            k + 1,
            stations.len(),
            s.poses.len(),
            shell_word(file.as_os_str()),
            rows.header()
        );
        for p in &s.points {
            csv.push_str(&rows.row(p));
            csv.push('\n');
        }
        basepos_outfile::write_bytes(&file, csv.as_bytes())
            .map_err(|e| anyhow::anyhow!("--out-dir {e}"))?;
        let p = plan(&seg.model, &s.points, &seg.settings, Some(prefilter));
        let json = to_json(&PlanOut::new(
            &p,
            10,
            false,
            &Speeds::default(),
            seg.settings.cell.as_deref(),
        )) + "\n";
        let plan_file = dir.join(format!("station_{:02}.plan.json", k + 1));
        basepos_outfile::write_bytes(&plan_file, json.as_bytes())
            .map_err(|e| anyhow::anyhow!("--out-dir {e}"))?;
        // A path station's robot program (a target set has no order to program).
        if let (Some(b), false) = (p.best(), targets) {
            let strokes = basepos_planner::plan::strokes_of(&s.points);
            let origin = format!("{command}, station {}", k + 1);
            let module = crate::rapid::Program {
                name: &format!("Station{:02}", k + 1),
                origin: &origin,
                model: &seg.model,
                base_mm: b.candidate.position_mm,
                joints: &b.track.as_ref().expect("feasible").joints,
                strokes: &strokes,
                speed_mm_s: cover_args.speed.mm_s,
            }
            .module();
            basepos_outfile::write_bytes(
                &dir.join(format!("station_{:02}.mod", k + 1)),
                module.as_bytes(),
            )
            .map_err(|e| anyhow::anyhow!("--out-dir {e}"))?;
        }
        files.push(file);
    }
    Ok(files)
}
