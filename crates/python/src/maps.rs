//! The reachability map of a process: opened (or built and cached, as the CLI does) on first
//! use, then kept for every later call with the same robot and `map=` file.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use basepos_commands::Notes;
use basepos_commands::map::MapPrefilter;
use basepos_kinematics::Model;

/// One opened map: the `map=` file it came from (`None`: the robot's cached map), the robot's
/// kinematic hash, and the map.
type Opened = (Option<PathBuf>, u64, Arc<MapPrefilter>);

/// The maps this process has opened.
static OPENED: Mutex<Vec<Opened>> = Mutex::new(Vec::new());

/// The prefilter of a call, as the CLI's `prefilter_for`, from this process's maps when it was
/// opened before.
pub fn prefilter(
    model: &Model,
    explicit: Option<&Path>,
    no_map: bool,
    notes: Notes,
) -> anyhow::Result<Option<Arc<MapPrefilter>>> {
    if no_map {
        return Ok(None);
    }
    let hash = model.kinematic_hash();
    let mut opened = OPENED.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((_, _, map)) = opened
        .iter()
        .find(|(file, h, _)| *h == hash && file.as_deref() == explicit)
    {
        return Ok(Some(map.clone()));
    }
    let found = basepos_commands::map::map_for(model, explicit, notes, &|_, _| {})?;
    let map = Arc::new(MapPrefilter(found));
    opened.push((explicit.map(Path::to_path_buf), hash, map.clone()));
    Ok(Some(map))
}
