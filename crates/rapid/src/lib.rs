//! ABB RAPID robot programs (docs/rapid.md) of planned tracks: a [`Program`] (the robot, its
//! base, the track, the strokes and the speed) written as one module by [`Program::module`].
//! The base position goes into the rail's external axes (or the work object's user frame); a
//! `MoveAbsJ` goes to the first pose's joints; each stroke is a `TriggL`/`MoveL` sequence
//! through robtargets (TCP in the cell frame, this model's configuration as `confdata`) that
//! switches the gun on at its first pose and off at its last, joined by `MoveJ` transitions
//! with the gun off. Names and words from outside are checked ([`identifier`]) or escaped.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

use basepos_outfile::escape::one_line;

mod names;
mod program;
mod task;

pub use names::identifier;
pub use program::{Along, Program, confdata};
pub use task::{Step, Task};

/// What is wrong with a value for a robot program; the front end names the option.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RapidError {
    /// Not a letter, then letters, digits or `_`, at most 32 characters.
    #[error("`{0}` is not a RAPID identifier (a letter, then letters, digits or _, at most 32)")]
    NotAnIdentifier(String),
    /// One of RAPID's reserved words.
    #[error("`{0}` is a RAPID reserved word")]
    ReservedWord(String),
    /// A name the module declares itself.
    #[error("`{0}` is a name the module declares itself (its targets, tool, triggers or routines)")]
    NameOfTheModule(String),
    /// Not three of `a`..`f` or `-`, each letter once.
    #[error("`{0}`: give three of a..f or - (e.g. a,b,c or a,-,-), no letter twice")]
    TrackAxes(String),
    /// Stations at different yaws on one rail: its carriage keeps one turn of the robot.
    #[error(
        "the stations stand at different yaws, and a robot keeps one turn on its rail's carriage"
    )]
    TurnedOnRail,
}

/// The external axis (0 = eax_a .. 5 = eax_f) carrying each base coordinate x, y, z, if any.
pub type TrackAxes = [Option<usize>; 3];

/// `--rapid-track-axes`: three of `a`..`f` or `-`, no letter twice.
pub fn track_axes(text: &str) -> Result<TrackAxes, RapidError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let wrong = || RapidError::TrackAxes(one_line(text).into_owned());
    let [x, y, z] = parts[..] else {
        return Err(wrong());
    };
    let mut out = [None; 3];
    for (o, p) in out.iter_mut().zip([x, y, z]) {
        *o = match p {
            "-" => None,
            _ => Some(
                "abcdef"
                    .find(p)
                    .filter(|_| p.len() == 1)
                    .ok_or_else(wrong)?,
            ),
        };
    }
    let used: Vec<usize> = out.iter().flatten().copied().collect();
    if (1..used.len()).any(|i| used[..i].contains(&used[i])) {
        return Err(wrong());
    }
    Ok(out)
}

/// Where a module puts the robot's base.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RapidBase {
    /// The base in the external axes eax_a..eax_c (a 3-axis rail coordinated with the robot).
    Track,
    /// The base in the work object's user frame; no external axes.
    Wobj,
}

/// Whether stations at `yaws_deg` can share `base`: on a rail (`Track`) all stand at one yaw,
/// since a carriage moves the robot but cannot turn it; in a work object any yaw goes.
pub fn one_turn_on_a_rail(base: RapidBase, yaws_deg: &[f64]) -> Result<(), RapidError> {
    let differ = yaws_deg.windows(2).any(|w| w[0] != w[1]);
    if base == RapidBase::Track && differ {
        return Err(RapidError::TurnedOnRail);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn track_axes_are_parsed_or_refused() {
        assert_eq!(track_axes("a,b,c"), Ok([Some(0), Some(1), Some(2)]));
        assert_eq!(track_axes("b, -, f"), Ok([Some(1), None, Some(5)]));
        for bad in ["a,a,b", "a,b", "a,b,g", "ab,c,d", "a,b,c,d", ""] {
            assert!(track_axes(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_rail_keeps_one_turn() {
        assert!(one_turn_on_a_rail(RapidBase::Track, &[90.0, 90.0]).is_ok());
        assert_eq!(
            one_turn_on_a_rail(RapidBase::Track, &[90.0, 0.0]),
            Err(RapidError::TurnedOnRail)
        );
        assert!(one_turn_on_a_rail(RapidBase::Wobj, &[90.0, 0.0]).is_ok());
    }
}
