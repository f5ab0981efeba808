//! The overlay: a small TOML file that supplies what a URDF lacks or states wrongly (docs/urdf.md).
//! Joints are named as in the URDF; angles are degrees.

use std::collections::{BTreeMap, HashMap};

use serde::Deserialize;

use crate::ImportError;
use crate::tree::JointKind;

/// A joint geared to another: `value = multiplier * joint + offset_deg`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MimicEntry {
    /// The joint it follows.
    pub joint: String,
    /// The gear.
    #[serde(default = "one")]
    pub multiplier: f64,
    /// The constant, degrees.
    #[serde(default)]
    pub offset_deg: f64,
}

fn one() -> f64 {
    1.0
}

/// `[wrist]`, as in a robot file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WristEntry {
    /// Singular values of q5, degrees.
    pub singular_q5_deg: Vec<f64>,
    /// The margin kept from them, degrees.
    pub margin_deg: f64,
}

/// `[tool]`: the TCP in the flange frame.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToolEntry {
    /// Translation, mm.
    pub translation_mm: [f64; 3],
    /// Yaw, pitch, roll, degrees.
    #[serde(default)]
    pub ypr_deg: [f64; 3],
}

/// The overlay file's contents.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Overlay {
    /// The robot's name (default: the URDF's).
    pub name: Option<String>,
    /// The link whose frame is the robot's base (default: the tree's root).
    pub base_link: Option<String>,
    /// The flange link (default: the end of the longest chain); `--flange-link` wins.
    pub flange_link: Option<String>,
    /// Joints geared to others, by follower name.
    #[serde(default)]
    pub mimic: BTreeMap<String, MimicEntry>,
    /// Corrected joint types, by joint name (`revolute`, `continuous`, `fixed`).
    #[serde(default)]
    pub types: BTreeMap<String, String>,
    /// Joint limits `[min, max]`, degrees, by joint name.
    #[serde(default)]
    pub limits: BTreeMap<String, [f64; 2]>,
    /// Axis speeds, deg/s, by joint name.
    #[serde(default)]
    pub speed_deg_s: BTreeMap<String, f64>,
    /// Axis accelerations, deg/s^2, by joint name.
    #[serde(default)]
    pub accel_deg_s2: BTreeMap<String, f64>,
    /// The wrist-singularity rule (default: computed from the wrist's geometry).
    pub wrist: Option<WristEntry>,
    /// The tool (default: none, the TCP is the flange).
    pub tool: Option<ToolEntry>,
}

impl Overlay {
    /// Reads an overlay; errors name the line.
    pub fn from_toml(text: &str) -> Result<Overlay, ImportError> {
        toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
            let at = line.map(|l| format!("line {l}: ")).unwrap_or_default();
            ImportError::Overlay(format!("{at}{}", e.message()))
        })
    }

    /// `[types]` as joint kinds.
    pub fn kinds(&self) -> Result<HashMap<String, JointKind>, ImportError> {
        self.types
            .iter()
            .map(|(joint, t)| match JointKind::from_name(t) {
                Some(k) => Ok((joint.clone(), k)),
                None => Err(ImportError::Overlay(format!(
                    "[types] {joint} = {t:?}: a type is revolute, continuous, prismatic or fixed"
                ))),
            })
            .collect()
    }
}
