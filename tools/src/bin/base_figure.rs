//! Writes `docs/base-frame.svg`: the bundled IRB 5500 seen from the side (the x-z plane of the
//! cell), drawn to scale from its robot file by forward kinematics, with the cell frame F0, the
//! robot frame F1 and the base point b (F1's origin) marked, standing on a rail carriage and
//! painting a vertical panel. The figure the docs use to say which point a base position is.
//!
//! Run: `cargo run --release -p basepos-tools --bin base-figure [-- OUT.svg]`

use std::fmt::Write as _;

use basepos_kinematics::{Joints, Pose, Robot};
use nalgebra::{Translation3, Vector3};

/// Pixels per millimetre.
const SCALE: f64 = 0.16;
/// The drawn window of the x-z plane, mm: x from X0, z from 0 up to Z1.
const X0: f64 = -1400.0;
const X1: f64 = 4000.0;
const Z1: f64 = 3400.0;

fn px(p: &Vector3<f64>) -> (f64, f64) {
    ((p.x - X0) * SCALE + 20.0, (Z1 - p.z) * SCALE + 10.0)
}

fn line(w: &mut String, a: &Vector3<f64>, b: &Vector3<f64>, style: &str) {
    let ((x1, y1), (x2, y2)) = (px(a), px(b));
    let _ = writeln!(
        w,
        "<line x1=\"{x1:.1}\" y1=\"{y1:.1}\" x2=\"{x2:.1}\" y2=\"{y2:.1}\" {style}/>"
    );
}

fn label(w: &mut String, p: &Vector3<f64>, dx: f64, dy: f64, text: &str) {
    let (x, y) = px(p);
    let _ = writeln!(
        w,
        "<text x=\"{:.1}\" y=\"{:.1}\">{text}</text>",
        x + dx,
        y + dy
    );
}

/// A frame's x and z axes (the y axis points into the page), 300 mm long, named `name`.
fn frame(w: &mut String, origin: &Vector3<f64>, name: &str) {
    let axis = "stroke-width=\"2.5\" marker-end=\"url(#arrow)\"";
    line(
        w,
        origin,
        &(origin + Vector3::x() * 300.0),
        &format!("stroke=\"#c00\" {axis}"),
    );
    line(
        w,
        origin,
        &(origin + Vector3::z() * 300.0),
        &format!("stroke=\"#00c\" {axis}"),
    );
    label(w, &(origin + Vector3::x() * 300.0), 4.0, 14.0, "x");
    label(w, &(origin + Vector3::z() * 300.0), -14.0, 0.0, "z");
    label(w, origin, -30.0, -6.0, name);
}

/// The floor, and the rail's carriage under the robot's foot `b` with its column.
fn cell(w: &mut String, b: &Vector3<f64>) {
    let floor = "stroke=\"#555\" stroke-width=\"2\"";
    line(
        w,
        &Vector3::new(X0, 0.0, 0.0),
        &Vector3::new(X1, 0.0, 0.0),
        floor,
    );
    let carriage = "stroke=\"#999\" stroke-width=\"14\"";
    let under = b - Vector3::z() * 60.0;
    line(
        w,
        &(under - Vector3::x() * 350.0),
        &(under + Vector3::x() * 350.0),
        carriage,
    );
    let column = "stroke=\"#bbb\" stroke-width=\"10\"";
    line(
        w,
        &Vector3::new(b.x, 0.0, 0.0),
        &(b - Vector3::z() * 110.0),
        column,
    );
}

