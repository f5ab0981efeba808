//! Gaps within a stroke: a step between consecutive poses of one stroke far beyond the path's
//! usual spacing (a raster that jumps across a hole) is where the gun must go off. Such a
//! stroke is split there: the poses after the gap start a new stroke, so the joint-step rule,
//! the gun-speed simulation and the robot program treat the jump as a move between strokes.
//!
//! A step `d_i = |p_{i+1} - p_i|` within a stroke is a gap when `d_i > g`, with `g` given
//! (`--max-gap MM`) or, by default, `g = GAP_FACTOR * median_i(d_i)` over every step within a
//! stroke of the path.

use crate::path::SurfacePoint;

/// The default gap: a step this many times the path's median step within a stroke.
pub const GAP_FACTOR: f64 = 4.0;

/// The largest step within a stroke that does not split it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MaxGap {
    /// [`GAP_FACTOR`] times the path's median step within a stroke.
    Auto,
    /// This many mm.
    Mm(f64),
}

/// One split: where the stroke jumped and how far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// The stroke as the file numbered it (0-based, before any split).
    pub stroke: usize,
    /// The 1-based file lines on either side of the jump.
    pub lines: (usize, usize),
    /// The jump, mm.
    pub jump_mm: f64,
    /// The largest step that does not split, mm.
    pub max_gap_mm: f64,
    /// The path's median step within a stroke, mm.
    pub median_step_mm: f64,
}

/// The distance between two consecutive poses, mm.
fn step_mm(a: &SurfacePoint, b: &SurfacePoint) -> f64 {
    (b.frame.translation.vector - a.frame.translation.vector).norm()
}

/// The median of the steps within strokes, mm (`None` without any).
fn median_step_mm(points: &[SurfacePoint]) -> Option<f64> {
    let mut steps: Vec<f64> = points
        .windows(2)
        .filter(|w| w[0].stroke == w[1].stroke)
        .map(|w| step_mm(&w[0], &w[1]))
        .collect();
    if steps.is_empty() {
        return None;
    }
    steps.sort_by(f64::total_cmp);
    Some(steps[steps.len() / 2])
}

/// Splits the strokes of `points` (in path order) at every gap beyond `max_gap`, renumbering
/// the strokes in path order, and returns the gaps found.
pub fn split_at_gaps(points: &mut [SurfacePoint], max_gap: MaxGap) -> Vec<Gap> {
    let Some(median) = median_step_mm(points) else {
        return Vec::new();
    };
    let limit = match max_gap {
        MaxGap::Auto => GAP_FACTOR * median,
        MaxGap::Mm(mm) => mm,
    };
    let mut gaps = Vec::new();
    let mut shift = 0;
    for i in 1..points.len() {
        let (before, after) = points.split_at_mut(i);
        let (prev, this) = (&before[i - 1], &mut after[0]);
        let same_stroke = this.stroke + shift == prev.stroke;
        let jump = step_mm(prev, this);
        if same_stroke && jump > limit {
            gaps.push(Gap {
                stroke: this.stroke,
                lines: (prev.line, this.line),
                jump_mm: jump,
                max_gap_mm: limit,
                median_step_mm: median,
            });
            shift += 1;
        }
        this.stroke += shift;
    }
    gaps
}

#[cfg(test)]
mod tests {
    use super::*;
    use basepos_kinematics::Pose;
    use nalgebra::{Rotation3, Translation3};

    fn at(x: f64, stroke: usize, line: usize) -> SurfacePoint {
        SurfacePoint {
            frame: Pose::from_parts(Translation3::new(x, 0.0, 0.0), Rotation3::identity()),
            line,
            stroke,
        }
    }

    /// Two strokes of 100 mm steps; the first jumps 1,100 mm across a hole.
    fn raster_with_hole() -> Vec<SurfacePoint> {
        let xs = [0.0, 100.0, 200.0, 1300.0, 1400.0];
        let mut p: Vec<SurfacePoint> = xs
            .iter()
            .enumerate()
            .map(|(i, &x)| at(x, 0, i + 2))
            .collect();
        p.extend((0..5).map(|i| at(1400.0 - 100.0 * i as f64, 1, i + 7)));
        p
    }

    #[test]
    fn a_jump_across_a_hole_splits_its_stroke_and_renumbers_the_rest() {
        let mut p = raster_with_hole();
        let gaps = split_at_gaps(&mut p, MaxGap::Auto);
        assert_eq!(gaps.len(), 1);
        assert_eq!((gaps[0].stroke, gaps[0].lines), (0, (4, 5)));
        assert!((gaps[0].jump_mm - 1100.0).abs() < 1e-9);
        assert!((gaps[0].median_step_mm - 100.0).abs() < 1e-9);
        let strokes: Vec<usize> = p.iter().map(|q| q.stroke).collect();
        assert_eq!(strokes, [0, 0, 0, 1, 1, 2, 2, 2, 2, 2]);
    }

    #[test]
    fn a_given_gap_is_the_limit_and_moves_between_strokes_never_split() {
        let mut p = raster_with_hole();
        assert!(split_at_gaps(&mut p.clone(), MaxGap::Mm(1200.0)).is_empty());
        // The move from stroke 0's end to stroke 1's start is 0 mm here; with 50 mm every
        // 100 mm step splits, but only within strokes.
        let gaps = split_at_gaps(&mut p, MaxGap::Mm(50.0));
        assert_eq!(gaps.len(), 4 + 4);
        assert_eq!(p.last().unwrap().stroke, 9);
    }
}
