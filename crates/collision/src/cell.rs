//! Collision and clearance of a base and its joint track (method section 13).
//!
//! The robot's solids (capsules on the chain's frames) must keep `clearance_mm` from every
//! object of the cell at every configuration the robot passes through: the poses of a track and
//! the joint-linear motion between consecutive ones (within a stroke, and the free transition
//! between strokes, which the RAPID export runs as a `MoveJ`). Self-collision pairs must not
//! touch. Nothing is sampled blindly. A capsule moves no further than its segment's ends, so a
//! test at one configuration with the capsule grown by the ends' largest displacement covers a
//! whole stretch of the track:
//! - over a range of poses, the ends' exact displacements between the poses (FK) plus how far
//!   each step's curve can leave its chord, `A / 8` with `A = 2 (sum_k |dtheta_k|)^2 R` a bound
//!   on the ends' second derivative along a joint-linear step (`R`, [`Solids::lever_arms_mm`],
//!   bounds their distance from every axis);
//! - within a step, `w / 2 (|chord| + A)` for a sub-step of width `w`.
//!
//! Ranges are tested from the whole track down, and split only where a grown capsule touches,
//! down to sub-steps on which no point moves more than [`SWEEP_TOLERANCE_MM`]; there the plain
//! capsule decides.

use basepos_kinematics::segment_in;
use basepos_kinematics::{ArmFrames, Joints, MOTION_ROWS, Pose, Robot, Solids};
use nalgebra::{Point3, Translation3, Vector3};

use crate::hull::{Hull, NoHull, Placed};
use crate::scene::{Scene, WorldCapsule};

/// How far any point of a solid may move within the smallest stretch tested, mm: the
/// clearance is guaranteed to within this.
pub const SWEEP_TOLERANCE_MM: f64 = 0.5;

/// Poses per piece of a track that [`Cell::track_clearance`] searches on its own (in parallel).
pub(crate) const CLEARANCE_PIECE_POSES: usize = 8;

/// How close [`Cell::track_clearance`] gets to the true smallest distance `d`, mm: 5 % of it,
/// at least 2 mm (precise where the robot comes close, cheap where it stays far).
pub fn clearance_tolerance_mm(d: f64) -> f64 {
    (0.05 * d).max(2.0)
}

/// What a solid touched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Other {
    /// An object of the scene (index).
    Object(usize),
    /// Another solid of the robot (index).
    Solid(usize),
}

/// A robot solid (index into the model's solids) that came too close to something.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Contact {
    /// The robot solid.
    pub solid: usize,
    /// What it came too close to.
    pub other: Other,
}

/// The smallest clearance found along a track, and between what.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// Distance, mm (to within [`clearance_tolerance_mm`] along the steps).
    pub distance_mm: f64,
    /// The pose nearest to where it was measured (0-based).
    pub pose: usize,
    /// The robot solid (index).
    pub solid: usize,
    /// The scene object (index).
    pub object: usize,
}

impl Clearance {
    /// The solid and object it was measured between, as a contact.
    pub fn contact(&self) -> Contact {
        Contact {
            solid: self.solid,
            other: Other::Object(self.object),
        }
    }
}

/// Why a cell cannot be set up.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CellError {
    /// The robot file has no collision solids.
    #[error(
        "the robot file has no collision solids ([[solid]] and [collision]; docs/robot-file.md)"
    )]
    NoSolids,
    /// The clearance is negative or not a number.
    #[error("clearance {0} mm must be a number of at least 0")]
    Clearance(f64),
    /// A solid's hull points make no hull.
    #[error(transparent)]
    Hull(#[from] NoHull),
}

/// The robot's solids, the cell's objects and the clearance: everything the collision rule
/// needs. Immutable; shared by every candidate.
#[derive(Debug)]
pub struct Cell {
    pub(crate) solids: Solids,
    /// Per solid and motion row, its lever arm, mm.
    pub(crate) arms: Vec<[f64; MOTION_ROWS]>,
    /// Per solid and motion row, the lever arm of its segment's ends
    /// ([`Solids::end_arms_mm`]), mm.
    pub(crate) end_arms: Vec<[f64; MOTION_ROWS]>,
    /// Per solid, the motion rows that move it ([`Solids::moving_rows`]).
    pub(crate) moving: Vec<[bool; MOTION_ROWS]>,
    /// Per motion row (the chain's, then the side joints), its joint and gear.
    pub(crate) rows: [(usize, f64); MOTION_ROWS],
    /// How many motion rows the robot uses: the chain's and its side joints.
    pub(crate) rows_used: usize,
    pub(crate) scene: Scene,
    pub(crate) clearance_mm: f64,
    /// Per solid, its hull where the robot file gives one.
    pub(crate) hulls: Vec<Option<Hull>>,
}

