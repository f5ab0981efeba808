//! The robot as a planner uses it: its [`Model`] (the chain, limits, wrist rule, tool and mount:
//! what the kinematics and the reachability map depend on, hashed by
//! [`Model::kinematic_hash`]) and what they do not depend on: the axes' speed and acceleration
//! limits (the gun-speed simulation of method section 12), the tool's load (the robot program)
//! and the collision solids (the swept check).

use nalgebra::Rotation3;

use crate::links::MAX_LINK_MM;
use crate::model::Model;
use crate::pose::Pose;
use crate::solids::Solids;

/// Speed and acceleration limits of the six axes, with where the figures come from.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisLimits {
    /// Largest speed per axis, rad/s.
    pub speed_rad_s: [f64; 6],
    /// Largest acceleration per axis, rad/s^2.
    pub accel_rad_s2: [f64; 6],
    /// Where the figures come from (shown with every output that uses them).
    pub source: String,
    /// The rail's (or track's) largest speed, mm/s, when the file gives one.
    pub rail_speed_mm_s: Option<f64>,
    /// The rail's largest acceleration, mm/s^2, when the file gives one.
    pub rail_accel_mm_s2: Option<f64>,
}

/// The tool's load as a controller wants it (ABB `loaddata`): its mass and centre of gravity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolLoad {
    /// Mass of the tool (gun, hoses carried by the flange), kg; positive.
    pub mass_kg: f64,
    /// Centre of gravity in the flange frame, mm.
    pub cog_mm: [f64; 3],
}

/// What is wrong with a tool load.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ToolLoadError {
    /// The mass is not in (0, [`ToolLoad::MAX_MASS_KG`]] kg.
    #[error("tool mass {0} kg is not in (0, {max}] kg", max = ToolLoad::MAX_MASS_KG)]
    Mass(f64),
    /// A coordinate of the centre of gravity is not within +-[`MAX_LINK_MM`] mm.
    #[error("centre of gravity coordinate {0} mm is not within +-{MAX_LINK_MM} mm")]
    CentreOfGravity(f64),
}

impl ToolLoad {
    /// Largest mass accepted, kg (a sanity bound, far above any painting robot's payload).
    pub const MAX_MASS_KG: f64 = 1000.0;

    /// A load from its mass and centre of gravity, or what is wrong with them.
    pub fn new(mass_kg: f64, cog_mm: [f64; 3]) -> Result<ToolLoad, ToolLoadError> {
        if !(mass_kg > 0.0 && mass_kg <= Self::MAX_MASS_KG) {
            return Err(ToolLoadError::Mass(mass_kg));
        }
        if let Some(v) = cog_mm
            .iter()
            .find(|v| !v.is_finite() || v.abs() > MAX_LINK_MM)
        {
            return Err(ToolLoadError::CentreOfGravity(*v));
        }
        Ok(ToolLoad { mass_kg, cog_mm })
    }
}

/// A robot: its kinematic [`Model`] and what the kinematics does not depend on. It reads as its
/// model (`Deref`), so that every kinematic query (`flange`, `ik_all`, ...) is asked of it
/// directly; what changes the model (tool, mount, yaw) keeps the rest.
#[derive(Debug, Clone)]
pub struct Robot {
    model: Model,
    axes: Option<AxisLimits>,
    tool_load: Option<ToolLoad>,
    solids: Option<Solids>,
}

impl std::ops::Deref for Robot {
    type Target = Model;

    fn deref(&self) -> &Model {
        &self.model
    }
}

impl Robot {
    /// A robot of `model` with none of the rest (no axis limits, tool load or solids).
    pub fn new(model: Model) -> Robot {
        Robot {
            model,
            axes: None,
            tool_load: None,
            solids: None,
        }
    }

    /// Its kinematic model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The axis speed and acceleration limits, if the robot file gives them.
    pub fn axes(&self) -> Option<&AxisLimits> {
        self.axes.as_ref()
    }

    /// The tool's load, if the robot file gives it.
    pub fn tool_load(&self) -> Option<&ToolLoad> {
        self.tool_load.as_ref()
    }

    /// The robot's collision solids, when the robot file gives them.
    pub fn solids(&self) -> Option<&Solids> {
        self.solids.as_ref()
    }

    /// A copy with these axis limits.
    pub fn with_axes(&self, axes: Option<AxisLimits>) -> Robot {
        Robot {
            axes,
            ..self.clone()
        }
    }

    /// A copy with this tool load.
    pub fn with_tool_load(&self, tool_load: Option<ToolLoad>) -> Robot {
        Robot {
            tool_load,
            ..self.clone()
        }
    }

    /// A copy with these solids.
    pub fn with_solids(&self, solids: Option<Solids>) -> Robot {
        Robot {
            solids,
            ..self.clone()
        }
    }

    /// A copy with another model (the rest kept).
    fn with_model(&self, model: Model) -> Robot {
        Robot {
            model,
            ..self.clone()
        }
    }

    /// A copy with another tool ([`Model::with_tool`]).
    pub fn with_tool(&self, tool: Pose) -> Robot {
        self.with_model(self.model.with_tool(tool))
    }

    /// A copy standing turned by `yaw_deg` about F0's z axis ([`Model::with_base_yaw`]).
    pub fn with_base_yaw(&self, yaw_deg: f64) -> Robot {
        self.with_model(self.model.with_base_yaw(yaw_deg))
    }

    /// A copy with another mount rotation ([`Model::with_mount`]).
    pub fn with_mount(&self, mount: Rotation3<f64>) -> Robot {
        self.with_model(self.model.with_mount(mount))
    }
}
