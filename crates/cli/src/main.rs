//! `basepos`: the command line over the planning libraries. Parses arguments, reads files,
//! prints results and maps errors to exit statuses (docs/exit-status.md); nothing else.
#![forbid(unsafe_code)]

/// `println!` to standard output through [`emit`].
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::emit(&format!("{}\n", format_args!($($arg)*)))
    };
}

/// A note or error line for the terminal on standard error, control characters escaped.
macro_rules! note {
    ($($arg:tt)*) => {
        $crate::tell(&format!("{}\n", basepos_outfile::escape::one_line(&format!($($arg)*))))
    };
}

mod batch;
mod booth_cmd;
mod check_cmd;
#[cfg(test)]
mod cli_docs;
mod cover_cmd;
mod map_cmd;
mod plan_args;
mod plan_cmd;
mod progress;
mod robot_cmd;

use std::path::Path;
use std::process::ExitCode;

use basepos_commands::options::count;
use basepos_commands::{Format, options, output, segment};
use clap::{Parser, Subcommand};

/// Exit status of a successful run.
pub const EXIT_OK: u8 = 0;
/// Exit status when the answer is "infeasible" (`basepos check`).
pub const EXIT_INFEASIBLE: u8 = 1;
/// Exit status for bad input or usage (clap also uses 2).
pub const EXIT_INPUT: u8 = 2;
/// Exit status for an internal error (a bug: please report it).
pub const EXIT_INTERNAL: u8 = 3;

/// Where a mobile IRB 5500 painting robot should stand to paint a path segment.
#[derive(Parser)]
#[command(name = "basepos", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The best base position for a path segment (exit 0 one is feasible, 1 none is).
    Plan(plan_args::PlanArgs),
    /// Whether a segment fits one base position, and how to cut it (exit 0 feasible, 1 not).
    Check(options::SegmentArgs),
    /// The fewest base stations for a surface too large for one base, with a path for each
    /// (exit 0 one station, 1 more).
    Cover(cover_cmd::CoverArgs),
    /// Several robots on one part: who paints what from where, in what order, with
    /// interlocks, for the shortest cycle (exit 0 all painted, 1 not).
    Booth(booth_cmd::BoothArgs),
    /// The reachability map: build, info, validate, query.
    Map {
        #[command(subcommand)]
        command: map_cmd::MapCommand,
    },
    /// Forward and inverse kinematics of the robot.
    Robot {
        #[command(subcommand)]
        command: robot_cmd::RobotCommand,
    },
}

/// What a command reports back to `main`.
pub enum Outcome {
    /// The command did its job.
    Done,
    /// The command answered "infeasible".
    Infeasible,
    /// Some of a batch's inputs were bad (their errors are in the answer).
    BadInput,
}

fn run(cli: Cli) -> anyhow::Result<Outcome> {
    let quiet = match &cli.command {
        Command::Plan(a) => a.segment.quiet,
        Command::Check(a) => a.quiet,
        Command::Cover(a) => a.segment.quiet,
        Command::Booth(a) => a.quiet,
        _ => false,
    };
    QUIET.store(quiet, std::sync::atomic::Ordering::Relaxed);
    match cli.command {
        Command::Robot { command } => robot_cmd::run(command),
        Command::Plan(args) => plan_cmd::run(args),
        Command::Check(args) => check_cmd::run(args),
        Command::Cover(args) => cover_cmd::run(args),
        Command::Booth(args) => booth_cmd::run(args),
        Command::Map { command } => map_cmd::run(command),
    }
}

/// Exit status after Ctrl-C (128 + SIGINT), as shells report it.
const EXIT_INTERRUPTED: i32 = 130;

/// The arguments parsed, or clap's error; a negative number given as a separate word (which
/// clap takes for an option and answers with a `-- -2` tip) gets our own message instead.
fn parse() -> Cli {
    let words: Vec<String> = std::env::args().collect();
    Cli::try_parse_from(&words).unwrap_or_else(|e| {
        let number = |w: &String| w.parse::<f64>().is_ok();
        let negative = |k: usize| {
            let w = &words[k];
            w.len() > 1 && w.starts_with('-') && number(w) && !words[k - 1].starts_with("--")
        };
        let unknown = e.kind() == clap::error::ErrorKind::UnknownArgument;
        if let (true, Some(k)) = (unknown, (2..words.len()).find(|&k| negative(k))) {
            let at = (0..k)
                .rev()
                .find(|&i| words[i].starts_with("--"))
                .unwrap_or(k - 1);
            let values: Vec<&str> = words[at + 1..]
                .iter()
                .take_while(|w| number(w))
                .map(String::as_str)
                .collect();
            note!(
                "error: `{}` is a negative number given as a separate word after `{}`: give \
                 the option's values as one word with `=`, as {}={}",
                words[k],
                words[at],
                words[at],
                values.join(",")
            );
            std::process::exit(i32::from(EXIT_INPUT));
        }
        e.exit()
    })
}

