//! Candidate sets (method section 14): where the robot may stand and how it may be turned.
//! The paper's cone grid (eq. 3-6) is one set; a lattice over the platform box, points along a
//! straight rail and a listed file are the others. Every position is tried at each base yaw
//! `psi` of the yaw rule, the base frame then being `Trans(p) Rz(psi) M`.

use nalgebra::Vector3;

use crate::cone::{Candidate, ConeGrid, PlatformBox};

/// Most candidates a set may hold, yaws included (as for the cone grid, docs/limits.md).
pub const MAX_SET_CANDIDATES: usize = 2_000_000;

/// One listed base: a position in F0 and, when the file gives it, a yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ListedBase {
    /// Position in F0, mm.
    pub position_mm: Vector3<f64>,
    /// Yaw about F0's z axis, degrees (overrides the yaw rule).
    pub yaw_deg: Option<f64>,
}

/// Where the candidate positions come from (`--candidates`).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum CandidateSet {
    /// The paper's cone grid around the surface normal (`--grid`).
    #[default]
    Cone,
    /// A lattice over a box (the platform's) with this step, mm; index `[i, j, k]`. Made by
    /// [`CandidateSet::lattice`].
    Lattice {
        /// The box it fills.
        region: PlatformBox,
        /// The spacing along x, y and z, mm.
        step_mm: f64,
    },
    /// Points along a straight rail from `from_mm` to `to_mm`, this far apart; index `[i, 0, 0]`.
    Rail {
        /// One end, F0 mm.
        from_mm: Vector3<f64>,
        /// The other end, F0 mm.
        to_mm: Vector3<f64>,
        /// The spacing along the rail, mm.
        step_mm: f64,
    },
    /// The rows of a file; index `[row, 0, 0]` (0-based data row).
    Listed(Vec<ListedBase>),
}

/// The number of steps of `step` that fit in `length`, plus one; `None` beyond the limit.
fn points_along(length: f64, step: f64) -> Option<usize> {
    let n = (length / step).floor() + 1.0;
    (n.is_finite() && n >= 1.0 && n <= MAX_SET_CANDIDATES as f64).then_some(n as usize)
}

/// Why a candidate set cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CandidateSetError {
    /// The step between positions is not a positive number of mm (`what` names the set).
    #[error("{what} step {step_mm:?} mm: must be a positive number of mm")]
    Step {
        /// `box` or `rail`.
        what: &'static str,
        /// The step given, mm.
        step_mm: f64,
    },
    /// The set would hold more positions than [`MAX_SET_CANDIDATES`].
    #[error(
        "a {step_mm:?} mm {what} grid would hold more than {MAX_SET_CANDIDATES} positions: take a larger step"
    )]
    TooMany {
        /// `box` or `rail`.
        what: &'static str,
        /// The step given, mm.
        step_mm: f64,
    },
}

/// The step of a set named `what`, checked.
fn positive_step(what: &'static str, step_mm: f64) -> Result<(), CandidateSetError> {
    match step_mm.is_finite() && step_mm > 0.0 {
        true => Ok(()),
        false => Err(CandidateSetError::Step { what, step_mm }),
    }
}

impl CandidateSet {
    /// A lattice over `region` with `step_mm`, or why not.
    pub fn lattice(region: PlatformBox, step_mm: f64) -> Result<CandidateSet, CandidateSetError> {
        positive_step("box", step_mm)?;
        let side = |k: usize| points_along(region.max_mm[k] - region.min_mm[k], step_mm);
        let count = match (side(0), side(1), side(2)) {
            (Some(a), Some(b), Some(c)) => a.saturating_mul(b).saturating_mul(c),
            _ => usize::MAX,
        };
        if count > MAX_SET_CANDIDATES {
            let what = "box";
            return Err(CandidateSetError::TooMany { what, step_mm });
        }
        Ok(CandidateSet::Lattice { region, step_mm })
    }

    /// A rail from `from_mm` to `to_mm` with `step_mm`, or why not.
    pub fn rail(
        from_mm: Vector3<f64>,
        to_mm: Vector3<f64>,
        step_mm: f64,
    ) -> Result<CandidateSet, CandidateSetError> {
        positive_step("rail", step_mm)?;
        if points_along((to_mm - from_mm).norm(), step_mm).is_none() {
            let what = "rail";
            return Err(CandidateSetError::TooMany { what, step_mm });
        }
        Ok(CandidateSet::Rail {
            from_mm,
            to_mm,
            step_mm,
        })
    }

    /// How many positions the set holds (the cone grid's distinct candidates for `cone`).
    pub fn positions(&self, cone_distinct: usize) -> usize {
        match self {
            CandidateSet::Cone => cone_distinct,
            CandidateSet::Lattice { region, step_mm } => (0..3)
                .map(|k| points_along(region.max_mm[k] - region.min_mm[k], *step_mm).unwrap_or(0))
                .product(),
            CandidateSet::Rail {
                from_mm,
                to_mm,
                step_mm,
            } => points_along((to_mm - from_mm).norm(), *step_mm).unwrap_or(0),
            CandidateSet::Listed(rows) => rows.len(),
        }
    }

