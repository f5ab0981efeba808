//! Writes the example inputs of `data/paths/` (docs/examples.md): the four segments of the
//! paper's kind (freeform patches with a raster of 66 points), rasters as stroke generators write
//! them (stroke ids; the ellipse axis along each stroke's direction, so flipping at every
//! reversal, or constant; the same points as normals only), a 2,116-pose raster at 40 mm for the
//! long-path benchmark, and a point cloud (PCL `.pcd`, metres, ASCII and binary) of both faces of
//! a blade-like part. Into `data/parts/` (beside OUT_DIR) it writes solids for the collision
//! examples (docs/collision.md): each scenario's surface as a 30 mm plate, a car-body-sized box
//! under scenario 1's surface, and a booth wall; with `--fine N` also scenario 1's plate and the
//! door panel with about N triangles each, to the temporary folder (the collision benchmarks;
//! not committed).
//!
//! Run: `cargo run --release -p basepos-tools --bin gen-paths [-- OUT_DIR] [--fine N]`

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use basepos_collision::Mesh;
use basepos_kinematics::pose::{rotation_from_ypr, ypr_of};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// One example patch: side length, tilt about the cell x axis, name.
struct Patch {
    file: &'static str,
    title: &'static str,
    side_mm: f64,
    lean_deg: f64,
}

const PATCHES: [Patch; 4] = [
    Patch {
        file: "scenario1_flat_1800.csv",
        title: "1.8 m x 1.8 m freeform patch, nearly horizontal",
        side_mm: 1800.0,
        lean_deg: 0.0,
    },
    Patch {
        file: "scenario2_right_1800.csv",
        title: "1.8 m x 1.8 m freeform patch, leaning right by 30 deg",
        side_mm: 1800.0,
        lean_deg: -30.0,
    },
    Patch {
        file: "scenario3_left_1800.csv",
        title: "1.8 m x 1.8 m freeform patch, leaning left by 30 deg",
        side_mm: 1800.0,
        lean_deg: 30.0,
    },
    Patch {
        file: "scenario4_flat_3500.csv",
        title: "3.5 m x 3.5 m freeform patch, nearly horizontal",
        side_mm: 3500.0,
        lean_deg: 0.0,
    },
];

/// Centre of every patch in the cell frame F0, mm (a part on a stand 800 mm high).
const CENTRE_MM: [f64; 3] = [0.0, 0.0, 800.0];
const PASSES: usize = 6;
const POINTS_PER_PASS: usize = 11;

/// Height of the freeform surface over its mid-plane at (u, v) in [-1, 1]^2, mm, and its slopes.
fn surface(u: f64, v: f64, side: f64) -> (f64, f64, f64) {
    let amp = 0.03 * side;
    let h = amp * ((PI * 0.5 * u).sin() * (PI * 0.4 * v).cos() + 0.3 * (PI * u * v).cos());
    let dh_du = amp
        * (0.5 * PI * (PI * 0.5 * u).cos() * (PI * 0.4 * v).cos()
            - 0.3 * PI * v * (PI * u * v).sin());
    let dh_dv = amp
        * (-0.4 * PI * (PI * 0.5 * u).sin() * (PI * 0.4 * v).sin()
            - 0.3 * PI * u * (PI * u * v).sin());
    // Slopes per mm of the patch coordinates.
    (h, dh_du / (side / 2.0), dh_dv / (side / 2.0))
}

/// Thickness of the example plates, mm.
const PLATE_MM: f64 = 30.0;

