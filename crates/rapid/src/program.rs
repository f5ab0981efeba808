//! The module of a [`Program`]: its header, data, targets and `main` (docs/rapid.md).

use std::fmt::Write as _;
use std::ops::Range;

use basepos_kinematics::pose::quaternion_wxyz;
use basepos_kinematics::{Joints, Pose, Robot, ToolLoad};
use basepos_outfile::escape::one_line;
use basepos_planner::plan::SpeedSettings;
use nalgebra::{Translation3, Vector3};

use crate::{RapidBase, TrackAxes};

/// What a module is written from.
pub struct Program<'a> {
    /// The module's name (a RAPID identifier).
    pub name: &'a str,
    /// Where it comes from: the command as typed (any text: it is escaped into a comment).
    pub origin: &'a str,
    /// The robot.
    pub model: &'a Robot,
    /// The base position in F0, mm (the rail's external axes).
    pub base_mm: Vector3<f64>,
    /// The track, one joint vector per pose.
    pub joints: &'a [Joints],
    /// The strokes, ranges of poses.
    pub strokes: &'a [Range<usize>],
    /// The programmed painting speed and the run-up.
    pub speed: &'a SpeedSettings,
    /// The digital output that switches the gun (a RAPID identifier).
    pub gun_signal: &'a str,
    /// Where the base position goes.
    pub base_in: RapidBase,
    /// With a rail: the axes that carry x, y, z.
    pub track_axes: TrackAxes,
    /// The tool's load, and where it comes from (named in the header).
    pub tool_load: (ToolLoad, &'a str),
    /// What its target names start with after their kind (`p`, `pRunIn`, `j`): empty for a
    /// module of one station, a leg's own prefix in a task of several ([`crate::Task`]).
    pub leg: &'a str,
    /// When the base moves while the gun paints: where it is at each pose.
    pub along: Option<Along<'a>>,
}

/// The base at each pose of a pass painted on the move (docs/rapid.md, "Painting on the
/// move").
#[derive(Clone, Copy)]
pub struct Along<'a> {
    /// The base at each pose in the cell frame F0, mm: each robtarget's external axes.
    pub bases_mm: &'a [Vector3<f64>],
    /// With a conveyor, the base at each pose seen from the part (F0 at the part's place when
    /// the pass starts), mm: the targets are the part's, in the conveyor's work object
    /// `wConveyor`.
    pub part_bases_mm: Option<&'a [Vector3<f64>]>,
}

