//! What the map's sampling collects before the dilation (method section 8).

use crate::grid::{AZIMUTH_CELLS, Grid, SphereLayout};

/// What the sampling collects: the packed direction bits ([`SphereLayout`]) per block and the
/// range of `sin psi0` of the samples per block and azimuth cell (of each sample's own
/// direction; queries look at the cells within the direction bound), in f32.
/// Small, so that the blocks one sweep of q2 touches stay in cache.
pub(crate) struct Acc {
    pub(crate) bits: Vec<u64>,
    pub(crate) umin: Vec<f32>,
    pub(crate) umax: Vec<f32>,
    pub(crate) samples: u64,
}

impl Acc {
    pub(crate) fn new(grid: &Grid, layout: &SphereLayout) -> Acc {
        Acc {
            bits: vec![0; grid.blocks() * layout.words()],
            umin: vec![f32::INFINITY; grid.blocks() * AZIMUTH_CELLS],
            umax: vec![f32::NEG_INFINITY; grid.blocks() * AZIMUTH_CELLS],
            samples: 0,
        }
    }

    pub(crate) fn merge(mut self, other: Acc) -> Acc {
        self.bits
            .iter_mut()
            .zip(&other.bits)
            .for_each(|(a, b)| *a |= b);
        self.umin
            .iter_mut()
            .zip(&other.umin)
            .for_each(|(a, b)| *a = a.min(*b));
        self.umax
            .iter_mut()
            .zip(&other.umax)
            .for_each(|(a, b)| *a = a.max(*b));
        self.samples += other.samples;
        self
    }
}