/// A patch's surface as a closed plate: an `n` x `n` grid of the painted face (outward normal
/// up), the same grid `PLATE_MM` behind it, and the four edges, faces outward.
fn plate(p: &Patch, n: usize) -> Mesh {
    let lean = Rotation3::from_axis_angle(&Vector3::x_axis(), p.lean_deg.to_radians());
    let centre = Vector3::from(CENTRE_MM);
    let id = |i: usize, j: usize, back: usize| (back * (n + 1) * (n + 1) + j * (n + 1) + i) as u32;
    let mut vertices = vec![[0.0; 3]; 2 * (n + 1) * (n + 1)];
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (
                -1.0 + 2.0 * i as f64 / n as f64,
                -1.0 + 2.0 * j as f64 / n as f64,
            );
            let (h, hx, hy) = surface(u, v, p.side_mm);
            let normal = lean * Vector3::new(-hx, -hy, 1.0).normalize();
            let top = centre + lean * Vector3::new(u * p.side_mm / 2.0, v * p.side_mm / 2.0, h);
            let back = top - normal * PLATE_MM;
            vertices[id(i, j, 0) as usize] = [top.x, top.y, top.z];
            vertices[id(i, j, 1) as usize] = [back.x, back.y, back.z];
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let quad = |layer| {
                [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)].map(|(u, v)| id(u, v, layer))
            };
            let ([a0, b0, c0, d0], [a1, b1, c1, d1]) = (quad(0), quad(1));
            // The painted face counter-clockwise seen from outside, the back face the other way.
            triangles.extend([[a0, b0, c0], [a0, c0, d0], [a1, c1, b1], [a1, d1, c1]]);
        }
    }
    // The boundary of the painted face, counter-clockwise seen from outside; each edge p -> q
    // gets the side quad q, p, p', q' (primes behind).
    let mut boundary = Vec::new();
    boundary.extend((0..n).map(|i| ((i, 0), (i + 1, 0))));
    boundary.extend((0..n).map(|j| ((n, j), (n, j + 1))));
    boundary.extend((0..n).map(|i| ((i + 1, n), (i, n))));
    boundary.extend((0..n).map(|j| ((0, j + 1), (0, j))));
    for ((pi, pj), (qi, qj)) in boundary {
        let (p0, q0, p1, q1) = (id(pi, pj, 0), id(qi, qj, 0), id(pi, pj, 1), id(qi, qj, 1));
        triangles.extend([[q0, p0, p1], [q0, p1, q1]]);
    }
    Mesh {
        vertices,
        triangles,
        slivers: Vec::new(),
    }
}

/// Writes a closed example solid as binary STL, after checking that it is closed and faces out.
fn write_solid(path: &Path, mesh: &Mesh) -> std::io::Result<()> {
    assert!(
        mesh.is_closed() && mesh.signed_volume6() > 0.0,
        "{}",
        path.display()
    );
    write(path, &mesh.to_binary_stl())
}

/// The example solids of `data/parts/` (and, with `fine`, the benchmark plate).
fn write_parts(dir: &Path, fine: Option<usize>) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    for (k, p) in PATCHES.iter().enumerate() {
        write_solid(
            &dir.join(format!("scenario{}_plate.stl", k + 1)),
            &plate(p, 36),
        )?;
    }
    // A car body (4.5 m x 1.8 m x 0.7 m) under scenario 1's surface, from the floor up to 70 mm
    // below the plate's lowest point.
    write_solid(
        &dir.join("car_body_box.stl"),
        &Mesh::cuboid([-2250.0, -900.0, 0.0], [2250.0, 900.0, 680.0]),
    )?;
    // A booth wall 10 m long, 4 m high and 100 mm thick, behind the robot's side of the part:
    // its face 2.1 m from the part's centre.
    write_solid(
        &dir.join("booth_wall.stl"),
        &Mesh::cuboid([-2200.0, -5000.0, 0.0], [-2100.0, 5000.0, 4000.0]),
    )?;
    // The door panel (30 mm thick, behind its painted face at y = 0), and a booth wall 10 m
    // long and 4 m high behind the robot's side of it, its face 2.5 m from the panel.
    write_solid(
        &dir.join("door_panel.stl"),
        &Mesh::cuboid([-600.0, 0.0, 800.0], [600.0, 30.0, 1600.0]),
    )?;
    write_solid(
        &dir.join("door_booth_wall.stl"),
        &Mesh::cuboid([-5000.0, -2600.0, 0.0], [5000.0, -2500.0, 4000.0]),
    )?;
    if let Some(triangles) = fine {
        // Top and back faces hold 4 n^2 of the 4 n^2 + 8 n triangles.
        let n = ((triangles as f64 / 4.0).sqrt().round() as usize).max(2);
        let m = plate(&PATCHES[0], n);
        let file = std::env::temp_dir().join(format!("scenario1_plate_{}.stl", m.triangles.len()));
        write_solid(&file, &m)?;
        // The door panel with each face in an n x n grid: 12 n^2 triangles.
        let n = ((triangles as f64 / 12.0).sqrt().round() as usize).max(1);
        let m = basepos_tools::solids::fine_cuboid([-600.0, 0.0, 800.0], [600.0, 30.0, 1600.0], n);
        let file = std::env::temp_dir().join(format!("door_panel_{}.stl", m.triangles.len()));
        write_solid(&file, &m)?;
    }
    Ok(())
}