    /// A name for sentences ("no candidate of the box grid (250 mm) ...").
    pub fn describe(&self) -> String {
        match self {
            CandidateSet::Cone => "the cone grid".into(),
            CandidateSet::Lattice { step_mm, .. } => format!("the box grid ({step_mm} mm)"),
            CandidateSet::Rail { step_mm, .. } => format!("the rail ({step_mm} mm steps)"),
            CandidateSet::Listed(rows) => format!("the {} listed bases", rows.len()),
        }
    }
}

/// How candidates are turned about F0's z axis (`--yaw`).
#[derive(Debug, Clone, PartialEq)]
pub enum YawRule {
    /// Each of these yaws, degrees (the default: 0 alone).
    Each(Vec<f64>),
    /// Each candidate's x axis toward the surface's centre, projected on the floor (rounded to
    /// whole degrees, so that candidates share their flange targets). On a rail, one yaw for
    /// the whole rail ([`rail_facing_yaw_deg`]): a carriage moves its robot, it cannot turn it.
    Face,
}

impl Default for YawRule {
    fn default() -> Self {
        YawRule::Each(vec![0.0])
    }
}

/// The positions of a set with their indices, before yaws. The cone set is `grid`'s.
fn positions(set: &CandidateSet, grid: &ConeGrid) -> Vec<([usize; 3], Vector3<f64>, Option<f64>)> {
    match set {
        CandidateSet::Cone => grid
            .candidates
            .iter()
            .map(|c| (c.index, c.position_mm, None))
            .collect(),
        CandidateSet::Lattice { region: b, step_mm } => {
            let n = |k: usize| points_along(b.max_mm[k] - b.min_mm[k], *step_mm).unwrap_or(0);
            let mut out = Vec::with_capacity(n(0) * n(1) * n(2));
            for i in 0..n(0) {
                for j in 0..n(1) {
                    for k in 0..n(2) {
                        let d = Vector3::new(i as f64, j as f64, k as f64) * *step_mm;
                        out.push(([i, j, k], b.min_mm + d, None));
                    }
                }
            }
            out
        }
        CandidateSet::Rail {
            from_mm,
            to_mm,
            step_mm,
        } => {
            let n = points_along((to_mm - from_mm).norm(), *step_mm).unwrap_or(0);
            let dir = (to_mm - from_mm).try_normalize(1e-9).unwrap_or_default();
            (0..n)
                .map(|i| ([i, 0, 0], from_mm + dir * (i as f64 * step_mm), None))
                .collect()
        }
        CandidateSet::Listed(rows) => rows
            .iter()
            .enumerate()
            .map(|(i, r)| ([i, 0, 0], r.position_mm, r.yaw_deg))
            .collect(),
    }
}

/// The yaw, degrees, that turns F1's x axis (`Rz(psi) M x`) toward `centre` from `p` on the
/// floor, rounded to a whole degree; 0 straight above or below it.
fn facing_yaw_deg(p: &Vector3<f64>, centre: &Vector3<f64>, mount_heading_rad: f64) -> f64 {
    let d = centre - p;
    if d.x.hypot(d.y) < 1e-6 {
        return 0.0;
    }
    let yaw = (d.y.atan2(d.x) - mount_heading_rad).to_degrees();
    let rounded = yaw.round();
    // Into (-180, 180].
    let wrapped = (rounded + 180.0).rem_euclid(360.0) - 180.0;
    if wrapped == -180.0 { 180.0 } else { wrapped }
}

/// The one yaw of `face` on the rail from `from_mm` to `to_mm`: the facing yaw from the rail's
/// point nearest to `centre` (every station of a rail shares its robot's yaw).
pub fn rail_facing_yaw_deg(
    from_mm: &Vector3<f64>,
    to_mm: &Vector3<f64>,
    centre: &Vector3<f64>,
    mount_heading_rad: f64,
) -> f64 {
    let d = to_mm - from_mm;
    let t = match d.norm_squared() {
        l if l > 0.0 => ((centre - from_mm).dot(&d) / l).clamp(0.0, 1.0),
        _ => 0.0,
    };
    facing_yaw_deg(&(from_mm + d * t), centre, mount_heading_rad)
}

/// Every candidate of `set` at every yaw of `rule`, the set's order outer and the yaws inner
/// (a listed yaw overrides the rule). `centre` is the surface's centre, `mount_heading_rad`
/// the heading of the mount's x axis on the floor. The caller bounds the count
/// ([`CandidateSet::positions`] times the yaws).
pub fn candidates(
    set: &CandidateSet,
    rule: &YawRule,
    grid: &ConeGrid,
    centre: &Vector3<f64>,
    mount_heading_rad: f64,
) -> Vec<Candidate> {
    let places = positions(set, grid);
    let per = match rule {
        YawRule::Each(yaws) => yaws.len().max(1),
        YawRule::Face => 1,
    };
    let rail_face =
        match (set, rule) {
            (CandidateSet::Rail { from_mm, to_mm, .. }, YawRule::Face) => Some(
                rail_facing_yaw_deg(from_mm, to_mm, centre, mount_heading_rad),
            ),
            _ => None,
        };
    let mut out = Vec::with_capacity(places.len() * per);
    // A base listed twice (the same position and yaw) is one candidate: the first.
    let mut seen = std::collections::HashSet::new();
    for (index, position_mm, listed) in places {
        let yaws: Vec<f64> = match (listed, rule, rail_face) {
            (Some(y), ..) => vec![y],
            (None, _, Some(y)) => vec![y],
            (None, YawRule::Each(yaws), _) => yaws.clone(),
            (None, YawRule::Face, None) => {
                vec![facing_yaw_deg(&position_mm, centre, mount_heading_rad)]
            }
        };
        for yaw_deg in yaws {
            let key = [position_mm.x, position_mm.y, position_mm.z, yaw_deg].map(f64::to_bits);
            if seen.insert(key) {
                out.push(Candidate {
                    index,
                    position_mm,
                    yaw_deg,
                });
            }
        }
    }
    out
}

