//! A stretch of a joint track, the unit the swept check and its proofs work on.

/// A stretch of a track: poses `i..=j`, or the fractions `lo..hi` of step `i` (to pose i + 1).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Span {
    /// Poses `i..=j` and the steps between them.
    Poses(usize, usize),
    /// The fractions `lo..hi` of step `i`.
    Step(usize, f64, f64),
}
