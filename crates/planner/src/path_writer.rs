//! Writes path files that the path reader ([`crate::path`], [`crate::pcd`]) reads back: a part
//! of a path (a cover's station, a booth robot's share) as a CSV with the source's own columns
//! and each point's own row, its stroke renumbered, or, for a point cloud, rows
//! `x,y,z,nx,ny,nz` in mm.

use crate::path::{SurfacePoint, content_lines};

/// What a written path's points came from.
#[derive(Debug, Clone, Copy)]
pub enum PathSource<'a> {
    /// A CSV path file's text (the one its points were read from: each point's `line` is a
    /// line of it).
    Csv(&'a str),
    /// A point cloud: its points are written with their normals.
    Cloud,
}

/// The points `points` of `source` as a path file: `comments` (whole `#` lines, or empty),
/// the header, then a row per point. A CSV keeps its header (with a `stroke` column added when
/// it has none) and each point's line, its stroke set to the point's.
pub fn write_points(source: PathSource, points: &[SurfacePoint], comments: &str) -> String {
    let mut out = String::from(comments);
    match source {
        PathSource::Csv(text) => {
            let lines = crate::path::text_lines(text.strip_prefix('\u{feff}').unwrap_or(text));
            let header = content_lines(text).next().map_or("", |(_, h)| h);
            let stroke_column = header
                .split(',')
                .position(|h| h.trim().eq_ignore_ascii_case("stroke"));
            out.push_str(header);
            if stroke_column.is_none() {
                out.push_str(",stroke");
            }
            out.push('\n');
            for p in points {
                out.push_str(&csv_row(lines[p.line - 1], stroke_column, p.stroke));
                out.push('\n');
            }
        }
        PathSource::Cloud => {
            out.push_str("x,y,z,nx,ny,nz\n");
            for p in points {
                out.push_str(&cloud_row(p));
                out.push('\n');
            }
        }
    }
    out
}

/// A CSV row with its stroke set to `stroke`: in its stroke column, or appended.
fn csv_row(line: &str, stroke_column: Option<usize>, stroke: usize) -> String {
    let fields: Vec<&str> = line.trim().split(',').map(str::trim).collect();
    let stroke = stroke.to_string();
    match stroke_column {
        Some(k) => fields
            .iter()
            .enumerate()
            .map(|(i, f)| if i == k { stroke.as_str() } else { f })
            .collect::<Vec<_>>()
            .join(","),
        None => format!("{},{stroke}", fields.join(",")),
    }
}

/// A cloud point as `x,y,z,nx,ny,nz`: mm to 6 decimals, the unit normal to 9.
fn cloud_row(p: &SurfacePoint) -> String {
    let t = p.frame.translation.vector;
    let n = p.frame.rotation * nalgebra::Vector3::z();
    let mm = |v: f64| decimals(v, 6);
    let unit = |v: f64| decimals(v, 9);
    format!(
        "{},{},{},{},{},{}",
        mm(t.x),
        mm(t.y),
        mm(t.z),
        unit(n.x),
        unit(n.y),
        unit(n.z)
    )
}

/// `v` with at most `places` decimals, trailing zeros dropped (a cloud's metres read as mm
/// keep the cloud's precision: `56.451142`, not `56.451142000000004`).
fn decimals(v: f64, places: usize) -> String {
    let text = format!("{v:.places$}");
    let text = match text.contains('.') {
        true => text.trim_end_matches('0').trim_end_matches('.'),
        false => &text,
    };
    match text {
        "-0" => "0".into(),
        t => t.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::parse_path;

    #[test]
    fn a_written_part_of_a_path_reads_back_as_those_points() {
        let text = "\u{feff}# made by hand\r\nx,y,z,yaw,pitch,roll\r\n\r\n0,0,0,0,0,0\r\n# gap\r\n100,0,0,90,0,0\r\n200,0,5,90,10,0\r\n";
        let points = parse_path(text).unwrap();
        let part = &points[1..];
        let written = write_points(PathSource::Csv(text), part, "# part\n");
        assert!(written.starts_with("# part\nx,y,z,yaw,pitch,roll,stroke\n"));
        let back = parse_path(&written).unwrap();
        assert_eq!(back.len(), 2);
        for (a, b) in back.iter().zip(part) {
            assert!((a.frame.translation.vector - b.frame.translation.vector).norm() < 1e-9);
            assert!(a.frame.rotation.angle_to(&b.frame.rotation) < 1e-12);
        }
    }

    #[test]
    fn decimals_drop_trailing_zeros_and_negative_zero() {
        assert_eq!(decimals(56.451142000000004, 6), "56.451142");
        assert_eq!(decimals(-0.0000001, 6), "0");
        assert_eq!(decimals(3.0, 6), "3");
    }
}
