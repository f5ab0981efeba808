//! The progress bar of long plans, checks and covers: an indicatif bar on standard error that
//! appears once a command has run for [`SHOW_AFTER`] and only when standard error is a
//! terminal (indicatif draws nothing otherwise); none at all with `--quiet`.

use std::sync::Mutex;
use std::time::{Duration, Instant};

use basepos_planner::progress::Progress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long a command runs before its bar appears: shorter runs stay silent. The environment
/// variable `BASEPOS_PROGRESS_AFTER_MS` sets another delay (the tests use 0).
pub const SHOW_AFTER: Duration = Duration::from_secs(2);

fn show_after() -> Duration {
    std::env::var("BASEPOS_PROGRESS_AFTER_MS")
        .ok()
        .and_then(|v| v.parse().ok())
        .map_or(SHOW_AFTER, Duration::from_millis)
}

/// A bar per stage, shown after [`SHOW_AFTER`].
pub struct TerminalBar {
    started: Instant,
    after: Duration,
    bar: Mutex<Option<ProgressBar>>,
}

impl TerminalBar {
    /// A bar whose clock starts now.
    pub fn new() -> TerminalBar {
        TerminalBar {
            started: Instant::now(),
            after: show_after(),
            bar: Mutex::new(None),
        }
    }
}

impl Progress for TerminalBar {
    fn begin(&self, stage: &'static str, total: u64) {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        let template = if total > 0 {
            format!("{stage} {{wide_bar}} {{pos}}/{{len}} {{elapsed}}")
        } else {
            format!("{stage} {{spinner}} {{pos}} {{elapsed}}")
        };
        bar.set_style(ProgressStyle::with_template(&template).expect("valid template"));
        if total == 0 {
            bar.set_length(0);
        }
        let mut held = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(old) = held.replace(bar) {
            old.finish_and_clear();
        }
    }

    fn advance(&self, n: u64) {
        let held = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(bar) = held.as_ref() {
            bar.inc(n);
            if bar.is_hidden() && self.started.elapsed() >= self.after {
                bar.set_draw_target(ProgressDrawTarget::stderr());
            }
        }
    }
}

impl Drop for TerminalBar {
    fn drop(&mut self) {
        if let Some(bar) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
            bar.finish_and_clear();
        }
    }
}
