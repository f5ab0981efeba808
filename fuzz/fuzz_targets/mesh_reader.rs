//! The mesh readers (STL binary and ASCII, OBJ) must reject bad bytes with an error, never
//! panic; a mesh they accept must build a cell object that answers clearance queries. The first
//! byte picks the format (bit 0: STL or OBJ) and the unit (bit 1: mm or m).
#![no_main]
use basepos_collision::{MeshFormat, MeshUnits, Object, Role, WorldCapsule, read_mesh};
use libfuzzer_sys::fuzz_target;
use nalgebra::Point3;

fuzz_target!(|data: &[u8]| {
    let Some((&head, rest)) = data.split_first() else {
        return;
    };
    let format = if head & 1 == 0 { MeshFormat::Stl } else { MeshFormat::Obj };
    let units = if head & 2 == 0 { MeshUnits::Millimetres } else { MeshUnits::Metres };
    let Ok(mesh) = read_mesh(rest, format, units) else {
        return;
    };
    assert!(!mesh.triangles.is_empty());
    assert!(mesh.vertices.iter().flatten().all(|v| v.is_finite()));
    let object = Object::new("fuzz".into(), Role::Part, mesh).expect("a checked mesh builds");
    let [lo, hi] = object.bounds_mm();
    let c = Point3::new((lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, (lo[2] + hi[2]) / 2.0);
    let capsule = WorldCapsule { ends: [c, Point3::new(hi[0], hi[1], hi[2] + 100.0)], radius_mm: 10.0 };
    let d = object.distance_to(&capsule);
    assert!(d >= 0.0 && d.is_finite());
    if object.touches(&capsule, 0.0) {
        assert!(d <= 1e-6 * (1.0 + hi[0].abs() + hi[1].abs() + hi[2].abs()) || object.closed);
    }
});
