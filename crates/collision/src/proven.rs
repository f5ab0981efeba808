//! Steps of a track on which a test is proven to hold by bounds alone, before the sweep's
//! search (method section 13; docs/collision.md, "Proven steps").
//!
//! Along a joint-linear step `l -> l + 1`, every end of a solid's capsule stays within
//! `A / 8` of the chord between its two end positions (`A` the bound on its second
//! derivative), so within `|chord| / 2 + A / 8` of its position at the nearer pose; and within
//! `sum_r min(R_r theta_r / 2, 2 R_r)` of it (each row `r` turning by `theta_r` moves it along
//! an arc of radius at most the lever arm `R_r`): `g` is the smaller.
//! - Against an object: the step's capsules lie in the box of the four end positions grown by
//!   the radius and the smaller of `A / 8` and that arc bound; when that box is farther than
//!   the clearance from the object's bounding box, no configuration of the step comes closer.
//!   Or when the capsule at both poses is farther than the clearance plus `g` from that box
//!   (the exact segment-box distance less the radius).
//! - A self pair `(a, b)`: when their step boxes do not meet, or both poses' capsules are
//!   farther apart than `g_a + g_b`, no configuration of the step lets them touch.
//!
//! A stretch whose steps are all proven needs no test. A proven test could never fail, so
//! leaving it out changes neither the verdict nor the contact the search reports.

use nalgebra::{Point3, Vector3};

use crate::scene::WorldCapsule;

/// How much a bound must clear its limit by to count as a proof, mm (rounding).
const PROOF_MARGIN_MM: f64 = 1e-6;

/// The proven steps of one test along one track.
pub(crate) struct Proven {
    /// Unproven steps before each step (one more entry than steps).
    unproven_before: Vec<u32>,
}

impl Proven {
    /// From each step's proof.
    pub(crate) fn from_steps(proven: impl Iterator<Item = bool>) -> Proven {
        let mut unproven_before = vec![0];
        let mut count = 0;
        for p in proven {
            count += u32::from(!p);
            unproven_before.push(count);
        }
        Proven { unproven_before }
    }

    fn steps(&self) -> usize {
        self.unproven_before.len() - 1
    }

    /// Whether step `l` is proven.
    pub(crate) fn step(&self, l: usize) -> bool {
        self.unproven_before[l + 1] == self.unproven_before[l]
    }

    /// Whether the stretch `span` of the track is proven.
    pub(crate) fn covers(&self, span: crate::span::Span) -> bool {
        match span {
            crate::span::Span::Poses(i, j) => self.poses(i, j),
            crate::span::Span::Step(l, ..) => self.step(l),
        }
    }

    /// Whether the poses `i..=j` and the steps between them are proven: for one pose, a step
    /// on either side (its ends are the pose).
    pub(crate) fn poses(&self, i: usize, j: usize) -> bool {
        if i == j {
            return (i > 0 && self.step(i - 1)) || (i < self.steps() && self.step(i));
        }
        self.unproven_before[j] == self.unproven_before[i]
    }
}

/// The box of a step's capsules: the four end positions, grown by `grow_mm`.
pub(crate) fn step_box(a: &WorldCapsule, b: &WorldCapsule, grow_mm: f64) -> [Vector3<f64>; 2] {
    let ends: [&Point3<f64>; 4] = [&a.ends[0], &a.ends[1], &b.ends[0], &b.ends[1]];
    let lo = ends.iter().fold(ends[0].coords, |m, p| m.inf(&p.coords));
    let hi = ends.iter().fold(ends[0].coords, |m, p| m.sup(&p.coords));
    let g = Vector3::repeat(grow_mm);
    [lo - g, hi + g]
}

/// The distance between two boxes `[lo, hi]` (0 when they overlap).
fn box_gap(a: &[Vector3<f64>; 2], b: &[Vector3<f64>; 2]) -> f64 {
    Vector3::from_fn(|k, _| (b[0][k] - a[1][k]).max(a[0][k] - b[1][k]).max(0.0)).norm()
}

/// Whether two boxes are apart (by more than the proof's margin).
pub(crate) fn boxes_apart(a: &[Vector3<f64>; 2], b: &[Vector3<f64>; 2]) -> bool {
    box_gap(a, b) > PROOF_MARGIN_MM
}

/// Whether a solid's step whose capsules lie in the box `swept` (its [`step_box`] grown by
/// the radius and by how far the ends leave it) keeps more than `clearance_mm` from an object
/// inside the box `object`.
pub(crate) fn object_step(
    swept: &[Vector3<f64>; 2],
    object: &[Vector3<f64>; 2],
    clearance_mm: f64,
) -> bool {
    box_gap(swept, object) > clearance_mm + PROOF_MARGIN_MM
}

/// Whether two sides apart by more than `d0_mm` and `d1_mm` at a step's two poses stay apart
/// along it, moving towards each other by at most `g_mm` from the nearer pose: a self pair,
/// or a solid and an object's bounding box (less the clearance).
pub(crate) fn apart_step(d0_mm: f64, d1_mm: f64, g_mm: f64) -> bool {
    d0_mm.min(d1_mm) - g_mm > PROOF_MARGIN_MM
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::capsule;

    #[test]
    fn stretches_are_proven_only_when_every_step_is() {
        let p = Proven::from_steps([true, false, true, true].into_iter());
        assert!(p.step(0) && !p.step(1) && p.step(2));
        assert!(p.poses(2, 4) && !p.poses(0, 2) && !p.poses(1, 2));
        // A pose is proven by a proven step on either side.
        assert!(p.poses(1, 1) && p.poses(4, 4) && p.poses(0, 0));
        let q = Proven::from_steps([false].into_iter());
        assert!(!q.poses(0, 0) && !q.poses(1, 1));
        assert!(!Proven::from_steps(std::iter::empty()).poses(0, 0));
    }

    #[test]
    fn a_step_box_holds_the_radius_and_the_sag() {
        let object = [
            Vector3::new(0.0, 100.0, 0.0),
            Vector3::new(10.0, 110.0, 10.0),
        ];
        let a = capsule([0.0, 0.0, 0.0], [10.0, 0.0, 0.0], 40.0);
        let b = capsule([0.0, 20.0, 0.0], [10.0, 20.0, 0.0], 40.0);
        // The box reaches y = 20 + 40 + A/8: 40 mm from the object with A = 0.
        let swept = |sag: f64| step_box(&a, &b, a.radius_mm + sag);
        assert!(object_step(&swept(0.0), &object, 39.0));
        assert!(!object_step(&swept(0.0), &object, 40.0));
        assert!(!object_step(&swept(2.0), &object, 39.0));
        assert!(apart_step(5.0, 7.0, 4.9) && !apart_step(5.0, 7.0, 5.0));
    }
}
