//! `basepos map build|info|validate|query`, and the map that `plan` and `check` use by default.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use basepos_commands::map::{
    BuildSettings, MapPrefilter, build_summary, default_map_path, prepare_cache,
};
use basepos_commands::map_queries;
use basepos_commands::robot::{Model, RobotSource, load_robot};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use crate::{Format, Outcome, count, print, seed};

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
fn build_with_progress(model: &Model, settings: &BuildSettings, out: &Path) -> Result<String> {
    let bar = map_bar();
    let map = basepos_commands::map::build_and_write(model, settings, out, &shown_on(&bar));
    bar.finish_and_clear();
    Ok(build_summary(&map?, out))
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

/// Runs `f` with a map build's progress shown (a bar on a terminal, else a line every 10 %).
pub fn with_map_progress<T>(f: impl FnOnce(basepos_commands::map::BuildProgress) -> T) -> T {
    let bar = map_bar();
    let shown = shown_on(&bar);
    let out = f(&shown);
    bar.finish_and_clear();
    out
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
    say!("{}", build_with_progress(&model, &settings, &out)?);
    Ok(())
}

/// `basepos map info`.
fn run_info(file: &Path, robot: &RobotSource, format: Format) -> Result<()> {
    let model = load_robot(robot)?;
    print(&map_queries::info(file, &model)?, format);
    Ok(())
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
    let v = map_queries::validate(file, &model, samples, seed)?;
    print(&v.printed, format);
    if v.misses > 0 {
        bail!(
            "{}: the map rejected {} reachable poses",
            file.display(),
            v.misses
        );
    }
    Ok(())
}

/// `basepos map query`.
fn run_query(file: &Path, poses: &Path, robot: &RobotSource) -> Result<()> {
    let model = load_robot(robot)?;
    crate::emit(&map_queries::query(file, poses, &model)?);
    Ok(())
}
