//! Two robot files of one arm against each other (for example the bundled IRB 5500 against the
//! CAD-based URDFs of `work-r-labs/robots`, imported with `basepos robot import`).
//!
//! The two base frames F1 may stand at different heights on axis 1 (each file puts F1 where its
//! source does): both are moved to the shoulder (axis 1 at the height where row 2 starts). Each
//! joint of B turns with A's or against it, as their axes point at zero, and the two files may
//! count a joint from different zeros: the whole quarter turns per joint that bring B's flange
//! closest to A's are found first (and printed). Over 1,000 random configurations within A's
//! limits it then prints the largest difference of the flange origins (mm) and of the flange z
//! axes (the spray direction, degrees), and both files' rows.
//!
//! Run: `cargo run --release -p basepos-tools --bin robot-compare A.toml B.toml`
//!
//! `robot-compare A.toml B.toml --solids-out OUT.toml` also writes A's robot file with B's
//! collision solids carried into A's frames (each of B's frames at its joints' match of A's
//! zero configuration, the shoulders aligned): A's kinematics with, say, CAD-fitted capsules.
//!
//! `robot-compare --urdf-lengths FILE.urdf BASE_LINK TIP_LINK` prints instead the DH lengths of
//! the six moving joints from BASE_LINK to TIP_LINK as the URDF's axes give them, for a chain
//! that cannot be imported (the IRB 5500-27 export has no axis 6).

use basepos_kinematics::sample::SplitMix64;
use basepos_kinematics::{Data, Joints, Pose, Robot};
use nalgebra::{Translation3, Vector3};

