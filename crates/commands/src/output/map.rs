//! `basepos map info` and `validate`'s answers: the map's header and its misses.

use serde::Serialize;

#[cfg(test)]
use schemars::JsonSchema;

/// The map's grid.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MapGrid {
    /// Position cell side, mm.
    pub cell_mm: f64,
    /// Cells along the radius.
    pub n_r: usize,
    /// Cells along z.
    pub n_z: usize,
    /// Lowest z, mm.
    pub z_min_mm: f64,
    /// Direction cells per axis.
    pub direction_cells: usize,
}

/// The map's build steps.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MapSteps {
    /// Largest step of q2 and q2 + q3, degrees.
    pub arm_step_deg: f64,
    /// Largest step of q4 and q5, degrees.
    pub wrist_step_deg: f64,
}

/// The map's build figures.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MapStats {
    /// Configurations sampled.
    pub samples: u64,
    /// Build time, s.
    pub build_seconds: f64,
    /// Direction bits set.
    pub set_bits: u64,
    /// Dilation bound of positions, mm.
    pub eps_position_mm: f64,
    /// Dilation bound of directions (chord of the unit sphere).
    pub eps_direction: f64,
}

/// `basepos map info --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct MapInfoOut {
    /// Map file format version.
    pub format_version: u32,
    /// Hash of the robot model it was built for, hexadecimal.
    pub robot_hash: String,
    /// Whether that is the robot asked (`--robot`, default the bundled one).
    pub matches_robot: bool,
    /// File size, bytes.
    pub file_bytes: usize,
    /// Grid.
    pub grid: MapGrid,
    /// Build steps.
    pub settings: MapSteps,
    /// Build figures.
    pub stats: MapStats,
}

/// `basepos map validate --format json`.
#[derive(Serialize)]
#[cfg_attr(test, derive(JsonSchema))]
pub struct ValidateOut {
    /// Random admissible configurations tried.
    pub samples: usize,
    /// Reachable flange poses the map rejected (must be 0).
    pub misses: usize,
    /// Seed of the sampler.
    pub seed: u64,
    /// Wall time, ms.
    pub ms: f64,
}