/// The arm through its frame origins to the TCP, and the panel across the spray a standoff
/// (250 mm) in front of the TCP. Returns the frame origins.
fn arm(w: &mut String, model: &Robot, base: &Pose, q: &Joints) -> Vec<Vector3<f64>> {
    let joints: Vec<Vector3<f64>> = model
        .frames(q)
        .iter()
        .map(|f| (base * f).translation.vector)
        .collect();
    let gun = base * model.tcp(q);
    let tcp = gun.translation.vector;
    let chain: Vec<String> = joints
        .iter()
        .chain([&tcp])
        .map(|p| {
            let (x, y) = px(p);
            format!("{x:.1},{y:.1}")
        })
        .collect();
    let _ = writeln!(
        w,
        "<polyline points=\"{}\" fill=\"none\" stroke=\"#e07818\" stroke-width=\"9\" \
         stroke-linejoin=\"round\" stroke-linecap=\"round\" opacity=\"0.85\"/>",
        chain.join(" ")
    );
    let spray = gun.rotation * Vector3::z();
    let panel = tcp + spray * 250.0;
    let across = Vector3::new(-spray.z, 0.0, spray.x).normalize();
    let blue = "stroke=\"#4a6fb0\" stroke-width=\"8\"";
    line(
        w,
        &(panel - across * 500.0),
        &(panel + across * 500.0),
        blue,
    );
    line(
        w,
        &tcp,
        &panel,
        "stroke=\"#4a6fb0\" stroke-dasharray=\"3,3\"",
    );
    label(w, &(panel + across * 520.0), -20.0, 0.0, "panel");
    label(w, &tcp, -40.0, -12.0, "TCP");
    joints
}

/// The frames F0 and F1, the base point b with its definition, and axis 2 above it.
fn base_marks(w: &mut String, b: &Vector3<f64>, axis2: &Vector3<f64>) {
    frame(w, &Vector3::zeros(), "F0");
    frame(w, b, "F1");
    let (bx, by) = px(b);
    let _ = writeln!(
        w,
        "<circle cx=\"{bx:.1}\" cy=\"{by:.1}\" r=\"6\" fill=\"none\" stroke=\"#1f4fb4\" stroke-width=\"2.5\"/>"
    );
    line(w, b, axis2, "stroke=\"#333\" stroke-dasharray=\"4,3\"");
    let above = format!("axis 2, {:.0} mm above b", axis2.z - b.z);
    label(w, axis2, 10.0, 30.0, &above);
    let _ = writeln!(
        w,
        "<text x=\"{:.1}\" y=\"{:.1}\">b = ({:.0}, {:.0}, {:.0}) mm: the base position, F1's origin in F0,</text>\n\
         <text x=\"{:.1}\" y=\"{:.1}\">on axis 1 at the robot's foot (the carriage's mounting face)</text>",
        bx - 10.0,
        by + 50.0,
        b.x,
        b.y,
        b.z,
        bx - 10.0,
        by + 66.0
    );
}

fn main() -> std::io::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/base-frame.svg".into());
    let model = Robot::irb5500();
    // A base on a carriage 1.2 m above the floor, the arm reaching forward to a panel.
    let b = Vector3::new(900.0, 0.0, 1200.0);
    let base = Pose::from_parts(Translation3::from(b), *model.mount());
    let q = Joints::new(0.0, 0.61, -0.09, 0.0, 0.44, 0.0);
    let (w_px, h_px) = ((X1 - X0) * SCALE + 40.0, Z1 * SCALE + 50.0);
    let mut w = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w_px:.0}\" height=\"{h_px:.0}\" \
         viewBox=\"0 0 {w_px:.0} {h_px:.0}\" font-family=\"sans-serif\" font-size=\"13\">\n\
         <defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"6\" \
         markerHeight=\"6\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"context-stroke\"/>\
         </marker></defs>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    cell(&mut w, &b);
    let joints = arm(&mut w, &model, &base, &q);
    base_marks(&mut w, &b, &joints[2]);
    let _ = writeln!(
        w,
        "<text x=\"20\" y=\"{:.1}\">{} from data/robots/irb5500.toml by forward kinematics, to scale; seen along y.</text>\n</svg>",
        h_px - 6.0,
        model.name()
    );
    basepos_outfile::write_bytes(std::path::Path::new(&out), w.as_bytes())
        .map_err(std::io::Error::other)?;
    println!("wrote {out}");
    Ok(())
}
