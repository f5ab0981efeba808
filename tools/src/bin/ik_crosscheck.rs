//! The closed-form seeds of `Model::ik_all` against numerical multi-start IK
//! (`Model::ik_all_numeric`) on random poses: how many branches each finds, and every branch
//! one finds that the other misses. Exit status 1 when the closed form misses an admissible
//! branch (within the limits and the wrist margin) or the sampled configuration itself.
//!
//! Run: `cargo run --release -p basepos-tools --bin ik-crosscheck ROBOT.toml [POSES] [STARTS]`
//! (defaults 10,000 poses, 128 starts; a URDF is imported first with `basepos robot import`).

use basepos_kinematics::sample::SplitMix64;
use basepos_kinematics::{Data, Robot};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .expect("usage: ik-crosscheck ROBOT.toml [POSES] [STARTS]");
    let poses: usize = args.next().map_or(10_000, |a| a.parse().expect("POSES"));
    let starts: usize = args.next().map_or(128, |a| a.parse().expect("STARTS"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let model = Robot::from_toml(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
    let spread = model.spread_starts(starts);
    let mut rng = SplitMix64(2026);
    let mut data = Data::default();
    let (mut closed_total, mut numeric_total, mut closed_missed, mut numeric_missed) = (0, 0, 0, 0);
    let (mut own_missed, mut admissible_missed) = (0, 0);
    // IK_CROSSCHECK_SHOW=1 prints every missed branch, degrees.
    let show = std::env::var_os("IK_CROSSCHECK_SHOW").is_some();
    let deg = |v: &basepos_kinematics::Joints| {
        let d: Vec<String> = v.iter().map(|x| format!("{:.2}", x.to_degrees())).collect();
        d.join(" ")
    };
    for _ in 0..poses {
        let q = model.random_admissible(&mut rng);
        let target = model.flange(&q);
        let closed = model.ik_all(&target, &mut data);
        let closed = closed.as_slice();
        let numeric = model.ik_all_numeric(&target, &spread, &mut data);
        let near =
            |a: &basepos_kinematics::Joints, b: &basepos_kinematics::Joints| (a - b).amax() < 1e-5;
        closed_total += closed.len();
        numeric_total += numeric.len();
        for n in numeric
            .iter()
            .filter(|n| !closed.iter().any(|c| near(&c.joints, n)))
        {
            closed_missed += 1;
            admissible_missed += usize::from(model.admissible(n));
            if show {
                // How far the wrist (frame 4's origin) lies from axis 1, mm.
                let wrist = model.frames(n)[4].translation.vector;
                println!(
                    "missed {} (pose of {}; closed form found {}; wrist {:.0} mm from axis 1)",
                    deg(n),
                    deg(&q),
                    closed.len(),
                    wrist.x.hypot(wrist.y)
                );
            }
        }
        numeric_missed += closed
            .iter()
            .filter(|c| !numeric.iter().any(|n| near(&c.joints, n)))
            .count();
        let own = model.canonical_turns(&q).unwrap_or(q);
        own_missed += usize::from(!closed.iter().any(|c| near(&c.joints, &own)));
    }
    println!(
        "robot: {} ({:?}); {poses} random admissible poses, {starts} Newton starts",
        model.name(),
        model.topology()
    );
    println!(
        "closed-form branches: {closed_total} ({:.2} per pose)",
        closed_total as f64 / poses as f64
    );
    println!(
        "numerical branches:   {numeric_total} ({:.2} per pose)",
        numeric_total as f64 / poses as f64
    );
    println!(
        "found numerically, missed by the closed form: {closed_missed} ({admissible_missed} of \
         them admissible: within the limits and the wrist margin)"
    );
    println!("found by the closed form, missed numerically: {numeric_missed}");
    println!("the sampled configuration itself missed by the closed form: {own_missed}");
    std::process::exit(i32::from(admissible_missed + own_missed > 0));
}
