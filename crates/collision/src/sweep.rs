//! The sweep of one track (method section 13): the capsules at every pose, per step and solid
//! how far the segment ends can move, the stretches that the search of [`crate::cell`] tests
//! from the whole track down, and the steps proven clear by bounds alone ([`crate::proven`]).

use basepos_kinematics::{Joints, MOTION_ROWS, Pose};
use nalgebra::Vector3;

use crate::cell::{Cell, Other, Test};
use crate::proven::{Proven, apart_step, boxes_apart, object_step, step_box};
use crate::proximity::segment_box_distance;
use crate::scene::WorldCapsule;
pub(crate) use crate::span::Span;
use basepos_kinematics::Robot;

/// Values per pose (or step) and solid in one allocation: `table[l][s]`.
pub(crate) struct Table<T> {
    solids: usize,
    cells: Vec<T>,
}

impl<T> Table<T> {
    fn with_rows(solids: usize, rows: usize) -> Table<T> {
        Table {
            solids,
            cells: Vec::with_capacity(solids * rows),
        }
    }

    /// Each row in order.
    pub(crate) fn rows(&self) -> std::slice::ChunksExact<'_, T> {
        self.cells.chunks_exact(self.solids.max(1))
    }
}

impl<T> std::ops::Index<usize> for Table<T> {
    type Output = [T];
    fn index(&self, l: usize) -> &[T] {
        &self.cells[l * self.solids..(l + 1) * self.solids]
    }
}

/// A track prepared for sweeping: the capsules at every pose, and per step and solid the
/// chord of the ends and the bound `A` on their second derivative.
pub(crate) struct Sweep<'a> {
    pub(crate) cell: &'a Cell,
    pub(crate) model: &'a Robot,
    pub(crate) base: Pose,
    pub(crate) joints: &'a [Joints],
    pub(crate) at_pose: Table<WorldCapsule>,
    pub(crate) chord: Table<f64>,
    pub(crate) accel: Table<f64>,
    /// Per step, how far each motion row (the chain's, then the side joints) turns along
    /// it, rad.
    pub(crate) turns: Vec<[f64; MOTION_ROWS]>,
    /// Per pose, the sum of the turns of the steps before it, rad (empty without self pairs).
    pub(crate) turned_before: Vec<[f64; MOTION_ROWS]>,
    /// Per step and solid, how far its ends move at most from the nearer pose, mm.
    pub(crate) moves: Table<f64>,
    /// Per step and solid, the box of its capsules along the step: the box of the ends at the
    /// two poses grown by the radius and how far the ends leave it (the chord's sag `A / 8`,
    /// or the motion from the nearer pose).
    pub(crate) boxes: Table<[Vector3<f64>; 2]>,
    /// How far the base may lie from `base` along the stretch, mm (0 for a fixed base): every
    /// object test keeps the clearance plus this ([`crate::moving`]).
    pub(crate) drift_mm: f64,
}

/// One stretch seen from its middle: the capsules there, the pose nearest, and per solid how
/// far its ends move at most within the stretch.
pub(crate) struct Node<'a> {
    pub(crate) capsules: std::borrow::Cow<'a, [WorldCapsule]>,
    pub(crate) near: usize,
    pub(crate) grow: Vec<f64>,
    /// The configuration at the middle.
    pub(crate) q: Joints,
}

/// The larger displacement of a capsule's two ends.
fn moved(a: &WorldCapsule, b: &WorldCapsule) -> f64 {
    (a.ends[0] - b.ends[0])
        .norm()
        .max((a.ends[1] - b.ends[1]).norm())
}

