//! Prints, for the best base of a path, the sampled joint path the speed simulation runs on and
//! what it found, for `tools/toppra-crosscheck.py`: a `# limits` line (speeds rad/s, then
//! accelerations rad/s^2), a `# ours` line (painting time s of each stroke), then one CSV row per
//! sample `stroke,s_mm,q1..q6` (radians).
//!
//! Run: `cargo run --release -p basepos-tools --bin speed-samples -- PATH.csv [SPEED_MM_S]`

use std::process::ExitCode;

use basepos_kinematics::Robot;
use basepos_planner::plan::strokes_of;
use basepos_planner::speed::{simulate, stroke_samples};
use basepos_planner::{PlanSettings, plan};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let Some(file) = args.get(1) else {
        eprintln!("usage: speed-samples PATH.csv [SPEED_MM_S]");
        return ExitCode::from(2);
    };
    let speed: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(500.0);
    let points = match basepos_tools::read_points(file) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let model = Robot::irb5500();
    let p = plan(&model, &points, &PlanSettings::default(), None);
    let Some(track) = p.best().map(|b| &b.feasible.track) else {
        eprintln!("{file}: no feasible base");
        return ExitCode::from(1);
    };
    let axes = model.axes().expect("the bundled robot has axis limits");
    let strokes = strokes_of(&points);
    let profile = simulate(&model, &strokes, track, speed, 0.0).expect("axis limits");
    let join = |v: &[f64]| {
        v.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    println!(
        "# limits {} {}",
        join(&axes.speed_rad_s),
        join(&axes.accel_rad_s2)
    );
    println!(
        "# ours painting {} s, programmed {} mm/s",
        profile.time_s, speed
    );
    println!("stroke,s_mm,q1,q2,q3,q4,q5,q6");
    for (k, stroke) in strokes.iter().enumerate() {
        let (samples, _) = stroke_samples(&model, track, stroke);
        for s in samples {
            println!("{k},{},{}", s.s_mm, join(s.q.as_slice()));
        }
    }
    ExitCode::SUCCESS
}
