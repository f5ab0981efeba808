//! PCL's point-cloud file (`.pcd`, versions 0.6 and 0.7), ASCII or binary, with normals: the
//! target sets that REACH-style tools and scanners write. Each point with fields `x y z
//! normal_x normal_y normal_z` becomes a [`SurfacePoint`] whose z axis is the normal; there is
//! no ellipse axis (see [`frame_from_normal`]). Coordinates are metres by PCL's convention
//! unless the caller says otherwise. `VIEWPOINT` is ignored: points are taken in F0. Points with
//! a NaN coordinate or normal (PCL's "invalid point") are skipped and counted;
//! `binary_compressed` data is refused with a way out.

use nalgebra::{Translation3, Vector3};

use crate::path::{
    ABSURD_COORDINATE_MM, PathError, PathFile, SurfacePoint, Units, err, frame_from_normal,
};
use basepos_kinematics::Pose;

/// Most points a cloud may hold: a path's limit (docs/limits.md).
pub const MAX_POINTS: usize = crate::path::MAX_POSES;

/// Whether `bytes` start like a PCD file (a `# .PCD` comment or a `VERSION`/`FIELDS` line).
pub fn looks_like_pcd(bytes: &[u8]) -> bool {
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(64)]).to_ascii_uppercase();
    head.starts_with("# .PCD") || head.starts_with("VERSION") || head.starts_with("FIELDS")
}

#[derive(Clone, Copy, PartialEq)]
enum Data {
    Ascii,
    Binary,
}

/// One field of the header: its byte size, type letter and count.
#[derive(Clone)]
struct Field {
    name: String,
    size: usize,
    kind: u8,
    count: usize,
}

/// The header lines as given, before they are checked against each other.
#[derive(Default)]
struct RawHeader {
    names: Option<Vec<String>>,
    sizes: Option<Vec<usize>>,
    kinds: Option<Vec<u8>>,
    counts: Option<Vec<usize>>,
    width: Option<usize>,
    height: Option<usize>,
    points: Option<usize>,
}

/// Stores `value` in `slot`, refusing a header line given twice.
fn once<T>(slot: &mut Option<T>, value: T, key: &str, line: usize) -> Result<(), PathError> {
    if slot.is_some() {
        return Err(err(line, format!("{key} is given twice")));
    }
    *slot = Some(value);
    Ok(())
}

impl RawHeader {
    /// Takes one header line (`key` upper-cased, then its words); `Some` for the DATA line.
    fn take(&mut self, key: &str, rest: &[&str], line: usize) -> Result<Option<Data>, PathError> {
        let whole = |w: &str| -> Result<usize, PathError> {
            w.parse::<usize>()
                .map_err(|_| err(line, format!("{key}: `{w}` is not a whole number")))
        };
        let wholes = || rest.iter().map(|w| whole(w)).collect::<Result<Vec<_>, _>>();
        let one = || match rest {
            [w] => whole(w),
            _ => Err(err(line, format!("{key} takes one number"))),
        };
        match key {
            "VERSION" | "VIEWPOINT" => {}
            "FIELDS" | "COLUMNS" => {
                let names = rest.iter().map(|s| s.to_string()).collect();
                once(&mut self.names, names, "FIELDS", line)?
            }
            "SIZE" => once(&mut self.sizes, wholes()?, key, line)?,
            "TYPE" => {
                let kinds: Result<Vec<u8>, PathError> = rest
                    .iter()
                    .map(|w| match w.as_bytes() {
                        [c @ (b'F' | b'I' | b'U')] => Ok(*c),
                        _ => Err(err(line, format!("TYPE: `{w}` is not F, I or U"))),
                    })
                    .collect();
                once(&mut self.kinds, kinds?, key, line)?
            }
            "COUNT" => once(&mut self.counts, wholes()?, key, line)?,
            "WIDTH" => once(&mut self.width, one()?, key, line)?,
            "HEIGHT" => once(&mut self.height, one()?, key, line)?,
            "POINTS" => once(&mut self.points, one()?, key, line)?,
            "DATA" => return data_kind(rest, line).map(Some),
            other => return Err(err(line, format!("unknown header line `{other}`"))),
        }
        Ok(None)
    }

