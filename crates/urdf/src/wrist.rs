//! The wrist-singularity rule of an imported arm (method section 4): the values of q5 at which
//! axis 6 lines up with axis 4, so that the two turn the flange alike, found from the rows.

use nalgebra::Vector3;

use crate::dh::DhArm;
use crate::overlay::Overlay;

/// The margin kept from a singular value when the overlay gives none, degrees (the bundled
/// IRB 5500's).
pub const DEFAULT_MARGIN_DEG: f64 = 10.0;

/// `|z4 x z6|` at q5 (radians): zero where axes 4 and 6 are parallel. Independent of q4, q6.
fn misalignment(arm: &DhArm, q5: f64) -> f64 {
    let [.., r5, r6] = &arm.rows;
    // Row 5b turns by -q5; a spherical wrist's row 6 is fixed.
    let gear = if arm.spherical { 0.0 } else { -1.0 };
    let t = DhArm::row_pose(r5, r5.offset + q5)
        * DhArm::row_pose(r6, r6.offset + gear * q5)
        * arm.flange;
    (t.rotation * Vector3::z()).cross(&Vector3::z()).norm()
}

/// A local minimum of the misalignment below this (the sine of the angle between axes 4 and
/// 6) is a singular value: URDFs round their angles (the ROS-Industrial IRB 5400 gives its wrist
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
        if misalignment(arm, q) < NEAR_SINGULAR
            && !found.iter().any(|&d: &f64| (d - deg).abs() < 1e-3)
        {
            found.push(deg);
        }
    }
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
                "Wrist rule: the q5 values where axes 4 and 6 line up, from the rows; the margin \
                 is the bundled IRB 5500's {DEFAULT_MARGIN_DEG} degrees."
            ),
        ),
    }
}
