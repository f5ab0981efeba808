//! `basepos map build|info|validate|query`, and the map that `plan` and `check` use by default.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use basepos_kinematics::Model;
use basepos_kinematics::pose::{pose_from_xyz_ypr, ypr_of};
use basepos_planner::parse_poses;
use basepos_reachmap::{BuildSettings, MapFile, ReachMap, count_misses};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use basepos_commands::map::{MapPrefilter, default_map_path, prepare_cache};
use basepos_commands::robot::{RobotSource, load_robot};

use crate::output::{MapGrid, MapInfoOut, MapStats, MapSteps, ValidateOut, to_json};
use crate::{Format, Outcome, count, seed};

/// Map subcommands.
#[derive(Subcommand)]
pub enum MapCommand {
    /// Build the reachability map of a robot (once per robot model).
    Build {
        /// Where to write it (default: the cache location that `plan` uses).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        #[command(flatten)]
        resolution: Resolution,
        #[command(flatten)]
        robot: RobotSource,
    },
    /// Print a map file's header: version, robot, resolution, build figures.
    Info {
        /// The map file.
        file: PathBuf,
        #[command(flatten)]
        robot: RobotSource,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: Format,
    },
    /// Count reachable flange poses the map rejects (it must be 0).
    Validate {
        /// The map file.
        file: PathBuf,
        /// Random admissible configurations to try.
        #[arg(long, default_value = "1000000", value_parser = count, allow_negative_numbers = true)]
        samples: usize,
        /// Seed of the sampler (the build samples a grid, not random values).
        #[arg(long, default_value = "20261213", value_parser = seed, allow_negative_numbers = true)]
        seed: u64,
        #[command(flatten)]
        robot: RobotSource,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: Format,
    },
    /// Answer 1 (allowed) or 0 (rejected) for flange poses in F1 (CSV x,y,z,yaw,pitch,roll).
    Query {
        /// The map file.
        file: PathBuf,
        /// Flange poses, one per line.
        #[arg(long, value_name = "POSES.csv")]
        poses: PathBuf,
        #[command(flatten)]
        robot: RobotSource,
    },
    /// Print where `plan` and `check` keep the map of the robot (built there on first use).
    Path {
        #[command(flatten)]
        robot: RobotSource,
    },
}

/// Map resolution options.
#[derive(Args)]
pub struct Resolution {
    /// Position cell side, mm.
    #[arg(long, default_value_t = BuildSettings::default().cell_mm, allow_negative_numbers = true)]
    pub cell_mm: f64,
    /// Direction cells per axis (2-32).
    #[arg(long, default_value_t = BuildSettings::default().direction_cells, value_parser = count, allow_negative_numbers = true)]
    pub direction_cells: usize,
    /// Largest step of q2 and q2 + q3, degrees.
    #[arg(long, default_value_t = BuildSettings::default().arm_step_deg, allow_negative_numbers = true)]
    pub arm_step_deg: f64,
    /// Largest step of q4 and q5, degrees.
    #[arg(long, default_value_t = BuildSettings::default().wrist_step_deg, allow_negative_numbers = true)]
    pub wrist_step_deg: f64,
}

/// The progress bar of a map build, as wide as the terminal.
fn map_bar() -> ProgressBar {
    let bar = ProgressBar::new(1);
    bar.set_style(
        // As wide as the terminal, never wider (a fixed bar wrapped at 80 columns).
        ProgressStyle::with_template("building reachability map {wide_bar} {pos}/{len} {elapsed}")
            .expect("valid template"),
    );
    bar
}

/// Builds a map with a progress bar and writes it to `out`.
fn build_with_progress(model: &Model, settings: &BuildSettings, out: &Path) -> Result<ReachMap> {
    let bar = map_bar();
    let map = basepos_commands::map::build_and_write(model, settings, out, &shown_on(&bar));
    bar.finish_and_clear();
    map
}

/// A map build's progress, shown on `bar` (on a terminal) or as a line every 10 %.
fn shown_on(bar: &ProgressBar) -> impl Fn(usize, usize) + Sync + '_ {
    let lines = crate::progress::TenthLines::new("building reachability map");
    move |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        if let Some(lines) = &lines {
            lines.update(done as u64, total as u64);
        }
    }
}

/// The prefilter of a segment command ([`basepos_commands::map::prefilter_for`]), its notes on
/// standard error and a progress bar while the cached map is built.
pub fn prefilter_for(
    model: &Model,
    explicit: Option<&Path>,
    no_map: bool,
) -> Result<Option<MapPrefilter>> {
    let bar = map_bar();
    let shown = shown_on(&bar);
    let found =
        basepos_commands::map::prefilter_for(model, explicit, no_map, &crate::notes, &shown);
    bar.finish_and_clear();
    found
}

/// Runs a map subcommand.
pub fn run(cmd: MapCommand) -> Result<Outcome> {
    match cmd {
        MapCommand::Build {
            out,
            resolution,
            robot,
        } => run_build(out, &resolution, &robot)?,
        MapCommand::Info {
            file,
            robot,
            format,
        } => run_info(&file, &robot, format)?,
        MapCommand::Validate {
            file,
            samples,
            seed,
            robot,
            format,
        } => run_validate(&file, samples, seed, &robot, format)?,
        MapCommand::Query { file, poses, robot } => run_query(&file, &poses, &robot)?,
        MapCommand::Path { robot } => {
            let model = load_robot(&robot)?;
            say!("{}", default_map_path(&model).display());
        }
    }
    Ok(Outcome::Done)
}

