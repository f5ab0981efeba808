//! Median time of the gun-speed simulation for the best track of each bundled scenario (single
//! thread, 51 runs): what `plan` adds per track it reports the speed of.
//!
//! Run: `cargo run --release -p basepos-tools --bin bench-speed`

use std::time::Instant;

use basepos_kinematics::Robot;
use basepos_planner::plan::strokes_of;
use basepos_planner::speed::simulate;
use basepos_planner::{PlanSettings, parse_path, plan};

fn main() {
    let model = Robot::irb5500();
    for name in [
        "scenario1_flat_1800.csv",
        "scenario2_right_1800.csv",
        "scenario3_left_1800.csv",
        "raster_strokes_along.csv",
    ] {
        let text =
            std::fs::read_to_string(format!("data/paths/{name}")).expect("run from the repository");
        let points = parse_path(&text).expect("a valid path");
        let p = plan(&model, &points, &PlanSettings::default(), None);
        let Some(track) = p.best().map(|b| &b.feasible.track) else {
            println!("{name:28} no feasible base");
            continue;
        };
        let strokes = strokes_of(&points);
        let mut times: Vec<f64> = (0..51)
            .map(|_| {
                let t = Instant::now();
                let s = simulate(&model, &strokes, track, 500.0, 0.0).expect("axis limits");
                std::hint::black_box(s);
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!(
            "{name:28} {:4} poses  simulate median {:.3} ms",
            points.len(),
            times[25]
        );
    }
}