/// Where the spray ellipse's long axis points.
#[derive(Clone, Copy, PartialEq)]
enum Axis {
    /// Across the passes (the same way on every pass).
    Across,
    /// Along the travel direction: flips by half a turn at every pass reversal.
    Travel,
    /// Along the passes, the same way on every pass.
    Along,
}

/// One raster point: position, frame (z = normal), pass.
struct RasterPoint {
    position: Vector3<f64>,
    frame: Rotation3<f64>,
    pass: usize,
}

/// A boustrophedon raster over a patch: `passes` passes of `per_pass` points.
fn raster(p: &Patch, passes: usize, per_pass: usize, axis: Axis) -> Vec<RasterPoint> {
    let lean = Rotation3::from_axis_angle(&Vector3::x_axis(), p.lean_deg.to_radians());
    let centre = Vector3::from(CENTRE_MM);
    let mut rows = Vec::new();
    for pass in 0..passes {
        let v = -1.0 + 2.0 * (pass as f64 + 0.5) / passes as f64;
        for i in 0..per_pass {
            let s = -1.0 + 2.0 * i as f64 / (per_pass - 1) as f64;
            // Boustrophedon: every other pass runs back.
            let forward = pass % 2 == 0;
            let u = if forward { s } else { -s };
            let (h, hx, hy) = surface(u, v, p.side_mm);
            let local = Vector3::new(u * p.side_mm / 2.0, v * p.side_mm / 2.0, h);
            let normal = Vector3::new(-hx, -hy, 1.0).normalize();
            let wanted = match axis {
                Axis::Across => Vector3::y(),
                Axis::Along => Vector3::x(),
                Axis::Travel if forward => Vector3::x(),
                Axis::Travel => -Vector3::x(),
            };
            let x = (wanted - normal * wanted.dot(&normal)).normalize();
            let y = normal.cross(&x);
            let r = lean * Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, normal]));
            rows.push(RasterPoint {
                position: centre + lean * local,
                frame: r,
                pass,
            });
        }
    }
    rows
}

/// A raster as CSV lines: `x,y,z,yaw,pitch,roll` (and `stroke`), or `x,y,z,nx,ny,nz,stroke`.
fn raster_csv(points: &[RasterPoint], normals_only: bool, strokes: bool) -> String {
    let mut text = String::from(match (normals_only, strokes) {
        (true, _) => "x,y,z,nx,ny,nz,stroke\n",
        (false, true) => "x,y,z,yaw,pitch,roll,stroke\n",
        (false, false) => "x,y,z,yaw,pitch,roll\n",
    });
    for p in points {
        let t = p.position;
        if normals_only {
            let n = p.frame * Vector3::z();
            text.push_str(&format!(
                "{:.3},{:.3},{:.3},{:.6},{:.6},{:.6},{}\n",
                t.x, t.y, t.z, n.x, n.y, n.z, p.pass
            ));
            continue;
        }
        let [yaw, pitch, roll] = ypr_of(&p.frame).map(f64::to_degrees);
        // Round-trip check of the angle convention.
        debug_assert!(
            (rotation_from_ypr(yaw.to_radians(), pitch.to_radians(), roll.to_radians()).matrix()
                - p.frame.matrix())
            .amax()
                < 1e-9
        );
        text.push_str(&format!(
            "{:.3},{:.3},{:.3},{yaw:.6},{pitch:.6},{roll:.6}",
            t.x, t.y, t.z
        ));
        if strokes {
            text.push_str(&format!(",{}", p.pass));
        }
        text.push('\n');
    }
    text
}

