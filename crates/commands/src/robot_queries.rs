//! `basepos robot fk|ik|import`'s work: forward kinematics `T = A1 A2 ... A6` and every IK branch
//! of a pose (method section 3), and what an import checked.

use anyhow::{Result, bail};
use basepos_kinematics::pose::pose_from_xyz_ypr;
use basepos_kinematics::{Data, Joints, Robot, Solid};

use crate::Printed;
use crate::output::{FkOut, IkOut, IkSolution, PoseOut, to_json};
use basepos_urdf::Imported;

use crate::robot::FK_CHECKS;
use crate::text::{fk_text, ik_text};

/// `what: v is not a finite number` for the first value of `values` that is not.
fn finite_values(values: &[f64], what: &str) -> Result<()> {
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        bail!("{what}: {v} is not a finite number");
    }
    Ok(())
}

/// The flange and TCP poses of `model` at the joint values `joints_deg` (q1..q6, degrees).
pub fn fk(model: &Robot, joints_deg: &[f64; 6]) -> Result<Printed> {
    finite_values(joints_deg, "joint values")?;
    let q = Joints::from_iterator(joints_deg.iter().map(|d| d.to_radians()));
    let (flange, tcp) = (model.flange(&q), model.tcp(&q));
    let json = to_json(&FkOut {
        flange: PoseOut::from(&flange),
        tcp: PoseOut::from(&tcp),
    });
    Ok(Printed {
        text: fk_text(&flange, &tcp),
        json,
    })
}

/// Every IK branch within the joint limits for `pose` = X Y Z (mm) YAW PITCH ROLL (degrees),
/// the TCP's pose, or the flange's when `flange`.
pub fn ik(model: &Robot, pose: &[f64; 6], flange: bool) -> Result<Printed> {
    finite_values(pose, "pose values")?;
    let target = pose_from_xyz_ypr(
        [pose[0], pose[1], pose[2]],
        [pose[3], pose[4], pose[5]].map(f64::to_radians),
    );
    let target = match flange {
        true => target,
        false => model.flange_target(&target),
    };
    let solutions = model
        .ik_all(&target, &mut Data::default())
        .as_slice()
        .iter()
        .map(|s| IkSolution {
            joints_deg: std::array::from_fn(|j| s.joints[j].to_degrees()),
            wrist_ok: model.wrist().ok(s.joints[4]),
        })
        .collect();
    let out = IkOut { solutions };
    Ok(Printed {
        text: ik_text(&out),
        json: to_json(&out),
    })
}

/// What `robot import` checked, for the line that says the robot file `out` was written.
pub fn import_summary(imported: &Imported, out: &std::path::Path) -> String {
    let (mm, rad) = imported.fk_check;
    let solids = imported.robot.solids().map_or(&[][..], |s| &s.solids);
    let count = |keep: fn(&Solid) -> bool| solids.iter().filter(|s| keep(s)).count();
    format!(
        "wrote {}: {}, {} link solids ({} of them convex hulls, {} on side joints); its flange matches the URDF's within {mm:.1e} mm and {rad:.1e} rad at {FK_CHECKS} random configurations",
        out.display(),
        imported.robot.name(),
        solids.len(),
        count(|s| !s.hull_mm.is_empty()),
        count(|s| !s.side.is_empty()),
    )
}
