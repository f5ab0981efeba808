//! `basepos booth BOOTH.toml`: several robots on one part (docs/booth.md). Exit status 0 when
//! every pose is painted, 1 when some cannot be (they are listed), 2 for bad input.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use basepos_commands::booth::{booth_answer, load_booth, open_map_with, write_booth_modules};
use basepos_commands::output::{BoothOut, to_json};
use basepos_commands::rapid_options::RapidArg;
use basepos_commands::report_file::booth_report;
use basepos_commands::text::booth_text;
use clap::Args;

use crate::{Format, Outcome};

/// `basepos booth` options.
#[derive(Args)]
pub struct BoothArgs {
    /// The booth file (TOML, docs/booth.md); the paths in it are relative to it.
    pub file: PathBuf,
    /// Write each robot's RAPID module here (`NAME.mod`, one task each).
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Write an HTML report: the robots at their stations and the cycle's Gantt chart.
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: Format,
    /// No progress bar, and no "wrote FILE" lines.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub rapid_options: RapidArg,
}

/// Runs `basepos booth`.
pub fn run(a: BoothArgs) -> Result<Outcome> {
    crate::check_outputs(&[("--report", a.report.as_deref())])?;
    if let Some(dir) = &a.out_dir {
        basepos_commands::stations::prepare_out_dir(dir)
            .map_err(|e| anyhow::anyhow!("--out-dir {e}"))?;
    }
    let booth = crate::map_cmd::with_map_progress(|progress| {
        let open = open_map_with(&crate::notes, progress);
        load_booth(&a.file, &crate::notes, crate::progress_hook(a.quiet), &open)
    })?;
    let started = Instant::now();
    let plan = booth_answer(&booth)?;
    let ms = started.elapsed().as_secs_f64() * 1e3;
    let out = BoothOut::new(&plan, booth.file.clearance_mm, ms);
    if let Some(dir) = &a.out_dir {
        write_modules(dir, &a, &booth, &plan)?;
    }
    let works: Vec<String> = booth
        .file
        .works
        .iter()
        .map(|w| w.path.display().to_string())
        .collect();
    let text = booth_text(&out, &works);
    if let Some(path) = &a.report {
        let page = booth_report(&booth, &plan, text.clone(), crate::command_line());
        crate::write_output(path, "--report", &page)?;
    }
    match a.format {
        Format::Json | Format::Jsonl => say!("{}", to_json(&out)),
        Format::Text => crate::emit(&text),
    }
    Ok(match out.unassigned.is_empty() {
        true => Outcome::Done,
        false => Outcome::Infeasible,
    })
}

/// Each robot's module in `dir`, all or nothing; a robot without a known tool load is said.
fn write_modules(
    dir: &std::path::Path,
    a: &BoothArgs,
    booth: &basepos_commands::booth::LoadedBooth,
    plan: &basepos_commands::booth::BoothPlan,
) -> Result<()> {
    let origin = crate::command_line();
    let n = write_booth_modules(dir, booth, plan, &a.rapid_options, &origin, &crate::notes)
        .map_err(|e| anyhow::anyhow!("--out-dir {e}"))?;
    crate::wrote(&format!(
        "{n} robot programs in {} (--out-dir)",
        dir.display()
    ));
    Ok(())
}