fn main() -> ExitCode {
    let cli = parse();
    // Ctrl-C leaves the old files or nothing: the temporaries being written go first.
    let _ = ctrlc::set_handler(|| {
        basepos_outfile::remove_pending();
        std::process::exit(EXIT_INTERRUPTED);
    });
    std::panic::set_hook(Box::new(|info| {
        note!("error: internal error (please report it): {info}")
    }));
    match std::panic::catch_unwind(move || run(cli)) {
        Err(_) => ExitCode::from(EXIT_INTERNAL),
        Ok(Ok(Outcome::Done)) => ExitCode::from(EXIT_OK),
        Ok(Ok(Outcome::Infeasible)) => ExitCode::from(EXIT_INFEASIBLE),
        Ok(Ok(Outcome::BadInput)) => ExitCode::from(EXIT_INPUT),
        Ok(Err(e)) => {
            note!("error: {}", error_chain(&e));
            ExitCode::from(EXIT_INPUT)
        }
    }
}

/// Writes to standard error. A standard error that cannot be written (a full device, a
/// closed pipe) loses the message, and the exit status still tells the outcome.
pub fn tell(text: &str) {
    use std::io::Write;
    let text = basepos_outfile::escape::lines(text);
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
}

/// Writes to standard output. A closed pipe (as in `basepos map query ... | head`) ends the
/// program quietly with success, as a reader that stopped reading expects.
pub fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let text = basepos_outfile::escape::lines(text);
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(i32::from(EXIT_OK));
        }
        note!("error: standard output: {e}");
        std::process::exit(i32::from(EXIT_INPUT));
    }
}

/// Checks, before any work, that each output file the user named (`option`, path) can be
/// written (`-`, standard output, always can), so that a long computation's answer is not
/// lost to a bad target found at its end.
pub fn check_outputs(outputs: &[(&str, Option<&Path>)]) -> anyhow::Result<()> {
    for (option, path) in outputs {
        if let Some(p) = path.filter(|p| p.as_os_str() != "-") {
            basepos_outfile::check_writable(p).map_err(|e| anyhow::anyhow!("{option} {e}"))?;
        }
    }
    Ok(())
}

/// `--quiet`: no progress bar, and no "wrote FILE" lines.
static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether `--quiet` was given.
pub fn quiet() -> bool {
    QUIET.load(std::sync::atomic::Ordering::Relaxed)
}

/// Says on standard error that `what` was written (not with `--quiet`).
pub fn wrote(what: &str) {
    if !quiet() {
        note!("wrote {what}");
    }
}

/// Writes a text output file the user named (`option` FILE): `-` is standard output; any other
/// path is written atomically by the rules of `basepos_outfile`, and said.
pub fn write_output(path: &Path, option: &str, text: &str) -> anyhow::Result<()> {
    if path.as_os_str() == "-" {
        emit(text);
        return Ok(());
    }
    basepos_outfile::write_bytes(path, text.as_bytes())
        .map_err(|e| anyhow::anyhow!("{option} {e}"))?;
    wrote(&format!(
        "{} ({option}, {} bytes)",
        path.display(),
        text.len()
    ));
    Ok(())
}

/// The command as the user typed it, quoted for a shell and free of control characters, for
/// the headers of the files we write (`basepos` stands for the program's own path).
pub fn command_line() -> String {
    let words = std::env::args_os().skip(1);
    basepos_outfile::escape::shell_command(std::iter::once("basepos".into()).chain(words))
}

/// Prints a command's answer in `format`.
pub fn print(answer: &basepos_commands::Printed, format: Format) {
    match format {
        Format::Json | Format::Jsonl => say!("{}", answer.json),
        Format::Text => emit(&answer.text),
    }
}

/// Where the CLI's notes go: standard error, one line each, control characters escaped.
pub fn notes(text: &str) {
    note!("{text}");
}

/// The progress bar of a segment command: on a terminal unless `--quiet`.
pub fn progress_hook(quiet: bool) -> basepos_commands::progress::ProgressHook {
    match quiet {
        true => Default::default(),
        false => basepos_commands::progress::ProgressHook::new(std::sync::Arc::new(
            progress::TerminalBar::new(),
        )),
    }
}

/// A segment command's inputs read, with its notes on standard error and its progress bar.
pub fn load_segment(a: &options::SegmentArgs, path: &Path) -> anyhow::Result<segment::Segment> {
    segment::load_segment(a, path, &notes, progress_hook(a.quiet))
}

/// Parses a seed option (a whole number from 0 to 2^64 - 1).
pub fn seed(text: &str) -> Result<u64, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a whole number from 0 to 18446744073709551615"))
}

/// `outer: inner: innermost`, the context chain of an error on one line.
fn error_chain(e: &anyhow::Error) -> String {
    e.chain()
        .map(|c| c.to_string())
        .collect::<Vec<_>>()
        .join(": ")
        .replace('\n', " ")
}