    /// The fields, checked: one name, size, type and count each, no name twice.
    fn fields(&self) -> Result<Vec<Field>, PathError> {
        let names = self
            .names
            .as_ref()
            .ok_or_else(|| err(0, "no FIELDS line"))?;
        let n = names.len();
        let sizes = self.sizes.as_ref().ok_or_else(|| err(0, "no SIZE line"))?;
        let kinds = self.kinds.as_ref().ok_or_else(|| err(0, "no TYPE line"))?;
        let counts = self.counts.clone().unwrap_or_else(|| vec![1; n]);
        if sizes.len() != n || kinds.len() != n || counts.len() != n {
            return Err(err(
                0,
                format!("FIELDS names {n} fields, but SIZE, TYPE or COUNT do not"),
            ));
        }
        let fields: Vec<Field> = (0..n)
            .map(|i| Field {
                name: names[i].to_ascii_lowercase(),
                size: sizes[i],
                kind: kinds[i],
                count: counts[i],
            })
            .collect();
        for (i, f) in fields.iter().enumerate() {
            if fields[..i].iter().any(|g| g.name == f.name) {
                return Err(err(0, format!("FIELDS names `{}` twice", f.name)));
            }
            let ok = match f.kind {
                b'F' => matches!(f.size, 4 | 8),
                _ => matches!(f.size, 1 | 2 | 4 | 8),
            };
            if !ok || f.count == 0 || f.count > 100_000 {
                return Err(err(
                    0,
                    format!(
                        "field `{}`: size {} count {} of type {} is not valid",
                        f.name, f.size, f.count, f.kind as char
                    ),
                ));
            }
        }
        Ok(fields)
    }

    /// The number of points: POINTS, or WIDTH x HEIGHT, which must agree.
    fn point_count(&self) -> Result<usize, PathError> {
        let n = match (self.points, self.width, self.height) {
            (Some(p), Some(w), Some(h)) if w.checked_mul(h) != Some(p) => {
                return Err(err(0, format!("POINTS {p} is not WIDTH {w} x HEIGHT {h}")));
            }
            (Some(p), _, _) => p,
            (None, Some(w), Some(h)) => w
                .checked_mul(h)
                .ok_or_else(|| err(0, "WIDTH x HEIGHT overflows"))?,
            _ => return Err(err(0, "no POINTS line (nor WIDTH and HEIGHT)")),
        };
        if n == 0 {
            return Err(err(0, "the cloud has no points"));
        }
        if n > MAX_POINTS {
            return Err(err(
                0,
                format!(
                    "{n} points is more than {MAX_POINTS} (docs/limits.md), or a damaged header"
                ),
            ));
        }
        Ok(n)
    }
}

/// The DATA line's kind.
fn data_kind(rest: &[&str], line: usize) -> Result<Data, PathError> {
    match rest.first().map(|w| w.to_ascii_lowercase()).as_deref() {
        Some("ascii") => Ok(Data::Ascii),
        Some("binary") => Ok(Data::Binary),
        Some("binary_compressed") => Err(err(
            line,
            "DATA binary_compressed is not read: save the cloud as ascii or binary \
             (pcl_convert_pcd_ascii_binary)",
        )),
        _ => Err(err(line, "DATA must be ascii or binary")),
    }
}

