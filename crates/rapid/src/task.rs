//! The module of one robot's task in a booth (docs/rapid.md, "Booth tasks"): its legs (a run
//! painted from one station each, [`Program`]s sharing the tool, the work object, the speed and
//! the triggers; each leg's `MoveAbsJ` takes the rail to the leg's station and the arm to its
//! first pose) in painting order, and its interlocks: `WaitSyncTask` with a `syncident` and a
//! task list that the other robot's module declares alike, so that both tasks hold there until
//! both have come.

use std::fmt::Write as _;

use basepos_outfile::escape::one_line;

use crate::Program;

/// One step of a task's `main`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// The move to leg `k`'s start (its station and first pose).
    Arrive(usize),
    /// Leg `k`'s strokes.
    Paint(usize),
    /// An interlock: `WaitSyncTask sync{id}, tl{id}`.
    Sync(usize),
}

/// A task's module: its legs and interlocks in order.
pub struct Task<'a> {
    /// The module's name (a RAPID identifier).
    pub name: &'a str,
    /// Where it comes from: the command as typed.
    pub origin: &'a str,
    /// The legs; the first one's data (tool, load, speed) serve them all.
    pub legs: Vec<Program<'a>>,
    /// The steps, in order.
    pub steps: Vec<Step>,
    /// For each interlock of this task, its number and the tasks it holds (controller task
    /// names, `T_ROB1` ...).
    pub interlocks: Vec<(usize, Vec<String>)>,
}

impl Task<'_> {
    /// The module's text.
    pub fn module(&self) -> String {
        let legs = &self.legs;
        let mut out = String::new();
        let w = &mut out;
        let _ = writeln!(w, "MODULE {}", self.name);
        let _ = writeln!(w, "  ! Written by: {}", one_line(self.origin));
        let _ = writeln!(
            w,
            "  ! One task of a booth: {} legs, {} interlocks (WaitSyncTask with the other tasks' modules).",
            legs.len(),
            self.interlocks.len()
        );
        if let Some(first) = legs.first() {
            first.header(w);
            first.declarations(w);
        }
        for (id, tasks) in &self.interlocks {
            let names: Vec<String> = tasks
                .iter()
                .map(|t| format!("[\"{}\"]", one_line(t)))
                .collect();
            let _ = writeln!(
                w,
                "  PERS tasks tl{id:02}{{{}}} := [{}];",
                tasks.len(),
                names.join(",")
            );
            let _ = writeln!(w, "  VAR syncident sync{id:02};");
        }
        for leg in legs {
            leg.targets(w);
        }
        let _ = writeln!(w, "  PROC main()");
        if let Some(first) = legs.first() {
            first.triggers(w);
        }
        for step in &self.steps {
            match *step {
                Step::Arrive(k) => {
                    let (p, b) = (&legs[k], legs[k].base_mm);
                    let _ = writeln!(
                        w,
                        "    ! Leg {}: base at [{:.1},{:.1},{:.1}] mm",
                        p.leg, b.x, b.y, b.z
                    );
                    p.arrive(w);
                }
                Step::Paint(k) => legs[k].paint(w),
                Step::Sync(id) => {
                    let _ = writeln!(w, "    WaitSyncTask sync{id:02}, tl{id:02};");
                }
            }
        }
        let _ = writeln!(w, "  ENDPROC");
        let _ = writeln!(w, "ENDMODULE");
        out
    }
}
