//! The path reader must reject bad text with an error, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(points) = basepos_planner::parse_path(text) {
            // What it accepts must be usable: gun poses and a cone grid.
            let guns = basepos_planner::gun_poses(&points, 250.0);
            assert_eq!(guns.len(), points.len());
            let spec = basepos_planner::ConeGridSpec { k: 2, l: 3, q: 2, r_min_mm: 600.0, r_max_mm: 3000.0 };
            let grid = basepos_planner::ConeGrid::new(&points, 250.0, spec);
            assert!(grid.candidates.iter().all(|c| c.position_mm.iter().all(|v| v.is_finite())));
        }
    }
});
