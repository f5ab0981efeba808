//! The robot a command plans for: a robot file (TOML, docs/robot-file.md) or the bundled
//! IRB 5500.

use std::path::Path;

use anyhow::{Context, Result};
use basepos_kinematics::Model;

/// Loads the robot file, or the bundled IRB 5500; errors name the file and, when known, the
/// line.
pub fn load_robot(path: Option<&Path>) -> Result<Model> {
    match path {
        None => Ok(Model::irb5500()),
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("{}", p.display()))?;
            // `file:line: problem` when the line is known, `file: problem` otherwise.
            Model::from_toml(&text).map_err(|e| match e.line() {
                Some(_) => anyhow::anyhow!("{}:{e}", p.display()),
                None => anyhow::anyhow!("{}: {e}", p.display()),
            })
        }
    }
}