/// A RAPID number: fixed decimals without a negative zero.
fn num(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// The two parts of a RAPID `pose`, `[x,y,z],[q1,q2,q3,q4]`: mm to 3 decimals, the unit
/// quaternion (w first) to 7.
fn pose_text(p: &Vector3<f64>, r: &nalgebra::Rotation3<f64>) -> String {
    let q = quaternion_wxyz(r);
    format!(
        "[{},{},{}],[{},{},{},{}]",
        num(p.x, 3),
        num(p.y, 3),
        num(p.z, 3),
        num(q[0], 7),
        num(q[1], 7),
        num(q[2], 7),
        num(q[3], 7)
    )
}

/// The two ends of the line of bases `bases` (a rail's): the extremes along the direction from
/// the first base to the one farthest from it.
fn extremes(bases: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    let first = bases[0];
    let far = bases
        .iter()
        .max_by(|a, b| (*a - first).norm().total_cmp(&(*b - first).norm()))
        .copied()
        .unwrap_or(first);
    let along = |b: &&Vector3<f64>| (*b - first).dot(&(far - first));
    let lo = bases.iter().min_by(|a, b| along(a).total_cmp(&along(b)));
    let hi = bases.iter().max_by(|a, b| along(a).total_cmp(&along(b)));
    (*lo.unwrap_or(&first), *hi.unwrap_or(&first))
}

/// ABB's quarter-turn number of an axis angle: floor(q / 90 deg).
fn quadrant(q: f64) -> i64 {
    (q.to_degrees() / 90.0).floor() as i64
}

/// `confdata` [cf1, cf4, cf6, cfx] of this model's joints: the quarter turns of axes 1, 4 and
/// 6, and cfx = 4 (wrist centre behind axis 1) + 2 (elbow below the shoulder-wrist line) +
/// 1 (q5 < 0).
pub fn confdata(model: &Robot, q: &Joints) -> [i64; 4] {
    let frame = |rows: usize| model.chain_product(0..rows, q);
    let (f1, shoulder, elbow, wrist) = (frame(1), frame(2), frame(3), frame(4));
    let w = wrist.translation.vector;
    let forward = f1.rotation * Vector3::x();
    let behind = (w - f1.translation.vector).dot(&forward) < 0.0;
    let s = shoulder.translation.vector;
    let axis2 = shoulder.rotation * Vector3::z();
    let below = (elbow.translation.vector - s).cross(&(w - s)).dot(&axis2) < 0.0;
    let cfx = 4 * i64::from(behind) + 2 * i64::from(below) + i64::from(q[4] < 0.0);
    [quadrant(q[0]), quadrant(q[3]), quadrant(q[5]), cfx]
}

impl Program<'_> {
    /// The external axes: the base's x, y, z on the rail, 9E9 for the three unused (all 9E9
    /// when the base is in the work object).
    fn eax(&self) -> String {
        self.eax_of(&self.base_mm)
    }

    /// The external axes with the base at `base_mm`.
    fn eax_of(&self, base_mm: &Vector3<f64>) -> String {
        let mut eax = [
            "9E9".to_string(),
            "9E9".into(),
            "9E9".into(),
            "9E9".into(),
            "9E9".into(),
            "9E9".into(),
        ];
        if self.base_in == RapidBase::Track {
            for (c, axis) in self.track_axes.iter().enumerate() {
                if let Some(a) = axis {
                    eax[*a] = num(base_mm[c], 2);
                }
            }
        }
        format!("[{}]", eax.join(","))
    }

    /// A `CONST robtarget` named `name`: the TCP of joints `q` from `base`, moved `along_mm`
    /// straight away from pose `toward`'s TCP (a run-up point; 0 for the pose itself).
    fn robtarget(&self, name: &str, pose: usize, along_mm: f64, toward: usize) -> String {
        let (m, q) = (self.model, &self.joints[pose]);
        let base = &self.target_base(pose);
        let tcp = base * m.tcp(q);
        let mut p = tcp.translation.vector;
        if along_mm > 0.0 {
            let other = (base * m.tcp(&self.joints[toward])).translation.vector;
            p += (p - other).try_normalize(1e-9).unwrap_or_default() * along_mm;
        }
        let c = confdata(m, q);
        format!(
            "  CONST robtarget {name} := [{},[{},{},{},{}],{}];",
            pose_text(&p, &tcp.rotation),
            c[0],
            c[1],
            c[2],
            c[3],
            self.eax_at(pose)
        )
    }

    /// The frame the TCP of pose `i` is written from: the base (F1) in the work object's user
    /// frame, at that pose when it moves.
    fn target_base(&self, i: usize) -> Pose {
        let b = match self.along {
            Some(Along {
                part_bases_mm: Some(part),
                ..
            }) => part[i],
            Some(a) => a.bases_mm[i],
            None => self.base_mm,
        };
        Pose::from_parts(Translation3::from(b), *self.model.mount())
    }

    /// The external axes at pose `i`.
    fn eax_at(&self, i: usize) -> String {
        match self.along {
            Some(a) => self.eax_of(&a.bases_mm[i]),
            None => self.eax(),
        }
    }

    /// The work object the moves are in: the conveyor's with one.
    fn wobj(&self) -> &'static str {
        match self.along {
            Some(Along {
                part_bases_mm: Some(_),
                ..
            }) => "wConveyor",
            _ => "wCell",
        }
    }

    /// The run-up targets of stroke `k`: (name, pose it extends, the pose it leads away from).
    fn run_ups(&self, k: usize, stroke: &Range<usize>) -> Vec<(String, usize, usize)> {
        if self.speed.run_up_mm <= 0.0 || stroke.len() < 2 {
            return Vec::new();
        }
        vec![
            (
                format!("pRunIn{}{k:02}", self.leg),
                stroke.start,
                stroke.start + 1,
            ),
            (
                format!("pRunOut{}{k:02}", self.leg),
                stroke.end - 1,
                stroke.end - 2,
            ),
        ]
    }

    /// The moves of stroke `k`: to its start (a joint move between strokes, the run-in with a
    /// run-up), through its poses at the painting speed with the gun switched on at the first
    /// pose and off at the last (`TriggL` with the `TriggIO` events of `main`), and out along
    /// the run-up.
    fn stroke_moves(&self, k: usize, stroke: &Range<usize>) -> String {
        let mut w = String::new();
        let (start, last) = (stroke.start, stroke.end - 1);
        let _ = writeln!(w, "    ! Stroke {k}: poses {start} to {last}");
        let tool = format!("tGun\\WObj:={}", self.wobj());
        if start == last {
            let _ = writeln!(w, "    ! one pose: no motion to paint along");
            return w;
        }
        let run_ups = self.run_ups(k, stroke);
        let out_zone = if run_ups.is_empty() { "fine" } else { "z1" };
        let last_trigg = |w: &mut String| {
            let _ = writeln!(
                w,
                "    TriggL p{}{last:04}, vPaint, gunOff, {out_zone}, {tool};",
                self.leg
            );
        };
        match run_ups.first() {
            // The run-in with the gun off, then on as the gun reaches the first pose.
            Some((name, ..)) => {
                let _ = writeln!(w, "    MoveJ {name}, v1000, z10, {tool};");
                let _ = writeln!(
                    w,
                    "    TriggL p{}{start:04}, vPaint, gunOn, z1, {tool};",
                    self.leg
                );
            }
            // The arm stands at the first pose (jStart, or a joint move there): the gun goes
            // on as the first painting move starts.
            None => {
                if k > 0 {
                    let _ = writeln!(w, "    MoveJ p{}{start:04}, v1000, fine, {tool};", self.leg);
                }
                if start + 1 == last {
                    let _ = writeln!(
                        w,
                        "    TriggL p{}{last:04}, vPaint, gunOnStart\\T2:=gunOff, {out_zone}, {tool};",
                        self.leg
                    );
                    return w;
                }
                let _ = writeln!(
                    w,
                    "    TriggL p{}{:04}, vPaint, gunOnStart, z1, {tool};",
                    self.leg,
                    start + 1
                );
            }
        }
        let from = if run_ups.is_empty() {
            start + 2
        } else {
            start + 1
        };
        for i in from..last {
            let _ = writeln!(w, "    MoveL p{}{i:04}, vPaint, z1, {tool};", self.leg);
        }
        last_trigg(&mut w);
        if let Some((name, ..)) = run_ups.get(1) {
            let _ = writeln!(w, "    MoveL {name}, vPaint, fine, {tool};");
        }
        w
    }

    /// The header comments after the command: the base position, the joint convention, the
    /// axis limits.
    pub(crate) fn header(&self, w: &mut String) {
        let b = self.base_mm;
        let x = self.model.mount() * Vector3::x();
        let heading = num(x.y.atan2(x.x).to_degrees(), 3);
        let _ = match self.base_in {
            RapidBase::Track => writeln!(
                w,
                "  ! Base position (robot frame origin F1 in the cell frame F0, mm): [{},{},{}], x y z in the rail axes {}",
                num(b.x, 2),
                num(b.y, 2),
                num(b.z, 2),
                self.track_axes
                    .map(|a| a.map_or("(fixed)".to_string(), |a| format!(
                        "eax_{}",
                        &"abcdef"[a..=a]
                    )))
                    .join(" ")
            )
            .and_then(|_| {
                // The rail moves the robot; its turn on the carriage is the robot's base frame.
                let turn = self.model.mount();
                writeln!(
                    w,
                    "  ! The robot on its carriage: F1's x axis heading {heading} deg about z; its base frame relative to the rail's carriage (the controller's system parameters, Motion: Robot, base frame) is [{}]",
                    pose_text(&Vector3::zeros(), turn)
                )
            }),
            RapidBase::Wobj => {
                writeln!(
                    w,
                    "  ! Base position (robot frame origin F1 in the cell frame F0, mm): [{},{},{}], F1's x axis heading {} deg about z; in the user frame of wCell",
                    num(b.x, 2),
                    num(b.y, 2),
                    num(b.z, 2),
                    heading
                )
            }
        };
        if let Some(a) = self.along {
            let (lo, hi) = extremes(a.bases_mm);
            let _ = writeln!(
                w,
                "  ! Painted on the move: the base moves between [{},{},{}] and [{},{},{}] mm over the pass, each target with its own external axes (a coordinated rail){}",
                num(lo.x, 2),
                num(lo.y, 2),
                num(lo.z, 2),
                num(hi.x, 2),
                num(hi.y, 2),
                num(hi.z, 2),
                if a.part_bases_mm.is_some() {
                    "; the part rides the conveyor: the targets are in wConveyor"
                } else {
                    ""
                }
            );
        }
        let _ = writeln!(
            w,
            "  ! Joint values are this model's (docs/robot-file.md); check them against the controller's axes."
        );
        if let Some(a) = self.model.axes() {
            let _ = writeln!(w, "  ! Axis limits used to plan: {}", one_line(&a.source));
        }
    }

    /// The module's data shared by its legs: the tool, the cell's work object, the painting
    /// speed and the spray's triggers.
    pub(crate) fn declarations(&self, w: &mut String) {
        let m = self.model;
        let base = Pose::from_parts(Translation3::from(self.base_mm), *m.mount());
        let tool = m.tool();
        let (load, load_from) = self.tool_load;
        let [cx, cy, cz] = load.cog_mm.map(|v| num(v, 1));
        let _ = writeln!(
            w,
            "  ! Tool load from {load_from}: {} kg, centre of gravity [{cx},{cy},{cz}] mm in the flange frame",
            num(load.mass_kg, 3)
        );
        let _ = writeln!(
            w,
            "  PERS tooldata tGun := [TRUE,[{}],[{},[{cx},{cy},{cz}],[1,0,0,0],0,0,0]];",
            pose_text(&tool.translation.vector, &tool.rotation),
            num(load.mass_kg, 3)
        );
        // The cell frame F0 seen from the robot: itself with a rail, the base's inverse without.
        let cell = match self.base_in {
            RapidBase::Track => Pose::identity(),
            RapidBase::Wobj => base.inverse(),
        };
        let _ = writeln!(
            w,
            "  PERS wobjdata wCell := [FALSE,TRUE,\"\",[{}],[[0,0,0],[1,0,0,0]]];",
            pose_text(&cell.translation.vector, &cell.rotation)
        );
        if self.wobj() == "wConveyor" {
            let _ = writeln!(
                w,
                "  ! The conveyor's work object: user frame from the conveyor's calibration (mechanical unit CNV1), object frame where the path's frame F0 sits on the part when it passes the sync switch; the targets are the part's."
            );
            let _ = writeln!(
                w,
                "  PERS wobjdata wConveyor := [FALSE,FALSE,\"CNV1\",[[0,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];"
            );
        }
        let v = num(self.speed.programmed_mm_s, 1);
        let _ = writeln!(w, "  CONST speeddata vPaint := [{v},500,5000,1000];");
        let _ = writeln!(w, "  VAR triggdata gunOnStart;");
        let _ = writeln!(w, "  VAR triggdata gunOn;");
        let _ = writeln!(w, "  VAR triggdata gunOff;");
    }

    /// This leg's targets: its start joints, each pose's robtarget and the run-ups.
    pub(crate) fn targets(&self, w: &mut String) {
        let q0 = &self.joints[0];
        let _ = writeln!(
            w,
            "  CONST jointtarget j{}Start := [[{}],{}];",
            self.leg,
            (0..6)
                .map(|j| num(q0[j].to_degrees(), 4))
                .collect::<Vec<_>>()
                .join(","),
            self.eax_at(0)
        );
        for i in 0..self.joints.len() {
            let name = format!("p{}{i:04}", self.leg);
            let _ = writeln!(w, "{}", self.robtarget(&name, i, 0.0, 0));
        }
        for (k, stroke) in self.strokes.iter().enumerate() {
            for (name, pose, next) in self.run_ups(k, stroke) {
                let d = self.speed.run_up_mm;
                let _ = writeln!(w, "{}", self.robtarget(&name, pose, d, next));
            }
        }
    }

    /// The spray's trigger events, set once at the start of `main`: on at the start of a move
    /// (gunOnStart) or at its end (gunOn, after a run-in), off at the end of a stroke's last
    /// move.
    pub(crate) fn triggers(&self, w: &mut String) {
        let sig = self.gun_signal;
        let _ = writeln!(w, "    TriggIO gunOnStart, 0\\Start\\DOp:={sig}, 1;");
        let _ = writeln!(w, "    TriggIO gunOn, 0\\DOp:={sig}, 1;");
        let _ = writeln!(w, "    TriggIO gunOff, 0\\DOp:={sig}, 0;");
    }

    /// The move to this leg's start: the rail to its station, the arm to its first pose.
    pub(crate) fn arrive(&self, w: &mut String) {
        let _ = writeln!(
            w,
            "    MoveAbsJ j{}Start\\NoEOffs, v1000, fine, tGun\\WObj:=wCell;",
            self.leg
        );
    }

    /// This leg's strokes.
    pub(crate) fn paint(&self, w: &mut String) {
        for (k, stroke) in self.strokes.iter().enumerate() {
            w.push_str(&self.stroke_moves(k, stroke));
        }
    }

    /// The module's text.
    pub fn module(&self) -> String {
        let mut out = String::new();
        let w = &mut out;
        let _ = writeln!(w, "MODULE {}", self.name);
        let _ = writeln!(w, "  ! Written by: {}", one_line(self.origin));
        self.header(w);
        self.declarations(w);
        self.targets(w);
        let _ = writeln!(w, "  PROC main()");
        self.arrive(w);
        self.triggers(w);
        let conveyor = self.wobj() == "wConveyor";
        if conveyor {
            let _ = writeln!(w, "    WaitWObj wConveyor;");
        }
        self.paint(w);
        if conveyor {
            let _ = writeln!(w, "    DropWObj wConveyor;");
        }
        let _ = writeln!(w, "  ENDPROC");
        let _ = writeln!(w, "ENDMODULE");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_no_negative_zero() {
        assert_eq!(num(-0.00001, 3), "0.000");
        assert_eq!(num(-1.5, 1), "-1.5");
    }

    #[test]
    fn confdata_follows_the_ik_branches() {
        let model = Robot::irb5500();
        let mut data = basepos_kinematics::Data::default();
        let q = Joints::new(0.3, 0.2, -0.1, 2.0, 0.8, -1.7);
        let sols = model.ik_all(&model.flange(&q), &mut data);
        // Each branch of one pose has its own cfx; the quarter turns follow the angles.
        let mut seen = std::collections::HashSet::new();
        for s in sols.as_slice() {
            let c = confdata(&model, &s.joints);
            assert_eq!(c[3] & 1, i64::from(s.joints[4] < 0.0));
            assert_eq!(c[3] & 4 != 0, !s.branch.shoulder_front, "{s:?}");
            assert!(seen.insert(c[3]), "two branches share cfx {}", c[3]);
        }
        assert_eq!(confdata(&model, &q)[..3], [0, 1, -2]);
    }

    #[test]
    fn a_base_in_the_work_object_puts_the_cell_frame_there_and_no_rail_axes() {
        let model = Robot::irb5500();
        let q = Joints::new(0.3, 0.2, -0.1, 2.0, 0.8, -1.7);
        let joints = [q, q + Joints::new(0.01, 0.0, 0.0, 0.0, 0.0, 0.0)];
        let stroke = 0..2;
        let strokes = std::slice::from_ref(&stroke);
        let speed = SpeedSettings::default();
        let module = |base_in| {
            Program {
                name: "T",
                origin: "test",
                model: &model,
                base_mm: Vector3::new(1000.0, -2000.0, 500.0),
                joints: &joints,
                strokes,
                speed: &speed,
                gun_signal: "doGunOn",
                base_in,
                track_axes: [Some(0), Some(1), Some(2)],
                tool_load: (ToolLoad::new(7.5, [0.0, 0.0, 120.0]).unwrap(), "test"),
                leg: "",
                along: None,
            }
            .module()
        };
        let wobj = module(RapidBase::Wobj);
        assert!(wobj.contains("wCell := [FALSE,TRUE,\"\",[[-1000.000,2000.000,-500.000],[1.0000000,0.0000000,0.0000000,0.0000000]]"), "{wobj}");
        assert_eq!(
            wobj.matches("[9E9,9E9,9E9,9E9,9E9,9E9]").count(),
            3,
            "jStart and both targets"
        );
        let track = module(RapidBase::Track);
        assert!(track.contains("[1000.00,-2000.00,500.00,9E9,9E9,9E9]"));
        assert!(track.contains("wCell := [FALSE,TRUE,\"\",[[0.000,0.000,0.000],[1.0000000,"));
        assert!(
            track.contains("[7.500,[0.0,0.0,120.0],[1,0,0,0],0,0,0]];"),
            "{track}"
        );
    }
}
