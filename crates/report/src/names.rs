//! How the output names what the planner returns: the robot solid of a contact and what it
//! touched. The text, the JSON and the report all name them here.

use basepos_collision::{Cell, Contact, Other};

/// The names of a contact.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ContactNames {
    /// The robot solid (its name in the robot file).
    pub solid: String,
    /// What it touched: `part NAME`, `obstacle NAME` or `robot SOLID`.
    pub other: String,
    /// Whether the solid is static (the pedestal): no pose is involved.
    pub solid_is_static: bool,
}

/// The names of `contact`'s solid and of what it touched, in `cell`.
pub fn contact(cell: &Cell, contact: &Contact) -> ContactNames {
    let solids = &cell.solids().solids;
    let solid = &solids[contact.solid];
    let other = match contact.other {
        Other::Object(o) => {
            let obj = &cell.scene().objects[o];
            format!("{} {}", obj.role.name(), obj.name)
        }
        Other::Solid(b) => format!("robot {}", solids[b].name),
    };
    ContactNames {
        solid: solid.name.clone(),
        other,
        solid_is_static: solid.is_static(),
    }
}
