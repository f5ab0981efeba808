//! The robot file reader must reject bad text with an error, never panic; an accepted model
//! must evaluate FK and IK without panicking, and its solids (capsules and hulls) must make a
//! collision cell that sweeps a short track without panicking.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(model) = basepos_kinematics::Robot::from_toml(text) {
            let q = basepos_kinematics::Joints::new(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
            let pose = model.flange(&q);
            let mut data = basepos_kinematics::Data::default();
            let _ = model.ik_all(&pose, &mut data);
            let scene = basepos_collision::Scene::default();
            if let Ok(cell) = basepos_collision::Cell::new(&model, scene, 20.0) {
                let base = nalgebra::Vector3::zeros();
                let track = [basepos_kinematics::Joints::zeros(), q];
                let _ = cell.track_contact(&model, &base, &track, true);
                let _ = cell.track_contact(&model, &base, &track, false);
            }
        }
    }
});
