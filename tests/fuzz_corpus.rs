//! The fuzz targets' inputs kept in `fuzz/seeds/` and `fuzz/regressions/` (inputs that once
//! found a bug) run as ordinary tests: every reader must answer them without panicking.

use std::path::PathBuf;

fn inputs(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let mut out = Vec::new();
    for dir in ["seeds", "regressions"] {
        if let Ok(entries) = std::fs::read_dir(root.join(dir).join(target)) {
            for e in entries.flatten() {
                out.push((e.path(), std::fs::read(e.path()).unwrap()));
            }
        }
    }
    out.sort();
    assert!(!out.is_empty(), "no inputs for {target}");
    out
}

/// A path input's first byte picks the unit (even: mm, odd: m), the rest is the file.
#[test]
fn path_reader_inputs() {
    for (path, bytes) in inputs("path_reader") {
        let Some((&unit, rest)) = bytes.split_first() else {
            continue;
        };
        let units = if unit & 1 == 0 {
            basepos_planner::Units::Millimetres
        } else {
            basepos_planner::Units::Metres
        };
        if let Ok(text) = std::str::from_utf8(rest) {
            let r = basepos_planner::read_path(text, units);
            if path.components().any(|c| c.as_os_str() == "seeds") {
                assert!(r.is_ok(), "{}: {r:?}", path.display());
            }
        }
    }
}

#[test]
fn pcd_reader_inputs() {
    for (path, bytes) in inputs("pcd_reader") {
        let r = basepos_planner::pcd::read_pcd(&bytes, basepos_planner::Units::Metres);
        if path.components().any(|c| c.as_os_str() == "seeds") {
            assert!(r.is_ok(), "{}: {r:?}", path.display());
        }
    }
}

#[test]
fn robot_file_inputs() {
    for (_, bytes) in inputs("robot_file") {
        if let Ok(text) = std::str::from_utf8(&bytes)
            && let Ok(model) = basepos_kinematics::Robot::from_toml(text)
        {
            let q = basepos_kinematics::Joints::new(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
            let mut data = basepos_kinematics::Data::default();
            let _ = model.ik_all(&model.flange(&q), &mut data);
            let scene = basepos_collision::Scene::default();
            if let Ok(cell) = basepos_collision::Cell::new(&model, scene, 20.0) {
                let track = [basepos_kinematics::Joints::zeros(), q];
                let base = nalgebra::Vector3::zeros();
                let _ = cell.track_contact(&model, &base, &track, true);
            }
        }
    }
}

/// A URDF input, optionally followed by a NUL byte and an overlay.
#[test]
fn urdf_reader_inputs() {
    for (path, bytes) in inputs("urdf_reader") {
        let (urdf, overlay) = match bytes.iter().position(|&b| b == 0) {
            Some(i) => (&bytes[..i], &bytes[i + 1..]),
            None => (&bytes[..], &[][..]),
        };
        let (Ok(urdf), Ok(overlay)) = (std::str::from_utf8(urdf), std::str::from_utf8(overlay))
        else {
            continue;
        };
        let Ok(overlay) = basepos_urdf::Overlay::from_toml(overlay) else {
            continue;
        };
        let options = basepos_urdf::ImportOptions {
            overlay,
            ..Default::default()
        };
        let r = basepos_urdf::import(urdf, &options);
        if path.components().any(|c| c.as_os_str() == "seeds") {
            assert!(r.is_ok(), "{}: {:?}", path.display(), r.err());
        }
    }
}

#[test]
fn map_open_inputs() {
    for (path, bytes) in inputs("map_open") {
        let r = basepos_reachmap::file::check_bytes(&bytes, None);
        if path.components().any(|c| c.as_os_str() == "seeds") {
            assert!(r.is_ok(), "{}: {r:?}", path.display());
        }
    }
}

/// A mesh input's first byte picks the format (bit 0: STL, OBJ) and the unit (bit 1: mm, m).
#[test]
fn mesh_reader_inputs() {
    use basepos_collision::{MeshFormat, MeshUnits, read_mesh};
    for (path, bytes) in inputs("mesh_reader") {
        let Some((&head, rest)) = bytes.split_first() else {
            continue;
        };
        let format = if head & 1 == 0 {
            MeshFormat::Stl
        } else {
            MeshFormat::Obj
        };
        let units = if head & 2 == 0 {
            MeshUnits::Millimetres
        } else {
            MeshUnits::Metres
        };
        let r = read_mesh(rest, format, units);
        if path.components().any(|c| c.as_os_str() == "seeds") {
            assert!(r.is_ok(), "{}: {r:?}", path.display());
        }
    }
}

#[test]
fn bases_file_inputs() {
    for (path, bytes) in inputs("bases_file") {
        if let Ok(text) = std::str::from_utf8(&bytes) {
            let r = basepos_planner::candidates::read_bases(text);
            assert!(
                r.as_ref().is_ok_and(|rows| !rows.is_empty())
                    || r.is_err_and(|e| e.starts_with("line ") || e.starts_with("no base")),
                "{}",
                path.display()
            );
        }
    }
}
