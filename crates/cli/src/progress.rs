//! The progress bar of long plans, checks and covers: an indicatif bar on standard error that
//! appears once a command has run for [`SHOW_AFTER`] and only when standard error is a
//! terminal (indicatif draws nothing otherwise); none at all with `--quiet`. When standard
//! error is not a terminal (a log, CI), a line every 10 % instead ([`TenthLines`]).

use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use basepos_commands::progress::Progress;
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

/// Progress as lines, one each time another tenth of a stage is done once the stage has run
/// for [`SHOW_AFTER`], for a standard error that is not a terminal.
pub struct TenthLines {
    stage: Mutex<(&'static str, Instant)>,
    after: Duration,
    /// The last tenth said, + 1 (0: none yet).
    said: AtomicU64,
}

impl TenthLines {
    /// Lines for `stage`, when standard error is not a terminal.
    pub fn new(stage: &'static str) -> Option<TenthLines> {
        (!std::io::stderr().is_terminal() && !crate::quiet()).then(|| TenthLines {
            stage: Mutex::new((stage, Instant::now())),
            after: show_after(),
            said: AtomicU64::new(0),
        })
    }

    /// A new stage: its tenths are said afresh.
    fn restart(&self, stage: &'static str) {
        *self.stage.lock().unwrap_or_else(|e| e.into_inner()) = (stage, Instant::now());
        self.said.store(0, Ordering::Relaxed);
    }

    /// `done` of `total`: a line when a new tenth is reached.
    pub fn update(&self, done: u64, total: u64) {
        let (stage, started) = *self.stage.lock().unwrap_or_else(|e| e.into_inner());
        if total == 0 || started.elapsed() < self.after {
            return;
        }
        let tenth = (done.min(total) * 10 / total) + 1;
        if self.said.fetch_max(tenth, Ordering::Relaxed) < tenth && tenth > 1 {
            note!(
                "{stage}: {} % ({done} of {total}, {:.0} s)",
                (tenth - 1) * 10,
                started.elapsed().as_secs_f64()
            );
        }
    }
}

/// A bar per stage, shown after [`SHOW_AFTER`] (or lines, off a terminal).
pub struct TerminalBar {
    started: Instant,
    after: Duration,
    bar: Mutex<Option<ProgressBar>>,
    lines: Option<TenthLines>,
}

impl TerminalBar {
    /// A bar whose clock starts now.
    pub fn new() -> TerminalBar {
        TerminalBar {
            started: Instant::now(),
            after: show_after(),
            bar: Mutex::new(None),
            lines: TenthLines::new(""),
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
        if let Some(lines) = &self.lines {
            lines.restart(stage);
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
            if let Some(lines) = &self.lines {
                lines.update(bar.position(), bar.length().unwrap_or(0));
            } else if bar.is_hidden() && self.started.elapsed() >= self.after {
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