/// One test of the sweep: a moving solid against an object or a self pair.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Test {
    /// The moving solid.
    pub(crate) solid: usize,
    /// What it must keep clear of.
    pub(crate) other: Other,
}

impl Test {
    pub(crate) fn contact(&self) -> Contact {
        Contact {
            solid: self.solid,
            other: self.other,
        }
    }
}

impl Cell {
    /// The cell of `model`'s solids among `scene`'s objects.
    pub fn new(model: &Robot, scene: Scene, clearance_mm: f64) -> Result<Cell, CellError> {
        let solids = model.solids().ok_or(CellError::NoSolids)?.clone();
        if !(clearance_mm >= 0.0 && clearance_mm.is_finite()) {
            return Err(CellError::Clearance(clearance_mm));
        }
        let hulls = solids
            .solids
            .iter()
            .map(Hull::of)
            .collect::<Result<_, _>>()?;
        Ok(Cell {
            hulls,
            arms: solids.lever_arms_mm(model),
            end_arms: solids.end_arms_mm(model),
            moving: (0..solids.solids.len())
                .map(|s| solids.moving_rows(s))
                .collect(),
            rows: solids.motion_rows(model),
            rows_used: solids.rows_used(),
            solids,
            scene,
            clearance_mm,
        })
    }

    /// The bound `A` on the second derivative of solid `s`'s points along a joint-linear step
    /// that turns the rows by `turn` (rad), mm: over the rows that move it, in the order they
    /// act (the chain's, then its side joints).
    pub(crate) fn accel_bound(&self, s: usize, turn: &[f64; MOTION_ROWS]) -> f64 {
        let n = self.rows_used;
        let arms = &self.arms[s];
        // `after[k]`: the sum of arm times turn over rows k and later (rows that do not move
        // the solid have no arm).
        let mut after = [0.0; MOTION_ROWS + 1];
        for k in (0..n).rev() {
            after[k] = after[k + 1] + arms[k] * turn[k];
        }
        let mut before = 0.0;
        let mut total = 0.0;
        for k in (0..n).filter(|&k| self.moving[s][k]) {
            total += turn[k] * (2.0 * arms[k] * before + after[k]);
            before += turn[k];
        }
        total
    }

    /// How far solid `s`'s segment ends move at most when the rows turn by `fraction` of
    /// `turn` (rad), mm: each row moves them along an arc about its axis, no longer than its
    /// angle times the ends' lever arm and no farther than the arc's diameter (method section
    /// 13).
    pub(crate) fn turn_bound(&self, s: usize, turn: &[f64; MOTION_ROWS], fraction: f64) -> f64 {
        let arms = &self.end_arms[s];
        (0..self.rows_used)
            .map(|r| (arms[r] * turn[r] * fraction).min(2.0 * arms[r]))
            .sum()
    }

    /// The robot's solids.
    pub fn solids(&self) -> &Solids {
        &self.solids
    }

    /// The cell's objects.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The clearance every solid keeps from every object, mm.
    pub fn clearance_mm(&self) -> f64 {
        self.clearance_mm
    }

    /// F1 in F0 for `model`'s base at `base_mm`: the translation and `model`'s mount, which
    /// holds the base's yaw ([`Model::with_base_yaw`]). The cell keeps no mount of its own:
    /// the model whose IK gave the joints is the one whose solids are placed.
    pub(crate) fn base_pose(model: &Robot, base_mm: &Vector3<f64>) -> Pose {
        Pose::from_parts(Translation3::from(*base_mm), *model.mount())
    }

    /// Every solid's capsule in F0 at joints `q`, F1 at `base`.
    pub(crate) fn posed(&self, model: &Robot, base: &Pose, q: &Joints) -> Vec<WorldCapsule> {
        let mut out = Vec::with_capacity(self.solids.solids.len());
        self.posed_into(model, base, q, &mut out);
        out
    }

    /// [`Self::posed`], appended to `out`.
    pub(crate) fn posed_into(
        &self,
        model: &Robot,
        base: &Pose,
        q: &Joints,
        out: &mut Vec<WorldCapsule>,
    ) {
        let frames = model.solid_frames(base, q);
        out.extend(self.solids.solids.iter().map(|s| WorldCapsule {
            ends: segment_in(&frames, s),
            radius_mm: s.radius_mm,
        }));
    }

