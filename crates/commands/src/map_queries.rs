//! `basepos map info|validate|query`'s work: a map file's header, its misses against sampled
//! reachable poses (the map's promise: no reachable flange pose rejected), and its answer per
//! pose.

use std::path::Path;

use anyhow::{Context, Result};
use basepos_kinematics::Robot;
use basepos_kinematics::pose::{pose_from_xyz_ypr, ypr_of};
use basepos_planner::parse_poses;
use basepos_reachmap::file::FORMAT_VERSION;
use basepos_reachmap::{MapFile, ReachMap, count_misses};

use crate::Printed;
use crate::output::{MapGrid, MapInfoOut, MapStats, MapSteps, ValidateOut, to_json};
use crate::text::info_text;

/// The header of the map file `file`, and whether it is `model`'s own map.
pub fn info(file: &Path, model: &Robot) -> Result<Printed> {
    let f = MapFile::open(file, None)?;
    let (h, g, s, st) = (&f.header, &f.grid, f.settings(), f.stats());
    let matches = h.robot_hash == model.kinematic_hash();
    let v = MapInfoOut {
        format_version: FORMAT_VERSION,
        robot_hash: format!("{:016x}", h.robot_hash),
        matches_robot: matches,
        file_bytes: f.file_bytes(),
        grid: MapGrid {
            cell_mm: g.cell_mm,
            n_r: g.n_r,
            n_z: g.n_z,
            z_min_mm: g.z_min_mm,
            direction_cells: g.n_d,
        },
        settings: MapSteps {
            arm_step_deg: s.arm_step_deg,
            wrist_step_deg: s.wrist_step_deg,
        },
        stats: MapStats {
            samples: st.samples,
            build_seconds: st.seconds,
            set_bits: st.set_bits,
            eps_position_mm: st.eps_position_mm,
            eps_direction: st.eps_direction,
        },
    };
    Ok(Printed {
        text: info_text(&f, matches),
        json: to_json(&v),
    })
}

/// A map's validation: what to print, and how many reachable poses it rejected.
pub struct Validation {
    /// The answer, as text and JSON.
    pub printed: Printed,
    /// Reachable poses the map rejected: 0 when it keeps its promise.
    pub misses: usize,
}

/// `samples` reachable flange poses of `model` (random admissible configurations from `seed`)
/// tried on the map file `file`.
pub fn validate(file: &Path, model: &Robot, samples: usize, seed: u64) -> Result<Validation> {
    let map = ReachMap::open(file, model)?;
    let t = std::time::Instant::now();
    let misses = count_misses(&map, model, samples, seed);
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let out = ValidateOut {
        samples,
        misses,
        seed,
        ms,
    };
    let printed = Printed {
        text: format!("{misses} misses in {samples} reachable poses (seed {seed}, {ms:.0} ms)\n"),
        json: to_json(&out),
    };
    Ok(Validation { printed, misses })
}

/// The map file's answer for each flange pose of the CSV `poses` (F1, `x,y,z,yaw,pitch,roll`
/// or a quaternion form): `1` (allowed) or `0` (rejected), a line each.
pub fn query(file: &Path, poses: &Path, model: &Robot) -> Result<String> {
    let map = ReachMap::open(file, model)?;
    let text = std::fs::read_to_string(poses).with_context(|| poses.display().to_string())?;
    let rows = parse_poses(&text).map_err(|e| crate::segment::path_error(poses, &e))?;
    let mut out = String::with_capacity(rows.len() * 2);
    for r in rows {
        // Rebuild from position and angles so both column forms are read the same way.
        let t = r.frame.translation.vector;
        let pose = pose_from_xyz_ypr([t.x, t.y, t.z], ypr_of(&r.frame.rotation));
        out.push_str(if map.allows(&pose) { "1\n" } else { "0\n" });
    }
    Ok(out)
}