/// Both faces of a blade-like part standing on its root: a cambered plate `span` mm high and
/// `chord` mm wide, its faces sampled on a grid; positions in metres with outward normals.
fn blade_points(span: f64, chord: f64, rows: usize, cols: usize) -> Vec<[f64; 6]> {
    let root = Vector3::new(0.0, 1200.0, 300.0);
    let mut out = Vec::new();
    for face in [1.0, -1.0] {
        for r in 0..rows {
            let h = span * (r as f64 + 0.5) / rows as f64;
            // A slight twist along the span.
            let twist = 0.25 * h / span;
            for c in 0..cols {
                let s = -1.0 + 2.0 * (c as f64 + 0.5) / cols as f64;
                // Camber line y = k (1 - s^2) across the chord; the faces lie 15 mm either side.
                let k = 0.08 * chord;
                let (x, y) = (0.5 * chord * s, k * (1.0 - s * s));
                let slope = -2.0 * k * s / (0.5 * chord);
                let n_local = Vector3::new(-slope, 1.0, 0.0).normalize() * face;
                let p_local = Vector3::new(x, y, h) + n_local * 15.0;
                let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), twist);
                let p = root + turn * p_local;
                let n = turn * n_local;
                out.push([p.x / 1000.0, p.y / 1000.0, p.z / 1000.0, n.x, n.y, n.z]);
            }
        }
    }
    out
}

const PCD_FIELDS: &str = "FIELDS x y z normal_x normal_y normal_z\nSIZE 4 4 4 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1";

fn pcd_header(n: usize, data: &str) -> String {
    format!(
        "# .PCD v0.7 - Point Cloud Data file format\n# Generated by tools/src/bin/gen_paths.rs: both faces of a blade-like part, metres.\n\
         VERSION 0.7\n{PCD_FIELDS}\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n"
    )
}

/// A horizontal panel 3.2 m x 2.4 m at 800 mm with gentle waves, `passes` passes of `per_pass`
/// points along x, as `x,y,z,nx,ny,nz,ax,ay,az,stroke` (the ellipse axis across the passes).
fn panel(passes: usize, per_pass: usize) -> String {
    let mut text = format!(
        "# A horizontal panel 3.2 m x 2.4 m at 800 mm (gentle waves), {passes} passes x {per_pass} points along x, stroke ids.\n\
         # Generated by tools/src/bin/gen_paths.rs; ellipse axis across the passes (y).\n\
         x,y,z,nx,ny,nz,ax,ay,az,stroke\n"
    );
    for pass in 0..passes {
        let y = -1200.0 + 2400.0 * (pass as f64 + 0.5) / passes as f64;
        for i in 0..per_pass {
            let s = -1600.0 + 3200.0 * i as f64 / (per_pass - 1) as f64;
            let x = if pass % 2 == 0 { s } else { -s };
            // z = 800 + 20 sin(x / 500) cos(y / 700): its normal from the slopes.
            let (kx, ky) = (1.0 / 500.0, 1.0 / 700.0);
            let z = 800.0 + 20.0 * (x * kx).sin() * (y * ky).cos();
            let dzdx = 20.0 * kx * (x * kx).cos() * (y * ky).cos();
            let dzdy = -20.0 * ky * (x * kx).sin() * (y * ky).sin();
            let n = Vector3::new(-dzdx, -dzdy, 1.0).normalize();
            text.push_str(&format!(
                "{x:.3},{y:.3},{z:.3},{:.6},{:.6},{:.6},0,1,0,{pass}\n",
                n.x, n.y, n.z
            ));
        }
    }
    text
}

fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    basepos_outfile::write_bytes(path, bytes).map_err(std::io::Error::other)?;
    println!("wrote {}", path.display());
    Ok(())
}

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let fine = args.iter().position(|a| a == "--fine").map(|i| {
        args.get(i + 1)
            .and_then(|n| n.parse().ok())
            .expect("--fine N")
    });
    let out = args
        .first()
        .filter(|a| !a.starts_with("--"))
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("data/paths"));
    std::fs::create_dir_all(&out)?;
    write_parts(&out.with_file_name("parts"), fine)?;
    write_scenarios(&out)?;
    write_strokes(&out)?;
    write_long_paths(&out)?;
    write_clouds(&out)
}

/// The four scenarios of the paper's examples.
fn write_scenarios(out: &Path) -> std::io::Result<()> {
    for p in &PATCHES {
        let text = format!(
            "# {}\n# Generated by tools/src/bin/gen_paths.rs; raster of {PASSES} passes x {POINTS_PER_PASS} points.\n\
             # Frame: z = outward surface normal, x = spray ellipse long axis (across the passes).\n{}",
            p.title,
            raster_csv(
                &raster(p, PASSES, POINTS_PER_PASS, Axis::Across),
                false,
                false
            )
        );
        write(&out.join(p.file), text.as_bytes())?;
    }
    Ok(())
}

/// Scenario 1's surface as stroke generators write it, and its long-path benchmark.
fn write_strokes(out: &Path) -> std::io::Result<()> {
    // Scenario 1's surface as a stroke generator writes it: 8 strokes of 23 points (80 mm).
    let s1 = &PATCHES[0];
    let head = |what: &str| {
        format!(
            "# Scenario 1's surface (1.8 m x 1.8 m), 8 strokes x 23 points, stroke ids; {what}.\n\
             # Generated by tools/src/bin/gen_paths.rs.\n"
        )
    };
    for (file, axis, what) in [
        (
            "raster_strokes_travel.csv",
            Axis::Travel,
            "ellipse axis along each stroke's travel (flips at every reversal)",
        ),
        (
            "raster_strokes_along.csv",
            Axis::Along,
            "ellipse axis along the passes, the same way on every stroke",
        ),
    ] {
        let text = head(what) + &raster_csv(&raster(s1, 8, 23, axis), false, true);
        write(&out.join(file), text.as_bytes())?;
    }
    let text = head("points and outward normals only")
        + &raster_csv(&raster(s1, 8, 23, Axis::Along), true, true);
    write(&out.join("raster_strokes_normals.csv"), text.as_bytes())?;
    // The long-path benchmark: 46 strokes x 46 points at 40 mm.
    let text = format!(
        "# Scenario 1's surface, 46 strokes x 46 points (40 mm): 2,116 poses, the long-path benchmark.\n\
         # Generated by tools/src/bin/gen_paths.rs; ellipse axis across the strokes.\n{}",
        raster_csv(&raster(s1, 46, 46, Axis::Across), false, true)
    );
    write(&out.join("raster_2116_40mm.csv"), text.as_bytes())?;
    Ok(())
}

/// A car door's outer panel as a flat vertical stand-in: 1.2 m wide (x), 0.8 m high (z 800 to
/// 1600 mm), facing -y at y = 0; 16 strokes of 25 points (50 mm) along x, boustrophedon.
fn door_panel() -> String {
    let mut text = String::from(
        "# A vertical door panel 1.2 m x 0.8 m facing -y at y = 0, z 800-1600 mm: 16 strokes x 25 points at 50 mm.\n\
         # Generated by tools/src/bin/gen_paths.rs; ellipse axis across the strokes (z). Solid: data/parts/door_panel.stl.\n\
         x,y,z,nx,ny,nz,ax,ay,az,stroke\n",
    );
    for stroke in 0..16 {
        let z = 800.0 + 800.0 * (stroke as f64 + 0.5) / 16.0;
        for i in 0..25 {
            let s = -600.0 + 1200.0 * i as f64 / 24.0;
            let x = if stroke % 2 == 0 { s } else { -s };
            text.push_str(&format!("{x:.3},0.000,{z:.3},0,-1,0,0,0,1,{stroke}\n"));
        }
    }
    text
}

