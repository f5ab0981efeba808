//! The PCD reader must reject bad clouds (ASCII or binary headers and data) with an error,
//! never panic; what it accepts has finite frames.
#![no_main]
use basepos_planner::Units;
use basepos_planner::pcd::read_pcd;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(file) = read_pcd(data, Units::Metres) {
        assert!(!file.points.is_empty());
        for p in &file.points {
            assert!(p.frame.translation.vector.iter().all(|v| v.is_finite()));
            assert!(p.frame.rotation.matrix().iter().all(|v| v.is_finite()));
        }
    }
});
