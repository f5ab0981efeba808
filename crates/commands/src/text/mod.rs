//! What the commands print for people (`--format text`), a module per command's answer, as
//! [`crate::output`] holds what they print for programs.

mod booth;
mod check;
mod cover;
mod map;
mod moving;
mod plan;
mod robot;

pub use booth::booth_text;
pub use check::check_text;
pub use cover::cover_text;
pub use map::info_text;
pub use moving::{moving_cover_text, moving_text};
pub use plan::{
    diagnosis_text, failure_text, given_base_text, margins_text, plan_text, refined_text,
    speed_text, yaw_text,
};
pub use robot::{fk_text, ik_text};
