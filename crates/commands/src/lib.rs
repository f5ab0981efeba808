//! The commands `plan`, `check` and `cover` without a terminal: their options (parsed by clap,
//! so that the CLI and the Python package take the same words), the inputs they read (path
//! files, robot files, meshes, the cached reachability map) and their answers as the JSON
//! objects of `docs/json.md`. Nothing here prints or exits: notes go to a [`Notes`] sink that the
//! caller gives, and errors are returned with the file, line or value they name.
// One call maps the cached reachability map (`map::open_cached`, its safety argument beside it).
#![deny(unsafe_code)]

/// Appends one formatted line to a `String`.
macro_rules! put {
    ($s:expr, $($arg:tt)*) => {
        $s.push_str(&format!("{}\n", format_args!($($arg)*)))
    };
}

pub mod answer;
pub mod booth;
pub mod candidates_arg;
mod file_cache;
pub mod fit;
pub mod map;
pub mod map_queries;
pub mod motion_args;
pub mod options;
pub mod output;
pub mod rapid_options;
pub mod report_file;
pub mod robot;
pub mod robot_queries;
pub mod segment;
pub mod stations;
pub mod text;

pub use basepos_planner::progress;

use clap::ValueEnum;

/// Where a command's notes and warnings go, one line each ("note: ..." or "warning: ..."):
/// the CLI writes them to standard error; the Python package gives them to `warnings`.
pub type Notes<'a> = &'a (dyn Fn(&str) + Sync);

/// Output format shared by all commands.
#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum Format {
    /// A short, readable summary.
    Text,
    /// One JSON object (with several paths, one per line: JSON Lines).
    Json,
    /// JSON Lines: the same as `json`, one object per line.
    Jsonl,
}

/// A command's answer ready to print: for people (`--format text`, whole lines) and for
/// programs (`--format json`, one line without its newline).
pub struct Printed {
    /// The text answer.
    pub text: String,
    /// The JSON answer.
    pub json: String,
}
