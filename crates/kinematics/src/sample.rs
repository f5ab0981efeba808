//! Reproducible sampling of admissible configurations (tests, benchmarks, map validation).

use crate::links::Joints;
use crate::model::Model;

/// SplitMix64: a small, fast, seedable generator, the same on every platform.
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// Next value, uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

impl Model {
    /// A uniformly drawn configuration within the joint limits that keeps the wrist margin.
    pub fn random_admissible(&self, rng: &mut SplitMix64) -> Joints {
        loop {
            let q = Joints::from_fn(|j, _| {
                let r = self.limits[j];
                r.min + (r.max - r.min) * rng.next_f64()
            });
            if self.wrist.ok(q[4]) {
                return q;
            }
        }
    }
}