fn load(path: &str) -> Robot {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Robot::from_toml(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The flange seen from the shoulder: F1 lowered by row 1's height, turned by the mount.
fn from_shoulder(model: &Robot, q: &Joints) -> Pose {
    let d1 = model.dh_rows()[0].d_mm;
    let mount = Pose::from_parts(Translation3::identity(), *model.mount());
    Pose::from_parts(Translation3::new(0.0, 0.0, -d1), Default::default()) * mount * model.flange(q)
}

/// +1 or -1 per joint: whether B's axis points as A's at zero (seen from the shoulder).
fn joint_signs(a: &Robot, b: &Robot) -> [f64; 6] {
    let axes = |m: &Robot| {
        let mut data = Data::default();
        m.fk_axes(&Joints::zeros(), &mut data);
        let rows = [0, 1, 2, 3, 4, 6];
        rows.map(|r| *m.mount() * data.axes[r].z)
    };
    let (za, zb) = (axes(a), axes(b));
    std::array::from_fn(|i| za[i].dot(&zb[i]).signum())
}

fn print_rows(name: &str, m: &Robot) {
    println!("{name}: {}", m.name());
    for (r, label) in m.dh_rows().iter().zip(["1", "2", "3", "4", "5", "6th"]) {
        println!(
            "  row {label:>3}: alpha {:9.4} deg  a {:10.3} mm  d {:10.3} mm  offset {:9.4} deg",
            r.alpha.to_degrees(),
            r.a_mm,
            r.d_mm,
            r.offset.to_degrees()
        );
    }
}

/// `--urdf-lengths`: twist, normal and offset of each pair of consecutive axes.
fn urdf_lengths(path: &str, base: &str, tip: &str) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let pairs =
        basepos_urdf::axis_pairs(&text, base, tip).unwrap_or_else(|e| panic!("{path}: {e}"));
    for p in pairs {
        println!(
            "{:>8} -> {:<8} twist {:8.4} deg  normal {:9.3} mm  then along {:<8} {:9.3} mm",
            p.from,
            p.to,
            p.twist_rad.to_degrees(),
            p.normal_mm,
            p.to,
            p.offset_mm
        );
    }
}

/// A's robot file text with B's solids, moved from B's frames into A's at the zero
/// configuration (`zeros`: B's joint values there; the shoulders aligned).
fn solids_in(a_text: &str, a: &Robot, b: &Robot, zeros: &Joints) -> String {
    let solids = b.solids().expect("B has no collision solids");
    let (fa, fb) = (a.frames(&Joints::zeros()), b.frames(zeros));
    let shoulder = |m: &Robot| Translation3::new(0.0, 0.0, -m.dh_rows()[0].d_mm);
    let mount = |m: &Robot| Pose::from_parts(Translation3::identity(), *m.mount());
    // A point of B's frame k seen in A's frame k.
    let carry = |k: usize, p: &Vector3<f64>| {
        let world = shoulder(b) * mount(b) * fb[k] * nalgebra::Point3::from(*p);
        let in_a = (shoulder(a) * mount(a) * fa[k]).inverse() * world;
        format!("[{}, {}, {}]", in_a.x, in_a.y, in_a.z)
    };
    let kept = a_text
        .split("\n[collision]")
        .next()
        .unwrap_or(a_text)
        .trim_end();
    let kept = kept
        .split("\n# Collision solids")
        .next()
        .unwrap_or(kept)
        .trim_end();
    let pairs: Vec<String> = solids
        .self_pairs
        .iter()
        .map(|[i, j]| {
            format!(
                "[{:?}, {:?}]",
                solids.solids[*i].name, solids.solids[*j].name
            )
        })
        .collect();
    let mut out = format!(
        "{kept}\n\n# Solids carried from {} by robot-compare --solids-out.\n[collision]\nself_pairs = [{}]\nsource = {:?}\n",
        b.name(),
        pairs.join(", "),
        format!("{}, carried into this robot's frames", solids.source)
    );
    for s in &solids.solids {
        if !s.side.is_empty() {
            eprintln!("{}: on side joints, left out (not carried)", s.name);
            continue;
        }
        out += &format!(
            "\n[[solid]]\nname = {:?}\nframe = {:?}\na_mm = {}\nb_mm = {}\nradius_mm = {}\n",
            s.name,
            basepos_kinematics::FRAME_NAMES[s.frame],
            carry(s.frame, &s.a_mm),
            carry(s.frame, &s.b_mm),
            s.radius_mm
        );
        if !s.hull_mm.is_empty() {
            let corners: Vec<String> = s.hull_mm.iter().map(|p| carry(s.frame, p)).collect();
            out += &format!("hull_mm = [{}]\n", corners.join(", "));
        }
    }
    out
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let [flag, path, base, tip] = args.as_slice()
        && flag == "--urdf-lengths"
    {
        return urdf_lengths(path, base, tip);
    }
    let (a_path, b_path, solids_out) = match args.as_slice() {
        [a, b] => (a, b, None),
        [a, b, flag, out] if flag == "--solids-out" => (a, b, Some(out)),
        _ => panic!("usage: robot-compare A.toml B.toml [--solids-out OUT.toml]"),
    };
    let (a, b) = (load(a_path), load(b_path));
    print_rows("A", &a);
    print_rows("B", &b);
    let signs = joint_signs(&a, &b);
    println!("joint signs of B against A: {signs:?}");
    let mut rng = SplitMix64(23);
    let configs: Vec<Joints> = (0..1000).map(|_| a.random_admissible(&mut rng)).collect();
    let compare = |zeros: &[f64; 6], configs: &[Joints]| {
        let (mut mm, mut deg, mut worst) = (0.0_f64, 0.0_f64, Joints::zeros());
        for q in configs {
            let qb = Joints::from_fn(|i, _| signs[i] * q[i] + zeros[i]);
            let (fa, fb) = (from_shoulder(&a, q), from_shoulder(&b, &qb));
            let d = (fa.translation.vector - fb.translation.vector).norm();
            let (za, zb) = (fa.rotation * Vector3::z(), fb.rotation * Vector3::z());
            if d > mm {
                worst = *q;
            }
            mm = mm.max(d);
            deg = deg.max(za.cross(&zb).norm().atan2(za.dot(&zb)).to_degrees());
        }
        (mm, deg, worst)
    };
    // Quarter-turn zero offsets for joints 1, 4 and 6 (the arm's joints 2 and 3 are pinned by
    // the shared zero pose of the arm), scored on 50 configurations.
    let quarter = std::f64::consts::FRAC_PI_2;
    let mut best = ([0.0; 6], f64::INFINITY);
    for code in 0..4usize.pow(4) {
        let k = |j: usize| ((code / 4usize.pow(j as u32)) % 4) as f64 * quarter;
        let zeros = [k(0), 0.0, 0.0, k(1), k(2), k(3)];
        let (mm, deg, _) = compare(&zeros, &configs[..50]);
        if mm + deg < best.1 {
            best = (zeros, mm + deg);
        }
    }
    let zeros = best.0;
    let shown: Vec<String> = zeros
        .iter()
        .map(|z| format!("{:.0}", z.to_degrees()))
        .collect();
    println!("zero offsets of B's joints (deg): {}", shown.join(", "));
    let (mm, deg, worst) = compare(&zeros, &configs);
    if let Some(out) = solids_out {
        let text = std::fs::read_to_string(a_path).expect("A's file");
        let b_zero = Joints::from_fn(|i, _| zeros[i]);
        std::fs::write(out, solids_in(&text, &a, &b, &b_zero)).expect("write --solids-out");
        println!("wrote {out}: A's robot with B's solids");
    }
    println!("over 1000 random configurations within A's limits:");
    println!("  largest flange position difference {mm:.3} mm");
    println!("  largest flange z-axis difference   {deg:.4} deg");
    let w: Vec<String> = worst
        .iter()
        .map(|v| format!("{:.1}", v.to_degrees()))
        .collect();
    println!(
        "  (largest position difference at q = {} deg)",
        w.join(", ")
    );
}
