//! The booth file (TOML, docs/booth.md): top-level `clearance_mm` and `speed_mm_s`, a
//! `[[robot]]` table per robot, a `[[work]]` table per path, and a `[cell]`. Every key that
//! `plan` takes keeps its name and meaning (`candidates`, `yaw`, `spray`, `standoff`, ...; the
//! option's words with `_` for `-`), in the table it belongs to; the booth's own keys are
//! `name`, `rail_speed_mm_s`, `rail_accel_mm_s2`, `path`, `parts` and `obstacles`. Paths are
//! relative to the booth file. An unknown key is refused with its table and name.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{CommandFactory, Parser};
use serde::Deserialize;

use crate::options::SegmentArgs;

/// Largest booth file read, bytes.
pub const MAX_BOOTH_FILE_BYTES: u64 = 1 << 20;

/// The booth file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    clearance_mm: Option<f64>,
    speed_mm_s: Option<f64>,
    #[serde(default)]
    robot: Vec<toml::Table>,
    #[serde(default)]
    work: Vec<toml::Table>,
    cell: Option<toml::Table>,
}

/// One `[[robot]]`, its own keys read and its `plan` keys as command-line words.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotEntry {
    /// `name`.
    pub name: String,
    /// `rail_speed_mm_s` (default 1000).
    pub rail_speed_mm_s: f64,
    /// `rail_accel_mm_s2` (default 1000).
    pub rail_accel_mm_s2: f64,
    /// `works`: the works it may paint, 0-based indices into `[[work]]` (default: all).
    pub works: Option<Vec<usize>>,
    /// Its `plan` keys as words (`--candidates=...`).
    pub words: Vec<String>,
}

/// One `[[work]]`: its path and its `plan` keys as words.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkEntry {
    /// `path`, relative to the booth file's folder.
    pub path: PathBuf,
    /// Its `plan` keys as words.
    pub words: Vec<String>,
}

/// A booth file read: what it gives, paths made relative to the current folder.
#[derive(Debug, Clone, PartialEq)]
pub struct BoothFile {
    /// `clearance_mm` (default 50): between the solids of any two robots, mm.
    pub clearance_mm: f64,
    /// `speed_mm_s`: the programmed gun speed, mm/s (default: the plan's).
    pub speed_mm_s: Option<f64>,
    /// The robots.
    pub robots: Vec<RobotEntry>,
    /// The works.
    pub works: Vec<WorkEntry>,
    /// The `[cell]`'s words (`--part=...`, `--obstacle=...`, `--mesh-units=...`).
    pub cell_words: Vec<String>,
}

/// The words a segment of the booth is read with, parsed as `plan`'s options.
#[derive(Parser)]
#[command(name = "booth", no_binary_name = true)]
pub(crate) struct Words {
    #[command(flatten)]
    pub(crate) segment: SegmentArgs,
}

/// Keys whose values are paths (made relative to the booth file's folder).
const PATH_KEYS: [&str; 6] = [
    "robot",
    "robot_overlay",
    "map",
    "urdf_packages",
    "part",
    "obstacle",
];

/// `plan` keys a booth does not take, and why.
const NOT_IN_A_BOOTH: [(&str, &str); 3] = [
    ("format", "give --format to `basepos booth`"),
    ("quiet", "give --quiet to `basepos booth`"),
    ("report", "give --report to `basepos booth`"),
];

/// The `plan` keys (`candidates`, `no_map`, ...).
fn plan_keys() -> Vec<String> {
    Words::command()
        .get_arguments()
        .filter_map(|a| a.get_long())
        .map(|l| l.replace('-', "_"))
        .collect()
}

/// `value` as the words of option `key` (`dir` resolves paths).
fn words_of(key: &str, value: &toml::Value, dir: &Path, at: &str) -> Result<Vec<String>> {
    let flag = format!("--{}", key.replace('_', "-"));
    let path = |s: &str| match PATH_KEYS.contains(&key) && !(key == "robot" && s == "irb5500") {
        true => dir.join(s).display().to_string(),
        false => s.to_string(),
    };
    let scalar = |v: &toml::Value| -> Result<String> {
        Ok(match v {
            toml::Value::String(s) => path(s),
            toml::Value::Integer(i) => i.to_string(),
            toml::Value::Float(f) => f.to_string(),
            _ => bail!("{at}: `{key}` must be a string, a number or a list of them"),
        })
    };
    Ok(match value {
        toml::Value::Boolean(true) => vec![flag],
        toml::Value::Boolean(false) => vec![],
        toml::Value::String(s) if key == "robot" && s == "irb5500" => vec![],
        toml::Value::Array(items) if matches!(key, "part" | "obstacle" | "urdf_packages") => items
            .iter()
            .map(|i| Ok(format!("{flag}={}", scalar(i)?)))
            .collect::<Result<_>>()?,
        toml::Value::Array(items) => {
            let parts: Vec<String> = items.iter().map(scalar).collect::<Result<_>>()?;
            vec![format!("{flag}={}", parts.join(","))]
        }
        v => vec![format!("{flag}={}", scalar(v)?)],
    })
}