/// The header up to its DATA line: its lines, the data's kind, where the data starts and the
/// header's last line number.
fn read_header(bytes: &[u8]) -> Result<(RawHeader, Data, usize, usize), PathError> {
    let (mut pos, mut line) = (0, 0);
    let mut raw = RawHeader::default();
    loop {
        if pos >= bytes.len() {
            return Err(err(0, "the header ends before its DATA line"));
        }
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |e| pos + e);
        line += 1;
        let text = std::str::from_utf8(&bytes[pos..end])
            .map_err(|_| err(line, "the header is not text"))?;
        // A byte-order mark before the first line, as some editors write it.
        let text = if line == 1 {
            text.trim_start_matches('\u{feff}')
        } else {
            text
        };
        let text = text.trim();
        pos = (end + 1).min(bytes.len());
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let mut words = text.split_whitespace();
        let key = words.next().unwrap_or("").to_ascii_uppercase();
        let rest: Vec<&str> = words.collect();
        if let Some(data) = raw.take(&key, &rest, line)? {
            return Ok((raw, data, pos, line));
        }
    }
}

/// The columns of `x y z normal_x normal_y normal_z` among `fields`: each one float.
fn wanted_fields(fields: &[Field]) -> Result<[usize; 6], PathError> {
    let wanted = ["x", "y", "z", "normal_x", "normal_y", "normal_z"];
    let mut at = [0usize; 6];
    for (k, w) in wanted.iter().enumerate() {
        let i = fields.iter().position(|f| f.name == *w).ok_or_else(|| {
            err(
                0,
                format!("no field `{w}`: the targets need positions and normals"),
            )
        })?;
        if fields[i].kind != b'F' || fields[i].count != 1 {
            return Err(err(
                0,
                format!("field `{w}` must be one float (TYPE F, COUNT 1)"),
            ));
        }
        at[k] = i;
    }
    Ok(at)
}

/// The wanted values of each point of ASCII data (lines after the header's `line`).
fn ascii_values(
    body: &[u8],
    fields: &[Field],
    at: &[usize; 6],
    n: usize,
    mut line: usize,
) -> Result<Vec<[f64; 6]>, PathError> {
    let text = std::str::from_utf8(body).map_err(|_| err(0, "the ascii data is not text"))?;
    let columns: usize = fields.iter().map(|f| f.count).sum();
    // Column of each field's first value.
    let first: Vec<usize> = fields
        .iter()
        .scan(0, |c, f| {
            let here = *c;
            *c += f.count;
            Some(here)
        })
        .collect();
    let mut values: Vec<[f64; 6]> = Vec::with_capacity(n.min(1 << 20));
    for raw in text.lines() {
        line += 1;
        let t = raw.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let words: Vec<&str> = t.split_whitespace().collect();
        if words.len() != columns {
            return Err(err(
                line,
                format!("{} values, but the fields give {columns}", words.len()),
            ));
        }
        let mut v = [0.0; 6];
        for (k, &i) in at.iter().enumerate() {
            let w = words[first[i]];
            v[k] = w
                .parse()
                .map_err(|_| err(line, format!("`{w}` is not a number")))?;
        }
        values.push(v);
        if values.len() > n {
            return Err(err(line, format!("more points than POINTS {n}")));
        }
    }
    Ok(values)
}

/// The wanted values of each of the `n` records of binary (little-endian) data.
fn binary_values(
    body: &[u8],
    fields: &[Field],
    at: &[usize; 6],
    n: usize,
) -> Result<Vec<[f64; 6]>, PathError> {
    let record: usize = fields.iter().map(|f| f.size * f.count).sum();
    let need = record
        .checked_mul(n)
        .ok_or_else(|| err(0, "the data size overflows"))?;
    if body.len() < need {
        return Err(err(
            0,
            format!(
                "binary data holds {} bytes, {n} points need {need}: truncated",
                body.len()
            ),
        ));
    }
    let offset: Vec<usize> = fields
        .iter()
        .scan(0, |o, f| {
            let here = *o;
            *o += f.size * f.count;
            Some(here)
        })
        .collect();
    // The wanted fields are floats of 4 or 8 bytes (checked with the header).
    let value = |b: &[u8]| match *b {
        [a, b, c, d] => Some(f64::from(f32::from_le_bytes([a, b, c, d]))),
        [a, b, c, d, e, f, g, h] => Some(f64::from_le_bytes([a, b, c, d, e, f, g, h])),
        _ => None,
    };
    let mut out = Vec::with_capacity(n);
    for p in 0..n {
        let rec = &body[p * record..(p + 1) * record];
        let mut v = [0.0; 6];
        for (k, &i) in at.iter().enumerate() {
            v[k] = value(&rec[offset[i]..offset[i] + fields[i].size]).ok_or_else(|| {
                err(
                    0,
                    format!("field `{}` is not a 4- or 8-byte float", fields[i].name),
                )
            })?;
        }
        out.push(v);
    }
    Ok(out)
}