    /// Every solid's capsule in F0 at joints `q` of the robot standing at `base_mm`.
    pub fn capsules(&self, model: &Robot, base_mm: &Vector3<f64>, q: &Joints) -> Vec<WorldCapsule> {
        self.posed(model, &Self::base_pose(model, base_mm), q)
    }

    /// The first static solid (on the base frame: the pedestal) that comes within the
    /// clearance of an object, with `model`'s robot (its mount and yaw) at `base_mm`: such a
    /// base is refused before IK. Needs no FK: these solids sit on the base frame itself.
    pub fn pedestal_contact(&self, model: &Robot, base_mm: &Vector3<f64>) -> Option<Contact> {
        self.pedestal_within(model, base_mm, 0.0)
    }

    /// [`Self::pedestal_contact`] with the clearance grown by `extra_mm`.
    pub(crate) fn pedestal_within(
        &self,
        model: &Robot,
        base_mm: &Vector3<f64>,
        extra_mm: f64,
    ) -> Option<Contact> {
        let base = Self::base_pose(model, base_mm);
        let clearance = self.clearance_mm + extra_mm;
        self.solids
            .solids
            .iter()
            .enumerate()
            .filter(|(_, s)| s.is_static())
            .find_map(|(s, solid)| {
                let capsule = WorldCapsule {
                    ends: [
                        base * Point3::from(solid.a_mm),
                        base * Point3::from(solid.b_mm),
                    ],
                    radius_mm: solid.radius_mm,
                };
                let hull = self.hulls[s].as_ref().map(|h| h.at(&base, &capsule));
                self.scene
                    .objects
                    .iter()
                    .position(|o| {
                        o.touches(&capsule, clearance)
                            && hull.as_ref().is_none_or(|h| o.touches_hull(h, clearance))
                    })
                    .map(|o| Contact {
                        solid: s,
                        other: Other::Object(o),
                    })
            })
    }

    /// The tests a moving configuration needs: each moving solid against each object, and the
    /// self pairs.
    pub(crate) fn tests(&self) -> Vec<Test> {
        let mut tests = Vec::new();
        for (s, solid) in self.solids.solids.iter().enumerate() {
            if !solid.is_static() {
                tests.extend((0..self.scene.objects.len()).map(|o| Test {
                    solid: s,
                    other: Other::Object(o),
                }));
            }
        }
        tests.extend(self.solids.self_pairs.iter().map(|&[a, b]| Test {
            solid: a,
            other: Other::Solid(b),
        }));
        tests
    }

    /// How far test `t`'s two sides move towards each other at most, each solid `s` by
    /// `grow(s)`.
    pub(crate) fn closing(t: &Test, grow: impl Fn(usize) -> f64) -> f64 {
        match t.other {
            Other::Object(_) => grow(t.solid),
            Other::Solid(b) => grow(t.solid) + grow(b),
        }
    }

    /// Whether test `t` fails at `caps`, with the gap narrowed by `extra_mm`.
    pub(crate) fn touches(&self, t: &Test, caps: &[WorldCapsule], extra_mm: f64) -> bool {
        match t.other {
            Other::Object(o) => {
                self.scene.objects[o].touches(&caps[t.solid], self.clearance_mm + extra_mm)
            }
            Other::Solid(b) => caps[t.solid].distance_to(&caps[b]) <= extra_mm,
        }
    }

    /// Whether test `t` involves a solid with a hull.
    pub(crate) fn has_hull(&self, t: &Test) -> bool {
        let other = match t.other {
            Other::Object(_) => None,
            Other::Solid(b) => Some(b),
        };
        self.hulls[t.solid].is_some() || other.is_some_and(|b| self.hulls[b].is_some())
    }

    /// How far solid `s`'s hull points lie from its segment, mm (0 for a capsule).
    pub(crate) fn hull_offset_mm(&self, s: usize) -> f64 {
        self.hulls[s].as_ref().map_or(0.0, |h| h.offset_mm)
    }

    /// Solid `s` as a collision shape: its hull at its frame among `frames`, or its capsule.
    fn placed<'a>(&'a self, s: usize, caps: &'a [WorldCapsule], frames: &ArmFrames) -> Placed<'a> {
        match &self.hulls[s] {
            Some(h) => Placed::Hull(h.at(&frames.of(&self.solids.solids[s]), &caps[s])),
            None => Placed::Capsule(&caps[s]),
        }
    }

