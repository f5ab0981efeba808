//! The options of the robot programs that `plan --rapid` and `cover --out-dir` write (the CLI's
//! and Python's), and the module of a plan's answer; the programs themselves are
//! `basepos_rapid`'s.

use anyhow::{Result, bail};
use basepos_kinematics::{Robot, ToolLoad};
use basepos_outfile::escape::one_line;
use basepos_planner::moving::PassMotion;
use basepos_planner::plan::strokes_of;
use basepos_planner::{SurfacePoint, Track};
use basepos_rapid::{RapidBase, TrackAxes};
use nalgebra::Vector3;

use crate::answer::PlanAnswer;
use crate::segment::Segment;

/// The options of the RAPID modules that `plan --rapid` and `cover --out-dir` write.
#[derive(clap::Args)]
pub struct RapidArg {
    /// The digital output that switches the gun on (1) and off (0), a RAPID identifier.
    #[arg(long = "rapid-gun-signal", default_value = "doGunOn", value_name = "NAME", value_parser = gun_signal)]
    pub gun_signal: String,
    /// Where the base position goes: the rail's coordinated external axes (`track`), or the
    /// work object's user frame (`wobj`: a fixed robot or a vehicle).
    #[arg(long = "rapid-base", value_enum, default_value = "track")]
    pub rapid_base: RapidBaseArg,
    /// With `--rapid-base track`: the external axes that carry the base's x, y and z, each a
    /// letter a..f, or `-` for a coordinate no axis moves (fixed by the installation).
    #[arg(long = "rapid-track-axes", default_value = "a,b,c", value_name = "X,Y,Z", value_parser = track_axes)]
    pub track_axes: TrackAxes,
    /// The tool's load for the module's `tooldata`: mass in kg, then optionally its centre of
    /// gravity in the flange frame, mm. Overrides the robot file's `[tool] load_kg`/`cog_mm`.
    #[arg(long = "rapid-tool-load", value_name = "KG[,X,Y,Z]", value_parser = tool_load)]
    pub tool_load: Option<ToolLoad>,
}

impl RapidArg {
    /// The tool load for `model`'s modules: `--rapid-tool-load`, else the robot file's, and
    /// where it comes from; an error when neither gives one (a program declares it).
    pub fn load_for(&self, model: &Robot) -> Result<(ToolLoad, &'static str)> {
        match (self.tool_load, model.tool_load()) {
            (Some(l), _) => Ok((l, "--rapid-tool-load")),
            (None, Some(l)) => Ok((*l, "the robot file's [tool]")),
            (None, None) => bail!(
                "a robot program declares the tool's load, and none is known: give the gun's mass \
                 as `load_kg` (and `cog_mm`) in the robot file's [tool], or `--rapid-tool-load KG[,X,Y,Z]`"
            ),
        }
    }
}

/// The RAPID module `BasePos` of the base `answer` plans (`origin`: the command, for its
/// header), or `None` when no base is feasible.
pub fn plan_module(
    seg: &Segment,
    answer: &PlanAnswer,
    options: &RapidArg,
    origin: &str,
) -> Result<Option<String>> {
    let Some((base_mm, yaw_deg, track, _)) = answer.planned() else {
        return Ok(None);
    };
    if !seg.is_path() {
        bail!("a target set has no path order to program; plan it as a path");
    }
    let planned = ProgrammedPass {
        name: "BasePos",
        base_mm: *base_mm,
        yaw_deg,
        track,
        motion: answer.motion(),
    };
    module_of(seg, &seg.points, &planned, options, origin).map(Some)
}

/// What one module programs: its name, the base and its yaw, the track and, on the move, the
/// base at each pose.
pub struct ProgrammedPass<'a> {
    /// The module's name (a RAPID identifier).
    pub name: &'a str,
    /// The base (the rail's first end for a pass on the move), F0 mm.
    pub base_mm: Vector3<f64>,
    /// Its yaw, degrees.
    pub yaw_deg: f64,
    /// The track.
    pub track: &'a Track,
    /// Where the base is at each pose, on the move.
    pub motion: Option<&'a PassMotion>,
}

