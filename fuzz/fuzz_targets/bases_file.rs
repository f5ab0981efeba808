//! The reader of `--candidates FILE.csv` must reject bad text with an error naming the line,
//! never panic; what it accepts must give finite candidates at every yaw rule.
#![no_main]
use basepos_planner::candidates::{CandidateSet, YawRule, candidates, read_bases};
use basepos_planner::{ConeGrid, ConeGridSpec, SurfacePoint};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match read_bases(text) {
        Err(e) => assert!(e.starts_with("line ") || e.starts_with("no base"), "{e}"),
        Ok(rows) => {
            let point = SurfacePoint {
                frame: basepos_kinematics::Pose::identity(),
                line: 1,
                stroke: 0,
            };
            let spec = ConeGridSpec { k: 1, l: 1, q: 0, r_min_mm: 600.0, r_max_mm: 600.0 };
            let grid = ConeGrid::new(&[point], 250.0, spec);
            let centre = nalgebra::Vector3::new(0.0, 0.0, 0.0);
            let n = rows.len();
            let set = CandidateSet::Listed(rows);
            for rule in [YawRule::Face, YawRule::Each(vec![0.0, 90.0])] {
                let c = candidates(&set, &rule, &grid, &centre, 0.0);
                assert!(c.len() >= n);
                assert!(c.iter().all(|c| c.yaw_deg.is_finite() && c.position_mm.iter().all(|v| v.is_finite())));
            }
        }
    }
});
