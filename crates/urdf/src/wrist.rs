//! The wrist-singularity rule of an imported arm (method section 4): the values of q5 at which
//! the wrist's three rotation axes (axis 4, joint 5's effective axis, axis 6) lie in one plane,
//! so that the wrist loses a direction, found from the rows. A spherical wrist is singular
//! where axes 4 and 6 line up (q5 = 0 and 180 degrees); a coupled wrist there and where its
//! bend is largest (q5 = 180 degrees for the IRB 5500's).

use basepos_kinematics::{DhRow, Link};
use nalgebra::Vector3;

use crate::dh::DhArm;
use crate::overlay::Overlay;

/// The margin kept from a singular value when the overlay gives none, degrees (the bundled
/// IRB 5500's).
pub const DEFAULT_MARGIN_DEG: f64 = 10.0;

/// `|det[z4, w5, z6]|` at q5 (radians), in frame 4: zero where the wrist is singular. Joint 5
/// turns row 5 and, through its gear, row 5b: its effective axis is `w5 = z5 + gear z5b`.
/// Independent of q4 (which turns all three) and q6 (which turns about z6).
fn misalignment(arm: &DhArm, q5: f64) -> f64 {
    let [.., r5, r6] = &arm.rows;
    // Row 5b turns by -q5; a spherical wrist's row 6 is fixed.
    let gear = arm.sixth.gear();
    let row = |r: &DhRow, theta: f64| Link::from_dh(r, 4, 1.0).at_angle(theta);
    let t5 = row(r5, r5.offset + q5);
    let t6 = t5 * row(r6, r6.offset + gear * q5);
    let z = Vector3::z();
    let w5 = t5.rotation * z + t6.rotation * z * gear;
    let z6 = (t6 * arm.flange).rotation * z;
    z.dot(&w5.cross(&z6)).abs()
}

/// A local minimum of the misalignment below this is a singular value: URDFs round their angles (the ROS-Industrial IRB 5400 gives its wrist
/// tilts as 0.6109 and 1.2217 rad, which leave axis 6 off axis 4 by 1e-4 rad at q5 = 0).
const NEAR_SINGULAR: f64 = 1e-3;

/// Local minima of the misalignment over a full turn, refined, where it vanishes (degrees).
fn singular_q5_deg(arm: &DhArm) -> Vec<f64> {
    const STEPS: usize = 3600;
    let step = std::f64::consts::TAU / STEPS as f64;
    let at = |k: usize| -std::f64::consts::PI + k as f64 * step;
    let f: Vec<f64> = (0..STEPS).map(|k| misalignment(arm, at(k))).collect();
    let mut found = Vec::new();
    for k in 0..STEPS {
        let (prev, next) = (f[(k + STEPS - 1) % STEPS], f[(k + 1) % STEPS]);
        if f[k] > prev || f[k] > next {
            continue;
        }
        // Golden-section search on [at(k) - step, at(k) + step].
        let (mut lo, mut hi) = (at(k) - step, at(k) + step);
        for _ in 0..100 {
            let m1 = lo + (hi - lo) * 0.382;
            let m2 = lo + (hi - lo) * 0.618;
            if misalignment(arm, m1) < misalignment(arm, m2) {
                hi = m2
            } else {
                lo = m1
            }
        }
        let q = 0.5 * (lo + hi);
        let deg = (basepos_kinematics::wrap_angle(q).to_degrees() * 1e6).round() / 1e6;
        // Half a turn either way is one value: 180.
        let deg = if deg <= -180.0 + 1e-6 { 180.0 } else { deg };
        if misalignment(arm, q) < NEAR_SINGULAR
            && !found.iter().any(|&d: &f64| (d - deg).abs() < 1e-3)
        {
            found.push(deg);
        }
    }
    found.sort_by(f64::total_cmp);
    found
}

/// The overlay's `[wrist]`, else the computed singular values with [`DEFAULT_MARGIN_DEG`]:
/// singular values (deg), margin (deg) and the source line.
pub fn rule(arm: &DhArm, overlay: &Overlay) -> (Vec<f64>, f64, String) {
    match &overlay.wrist {
        Some(w) => (
            w.singular_q5_deg.clone(),
            w.margin_deg,
            "Wrist rule from the overlay.".into(),
        ),
        None => (
            singular_q5_deg(arm),
            DEFAULT_MARGIN_DEG,
            format!(
                "Wrist rule: the q5 values where the wrist's axes lie in one plane, from the \
                 rows; the margin is the bundled IRB 5500's {DEFAULT_MARGIN_DEG} degrees."
            ),
        ),
    }
}