    /// [`Self::touches`] with each solid's hull where it has one (frames `frames`).
    pub(crate) fn hull_touches(
        &self,
        t: &Test,
        caps: &[WorldCapsule],
        frames: &ArmFrames,
        extra_mm: f64,
    ) -> bool {
        let a = self.placed(t.solid, caps, frames);
        match (t.other, &a) {
            (Other::Object(o), Placed::Hull(h)) => {
                self.scene.objects[o].touches_hull(h, self.clearance_mm + extra_mm)
            }
            (Other::Object(_), Placed::Capsule(_)) => self.touches(t, caps, extra_mm),
            (Other::Solid(b), _) => a.within(&self.placed(b, caps, frames), extra_mm),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Mesh;
    use crate::scene::{Object, Role};
    use crate::sweep::Sweep;
    use proptest::prelude::*;

    /// Distance from `p` to the box `[lo, hi]` (0 inside).
    fn box_distance(p: &nalgebra::Point3<f64>, lo: [f64; 3], hi: [f64; 3]) -> f64 {
        Vector3::from_fn(|k, _| (lo[k] - p[k]).max(p[k] - hi[k]).max(0.0)).norm()
    }

    #[test]
    fn bounds_prove_a_far_track_and_leave_a_near_one_to_the_search() {
        let model = Robot::irb5500();
        let cell_at = |x: f64| {
            let (lo, hi) = ([x, -400.0, 0.0], [x + 600.0, 400.0, 1500.0]);
            let object = Object::new("box".into(), Role::Obstacle, Mesh::cuboid(lo, hi)).unwrap();
            let scene = Scene {
                objects: vec![object],
            };
            Cell::new(&model, scene, 20.0).unwrap()
        };
        let joints: Vec<Joints> = (0..5)
            .map(|i| Joints::new(0.1 * i as f64, 0.2, 0.1, 0.3 * i as f64, 0.5, -0.2))
            .collect();
        let base = Vector3::zeros();
        let open = |cell: &Cell| {
            let sweep = Sweep::new(cell, &model, &base, &joints);
            let tests = cell.tests();
            let objects = tests.iter().filter(|t| matches!(t.other, Other::Object(_)));
            objects
                .filter(|t| !sweep.proven(t).covers(sweep.root()))
                .count()
        };
        // Ten metres away every object test is proven at once; next to the arm some are not,
        // and the search then finds the contact.
        let (far, near) = (cell_at(10_000.0), cell_at(900.0));
        assert_eq!(open(&far), 0);
        assert!(far.track_contact(&model, &base, &joints, true).is_none());
        assert!(open(&near) > 0);
        assert!(near.track_contact(&model, &base, &joints, true).is_some());
    }

    /// A 600 x 800 x 1500 mm box 1.2 m in front of the robot, shifted sideways by `shift`, as
    /// the only object of a cell of `model`'s solids without self pairs (clearance 20 mm);
    /// with the box's corners.
    fn box_cell(model: &Robot, shift: f64) -> (Cell, [f64; 3], [f64; 3]) {
        let (lo, hi) = (
            [1200.0, -400.0 + shift, 0.0],
            [1800.0, 400.0 + shift, 1500.0],
        );
        let object = Object::new("box".into(), Role::Obstacle, Mesh::cuboid(lo, hi)).unwrap();
        let scene = Scene {
            objects: vec![object],
        };
        let solids = model.solids().map(|s| Solids {
            self_pairs: vec![],
            ..s.clone()
        });
        (
            Cell::new(&model.with_solids(solids), scene, 20.0).unwrap(),
            lo,
            hi,
        )
    }

    /// A step from `a` the `share` of the way to `b`, each joint given in [-1, 1] of its range
    /// (at most a turn either side of the range's middle).
    fn random_step(model: &Robot, a: &[f64], b: &[f64], share: f64) -> [Joints; 2] {
        let l = model.limits();
        let q = |v: &[f64]| {
            Joints::from_fn(|j, _| {
                let (m, h) = (
                    0.5 * (l[j].min + l[j].max),
                    0.5 * (l[j].max - l[j].min).min(6.0),
                );
                m + h * v[j]
            })
        };
        [q(a), q(b) * share + q(a) * (1.0 - share)]
    }

    /// The bundled robot with its forearm as a box-shaped hull inside the forearm's capsule
    /// (the box's corners at `fill` of the radius from the segment), and no self pairs.
    fn with_forearm_hull(model: &Robot, fill: f64) -> Robot {
        let mut solids = model.solids().unwrap().clone();
        solids.self_pairs.clear();
        let f = solids
            .solids
            .iter_mut()
            .find(|s| s.name == "forearm")
            .unwrap();
        f.hull_mm = box_about(&f.a_mm, &f.b_mm, fill * f.radius_mm / 2f64.sqrt());
        model.with_solids(Some(solids))
    }

    /// The corners of the box about the segment `a`-`b` that reaches `half` to either side of
    /// it across (a hull inside the segment's capsule when `half` is below radius / sqrt 2).
    fn box_about(a: &Vector3<f64>, b: &Vector3<f64>, half: f64) -> Vec<Vector3<f64>> {
        let axis = (b - a).try_normalize(1e-9).unwrap_or(Vector3::z());
        let u = axis
            .cross(&Vector3::x())
            .try_normalize(1e-9)
            .unwrap_or(Vector3::y());
        let v = axis.cross(&u);
        let h = half;
        [a, b]
            .iter()
            .flat_map(|e| [(-h, -h), (-h, h), (h, -h), (h, h)].map(|(x, y)| *e + u * x + v * y))
            .collect()
    }

    /// `model` with two more solids, each a bar 800 mm long (with a box-shaped hull inside its
    /// capsule when `hulls`), on side joints: one on frame 2 turned by a quarter of axis 2
    /// backwards (like a balancing cylinder), one on frame 3 after two side joints turned by
    /// axes 3 and 5.
    fn with_side_solids(model: &Robot, hulls: bool) -> Robot {
        use basepos_kinematics::pose::pose_from_xyz_ypr;
        use basepos_kinematics::{SideJoint, Solid};
        let side = |xyz, ypr, axis, multiplier| SideJoint {
            origin: pose_from_xyz_ypr(xyz, ypr),
            axis,
            multiplier,
            offset_rad: 0.2,
        };
        let bar = |name: &str, frame, side| {
            let (r, end) = (90.0, Vector3::new(800.0, 0.0, 0.0));
            let hull_mm = if hulls {
                box_about(&Vector3::zeros(), &end, 0.99 * r / 2f64.sqrt())
            } else {
                Vec::new()
            };
            Solid {
                name: name.into(),
                frame,
                side,
                a_mm: Vector3::zeros(),
                b_mm: end,
                radius_mm: r,
                hull_mm,
            }
        };
        let mut solids = model.solids().unwrap().clone();
        solids.self_pairs.clear();
        solids.solids.push(bar(
            "cylinder",
            2,
            vec![side([200.0, 100.0, -150.0], [0.3, 0.5, 0.2], 1, -0.25)],
        ));
        solids.solids.push(bar(
            "piston",
            3,
            vec![
                side([100.0, -50.0, 300.0], [0.0, 1.2, 0.0], 2, 1.5),
                side([300.0, 0.0, 0.0], [0.7, 0.0, 0.4], 4, -1.0),
            ],
        ));
        model.with_solids(Some(solids))
    }

    #[test]
    fn a_hull_inside_its_capsule_decides_where_the_capsule_touches() {
        let model = Robot::irb5500();
        let q = Joints::new(0.0, 0.3, 0.2, 0.0, 0.4, 0.0);
        let base = Vector3::zeros();
        // A box beside the forearm, 30 mm beyond its capsule's surface (clearance 20 mm): the
        // capsule keeps the clearance; a box 5 mm beyond it does not, but a hull at a tenth of
        // the radius still does.
        let forearm = model
            .solids()
            .unwrap()
            .solids
            .iter()
            .position(|s| s.name == "forearm")
            .unwrap();
        let cell0 = Cell::new(&model, Scene::default(), 20.0).unwrap();
        let c = cell0.capsules(&model, &base, &q)[forearm];
        let mid = nalgebra::center(&c.ends[0], &c.ends[1]);
        // q1 = 0: the arm in the x-z plane, the side along y.
        let side = (c.ends[1] - c.ends[0]).cross(&Vector3::z()).normalize();
        assert!(side.y.abs() > 1.0 - 1e-9);
        let cell_at = |m: &Robot, gap: f64| {
            let centre = mid + side * (c.radius_mm + gap + 100.0);
            let (lo, hi) = (
                centre.coords.add_scalar(-100.0),
                centre.coords.add_scalar(100.0),
            );
            let object = Object::new(
                "box".into(),
                Role::Obstacle,
                Mesh::cuboid(lo.into(), hi.into()),
            );
            let scene = Scene {
                objects: vec![object.unwrap()],
            };
            Cell::new(m, scene, 20.0).unwrap()
        };
        let track = [q, q];
        let capsules = model.with_solids(model.solids().map(|s| Solids {
            self_pairs: vec![],
            ..s.clone()
        }));
        let hulled = with_forearm_hull(&model, 0.1);
        assert!(
            cell_at(&capsules, 30.0)
                .track_contact(&capsules, &base, &track, true)
                .is_none()
        );
        let near = cell_at(&capsules, 5.0).track_contact(&capsules, &base, &track, true);
        assert_eq!(near.map(|(_, c)| c.solid), Some(forearm));
        assert!(
            cell_at(&hulled, 5.0)
                .track_contact(&hulled, &base, &track, true)
                .is_none()
        );
        assert!(
            cell_at(&hulled, 5.0)
                .track_contact(&hulled, &base, &track, false)
                .is_none()
        );
        // The clearance reported is the hull's: about 5 + 0.9 r further than the capsule's.
        let d = |m: &Robot| {
            cell_at(m, 5.0)
                .track_clearance(m, &base, &track, true)
                .unwrap()
        };
        let (dc, dh) = (d(&capsules).distance_mm, d(&hulled).distance_mm);
        assert!(dh > dc + 0.8 * c.radius_mm, "{dc} {dh}");
    }

    /// The bundled robot and its two side-joint bars, with hulls for every moving solid (boxes
    /// at `fill` of the radius about their segments), every two solids that are not in the same
    /// or next frames and keep apart at the zero configuration a self pair.
    fn hulled_with_pairs(fill: f64) -> Robot {
        use basepos_kinematics::Solid;
        let model = with_side_solids(&Robot::irb5500(), true);
        let mut solids = model.solids().unwrap().clone();
        for s in solids
            .solids
            .iter_mut()
            .filter(|s| s.frame > 0 && s.hull_mm.is_empty())
        {
            s.hull_mm = box_about(&s.a_mm, &s.b_mm, fill * s.radius_mm / 2f64.sqrt());
        }
        // Every pair of solids two or more frames apart, or one of them on side joints.
        let n = solids.solids.len();
        let apart = |x: &Solid, y: &Solid| {
            x.frame.abs_diff(y.frame) >= 2 || !x.side.is_empty() || !y.side.is_empty()
        };
        let pairs: Vec<[usize; 2]> = (0..n)
            .flat_map(|x| (x + 1..n).map(move |y| [x, y]))
            .filter(|&[x, y]| apart(&solids.solids[x], &solids.solids[y]))
            .collect();
        // Those that keep apart at the zero configuration, as the importer's.
        solids.self_pairs = pairs.clone();
        let all = model.with_solids(Some(solids.clone()));
        let cell = Cell::new(&all, Scene::default(), 20.0).unwrap();
        let zero = Joints::zeros();
        let (caps, frames) = (
            cell.capsules(&all, &Vector3::zeros(), &zero),
            all.solid_frames(&Pose::identity(), &zero),
        );
        solids.self_pairs = pairs
            .into_iter()
            .filter(|&[x, y]| {
                cell.placed(x, &caps, &frames)
                    .distance_to(&cell.placed(y, &caps, &frames))
                    > 0.0
            })
            .collect();
        model.with_solids(Some(solids))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Self pairs, hulls and side joints included: when the sweep finds no contact, no
        /// sampled configuration of a random step has a pair that touches (the pairs' own
        /// distances: hull to hull where both have one); when a sample touches, it reports a
        /// contact.
        #[test]
        fn the_sweep_never_misses_a_self_contact(
            a in proptest::collection::vec(-1.0f64..1.0, 6),
            b in proptest::collection::vec(-1.0f64..1.0, 6),
            fill in 0.2f64..0.99,
        ) {
            let model = hulled_with_pairs(fill);
            let cell = Cell::new(&model, Scene::default(), 20.0).unwrap();
            let [qa, qb] = random_step(&model, &a, &b, 0.3);
            let base = Vector3::zeros();
            let found = cell.track_contact(&model, &base, &[qa, qb], true);
            let mut lowest = f64::INFINITY;
            for k in 0..=100 {
                let qk = qa + (qb - qa) * (k as f64 / 100.0);
                let caps = cell.capsules(&model, &base, &qk);
                let frames = model.solid_frames(&Cell::base_pose(&model, &base), &qk);
                for &[x, y] in &cell.solids().self_pairs {
                    let d = cell.placed(x, &caps, &frames).distance_to(&cell.placed(y, &caps, &frames));
                    lowest = lowest.min(d);
                }
            }
            // Distances are 0 for shapes that overlap (GJK): a touching sample must be reported,
            // and when none is, every sample keeps apart.
            if found.is_none() {
                prop_assert!(lowest > 0.0, "missed: {}", lowest);
            }
            if lowest <= 0.0 {
                prop_assert!(found.is_some(), "a touching sample went unreported");
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Along a whole joint-linear step, no end of any solid (side-joint solids included)
        /// leaves the straight line between its ends at the two poses by more than `A / 8`,
        /// nor moves from the nearer pose by more than the arc bound.
        #[test]
        fn the_ends_curve_within_the_sag_and_arc_bounds(
            a in proptest::collection::vec(-1.0f64..1.0, 6),
            b in proptest::collection::vec(-1.0f64..1.0, 6),
        ) {
            let model = with_side_solids(&Robot::irb5500(), false);
            let (cell, _, _) = box_cell(&model, 0.0);
            let [qa, qb] = random_step(&model, &a, &b, 1.0);
            let base = Vector3::zeros();
            let track = [qa, qb];
            let sweep = Sweep::new(&cell, &model, &base, &track);
            let (ca, cb) = (cell.capsules(&model, &base, &qa), cell.capsules(&model, &base, &qb));
            for k in 0..=200 {
                let t = k as f64 / 200.0;
                let at = cell.capsules(&model, &base, &(qa + (qb - qa) * t));
                for s in 0..at.len() {
                    for e in 0..2 {
                        let line = ca[s].ends[e].coords.lerp(&cb[s].ends[e].coords, t);
                        let sag = (at[s].ends[e].coords - line).norm();
                        prop_assert!(sag <= sweep.accel[0][s] / 8.0 + 1e-6, "{} sag {sag}", cell.solids.solids[s].name);
                        let near = if t < 0.5 { &ca[s] } else { &cb[s] };
                        let from = (at[s].ends[e] - near.ends[e]).norm();
                        let arc = cell.turn_bound(s, &sweep.turns[0], 0.5);
                        prop_assert!(from <= arc + 1e-6, "{} moved {from} > {arc}", cell.solids.solids[s].name);
                    }
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// With a hull, the sweep never misses either: the hull's own distance (parry's, at
        /// sampled configurations of the step) is the truth it is checked against.
        #[test]
        fn the_sweep_never_misses_a_hull_contact(
            a in proptest::collection::vec(-1.0f64..1.0, 6),
            b in proptest::collection::vec(-1.0f64..1.0, 6),
            shift in -600.0f64..600.0,
            sides in any::<bool>(),
        ) {
            let model = with_forearm_hull(&Robot::irb5500(), 0.99);
            let model = if sides { with_side_solids(&model, true) } else { model };
            let (cell, lo, hi) = box_cell(&model, shift);
            let [qa, qb] = random_step(&model, &a, &b, 0.1);
            let base = Vector3::zeros();
            let found = cell.track_contact(&model, &base, &[qa, qb], true);
            let centre = Vector3::from(lo).lerp(&Vector3::from(hi), 0.5);
            let half = (Vector3::from(hi) - Vector3::from(lo)) * 0.5;
            let cuboid = parry3d_f64::shape::Cuboid::new(parry3d_f64::math::Vector::new(half.x, half.y, half.z));
            let at = crate::hull::parry_pose(&Pose::from_parts(Translation3::from(centre), Default::default()));
            let mut lowest = f64::INFINITY;
            for k in 0..=100 {
                let qk = qa + (qb - qa) * (k as f64 / 100.0);
                let frames = model.solid_frames(&Cell::base_pose(&model, &base), &qk);
                for (s, c) in cell.capsules(&model, &base, &qk).iter().enumerate() {
                    let solid = &cell.solids().solids[s];
                    if solid.is_static() {
                        continue;
                    }
                    let d = match &cell.hulls[s] {
                        Some(h) => h.at(&frames.of(solid), c).distance_to_shape(&at, &cuboid),
                        None => (0..=20)
                            .map(|i| {
                                let p = c.ends[0] + (c.ends[1] - c.ends[0]) * (i as f64 / 20.0);
                                box_distance(&p, lo, hi) - c.radius_mm
                            })
                            .fold(f64::INFINITY, f64::min),
                    };
                    lowest = lowest.min(d);
                }
            }
            if found.is_none() {
                prop_assert!(lowest >= 20.0 - SWEEP_TOLERANCE_MM - 1e-6, "missed: {}", lowest);
            }
            if lowest < 20.0 - 1e-6 {
                prop_assert!(found.is_some(), "a sample at {} mm went unreported", lowest);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The sweep never misses: when it finds no contact, no sampled configuration of the
        /// step comes closer than the clearance (less the tolerance); when a sample does, it
        /// reports a contact.
        #[test]
        fn the_sweep_never_misses_a_contact(
            a in proptest::collection::vec(-1.0f64..1.0, 6),
            b in proptest::collection::vec(-1.0f64..1.0, 6),
            shift in -600.0f64..600.0,
            sides in any::<bool>(),
        ) {
            let model = Robot::irb5500();
            // Capsules alone: the truth here is the capsule's distance.
            let model = if sides { with_side_solids(&model, false) } else { model };
            let (cell, lo, hi) = box_cell(&model, shift);
            let [qa, qb] = random_step(&model, &a, &b, 0.1);
            let base = Vector3::zeros();
            let found = cell.track_contact(&model, &base, &[qa, qb], true);
            let mut lowest = f64::INFINITY;
            for k in 0..=100 {
                let qk = qa + (qb - qa) * (k as f64 / 100.0);
                for (c, solid) in cell.capsules(&model, &base, &qk).iter().zip(&cell.solids().solids) {
                    if solid.is_static() {
                        continue;
                    }
                    for i in 0..=20 {
                        let p = c.ends[0] + (c.ends[1] - c.ends[0]) * (i as f64 / 20.0);
                        lowest = lowest.min(box_distance(&p, lo, hi) - c.radius_mm);
                    }
                }
            }
            if found.is_none() {
                prop_assert!(lowest >= 20.0 - SWEEP_TOLERANCE_MM - 1e-9, "missed: {}", lowest);
            }
            if lowest < 20.0 - 1e-9 {
                prop_assert!(found.is_some(), "a sample at {} mm went unreported", lowest);
            }
        }

        /// A moving base's check never misses either: the joints and the base move linearly
        /// together over a step (the base up to 400 mm); no contact found means no sample of
        /// the motion comes closer than the clearance (less the tolerance), and a sample that
        /// does is reported.
        #[test]
        fn the_moving_sweep_never_misses_a_contact(
            a in proptest::collection::vec(-1.0f64..1.0, 6),
            b in proptest::collection::vec(-1.0f64..1.0, 6),
            shift in -600.0f64..600.0,
            travel in proptest::collection::vec(-200.0f64..200.0, 3),
            poses in 2usize..6,
        ) {
            let model = Robot::irb5500();
            let (cell, lo, hi) = box_cell(&model, shift);
            let [qa, qb] = random_step(&model, &a, &b, 0.1);
            let end = Vector3::new(travel[0], travel[1], travel[2]);
            let f = |k: usize| k as f64 / (poses - 1) as f64;
            let joints: Vec<Joints> = (0..poses).map(|k| qa + (qb - qa) * f(k)).collect();
            let bases: Vec<Vector3<f64>> = (0..poses).map(|k| end * f(k)).collect();
            let found = cell
                .moving_pedestal_contact(&model, &bases)
                .or_else(|| cell.moving_track_contact(&model, &bases, &joints));
            let mut lowest = f64::INFINITY;
            for k in 0..=200 {
                let s = k as f64 / 200.0;
                let (qk, bk) = (qa + (qb - qa) * s, end * s);
                for (c, solid) in cell.capsules(&model, &bk, &qk).iter().zip(&cell.solids().solids) {
                    for i in 0..=20 {
                        let p = c.ends[0] + (c.ends[1] - c.ends[0]) * (i as f64 / 20.0);
                        let _ = solid;
                        lowest = lowest.min(box_distance(&p, lo, hi) - c.radius_mm);
                    }
                }
            }
            if found.is_none() {
                prop_assert!(lowest >= 20.0 - SWEEP_TOLERANCE_MM - 1e-9, "missed: {}", lowest);
            }
            if lowest < 20.0 - 1e-9 {
                prop_assert!(found.is_some(), "a sample at {} mm went unreported", lowest);
            }
        }
    }
}
