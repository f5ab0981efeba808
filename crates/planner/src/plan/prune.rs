//! Candidates decided before any IK: outside the platform's motion range (method section 5),
//! or rejected at some pose by the prefilter, the inverse reachability map (method section 8).

use nalgebra::Vector3;
use rayon::prelude::*;

use super::outcome::Outcome;
use super::settings::{PlanSettings, Prefilter, SearchSpace};
use crate::gun::Aims;

/// The pose that rejected the latest candidate, which [`prefilter_rejection`] asks first:
/// neighbouring candidates tend to fall out of reach at the same pose.
#[derive(Debug, Clone, Copy, Default)]
pub struct RejectionHint(Option<usize>);

/// A pose that `prefilter` rejects at base `base_mm`, or `None` when it allows every pose. It
/// asks first the pose in `hint`, then the others in [`crate::FlangeTargets::rejection_order`],
/// and records the pose that rejects. Whether some pose is rejected does not depend on the
/// order; which one is reported does.
pub fn prefilter_rejection(
    prefilter: &dyn Prefilter,
    aims: &Aims,
    base_mm: &Vector3<f64>,
    hint: &mut RejectionHint,
) -> Option<usize> {
    let first = hint.0.filter(|&i| i < aims.len());
    let rejected = first
        .into_iter()
        .chain(
            aims.flange
                .rejection_order()
                .iter()
                .copied()
                .filter(|&i| Some(i) != first),
        )
        .find(|&i| aims.rejected(prefilter, i, base_mm));
    if rejected.is_some() {
        hint.0 = rejected;
    }
    rejected
}

/// Candidates pruned in sequence with one [`RejectionHint`] (a fixed split of the grid).
const PRUNE_CHUNK: usize = 64;

/// Each candidate's outcome when it is decided before any IK (`None`: it goes to IK). Fixed
/// chunks, each with its own hint, make the pose reported for a pruned candidate the same
/// however the threads share the work.
pub(crate) fn prune(
    space: &SearchSpace,
    settings: &PlanSettings,
    prefilter: Option<&dyn Prefilter>,
) -> Vec<Option<Outcome>> {
    space
        .grid
        .candidates
        .par_chunks(PRUNE_CHUNK)
        .flat_map_iter(|chunk| {
            let mut hint = RejectionHint::default();
            chunk.iter().map(move |c| {
                if !settings.on_platform(&c.position_mm) {
                    return Some(Outcome::OutsidePlatform);
                }
                let aims = &space.at_yaw(c.yaw_deg).aims;
                let pose = prefilter
                    .and_then(|f| prefilter_rejection(f, aims, &c.position_mm, &mut hint))?;
                Some(Outcome::Pruned { pose })
            })
        })
        .collect()
}
