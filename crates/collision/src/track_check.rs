//! The swept check of a whole track (docs/collision.md, "The rule, and how it is checked"): a
//! search over the track's stretches, each test proven clear by bounds, failed by the plain
//! solids, or split, down to the sweep tolerance.

use basepos_kinematics::{ArmFrames, Joints, Robot};
use nalgebra::Vector3;

use crate::cell::{Cell, Contact, Other, SWEEP_TOLERANCE_MM, Test};
use crate::proven::Proven;
use crate::span::Span;
use crate::sweep::{Node, Sweep};

/// What the sweep's search makes of one test on one stretch.
enum Verdict {
    /// No configuration of the stretch fails it (or, on a sub-step, none by more than the
    /// tolerance).
    Clear,
    /// The plain solids at the middle fail it.
    Contact,
    /// Undecided: the stretch is split.
    Open,
}

impl Verdict {
    fn open_unless(settled: bool) -> Verdict {
        if settled {
            Verdict::Clear
        } else {
            Verdict::Open
        }
    }
}

impl Cell {
    /// What the search does with test `t` on `span` (middle `node`): the grown capsules
    /// prove it clear, the plain solids fail it, or the span must be split. With a hull, the
    /// hull decides where the grown capsule touches (`frames`: the middle's, found once).
    fn verdict(
        &self,
        t: &Test,
        sweep: &Sweep,
        span: Span,
        node: &Node,
        frames: &mut Option<ArmFrames>,
    ) -> Verdict {
        // A self pair moves together with the arm before it: its relative motion bounds it.
        // A moving base moves the solids, not the objects: objects are kept the drift apart
        // more, which no split of the stretch makes smaller.
        let (relative, drift) = match t.other {
            Other::Solid(b) => (sweep.relative_growth(span, t.solid, b), 0.0),
            Other::Object(_) => (f64::INFINITY, sweep.drift_mm),
        };
        let closing = Self::closing(t, |s| node.grow[s]).min(relative);
        if !self.touches(t, &node.capsules, closing + drift) {
            return Verdict::Clear;
        }
        // Proven by the turns' bound: no configuration here touches.
        let turned = |s| sweep.turned(span, s).unwrap_or(f64::INFINITY);
        let bound = Self::closing(t, turned);
        if bound < closing && !self.touches(t, &node.capsules, bound + drift) {
            return Verdict::Clear;
        }
        let at_step = matches!(span, Span::Step(..));
        if self.has_hull(t) {
            let frames =
                frames.get_or_insert_with(|| sweep.model.solid_frames(&sweep.base, &node.q));
            let hull_grow = |s| node.grow[s] + self.hull_offset_mm(s) * sweep.frame_turn(span, s);
            let closing = Self::closing(t, hull_grow).min(relative);
            if !self.hull_touches(t, &node.capsules, frames, closing + drift) {
                return Verdict::Clear;
            }
            if closing == 0.0 || self.hull_touches(t, &node.capsules, frames, drift) {
                return Verdict::Contact;
            }
            return Verdict::open_unless(at_step && closing <= SWEEP_TOLERANCE_MM);
        }
        // The grown capsules touch: the plain ones here may already.
        if closing == 0.0 || self.touches(t, &node.capsules, drift) {
            return Verdict::Contact;
        }
        // Within the tolerance of a configuration that keeps the rule, or still open.
        Verdict::open_unless(at_step && closing <= SWEEP_TOLERANCE_MM)
    }

    /// A configuration of the track at which the plain capsule of some test is too close, or
    /// `None` when the whole track keeps the rule. `joints` are consecutive configurations
    /// joined by joint-linear motion; with `swept` false only the configurations themselves
    /// count (a target set, which has no motion between targets).
    pub fn track_contact(
        &self,
        model: &Robot,
        base_mm: &Vector3<f64>,
        joints: &[Joints],
        swept: bool,
    ) -> Option<(usize, Contact)> {
        let tests = self.tests();
        if tests.is_empty() || joints.is_empty() {
            return None;
        }
        if !swept {
            let base = Self::base_pose(model, base_mm);
            for (i, q) in joints.iter().enumerate() {
                let caps = self.posed(model, &base, q);
                let mut frames = None;
                let mut fails = |t: &Test| {
                    self.touches(t, &caps, 0.0)
                        && (!self.has_hull(t) || {
                            let f = frames.get_or_insert_with(|| model.solid_frames(&base, q));
                            self.hull_touches(t, &caps, f, 0.0)
                        })
                };
                if let Some(t) = tests.iter().find(|t| fails(t)) {
                    return Some((i, t.contact()));
                }
            }
            return None;
        }
        self.swept_contact(&Sweep::new(self, model, base_mm, joints))
    }

    /// The swept check of one prepared sweep: the first configuration found too close.
    pub(crate) fn swept_contact(&self, sweep: &Sweep) -> Option<(usize, Contact)> {
        let tests = self.tests();
        // Each stretch carries the tests still open on it, so that its middle is computed
        // once for all of them; a test proven on the stretch by bounds alone is left out.
        let proven: Vec<Proven> = tests.iter().map(|t| sweep.proven(t)).collect();
        let mut stack: Vec<(Span, Vec<usize>)> = vec![(sweep.root(), (0..tests.len()).collect())];
        while let Some((span, mut open)) = stack.pop() {
            open.retain(|&k| !proven[k].covers(span));
            if open.is_empty() {
                continue;
            }
            let node = sweep.node(span);
            let mut frames = None;
            let mut still = Vec::new();
            for k in open {
                match self.verdict(&tests[k], sweep, span, &node, &mut frames) {
                    Verdict::Clear => {}
                    Verdict::Contact => return Some((node.near, tests[k].contact())),
                    Verdict::Open => still.push(k),
                }
            }
            if !still.is_empty() {
                sweep.split(span, |part| stack.push((part, still.clone())));
            }
        }
        None
    }
}
