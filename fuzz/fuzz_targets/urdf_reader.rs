//! The URDF importer must reject bad input (XML, tree, chain, overlay, link geometry and side
//! branches) with an error, never panic; an imported robot must evaluate FK, IK and its solids'
//! frames without panicking. The input is a URDF, optionally followed by a NUL byte and an
//! overlay (TOML). Meshes are looked for in a folder that does not exist: primitives (boxes,
//! cylinders, spheres) become solids, mesh references errors.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (urdf, overlay) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let (Ok(urdf), Ok(overlay)) = (std::str::from_utf8(urdf), std::str::from_utf8(overlay)) else {
        return;
    };
    let Ok(overlay) = basepos_urdf::Overlay::from_toml(overlay) else {
        return;
    };
    let meshes = basepos_urdf::MeshSearch {
        urdf_dir: "/nonexistent-basepos-fuzz".into(),
        ..Default::default()
    };
    let options = basepos_urdf::ImportOptions { overlay, meshes: Some(meshes), ..Default::default() };
    if let Ok(imported) = basepos_urdf::import(urdf, &options) {
        let q = basepos_kinematics::Joints::new(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
        let pose = imported.robot.flange(&q);
        let mut data = basepos_kinematics::Data::default();
        let _ = imported.robot.ik_all(&pose, &mut data);
        if let Some(solids) = imported.robot.solids() {
            let frames = imported.robot.solid_frames(&pose, &q);
            for s in &solids.solids {
                let _ = frames.of(s);
            }
        }
    }
});