/// A car's side as a flat vertical stand-in: 4.5 m long (x), 1.0 m high (z 300 to 1300 mm),
/// facing -y at y = 0; 10 strokes of 46 points (100 mm) along x.
fn car_side() -> String {
    let mut text = String::from(
        "# A car side 4.5 m x 1.0 m facing -y at y = 0, z 300-1300 mm: 10 strokes x 46 points at 100 mm.\n\
         # Generated by tools/src/bin/gen_paths.rs; ellipse axis across the strokes (z).\n\
         x,y,z,nx,ny,nz,ax,ay,az,stroke\n",
    );
    for stroke in 0..10 {
        let z = 300.0 + 1000.0 * (stroke as f64 + 0.5) / 10.0;
        for i in 0..46 {
            let s = -2250.0 + 100.0 * i as f64;
            let x = if stroke % 2 == 0 { s } else { -s };
            text.push_str(&format!("{x:.3},0.000,{z:.3},0,-1,0,0,0,1,{stroke}\n"));
        }
    }
    text
}

/// A car hood as a tilted flat stand-in: 1.4 m wide (x), 1.15 m deep (y), rising from 780 mm
/// at its front edge (y = -575) to 1100 mm at its back; 16 strokes of 19 points along x.
fn hood() -> String {
    let mut text = String::from(
        "# A car hood 1.4 m x 1.15 m, z 780-1100 mm (rising toward +y): 16 strokes x 19 points along x.\n\
         # Generated by tools/src/bin/gen_paths.rs; ellipse axis across the strokes.\n\
         x,y,z,nx,ny,nz,ax,ay,az,stroke\n",
    );
    let rise = 320.0 / 1150.0;
    let n = Vector3::new(0.0, -rise, 1.0).normalize();
    let a = Vector3::new(0.0, 1.0, rise).normalize();
    for stroke in 0..16 {
        let y = -575.0 + 1150.0 * (stroke as f64 + 0.5) / 16.0;
        let z = 780.0 + (y + 575.0) * rise;
        for i in 0..19 {
            let s = -700.0 + 1400.0 * i as f64 / 18.0;
            let x = if stroke % 2 == 0 { s } else { -s };
            text.push_str(&format!(
                "{x:.3},{y:.3},{z:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{stroke}\n",
                n.x, n.y, n.z, a.x, a.y, a.z
            ));
        }
    }
    text
}

/// A wall 1.2 m wide (y) and 1.0 m high (z 600 to 1600 mm) facing +x at x = 0: 11 strokes of
/// 13 points (100 mm) along y. A robot in front of it must turn to face -x (yaw 180).
fn wall_facing_x() -> String {
    let mut text = String::from(
        "# A wall 1.2 m x 1.0 m facing +x at x = 0, z 600-1600 mm: 11 strokes x 13 points at 100 mm.\n\
         # Generated by tools/src/bin/gen_paths.rs; ellipse axis across the strokes (z).\n\
         x,y,z,nx,ny,nz,ax,ay,az,stroke\n",
    );
    for stroke in 0..11 {
        let z = 600.0 + 100.0 * stroke as f64;
        for i in 0..13 {
            let s = -600.0 + 100.0 * i as f64;
            let y = if stroke % 2 == 0 { s } else { -s };
            text.push_str(&format!("0.000,{y:.3},{z:.3},1,0,0,0,0,1,{stroke}\n"));
        }
    }
    text
}

