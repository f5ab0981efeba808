//! The reachability map a segment command uses (docs/reachability-map.md): the file given, or
//! the robot's cached map, built and written once on first use.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use basepos_kinematics::{Model, Pose};
use basepos_outfile::Links;
use basepos_planner::Prefilter;
use basepos_reachmap::{ReachMap, build, write_map};

pub use basepos_reachmap::BuildSettings;

use crate::Notes;

/// What a map build reports as it goes: cells done, cells in all.
pub type BuildProgress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// Where `plan` and `check` keep the map of `model` unless `--map` is given:
/// `$BASEPOS_MAP_DIR`, else `$XDG_CACHE_HOME/basepos`, else `~/.cache/basepos`.
pub fn default_map_path(model: &Model) -> PathBuf {
    let dir = std::env::var_os("BASEPOS_MAP_DIR")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("XDG_CACHE_HOME").map(|d| PathBuf::from(d).join("basepos")))
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/basepos")))
        .unwrap_or_else(|| PathBuf::from(".basepos-cache"));
    dir.join(format!(
        "reachmap-{:016x}-v{}.bpmap",
        model.kinematic_hash(),
        basepos_reachmap::file::FORMAT_VERSION
    ))
}

/// Builds the map of `model` with `settings` and writes it to `out`.
pub fn build_and_write(
    model: &Model,
    settings: &BuildSettings,
    out: &Path,
    progress: BuildProgress,
) -> Result<ReachMap> {
    let data = build(model, settings, progress)?;
    write_map(&data, out, Links::Follow)?;
    Ok(ReachMap::from_data(data))
}

/// The cached map at `path` (the default location of `model`'s map), mapped into memory: a
/// plan reads a small part of it. A file given with `--map` is read whole instead
/// ([`ReachMap::open`]), since the tool cannot vouch for it.
#[allow(unsafe_code)]
fn open_cached(path: &Path, model: &Model) -> Result<ReachMap, basepos_reachmap::MapFileError> {
    // SAFETY: the cache holds files this tool wrote; it replaces them by rename and never
    // writes into one in place, so a mapped file does not change while the map lives (only a
    // user editing the cache by hand could break that).
    unsafe { ReachMap::map(path, model) }
}

/// The map for a segment command: `--map FILE` (must be valid), or the default location, built
/// and cached on first use (rebuilt when the cached file is invalid).
pub fn map_for(
    model: &Model,
    explicit: Option<&Path>,
    notes: Notes,
    progress: BuildProgress,
) -> Result<ReachMap> {
    if let Some(p) = explicit {
        return Ok(ReachMap::open(p, model)?);
    }
    let path = default_map_path(model);
    let e = match open_cached(&path, model) {
        Ok(m) => return Ok(m),
        Err(e) => e,
    };
    prepare_cache(&path)?;
    // Programs started at once build the map once: one builds under the lock, the others
    // wait for it and then open what it wrote.
    let lock = basepos_outfile::lock::lock_or_wait(&path, |pid| {
        let who = if pid > 0 {
            format!("process {pid}")
        } else {
            "a process".into()
        };
        notes(&format!(
            "note: another basepos ({who}) holds the map cache's lock {}.lock, building the map; waiting for it",
            path.display()
        ))
    })
    .with_context(|| format!("{}: the map cache's lock", path.display()))?;
    if let Ok(m) = open_cached(&path, model) {
        return Ok(m);
    }
    if std::fs::symlink_metadata(&path).is_ok() {
        notes(&format!("note: {e}; rebuilding it"));
    } else {
        notes(&format!(
            "note: no reachability map for this robot yet; building it once at {}",
            path.display()
        ));
    }
    let map = build(model, &BuildSettings::default(), progress)?;
    write_map(&map, &path, Links::Replace)?;
    drop(lock);
    Ok(ReachMap::from_data(map))
}

/// The cache folder made, and the map's place in it checked writable, before any build.
pub fn prepare_cache(path: &Path) -> Result<()> {
    let hint = "the map cache cannot be written, so the map cannot be built there: set \
                BASEPOS_MAP_DIR to a writable folder, or build one with `basepos map build \
                --out FILE` and pass `--map FILE`, or plan with `--no-map`";
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}", dir.display()))
            .context(hint)?;
    }
    basepos_outfile::check_writable_with(path, Links::Replace).context(hint)?;
    Ok(())
}

/// The reachability map as the planner's prefilter.
pub struct MapPrefilter(pub ReachMap);

impl MapPrefilter {
    /// The map as the planner's prefilter.
    pub fn as_prefilter(&self) -> &dyn Prefilter {
        self
    }
}

/// What a map build wrote to `out`: its size, samples, time and error bounds, one line.
pub fn build_summary(map: &ReachMap, out: &Path) -> String {
    let s = map.stats();
    let bytes = std::fs::metadata(out).map(|m| m.len()).unwrap_or(0);
    format!(
        "wrote {} ({:.1} MB): {} samples in {:.1} s, eps {:.1} mm / {:.3}",
        out.display(),
        bytes as f64 / 1e6,
        s.samples,
        s.seconds,
        s.eps_position_mm,
        s.eps_direction
    )
}

impl Prefilter for MapPrefilter {
    fn allows(&self, flange_in_f1: &Pose) -> bool {
        self.0.allows(flange_in_f1)
    }
}

/// The prefilter of a segment command, built once: the map of `--map FILE` or the cached one
/// ([`map_for`]), or none with `--no-map`.
pub fn prefilter_for(
    model: &Model,
    explicit: Option<&Path>,
    no_map: bool,
    notes: Notes,
    progress: BuildProgress,
) -> Result<Option<MapPrefilter>> {
    if no_map {
        return Ok(None);
    }
    Ok(Some(MapPrefilter(map_for(
        model, explicit, notes, progress,
    )?)))
}
