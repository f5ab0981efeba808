//! What `basepos cover` prints for people: the stations, their files, what no base reaches.

use std::path::PathBuf;

use basepos_planner::cover::Cover;

use super::plan::yaw_text;
use crate::output::{index_ranges, searched_words};

/// `cover`'s answer for people.
pub fn cover_text(found: &Cover, files: &[Option<PathBuf>], poses: usize) -> String {
    let mut t = String::new();
    let minimal = found.lower_bound == found.stations.len();
    put!(
        t,
        "{} station(s) for {poses} poses ({}; lower bound {}), platform travel {:.0} mm ({:.0} ms)",
        found.stations.len(),
        if minimal {
            "minimal"
        } else {
            "not proven minimal"
        },
        found.lower_bound,
        found.travel_mm,
        found.timing_ms
    );
    for (k, (s, f)) in found.stations.iter().zip(files).enumerate() {
        let p = s.base.position_mm;
        put!(
            t,
            "  station {:>2}: {:>4} poses  base {:.1} {:.1} {:.1} mm{}  xi* {}{}",
            k + 1,
            s.poses.len(),
            p.x,
            p.y,
            p.z,
            yaw_text(s.base.yaw_deg),
            s.xi_star.map_or("-".into(), |x| format!("{x:.4}")),
            f.as_ref()
                .map_or(String::new(), |f| format!("  {}", f.display()))
        );
    }
    if found.stations.iter().any(|s| s.xi_star.is_none()) {
        put!(
            t,
            "  xi* -: the station's base came from the cover's pool (bases that reach many poses at once), so it is scored alone, not ranked against a grid; its plan.json has its criteria"
        );
    }
    if !found.uncovered.is_empty() {
        put!(
            t,
            "  {} poses cannot be painted from {}: {}",
            found.uncovered.len(),
            searched_words(
                found.searched,
                found.stations.first().map(|s| s.base.yaw_deg)
            ),
            index_ranges(&found.uncovered)
        );
    }
    t
}