impl<'a> Sweep<'a> {
    pub(crate) fn new(
        cell: &'a Cell,
        model: &'a Robot,
        base_mm: &Vector3<f64>,
        joints: &'a [Joints],
    ) -> Self {
        let base = Cell::base_pose(model, base_mm);
        let n = cell.solids.solids.len();
        let steps = joints.len().saturating_sub(1);
        let mut at_pose = Table::with_rows(n, joints.len());
        for q in joints {
            cell.posed_into(model, &base, q, &mut at_pose.cells);
        }
        let [mut chord, mut accel, mut moves] = [(); 3].map(|_| Table::with_rows(n, steps));
        let mut boxes = Table::with_rows(n, steps);
        let mut turns = Vec::with_capacity(steps);
        for l in 0..steps {
            let dq = joints[l + 1] - joints[l];
            let mut turn = [0.0; MOTION_ROWS];
            for (t, &(j, k)) in turn.iter_mut().zip(&cell.rows[..cell.rows_used]) {
                *t = (k * dq[j]).abs();
            }
            for s in 0..n {
                let c = moved(&at_pose[l][s], &at_pose[l + 1][s]);
                let a = cell.accel_bound(s, &turn);
                let arc = cell.turn_bound(s, &turn, 0.5);
                chord.cells.push(c);
                accel.cells.push(a);
                moves.cells.push((0.5 * c + a / 8.0).min(arc));
                let (from, to) = (&at_pose[l][s], &at_pose[l + 1][s]);
                boxes
                    .cells
                    .push(step_box(from, to, from.radius_mm + (a / 8.0).min(arc)));
            }
            turns.push(turn);
        }
        // Only self pairs use them ([`Self::relative_growth`]).
        let mut turned_before = Vec::new();
        if !cell.solids.self_pairs.is_empty() {
            turned_before = vec![[0.0; MOTION_ROWS]; joints.len()];
            for (l, turn) in turns.iter().enumerate() {
                turned_before[l + 1] = std::array::from_fn(|r| turned_before[l][r] + turn[r]);
            }
        }
        Sweep {
            cell,
            model,
            base,
            joints,
            at_pose,
            chord,
            accel,
            turns,
            turned_before,
            moves,
            boxes,
            drift_mm: 0.0,
        }
    }

    pub(crate) fn root(&self) -> Span {
        Span::Poses(0, self.joints.len() - 1)
    }

