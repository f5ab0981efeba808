//! How far a long computation is: the planner says it, the command line draws it (a bar on
//! a terminal). Libraries never print; they call a [`Progress`] they are given.

use std::fmt;
use std::sync::Arc;

/// Receives the progress of a computation, from any thread.
pub trait Progress: Send + Sync {
    /// A stage of `total` steps begins (0 when the total is not known).
    fn begin(&self, stage: &'static str, total: u64);
    /// `n` more steps of the current stage are done.
    fn advance(&self, n: u64);
}

/// A [`Progress`] to call, or none (the default: silent).
#[derive(Clone, Default)]
pub struct ProgressHook(Option<Arc<dyn Progress>>);

impl ProgressHook {
    /// A hook that calls `p`.
    pub fn new(p: Arc<dyn Progress>) -> ProgressHook {
        ProgressHook(Some(p))
    }

    /// A stage of `total` steps begins.
    pub fn begin(&self, stage: &'static str, total: u64) {
        if let Some(p) = &self.0 {
            p.begin(stage, total);
        }
    }

    /// `n` more steps are done.
    pub fn advance(&self, n: u64) {
        if let Some(p) = &self.0 {
            p.advance(n);
        }
    }
}

impl fmt::Debug for ProgressHook {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.0.is_some() {
            "ProgressHook(on)"
        } else {
            "ProgressHook(off)"
        })
    }
}
