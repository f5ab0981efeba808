//! The options of `basepos plan`, checked before any work, and the segment they read: shared
//! by one plan and a batch of them.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use basepos_commands::answer::PlanOptions;
use clap::Args;

use crate::options::SegmentArgs;
use crate::segment::Segment;

/// `basepos plan` options.
#[derive(Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub segment: SegmentArgs,
    /// More path files or folders (their .csv and .pcd files): a batch, planned in one process
    /// with the robot, meshes and map loaded once; one answer per segment (with `--format
    /// json`, one JSON line each).
    #[arg(value_name = "MORE")]
    pub more: Vec<PathBuf>,
    #[command(flatten)]
    pub plan: PlanOptions,
    #[command(flatten)]
    pub rapid_options: basepos_commands::rapid_options::RapidArg,
    /// Write an ABB RAPID module for the best base (or `--base`) here (`-` for standard output).
    #[arg(long, value_name = "FILE.mod")]
    pub rapid: Option<PathBuf>,
    /// Write the best track here (CSV, one row per pose, degrees; `-` for standard output).
    #[arg(long, value_name = "FILE")]
    pub joints_out: Option<PathBuf>,
}

/// The segment of `a` read from `path`, with the plan's speed and ranking settings.
pub fn plan_segment(a: &PlanArgs, path: &Path) -> Result<Segment> {
    let mut seg = crate::load_segment(&a.segment, path)?;
    seg.settings.speed = a.plan.speed_settings(seg.settings.speed)?;
    Ok(seg)
}

impl PlanArgs {
    /// The checks before any work: the base, what goes with it, and every output writable.
    pub fn check(&self) -> Result<()> {
        self.plan.base_and_yaw()?;
        if self.plan.base.is_some() && self.segment.report.is_some() {
            bail!("--report shows a search of the cone grid; it does not go with --base");
        }
        crate::check_outputs(&[
            ("--rapid", self.rapid.as_deref()),
            ("--joints-out", self.joints_out.as_deref()),
            ("--report", self.segment.report.as_deref()),
        ])
    }
}
