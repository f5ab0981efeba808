//! What `basepos robot fk` and `ik` print for people: poses and IK branches, a line each.

use basepos_kinematics::Pose;
use basepos_kinematics::pose::{quaternion_wxyz, ypr_of};

use crate::output::IkOut;

/// One pose's line: position, yaw-pitch-roll and quaternion.
fn pose_text(name: &str, p: &Pose) -> String {
    let t = p.translation.vector;
    let [y, pi, r] = ypr_of(&p.rotation).map(f64::to_degrees);
    let [qw, qx, qy, qz] = quaternion_wxyz(&p.rotation);
    format!(
        "{name:<7} position_mm {:.3} {:.3} {:.3}  ypr_deg {:.4} {:.4} {:.4}  quaternion_wxyz {:.6} {:.6} {:.6} {:.6}\n",
        t.x, t.y, t.z, y, pi, r, qw, qx, qy, qz
    )
}

/// `robot fk`'s text: the flange's and the TCP's poses.
pub fn fk_text(flange: &Pose, tcp: &Pose) -> String {
    pose_text("flange", flange) + &pose_text("tcp", tcp)
}

/// `robot ik`'s text: how many branches, then each with its wrist verdict.
pub fn ik_text(ik: &IkOut) -> String {
    let mut t = String::new();
    put!(
        t,
        "{} solution(s) within the joint limits",
        ik.solutions.len()
    );
    for s in &ik.solutions {
        let q: Vec<String> = s.joints_deg.iter().map(|v| format!("{v:9.4}")).collect();
        let wrist = match s.wrist_ok {
            true => "ok",
            false => "too close to singular",
        };
        put!(t, "  q_deg {}  wrist {wrist}", q.join(" "));
    }
    t
}
