//! The arm's kind, found from the robot file's rows when a model is assembled: which joint drives
//! each row, and whether a closed-form IK kernel fits (a spherical wrist's axes 4, 5 and 6 meet
//! in one point; the IRB 5500's coupled wrist has its own).

use nalgebra::Vector3;

use crate::links::{CHAIN_ROWS, DhRow, Link, Turn, product_at_angles};

/// Why no closed-form IK kernel fits a chain (it gets the general, numerical one).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct NoKernel(pub String);

/// The kinds of arm this crate has kernels for, found from the robot file's rows when a model
/// is assembled. Both kernels share the arm (rows 1 to 4); their wrists differ in row 5b (the
/// file's sixth row). Any other chain is [`Topology::General`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topology {
    /// The IRB 5500 family: twists 0, -90, 0, -90 degrees on rows 1 to 4 (axes 2 and 3
    /// parallel), then a coupled wrist whose rows 5 and 5b are both driven by joint 5, with
    /// gears 1 and -1, closed by the flange row on joint 6.
    CoupledWrist,
    /// The common industrial arm (IRB 2400 and most six-axis arms): the same arm, then a
    /// spherical wrist whose axes 4, 5 and 6 meet in one point. The file's sixth row (named
    /// "6") is fixed: it places axis 6, about which the flange row turns by joint 6.
    SphericalWrist,
    /// Any other chain of these rows (other twists, an offset wrist), or one whose robot file
    /// asks for it (`ik = "numeric"`): FK row by row, and every IK branch by numerical
    /// multi-start (the `ik` module's `numeric`). The sixth row is as the file names it.
    General(SixthRow),
}

/// What the robot file's sixth row is, by its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SixthRow {
    /// Row "5b": the coupled wrist's second row, turned by -q5.
    CoupledRow5b,
    /// Row "6": the fixed row to axis 6 of a spherical wrist.
    Axis6,
}

impl SixthRow {
    /// The row's name in the robot file.
    pub fn name(self) -> &'static str {
        match self {
            SixthRow::CoupledRow5b => "5b",
            SixthRow::Axis6 => "6",
        }
    }

    /// Its gear from q5: -1 for row 5b, 0 for the fixed row 6.
    pub fn gear(self) -> f64 {
        match self {
            SixthRow::CoupledRow5b => -1.0,
            SixthRow::Axis6 => 0.0,
        }
    }
}

impl Topology {
    /// What its sixth row is.
    pub fn sixth(self) -> SixthRow {
        match self {
            Topology::CoupledWrist => SixthRow::CoupledRow5b,
            Topology::SphericalWrist => SixthRow::Axis6,
            Topology::General(sixth) => sixth,
        }
    }

    /// Whether IK has a closed-form kernel (else numerical multi-start).
    pub fn has_kernel(self) -> bool {
        !matches!(self, Topology::General(_))
    }

    /// The topology of these DH rows, or why no kernel fits them.
    pub fn of(dh: &[DhRow; 6], sixth: SixthRow) -> Result<Topology, NoKernel> {
        Topology::kernel_of(dh, sixth).map_err(NoKernel)
    }

    fn kernel_of(dh: &[DhRow; 6], sixth: SixthRow) -> Result<Topology, String> {
        let twists = [(0, 0.0), (3, -90.0), (0, 0.0), (3, -90.0)];
        for (i, (quarters, degrees)) in twists.into_iter().enumerate() {
            if Turn::of(dh[i].alpha) != Turn::Quarters(quarters) {
                return Err(format!(
                    "row {} alpha_deg must be {degrees}: the arm kernels are the IRB 5500's and \
                     the spherical wrist's (twists 0, -90, 0, -90 on rows 1 to 4)",
                    i + 1,
                ));
            }
        }
        if dh[2].a_mm.abs() < 1.0 || dh[3].d_mm.abs() < 1.0 {
            return Err(
                "rows 3 (a_mm) and 4 (d_mm) must give the arm links a length of at least 1 mm"
                    .into(),
            );
        }
        Ok(match sixth {
            SixthRow::CoupledRow5b => Topology::CoupledWrist,
            SixthRow::Axis6 => Topology::SphericalWrist,
        })
    }

    /// For each DH row (1, 2, 3, 4, 5, and 5b or 6): the joint (0-based) that drives it and
    /// its gear (0: a fixed row).
    pub fn row_joints(self) -> [(usize, f64); 6] {
        let sixth = self.sixth();
        [
            (0, 1.0),
            (1, 1.0),
            (2, 1.0),
            (3, 1.0),
            (4, 1.0),
            (4, sixth.gear()),
        ]
    }
}

/// Distance from the wrist centre within which axes 4, 5 and 6 count as meeting, mm.
const WRIST_CENTRE_MM: f64 = 1e-6;

/// Checks that axes 4, 5 and 6 of `links` (at zero) meet in one point: frame 4's origin lies
/// on axis 5 and on axis 6.
pub(crate) fn check_wrist_centre(links: &[Link; CHAIN_ROWS]) -> Result<(), String> {
    let at = |n: usize| {
        let angles: Vec<f64> = links[..n].iter().map(|l| l.offset).collect();
        product_at_angles(&links[..n], &angles)
    };
    let centre = at(4).translation.vector;
    for (name, frame) in [("5", at(5)), ("6", at(6) * links[6].fixed)] {
        let z = frame.rotation * Vector3::z();
        let off = centre - frame.translation.vector;
        let miss = (off - z * z.dot(&off)).norm();
        if miss > WRIST_CENTRE_MM {
            return Err(format!(
                "axis {name} passes {miss:.3} mm from where axes 4 and 5 meet: a spherical \
                 wrist's axes 4, 5 and 6 meet in one point"
            ));
        }
    }
    Ok(())
}