/// The `plan` keys of `table` as words; `own` are the table's own keys, left out.
fn table_words(table: &toml::Table, own: &[&str], dir: &Path, at: &str) -> Result<Vec<String>> {
    let known = plan_keys();
    let mut out = Vec::new();
    for (key, value) in table {
        if own.contains(&key.as_str()) {
            continue;
        }
        if let Some((_, why)) = NOT_IN_A_BOOTH.iter().find(|(k, _)| k == key) {
            bail!("{at}: `{key}` is not a booth key: {why}");
        }
        if !known.contains(key) {
            bail!("{at}: unknown key `{key}` (docs/booth.md lists the keys)");
        }
        out.extend(words_of(key, value, dir, at)?);
    }
    Ok(out)
}

/// A number key of `table`, or `default`.
fn number(table: &toml::Table, key: &str, default: f64, at: &str) -> Result<f64> {
    match table.get(key) {
        None => Ok(default),
        Some(toml::Value::Float(f)) => Ok(*f),
        Some(toml::Value::Integer(i)) => Ok(*i as f64),
        Some(_) => bail!("{at}: `{key}` must be a number"),
    }
}

/// `works` of a `[[robot]]`: indices into the `works` works, each once.
fn work_list(table: &toml::Table, works: usize, at: &str) -> Result<Option<Vec<usize>>> {
    let Some(v) = table.get("works") else {
        return Ok(None);
    };
    let wrong = || {
        anyhow::anyhow!(
            "{at}: `works` must list 0-based indices into [[work]] (0 to {}), each once",
            works.saturating_sub(1)
        )
    };
    let items = v.as_array().ok_or_else(wrong)?;
    let mut out = Vec::with_capacity(items.len());
    for i in items {
        let k = i
            .as_integer()
            .filter(|k| (0..works as i64).contains(k))
            .ok_or_else(wrong)? as usize;
        if out.contains(&k) {
            return Err(wrong());
        }
        out.push(k);
    }
    Ok(Some(out))
}

/// Reads the booth file at `path`.
pub fn read_booth_file(path: &Path) -> Result<BoothFile> {
    let text = basepos_outfile::input::read_text_bounded(path, MAX_BOOTH_FILE_BYTES, "booth file")?;
    parse_booth_file(&text, path)
}

/// A booth file's `text`, read as the file at `path` (its folder resolves the paths in it; the
/// messages name it).
pub fn parse_booth_file(text: &str, path: &Path) -> Result<BoothFile> {
    let raw: Raw = toml::from_str(text).with_context(|| path.display().to_string())?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let at = |what: &str| format!("{}: {what}", path.display());
    let mut robots = Vec::new();
    for (k, t) in raw.robot.iter().enumerate() {
        let here = at(&format!("[[robot]] {}", k + 1));
        let name = match t.get("name") {
            Some(toml::Value::String(s)) => s.clone(),
            Some(_) => bail!("{here}: `name` must be a string"),
            None => format!("robot{}", k + 1),
        };
        let own = ["name", "rail_speed_mm_s", "rail_accel_mm_s2", "works"];
        robots.push(RobotEntry {
            name,
            rail_speed_mm_s: number(t, "rail_speed_mm_s", 1000.0, &here)?,
            rail_accel_mm_s2: number(t, "rail_accel_mm_s2", 1000.0, &here)?,
            works: work_list(t, raw.work.len(), &here)?,
            words: table_words(t, &own, dir, &here)?,
        });
    }
    let mut works = Vec::new();
    for (k, t) in raw.work.iter().enumerate() {
        let here = at(&format!("[[work]] {}", k + 1));
        let Some(toml::Value::String(p)) = t.get("path") else {
            bail!("{here}: `path` (the path file to paint) is missing or not a string");
        };
        works.push(WorkEntry {
            path: dir.join(p),
            words: table_words(t, &["path"], dir, &here)?,
        });
    }
    let cell = raw.cell.unwrap_or_default();
    let mut renamed = toml::Table::new();
    for (key, value) in cell {
        let key = match key.as_str() {
            "parts" => "part".to_string(),
            "obstacles" => "obstacle".to_string(),
            _ => key,
        };
        renamed.insert(key, value);
    }
    Ok(BoothFile {
        clearance_mm: raw.clearance_mm.unwrap_or(50.0),
        speed_mm_s: raw.speed_mm_s,
        robots,
        works,
        cell_words: table_words(&renamed, &[], dir, &at("[cell]"))?,
    })
}
