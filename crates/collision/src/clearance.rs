//! The best track's smallest clearance (method section 13; docs/collision.md, "Output"):
//! branch and bound over the sweep's stretches, with exact distances (the hulls' where solids
//! have them) and the sweep's motion bounds.

use std::cell::OnceCell;

use basepos_kinematics::{ArmFrames, Joints, Robot};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::cell::{CLEARANCE_PIECE_POSES, Cell, Clearance, clearance_tolerance_mm};
use crate::scene::WorldCapsule;
use crate::sweep::{Span, Sweep};

impl Cell {
    /// The smallest distance from any solid to any object along the track (to within
    /// [`clearance_tolerance_mm`] along the steps when `swept`), or `None` without objects:
    /// branch and bound, where a stretch whose distance at its middle less the motion bound
    /// cannot beat the best so far is not split.
    pub fn track_clearance(
        &self,
        model: &Robot,
        base_mm: &Vector3<f64>,
        joints: &[Joints],
        swept: bool,
    ) -> Option<Clearance> {
        if self.scene.objects.is_empty() || joints.is_empty() {
            return None;
        }
        let sweep = Sweep::new(self, model, base_mm, joints);
        let start = self.pose_clearance(&sweep, joints.len());
        if !swept {
            return start;
        }
        let solids = &self.solids.solids;
        let pairs: Vec<(usize, usize)> = (0..solids.len())
            .filter(|&s| !solids[s].is_static())
            .flat_map(|s| (0..self.scene.objects.len()).map(move |o| (s, o)))
            .collect();
        // The track in pieces of a few poses, searched in parallel, each from the best of the
        // poses (the pieces share their end poses, so together they hold every step).
        let last = joints.len() - 1;
        let pieces: Vec<Span> = (0..last.max(1))
            .step_by(CLEARANCE_PIECE_POSES)
            .map(|i| Span::Poses(i, (i + CLEARANCE_PIECE_POSES).min(last)))
            .collect();
        pieces
            .into_par_iter()
            .map(|piece| self.piece_clearance(&sweep, piece, &pairs, start))
            .reduce(
                || start,
                |a, b| match (a, b) {
                    (Some(x), Some(y)) if y.distance_mm < x.distance_mm => Some(y),
                    (None, y) => y,
                    (x, _) => x,
                },
            )
    }

    /// The distance to object `o` of solid `s` (its hull where it has one, at its frame among
    /// `frames`; else its capsule, `caps[s]`) when below `cap`, which then updates `best`
    /// (near pose `near`). The capsule's distance comes first: it is never more than the
    /// hull's.
    fn consider(
        &self,
        best: &mut Option<Clearance>,
        (s, o): (usize, usize),
        (caps, frames): (&[WorldCapsule], impl FnOnce() -> ArmFrames),
        near: usize,
        cap: f64,
    ) -> Option<f64> {
        let object = &self.scene.objects[o];
        let mut d = object.distance_below(&caps[s], cap)?;
        if let Some(h) = &self.hulls[s] {
            let frame = frames().of(&self.solids.solids[s]);
            d = object.hull_distance_below(&h.at(&frame, &caps[s]), cap)?;
        }
        if best.is_none_or(|b| d < b.distance_mm) {
            *best = Some(Clearance {
                distance_mm: d,
                pose: near,
                solid: s,
                object: o,
            });
        }
        Some(d)
    }

    /// The smallest clearance at the `poses` poses themselves (a static solid has only one):
    /// the bound the sweep starts from.
    fn pose_clearance(&self, sweep: &Sweep, poses: usize) -> Option<Clearance> {
        let mut best: Option<Clearance> = None;
        // Each pose's frames, found once when some hull needs them.
        let at: Vec<OnceCell<ArmFrames>> = (0..poses).map(|_| OnceCell::new()).collect();
        for (s, solid) in self.solids.solids.iter().enumerate() {
            let poses = if solid.is_static() { 1 } else { poses };
            for o in 0..self.scene.objects.len() {
                for (i, caps) in sweep.at_pose.rows().take(poses).enumerate() {
                    let floor = best.map_or(f64::INFINITY, |b| b.distance_mm);
                    let frames = || {
                        *at[i]
                            .get_or_init(|| sweep.model.solid_frames(&sweep.base, &sweep.joints[i]))
                    };
                    self.consider(&mut best, (s, o), (caps, frames), i, floor);
                }
            }
        }
        best
    }

    /// The smallest clearance along one piece of the track, by branch and bound over its
    /// stretches from `start`: a stretch is split only while some pair of `pairs` could still
    /// beat the best by more than the tolerance.
    fn piece_clearance(
        &self,
        sweep: &Sweep,
        piece: Span,
        pairs: &[(usize, usize)],
        start: Option<Clearance>,
    ) -> Option<Clearance> {
        let mut best = start;
        let mut stack = vec![(piece, pairs.to_vec())];
        while let Some((span, open)) = stack.pop() {
            let node = sweep.node(span);
            let frames = OnceCell::new();
            let mut still = Vec::new();
            for &(s, o) in &open {
                let offset = self.hull_offset_mm(s);
                let turning = if offset > 0.0 {
                    offset * sweep.frame_turn(span, s)
                } else {
                    0.0
                };
                let moving = node.grow[s] + turning;
                let floor = best.map_or(f64::INFINITY, |b| b.distance_mm);
                // Only a distance below `floor + moving - tolerance` can matter: above it, no
                // configuration of the stretch beats the best by more than the tolerance.
                let tolerance = clearance_tolerance_mm(floor.min(1e9));
                let cap = floor + (moving - tolerance).max(0.0);
                let at = || *frames.get_or_init(|| sweep.model.solid_frames(&sweep.base, &node.q));
                let Some(d) =
                    self.consider(&mut best, (s, o), (&node.capsules, at), node.near, cap)
                else {
                    continue;
                };
                let floor = best.map_or(d, |b| b.distance_mm);
                let tolerance = clearance_tolerance_mm(floor);
                let settled = matches!(span, Span::Step(..)) && moving <= tolerance;
                if d - moving < floor - tolerance && !settled {
                    still.push((s, o));
                }
            }
            if !still.is_empty() {
                sweep.split(span, |part| stack.push((part, still.clone())));
            }
        }
        best
    }
}