/// The surface points of the values (in `units`), NaN points skipped and counted.
fn surface_points(
    values: &[[f64; 6]],
    units: Units,
) -> Result<(Vec<SurfacePoint>, usize), PathError> {
    let mut out = Vec::with_capacity(values.len());
    let mut skipped = 0;
    for (p, v) in values.iter().enumerate() {
        if v.iter().any(|x| x.is_nan()) {
            skipped += 1;
            continue;
        }
        let point = format!("point {}", p + 1);
        if v.iter().any(|x| x.is_infinite()) {
            return Err(err(0, format!("{point}: an infinite value")));
        }
        let position = Vector3::new(v[0], v[1], v[2]) * units.mm();
        if position.amax() > ABSURD_COORDINATE_MM {
            return Err(err(
                0,
                format!("{point}: a coordinate more than 1 km from the origin: wrong unit?"),
            ));
        }
        let rotation = frame_from_normal(&Vector3::new(v[3], v[4], v[5]), None)
            .map_err(|m| err(0, format!("{point}: {m}")))?;
        out.push(SurfacePoint {
            frame: Pose::from_parts(Translation3::from(position), rotation),
            line: p + 1,
            stroke: 0,
        });
    }
    Ok((out, skipped))
}

/// Reads a PCD file's points with normals, in `units`.
pub fn read_pcd(bytes: &[u8], units: Units) -> Result<PathFile, PathError> {
    let (raw, data, pos, line) = read_header(bytes)?;
    let fields = raw.fields()?;
    let n = raw.point_count()?;
    let at = wanted_fields(&fields)?;
    let body = &bytes[pos..];
    let values = match data {
        Data::Ascii => ascii_values(body, &fields, &at, n, line)?,
        Data::Binary => binary_values(body, &fields, &at, n)?,
    };
    if values.len() != n {
        return Err(err(
            0,
            format!("{} points, but POINTS says {n}", values.len()),
        ));
    }
    let (points, skipped) = surface_points(&values, units)?;
    if points.is_empty() {
        return Err(err(0, format!("all {n} points are invalid (NaN)")));
    }
    Ok(PathFile {
        points,
        largest_angle_deg: None,
        has_axis: false,
        skipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(data: &str, n: usize) -> String {
        format!(
            "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z curvature\n\
             SIZE 4 4 4 4 4 4 4\nTYPE F F F F F F F\nCOUNT 1 1 1 1 1 1 1\nWIDTH {n}\nHEIGHT 1\n\
             VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n"
        )
    }

    #[test]
    fn ascii_and_binary_read_alike_in_metres() {
        let pts = [
            [0.5f32, 1.0, 0.2, 0.0, 0.0, 1.0, 0.01],
            [0.6, 1.0, 0.2, 0.0, -1.0, 0.0, 0.0],
            [f32::NAN, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        ];
        let mut ascii = header("ascii", 3);
        for p in &pts {
            let w: Vec<String> = p.iter().map(|v| v.to_string()).collect();
            ascii.push_str(&w.join(" "));
            ascii.push('\n');
        }
        let mut binary = header("binary", 3).into_bytes();
        for p in &pts {
            for v in p {
                binary.extend_from_slice(&v.to_le_bytes());
            }
        }
        assert!(looks_like_pcd(ascii.as_bytes()) && looks_like_pcd(&binary));
        let a = read_pcd(ascii.as_bytes(), Units::Metres).unwrap();
        let b = read_pcd(&binary, Units::Metres).unwrap();
        assert_eq!(a.points.len(), 2);
        assert_eq!(a.skipped, 1);
        assert!(!a.has_axis);
        for (p, q) in a.points.iter().zip(&b.points) {
            assert!((p.frame.translation.vector - q.frame.translation.vector).amax() < 1e-3);
        }
        assert!(
            (a.points[0].frame.translation.vector - Vector3::new(500.0, 1000.0, 200.0)).amax()
                < 1e-3
        );
        let z = a.points[1].frame.rotation * Vector3::z();
        assert!((z - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-6);
    }

    #[test]
    fn bad_clouds_are_refused_with_the_reason() {
        let good = header("ascii", 1) + "0 0 0 0 0 1 0\n";
        assert!(read_pcd(good.as_bytes(), Units::Metres).is_ok());
        let cases: Vec<(String, &str)> = vec![
            (good.replace("normal_z", "nz"), "no field `normal_z`"),
            (
                good.replace("DATA ascii", "DATA binary_compressed"),
                "binary_compressed is not read",
            ),
            (good.replace("POINTS 1", "POINTS 2"), "is not WIDTH"),
            (good.replace("0 0 0 0 0 1 0\n", "0 0 0 0 0 1\n"), "6 values"),
            (
                good.replace("0 0 0 0 0 1 0\n", "0 0 0 0 0 0 0\n"),
                "no direction",
            ),
            (
                good.replace("0 0 0 0 0 1 0\n", "0 x 0 0 0 1 0\n"),
                "`x` is not a number",
            ),
            (
                good.replace("SIZE 4 4 4 4 4 4 4", "SIZE 4 4 4 3 4 4 4"),
                "is not valid",
            ),
            (
                good.replace("DATA ascii\n0 0 0 0 0 1 0\n", ""),
                "before its DATA",
            ),
            (header("binary", 2) + "abc", "truncated"),
            (
                good.replace("WIDTH 1", "WIDTH 99999999999")
                    .replace("POINTS 1", "POINTS 99999999999"),
                "more than",
            ),
            (
                good.replace("0 0 0 0 0 1 0\n", "nan nan nan 0 0 1 0\n"),
                "all 1 points are invalid",
            ),
            (
                good.replace("0 0 0 0 0 1 0\n", "5000 0 0 0 0 1 0\n"),
                "wrong unit",
            ),
        ];
        for (text, msg) in cases {
            let e = read_pcd(text.as_bytes(), Units::Metres).unwrap_err();
            assert!(e.message.contains(msg), "{msg}: {e}");
        }
    }

    #[test]
    fn repeated_fields_or_header_lines_are_refused_and_a_bom_is_read() {
        let body = "1 2 3 0 0 1 0\n";
        let good = format!("{}{body}", header("ascii", 1));
        assert_eq!(
            read_pcd(good.as_bytes(), Units::Metres)
                .unwrap()
                .points
                .len(),
            1
        );
        let bom = format!("\u{feff}{good}");
        assert_eq!(
            read_pcd(bom.as_bytes(), Units::Metres)
                .unwrap()
                .points
                .len(),
            1
        );
        let twice_x = good.replace("FIELDS x y z", "FIELDS x x z");
        let e = read_pcd(twice_x.as_bytes(), Units::Metres).unwrap_err();
        assert!(e.to_string().contains("names `x` twice"), "{e}");
        let twice_width = good.replace("WIDTH 1\n", "WIDTH 1\nWIDTH 1\n");
        let e = read_pcd(twice_width.as_bytes(), Units::Metres).unwrap_err();
        assert!(e.to_string().contains("WIDTH is given twice"), "{e}");
    }
}
