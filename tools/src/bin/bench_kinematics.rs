//! Single-thread micro-benchmark of the kinematics (FK, FK + Jacobian, tracking IK from a
//! seed within 2 degrees per joint, all-branches IK by the closed-form seeds and by 64-start
//! Newton). Prints the median over 21 batches.
//!
//! Run: `cargo run --release -p basepos-tools --bin bench-kinematics [ROBOT.toml]` (default: the
//! bundled IRB 5500; a URDF is imported to a robot file first with `basepos robot import`).

use std::hint::black_box;
use std::time::Instant;

use basepos_kinematics::sample::SplitMix64;
use basepos_kinematics::{Data, Joints, Robot};

fn median_ns(batches: usize, per_batch: usize, mut f: impl FnMut(usize)) -> f64 {
    let mut times: Vec<f64> = (0..batches)
        .map(|_| {
            let t = Instant::now();
            for i in 0..per_batch {
                f(i);
            }
            t.elapsed().as_nanos() as f64 / per_batch as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[batches / 2]
}

fn main() {
    let model = match std::env::args().nth(1) {
        None => Robot::irb5500(),
        Some(path) => {
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
            Robot::from_toml(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
        }
    };
    let mut rng = SplitMix64(42);
    let n = 4096;
    let configs: Vec<Joints> = (0..n).map(|_| model.random_admissible(&mut rng)).collect();
    let targets: Vec<_> = configs.iter().map(|q| model.flange(q)).collect();
    let seeds: Vec<Joints> = configs
        .iter()
        .map(|q| q + Joints::from_fn(|_, _| (rng.next_f64() * 2.0 - 1.0) * 2f64.to_radians()))
        .collect();
    let mut data = Data::default();

    let fk = median_ns(21, 200_000, |i| {
        let q = &configs[i % n];
        black_box(model.flange(black_box(q)));
    });
    let fk_tcp = median_ns(21, 200_000, |i| {
        black_box(model.tcp(black_box(&configs[i % n])));
    });
    let fk_jac = median_ns(21, 200_000, |i| {
        black_box(model.fk_jacobian(black_box(&configs[i % n]), &mut data));
    });
    let mut failures = 0usize;
    let track = median_ns(21, 50_000, |i| {
        if model
            .ik_track(&targets[i % n], &seeds[i % n], &mut data)
            .is_none()
        {
            failures += 1;
        }
    });
    let mut total_solutions = 0usize;
    let all = median_ns(21, 2_000, |i| {
        total_solutions += model
            .ik_all(black_box(&targets[i % n]), &mut data)
            .as_slice()
            .len();
    });
    let starts = model.spread_starts(64);
    let mut numeric_solutions = 0usize;
    let numeric = median_ns(21, 200, |i| {
        numeric_solutions += model
            .ik_all_numeric(black_box(&targets[i % n]), &starts, &mut data)
            .len();
    });
    println!("robot: {} ({:?})", model.name(), model.topology());
    println!(
        "machine: {} threads available; single-thread medians of 21 batches",
        std::thread::available_parallelism().map_or(1, |p| p.get())
    );
    println!("fk flange                 {fk:8.1} ns");
    println!("fk tcp                    {fk_tcp:8.1} ns");
    println!("fk + jacobian             {fk_jac:8.1} ns");
    println!(
        "ik track (2 deg seed)     {:8.1} ns   failures {failures} of {}",
        track,
        21 * 50_000
    );
    println!(
        "ik all branches           {:8.2} us   mean solutions {:.2}",
        all / 1000.0,
        total_solutions as f64 / (21.0 * 2000.0)
    );
    println!(
        "ik all, 64-start Newton   {:8.2} us   mean solutions {:.2}",
        numeric / 1000.0,
        numeric_solutions as f64 / (21.0 * 200.0)
    );
}
