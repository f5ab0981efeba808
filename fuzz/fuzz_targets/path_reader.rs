//! The path reader must reject bad text with an error, never panic, in every column form
//! (angles, quaternions, normals with or without an axis, strokes) and both units; what it
//! accepts splits at its stroke gaps into consecutive strokes, each gap one more.
#![no_main]
use basepos_planner::{
    ConeGrid, ConeGridSpec, PlanSettings, Spray, TrackSettings, Units, gun_poses, read_path,
};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&unit, rest)) = data.split_first() else {
        return;
    };
    let units = if unit & 1 == 0 { Units::Millimetres } else { Units::Metres };
    if let Ok(text) = std::str::from_utf8(rest)
        && let Ok(file) = read_path(text, units)
    {
        // What it accepts must be usable: gun poses, a cone grid and the segment's strokes.
        let points = &file.points;
        let guns = gun_poses(points, 250.0);
        assert_eq!(guns.len(), points.len());
        let spec = ConeGridSpec { k: 2, l: 3, q: 2, r_min_mm: 600.0, r_max_mm: 3000.0 };
        let grid = ConeGrid::new(points, 250.0, spec);
        assert!(grid.candidates.iter().all(|c| c.position_mm.iter().all(|v| v.is_finite())));
        let settings = PlanSettings {
            grid: spec,
            track: TrackSettings { spray: Spray::Symmetric, ..TrackSettings::default() },
            ..PlanSettings::default()
        };
        let model = basepos_kinematics::Robot::irb5500();
        let segment = basepos_planner::plan::SearchSpace::new(&model, points, &settings);
        assert_eq!(segment.strokes.iter().map(|s| s.len()).sum::<usize>(), points.len());
        assert_eq!(segment.strokes.len(), file.strokes());
        let mut split = file.points.clone();
        let gaps = basepos_planner::stroke_gaps::split_at_gaps(
            &mut split,
            basepos_planner::stroke_gaps::MaxGap::Auto,
        );
        let strokes = split.last().map_or(0, |p| p.stroke + 1);
        assert_eq!(strokes, file.strokes() + gaps.len());
        assert!(split.windows(2).all(|w| w[1].stroke == w[0].stroke || w[1].stroke == w[0].stroke + 1));
    }
});