/// Largest coordinate of a listed base, mm (1 km: beyond it the unit is wrong).
const ABSURD_BASE_MM: f64 = 1e6;

/// Reads a file of bases (method section 14): an optional header `x,y,z[,yaw_deg]`, then rows
/// `x,y,z` or `x,y,z,yaw_deg` in mm and degrees; `#` comments and blank lines are skipped.
/// Errors name the 1-based line.
pub fn read_bases(text: &str) -> Result<Vec<ListedBase>, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut rows = Vec::new();
    let mut width = None;
    for (i, raw) in crate::path::text_lines(text).into_iter().enumerate() {
        let line = i + 1;
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = content.split(',').map(str::trim).collect();
        if rows.is_empty()
            && width.is_none()
            && fields.first().is_some_and(|f| f.eq_ignore_ascii_case("x"))
        {
            let header: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
            if header != ["x", "y", "z"] && header != ["x", "y", "z", "yaw_deg"] {
                return Err(format!(
                    "line {line}: the header must be x,y,z or x,y,z,yaw_deg"
                ));
            }
            width = Some(fields.len());
            continue;
        }
        if !matches!(fields.len(), 3 | 4) || width.is_some_and(|w| w != fields.len()) {
            return Err(format!(
                "line {line}: {} values; a base is x,y,z or x,y,z,yaw_deg{}",
                fields.len(),
                width.map_or(String::new(), |w| format!(" ({w} by the header)"))
            ));
        }
        width = Some(fields.len());
        let mut v = [0.0; 4];
        for (k, f) in fields.iter().enumerate() {
            v[k] = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    format!("line {line}: `{}` is not a finite number", f.escape_debug())
                })?;
        }
        if v[..3].iter().any(|x| x.abs() > ABSURD_BASE_MM) {
            return Err(format!(
                "line {line}: a coordinate beyond +-{ABSURD_BASE_MM} mm (1 km): wrong unit?"
            ));
        }
        if v[3].abs() > 360.0 {
            return Err(format!("line {line}: yaw {} deg is beyond +-360", v[3]));
        }
        if rows.len() == MAX_SET_CANDIDATES {
            return Err(format!("line {line}: more than {MAX_SET_CANDIDATES} bases"));
        }
        rows.push(ListedBase {
            position_mm: Vector3::new(v[0], v[1], v[2]),
            yaw_deg: (fields.len() == 4).then_some(v[3]),
        });
    }
    if rows.is_empty() {
        return Err("no base in the file (rows x,y,z or x,y,z,yaw_deg)".into());
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bases_files_are_read_or_refused_with_the_line() {
        let rows = read_bases("# bases\nx,y,z,yaw_deg\n1,2,3,90\n\n4,5,6,-45\n").unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1].yaw_deg, Some(-45.0));
        assert_eq!(read_bases("1,2,3\r\n4,5,6").unwrap()[1].yaw_deg, None);
        for (text, needle) in [
            ("1,2\n", "line 1: 2 values"),
            ("1,2,3\n1,2,3,4\n", "line 2: 4 values"),
            ("1,2,nan\n", "line 1: `nan`"),
            ("1,2,3,400\n", "beyond +-360"),
            ("x,y\n", "header"),
            ("1,2,1e9\n", "1 km"),
            ("# nothing\n", "no base"),
        ] {
            let e = read_bases(text).unwrap_err();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
    }

    #[test]
    fn facing_turns_x_toward_the_centre() {
        let c = Vector3::new(0.0, 0.0, 1000.0);
        assert_eq!(
            facing_yaw_deg(&Vector3::new(-1500.0, 0.0, 0.0), &c, 0.0),
            0.0
        );
        assert_eq!(
            facing_yaw_deg(&Vector3::new(1500.0, 0.0, 0.0), &c, 0.0),
            180.0
        );
        assert_eq!(
            facing_yaw_deg(&Vector3::new(0.0, -1500.0, 0.0), &c, 0.0),
            90.0
        );
        assert_eq!(
            facing_yaw_deg(&Vector3::new(1000.0, 1000.0, 0.0), &c, 0.0),
            -135.0
        );
        assert_eq!(facing_yaw_deg(&Vector3::new(0.0, 0.0, 0.0), &c, 0.0), 0.0);
    }
}