    pub(crate) fn node(&self, span: Span) -> Node<'_> {
        let n_solids = self.cell.solids.solids.len();
        match span {
            Span::Poses(i, j) if i == j => Node {
                capsules: (&self.at_pose[i][..]).into(),
                near: i,
                grow: vec![0.0; n_solids],
                q: self.joints[i],
            },
            Span::Poses(i, j) => {
                let m = (i + j) / 2;
                let grow = (0..n_solids)
                    .map(|s| {
                        let far = (i..=j)
                            .map(|l| moved(&self.at_pose[l][s], &self.at_pose[m][s]))
                            .fold(0.0, f64::max);
                        let sag = (i..j).map(|l| self.accel[l][s] / 8.0).fold(0.0, f64::max);
                        far + sag
                    })
                    .collect();
                Node {
                    capsules: (&self.at_pose[m][..]).into(),
                    near: m,
                    grow,
                    q: self.joints[m],
                }
            }
            Span::Step(i, lo, hi) => {
                let mid = 0.5 * (lo + hi);
                let q = self.joints[i] + (self.joints[i + 1] - self.joints[i]) * mid;
                let w = hi - lo;
                Node {
                    capsules: self.cell.posed(self.model, &self.base, &q).into(),
                    near: if mid < 0.5 { i } else { i + 1 },
                    // From the middle, along the chord plus twice the curve's distance from it,
                    // or the speed bound |chord| + A over half the width.
                    grow: (0..n_solids)
                        .map(|s| {
                            let (c, a) = (self.chord[i][s], self.accel[i][s]);
                            (0.5 * w * (c + a)).min(0.5 * w * c + 0.25 * a)
                        })
                        .collect(),
                    q,
                }
            }
        }
    }

    /// How far solid `s`'s frame turns at most from the middle of `span`, rad: the sum of the
    /// turns of the rows that move it (a hull's points move that many times their offset from
    /// the segment beyond the segment's motion; [`crate::hull`]).
    pub(crate) fn frame_turn(&self, span: Span, s: usize) -> f64 {
        let used = self.cell.rows_used;
        let moving = &self.cell.moving[s][..used];
        let rows = self.cell.rows[..used]
            .iter()
            .zip(moving)
            .filter_map(|(r, &m)| m.then_some(r));
        match span {
            // Along the steps each joint stays between its values at the poses: per row, the
            // largest change from the middle pose.
            Span::Poses(i, j) => {
                let m = (i + j) / 2;
                let q = &self.joints[i..=j];
                rows.map(|&(jt, k)| {
                    let far = q.iter().map(|p| (p[jt] - self.joints[m][jt]).abs());
                    k.abs() * far.fold(0.0, f64::max)
                })
                .sum()
            }
            Span::Step(i, lo, hi) => {
                let d = self.joints[i + 1] - self.joints[i];
                0.5 * (hi - lo) * rows.map(|&(j, k)| (k * d[j]).abs()).sum::<f64>()
            }
        }
    }

    /// How far the solids `a` and `b` of a self pair can move relative to each other from the
    /// middle of `span`, mm. Seen from the nearer to the base of their chain frames, only the
    /// rows after it (with the side joints) move them; a point moves no faster than each row's
    /// turn rate times its lever arm about that row, so no farther than the sum of arm times
    /// the row's turn along the way. Two links of the wrist move together with the whole arm,
    /// and this bound, unlike the sum of their own motions, sees only the wrist's turns.
    pub(crate) fn relative_growth(&self, span: Span, a: usize, b: usize) -> f64 {
        let cell = self.cell;
        let from = cell.solids.solids[a].frame.min(cell.solids.solids[b].frame);
        let turn = |r: usize| match span {
            Span::Poses(i, j) => {
                let (before, m) = (&self.turned_before, (i + j) / 2);
                (before[j][r] - before[m][r]).max(before[m][r] - before[i][r])
            }
            Span::Step(i, lo, hi) => 0.5 * (hi - lo) * self.turns[i][r],
        };
        (from..cell.rows_used)
            .map(|r| (cell.arms[a][r] + cell.arms[b][r]) * turn(r))
            .sum()
    }

    /// Within a step, a second bound on how far solid `s` moves from the middle of `span`
    /// ([`Cell::turn_bound`]), tighter for large turns; it only proves tests (`Node::grow`
    /// alone decides what is split and settled). `None` over a range of poses.
    pub(crate) fn turned(&self, span: Span, s: usize) -> Option<f64> {
        match span {
            Span::Step(i, lo, hi) => Some(self.cell.turn_bound(s, &self.turns[i], 0.5 * (hi - lo))),
            Span::Poses(..) => None,
        }
    }

    /// Which steps of test `t` hold by bounds alone ([`crate::proven`]).
    pub(crate) fn proven(&self, t: &Test) -> Proven {
        match t.other {
            Other::Object(o) => self.proven_clear(t.solid, o),
            Other::Solid(b) => self.proven_apart(t.solid, b),
        }
    }

    /// The steps on which solid `s` keeps the clearance from object `o`: its step box is
    /// farther than the clearance from the object's box, or, failing that, its capsule at both
    /// poses is farther than the clearance plus its motion (the exact segment-box distance,
    /// each pose's computed once).
    fn proven_clear(&self, s: usize, o: usize) -> Proven {
        let (at, cell) = (&self.at_pose, self.cell);
        let [lo, hi] = cell.scene.objects[o].bounds_mm();
        let object = [Vector3::from(lo), Vector3::from(hi)];
        let clearance = cell.clearance_mm + self.drift_mm;
        let mut apart: Vec<Option<f64>> = vec![None; self.joints.len()];
        let mut gap = |i: usize| {
            *apart[i].get_or_insert_with(|| {
                let c = &at[i][s];
                segment_box_distance(&c.ends, &object[0], &object[1]) - c.radius_mm - clearance
            })
        };
        Proven::from_steps((0..self.turns.len()).map(|l| {
            object_step(&self.boxes[l][s], &object, clearance)
                || apart_step(gap(l), gap(l + 1), self.moves[l][s])
        }))
    }

    /// The steps on which solids `a` and `b` stay apart: their step boxes do not meet, or,
    /// failing that, their capsules at both poses are farther apart than both motions.
    fn proven_apart(&self, a: usize, b: usize) -> Proven {
        let at = &self.at_pose;
        let mut apart: Vec<Option<f64>> = vec![None; self.joints.len()];
        let mut gap = |i: usize| *apart[i].get_or_insert_with(|| at[i][a].distance_to(&at[i][b]));
        Proven::from_steps((0..self.turns.len()).map(|l| {
            let moving = self.moves[l][a] + self.moves[l][b];
            boxes_apart(&self.boxes[l][a], &self.boxes[l][b])
                || apart_step(gap(l), gap(l + 1), moving)
        }))
    }

    /// Hands the parts of a stretch to `push`, last first: a range of poses in halves, a
    /// range of one step as that step, a step in halves; one pose has none.
    pub(crate) fn split(&self, span: Span, mut push: impl FnMut(Span)) {
        match span {
            Span::Poses(i, j) if i == j => {}
            Span::Poses(i, j) if j == i + 1 => push(Span::Step(i, 0.0, 1.0)),
            Span::Poses(i, j) => {
                let m = (i + j) / 2;
                push(Span::Poses(m, j));
                push(Span::Poses(i, m));
            }
            Span::Step(i, lo, hi) => {
                let mid = 0.5 * (lo + hi);
                push(Span::Step(i, mid, hi));
                push(Span::Step(i, lo, mid));
            }
        }
    }
}
