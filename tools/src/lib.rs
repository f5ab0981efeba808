//! What the tools share: reading a path file the way the tools report errors, and benchmark
//! solids.

pub mod solids;

use basepos_planner::{SurfacePoint, parse_path};

/// The points of the path file `file` (the CSV reader's defaults), or `FILE: the error`.
pub fn read_points(file: &str) -> Result<Vec<SurfacePoint>, String> {
    std::fs::read_to_string(file)
        .map_err(|e| e.to_string())
        .and_then(|t| parse_path(&t).map_err(|e| e.to_string()))
        .map_err(|e| format!("{file}: {e}"))
}