/// `basepos map build`.
fn run_build(out: Option<PathBuf>, r: &Resolution, robot: &RobotSource) -> Result<()> {
    let model = load_robot(robot)?;
    let settings = BuildSettings {
        cell_mm: r.cell_mm,
        direction_cells: r.direction_cells,
        arm_step_deg: r.arm_step_deg,
        wrist_step_deg: r.wrist_step_deg,
    };
    if out.as_ref().is_some_and(|o| o.as_os_str() == "-") {
        bail!("--out -: the map is a binary file; give a file name");
    }
    let out = match out {
        Some(out) => out,
        None => {
            let cached = default_map_path(&model);
            prepare_cache(&cached)?;
            cached
        }
    };
    basepos_outfile::check_writable(&out).context("--out")?;
    let map = build_with_progress(&model, &settings, &out)?;
    let s = map.stats();
    let bytes = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
    say!(
        "wrote {} ({:.1} MB): {} samples in {:.1} s, eps {:.1} mm / {:.3}",
        out.display(),
        bytes as f64 / 1e6,
        s.samples,
        s.seconds,
        s.eps_position_mm,
        s.eps_direction
    );
    Ok(())
}

/// `basepos map info`.
fn run_info(file: &Path, robot: &RobotSource, format: Format) -> Result<()> {
    let model = load_robot(robot)?;
    let f = MapFile::open(file, None)?;
    let (h, g, s, st) = (&f.header, &f.grid, f.settings(), f.stats());
    let matches = h.robot_hash == model.kinematic_hash();
    let v = MapInfoOut {
        format_version: basepos_reachmap::file::FORMAT_VERSION,
        robot_hash: format!("{:016x}", h.robot_hash),
        matches_robot: matches,
        file_bytes: f.file_bytes(),
        grid: MapGrid {
            cell_mm: g.cell_mm,
            n_r: g.n_r,
            n_z: g.n_z,
            z_min_mm: g.z_min_mm,
            direction_cells: g.n_d,
        },
        settings: MapSteps {
            arm_step_deg: s.arm_step_deg,
            wrist_step_deg: s.wrist_step_deg,
        },
        stats: MapStats {
            samples: st.samples,
            build_seconds: st.seconds,
            set_bits: st.set_bits,
            eps_position_mm: st.eps_position_mm,
            eps_direction: st.eps_direction,
        },
    };
    match format {
        Format::Json | Format::Jsonl => say!("{}", to_json(&v)),
        Format::Text => crate::emit(&info_text(&f, matches)),
    }
    Ok(())
}

/// `map info`'s text.
fn info_text(f: &MapFile, matches: bool) -> String {
    let (h, g, s, st) = (&f.header, &f.grid, f.settings(), f.stats());
    let mut t = String::new();
    put!(
        t,
        "basepos reachability map, format version {}",
        basepos_reachmap::file::FORMAT_VERSION
    );
    put!(
        t,
        "robot hash {:016x} ({})",
        h.robot_hash,
        if matches {
            "matches this robot"
        } else {
            "another robot"
        }
    );
    put!(t, "file {:.1} MB", f.file_bytes() as f64 / 1e6);
    put!(
        t,
        "grid {} x {} cells of {} mm from z = {:.0} mm, {}^3 direction cells",
        g.n_r,
        g.n_z,
        g.cell_mm,
        g.z_min_mm,
        g.n_d
    );
    put!(
        t,
        "steps: arm {} deg, wrist {} deg",
        s.arm_step_deg,
        s.wrist_step_deg
    );
    put!(
        t,
        "built from {} samples in {:.1} s; {} direction bits set; bounds {:.1} mm, {:.3}",
        st.samples,
        st.seconds,
        st.set_bits,
        st.eps_position_mm,
        st.eps_direction
    );
    t
}

/// `basepos map validate`.
fn run_validate(
    file: &Path,
    samples: usize,
    seed: u64,
    robot: &RobotSource,
    format: Format,
) -> Result<()> {
    let model = load_robot(robot)?;
    let map = ReachMap::open(file, &model)?;
    let t = std::time::Instant::now();
    let misses = count_misses(&map, &model, samples, seed);
    let ms = t.elapsed().as_secs_f64() * 1e3;
    match format {
        Format::Json | Format::Jsonl => say!(
            "{}",
            to_json(&ValidateOut {
                samples,
                misses,
                seed,
                ms,
            })
        ),
        Format::Text => {
            say!("{misses} misses in {samples} reachable poses (seed {seed}, {ms:.0} ms)")
        }
    }
    if misses > 0 {
        bail!(
            "{}: the map rejected {misses} reachable poses",
            file.display()
        );
    }
    Ok(())
}

/// `basepos map query`.
fn run_query(file: &Path, poses: &Path, robot: &RobotSource) -> Result<()> {
    let model = load_robot(robot)?;
    let map = ReachMap::open(file, &model)?;
    let text = std::fs::read_to_string(poses).with_context(|| poses.display().to_string())?;
    let rows = parse_poses(&text).map_err(|e| crate::segment::path_error(poses, &e))?;
    let mut out = String::with_capacity(rows.len() * 2);
    for r in rows {
        // Rebuild from position and angles so both column forms are read the same way.
        let t = r.frame.translation.vector;
        let pose = pose_from_xyz_ypr([t.x, t.y, t.z], ypr_of(&r.frame.rotation));
        out.push_str(if map.allows(&pose) { "1\n" } else { "0\n" });
    }
    crate::emit(&out);
    Ok(())
}