/// The module of `pass` over `points` (of `seg`'s robot and speed).
pub fn module_of(
    seg: &Segment,
    points: &[SurfacePoint],
    pass: &ProgrammedPass,
    options: &RapidArg,
    origin: &str,
) -> Result<String> {
    if pass.motion.is_some() && options.rapid_base != RapidBaseArg::Track {
        bail!(
            "a pass painted on the move carries the base in the external axes: use --rapid-base track"
        );
    }
    let part_bases: Option<Vec<Vector3<f64>>> = pass.motion.and_then(|m| {
        let offsets = m.part_offset_mm.as_ref()?;
        Some(m.base_mm.iter().zip(offsets).map(|(b, o)| b - o).collect())
    });
    let along = pass.motion.map(|m| basepos_rapid::Along {
        bases_mm: &m.base_mm,
        part_bases_mm: part_bases.as_deref(),
    });
    let strokes = strokes_of(points);
    let turned = seg.model.with_base_yaw(pass.yaw_deg);
    Ok(basepos_rapid::Program {
        name: pass.name,
        origin,
        model: &turned,
        base_mm: pass.base_mm,
        joints: &pass.track.joints,
        strokes: &strokes,
        speed: &seg.settings.speed,
        gun_signal: &options.gun_signal,
        base_in: options.rapid_base.into(),
        track_axes: options.track_axes,
        tool_load: options.load_for(&seg.model)?,
        leg: "",
        along,
    }
    .module())
}

/// `--rapid-base`.
#[derive(Clone, Copy, Debug, clap::ValueEnum, PartialEq, Eq)]
pub enum RapidBaseArg {
    /// The base in the external axes eax_a..eax_c (a 3-axis rail coordinated with the robot).
    Track,
    /// The base in the work object's user frame; no external axes.
    Wobj,
}

impl From<RapidBaseArg> for RapidBase {
    fn from(a: RapidBaseArg) -> RapidBase {
        match a {
            RapidBaseArg::Track => RapidBase::Track,
            RapidBaseArg::Wobj => RapidBase::Wobj,
        }
    }
}

/// `--rapid-gun-signal`: a RAPID identifier the module does not use itself.
fn gun_signal(text: &str) -> Result<String, String> {
    basepos_rapid::identifier(text).map_err(|e| e.to_string())
}

/// `--rapid-track-axes`.
fn track_axes(text: &str) -> Result<TrackAxes, String> {
    basepos_rapid::track_axes(text).map_err(|e| e.to_string())
}

/// `--rapid-tool-load KG[,X,Y,Z]`.
fn tool_load(text: &str) -> Result<ToolLoad, String> {
    let parts: Result<Vec<f64>, _> = text.split(',').map(|p| p.trim().parse::<f64>()).collect();
    let wrong = |why: &str| format!("`{}`: {why}", one_line(text));
    match parts.map_err(|_| wrong("not numbers"))?[..] {
        [kg] => ToolLoad::new(kg, [0.0; 3]),
        [kg, x, y, z] => ToolLoad::new(kg, [x, y, z]),
        _ => {
            return Err(wrong(
                "give the mass in kg, or the mass and the centre of gravity KG,X,Y,Z",
            ));
        }
    }
    .map_err(|e| wrong(&e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tool_loads_are_parsed_or_refused() {
        assert_eq!(
            tool_load("7.5").unwrap(),
            ToolLoad::new(7.5, [0.0; 3]).unwrap()
        );
        assert_eq!(tool_load("7.5,0,0,120").unwrap().cog_mm, [0.0, 0.0, 120.0]);
        for bad in ["0", "-1", "nan", "5,1", "x", "5,0,0,1e9"] {
            assert!(tool_load(bad).is_err(), "{bad}");
        }
    }
}
