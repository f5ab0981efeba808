//! The report's colours, in one place: the SVG plots use them from here, and the 3-D view
//! (`view.js`) reads the same table from the page's data.

use serde::Serialize;

/// Every colour the report draws with (CSS hex).
#[derive(Debug, Serialize)]
pub struct Palette {
    /// Stations, runs and criteria, in turn (Tableau 10).
    pub series: [&'static str; 10],
    /// People's names of the first series colours, for legends.
    #[serde(skip)]
    pub series_names: [&'static str; 10],
    /// Text, axes and the stroke order.
    pub ink: &'static str,
    /// The best base.
    pub best: &'static str,
    /// The paper's naive base.
    pub naive: &'static str,
    /// Candidates by status (JSON names).
    pub statuses: Statuses,
    /// The wrist-margin bands of q5.
    pub wrist_margin: &'static str,
}

/// Candidate colours by status.
#[derive(Debug, Serialize)]
pub struct Statuses {
    /// Outside the platform.
    pub outside_platform: &'static str,
    /// Pruned by the map.
    pub pruned: &'static str,
    /// Infeasible.
    pub infeasible: &'static str,
    /// Collision.
    pub collision: &'static str,
    /// Feasible (the view shades them by xi* instead).
    pub feasible: &'static str,
}

/// The palette.
pub const PALETTE: Palette = Palette {
    series: [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
        "#bcbd22", "#17becf",
    ],
    series_names: [
        "blue", "orange", "green", "red", "purple", "brown", "pink", "grey", "olive", "cyan",
    ],
    ink: "#222222",
    best: "#0044cc",
    naive: "#888888",
    statuses: Statuses {
        outside_platform: "#bbbbbb",
        pruned: "#d9d9d9",
        infeasible: "#e08060",
        collision: "#b0308f",
        feasible: "#2a9d4a",
    },
    wrist_margin: "#f4c0c0",
};

impl Palette {
    /// A person's name for one of the palette's colours (for legends in text).
    pub fn name_of(&self, colour: &str) -> &'static str {
        if colour == self.ink {
            return "black";
        }
        self.series
            .iter()
            .position(|c| *c == colour)
            .map_or("grey", |k| self.series_names[k])
    }
}