/// The panels, the wall and the worst case of `check`.
fn write_long_paths(out: &Path) -> std::io::Result<()> {
    let s1 = &PATCHES[0];
    // A horizontal panel 3.2 m x 2.4 m, 10 passes of 33 points (100 mm) along x: too large for
    // one base, each half of it is not (the cover example); and the same panel with 2,000
    // poses (40 passes of 50 points), the cover benchmark.
    write(&out.join("panel_3200x2400.csv"), panel(10, 33).as_bytes())?;
    write(
        &out.join("panel_3200x2400_2000.csv"),
        panel(40, 50).as_bytes(),
    )?;
    // A vertical wall 1.8 m x 1.8 m (facing -y, centre 1.3 m high), 46 strokes x 46 points at
    // 40 mm, as points with normal and axis: a long path with hundreds of feasible bases.
    let mut wall = String::from(
        "# A vertical wall 1.8 m x 1.8 m facing -y, centre (0, 0, 1300) mm: 46 strokes x 46 points at 40 mm.\n\
         # Generated by tools/src/bin/gen_paths.rs; ellipse axis along the strokes (x).\n\
         x,y,z,nx,ny,nz,ax,ay,az,stroke\n",
    );
    for stroke in 0..46 {
        let z = 1300.0 - 900.0 + 1800.0 * (stroke as f64 + 0.5) / 46.0;
        for i in 0..46 {
            let s = -900.0 + 1800.0 * i as f64 / 45.0;
            let x = if stroke % 2 == 0 { s } else { -s };
            wall.push_str(&format!("{x:.3},0.000,{z:.3},0,-1,0,1,0,0,{stroke}\n"));
        }
    }
    write(&out.join("wall_2116_40mm.csv"), wall.as_bytes())?;
    write(&out.join("hood_1400x1150.csv"), hood().as_bytes())?;
    write(&out.join("car_side_4500x1000.csv"), car_side().as_bytes())?;
    write(
        &out.join("wall_facing_x_1200x1000.csv"),
        wall_facing_x().as_bytes(),
    )?;
    write(
        &out.join("door_panel_1200x800.csv"),
        door_panel().as_bytes(),
    )?;
    // The worst case of `check`: 2,000 poses of that raster whose ellipse axis turns half a
    // turn at every pose, so that every run is one pose.
    let mut worst = String::from(
        "# The first 2,000 poses of raster_2116_40mm.csv with the ellipse axis turned half a turn at every other pose.\n\
         # Generated by tools/src/bin/gen_paths.rs: the worst case of `basepos check` (every run is one pose).\n\
         x,y,z,yaw,pitch,roll\n",
    );
    let half = Rotation3::from_axis_angle(&Vector3::z_axis(), PI);
    for (i, p) in raster(s1, 46, 46, Axis::Across)
        .iter()
        .take(2000)
        .enumerate()
    {
        let r = if i % 2 == 1 { p.frame * half } else { p.frame };
        let [yaw, pitch, roll] = ypr_of(&r).map(f64::to_degrees);
        let t = p.position;
        worst.push_str(&format!(
            "{:.3},{:.3},{:.3},{yaw:.6},{pitch:.6},{roll:.6}\n",
            t.x, t.y, t.z
        ));
    }
    write(&out.join("check_worst_2000.csv"), worst.as_bytes())?;
    Ok(())
}

/// The blades' point clouds.
fn write_clouds(out: &Path) -> std::io::Result<()> {
    // Both faces of a larger blade, 2.6 m span, 600 mm chord (REACH's blade size), as a cloud.
    let big = blade_points(2600.0, 600.0, 18, 6);
    let mut text = pcd_header(big.len(), "ascii");
    for p in &big {
        let w: Vec<String> = p.iter().map(|v| format!("{:.6}", *v as f32)).collect();
        text.push_str(&w.join(" "));
        text.push('\n');
    }
    write(&out.join("blade_2600_two_faces.pcd"), text.as_bytes())?;
    // Both faces of a blade-like part, 1.2 m span, 400 mm chord, as a point cloud.
    let blade = blade_points(1200.0, 400.0, 12, 6);
    let mut ascii = pcd_header(blade.len(), "ascii");
    let mut binary = pcd_header(blade.len(), "binary").into_bytes();
    for p in &blade {
        let w: Vec<String> = p.iter().map(|v| format!("{:.6}", *v as f32)).collect();
        ascii.push_str(&w.join(" "));
        ascii.push('\n');
        for v in p {
            binary.extend_from_slice(&(*v as f32).to_le_bytes());
        }
    }
    write(&out.join("blade_two_faces.pcd"), ascii.as_bytes())?;
    write(&out.join("blade_two_faces_binary.pcd"), &binary)?;
    Ok(())
}
