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

/// More points than this is taken for a damaged header.
pub const MAX_POINTS: usize = 10_000_000;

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

/// Reads a PCD file's points with normals, in `units`.
pub fn read_pcd(bytes: &[u8], units: Units) -> Result<PathFile, PathError> {
    let mut pos = 0;
    let mut line = 0;
    let (mut names, mut sizes, mut kinds, mut counts) = (None, None, None, None);
    let (mut width, mut height, mut points) = (None::<usize>, None::<usize>, None::<usize>);
    let data = loop {
        if pos >= bytes.len() {
            return Err(err(0, "the header ends before its DATA line"));
        }
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |e| pos + e);
        line += 1;
        let text = std::str::from_utf8(&bytes[pos..end])
            .map_err(|_| err(line, "the header is not text"))?
            .trim();
        pos = (end + 1).min(bytes.len());
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let mut words = text.split_whitespace();
        let key = words.next().unwrap_or("").to_ascii_uppercase();
        let rest: Vec<&str> = words.collect();
        let whole = |w: &str| -> Result<usize, PathError> {
            w.parse::<usize>()
                .map_err(|_| err(line, format!("{key}: `{w}` is not a whole number")))
        };
        let one = |rest: &[&str]| -> Result<usize, PathError> {
            match rest {
                [w] => whole(w),
                _ => Err(err(line, format!("{key} takes one number"))),
            }
        };
        match key.as_str() {
            "VERSION" | "VIEWPOINT" => {}
            "FIELDS" | "COLUMNS" => {
                names = Some(rest.iter().map(|s| s.to_string()).collect::<Vec<_>>())
            }
            "SIZE" => {
                sizes = Some(
                    rest.iter()
                        .map(|w| whole(w))
                        .collect::<Result<Vec<_>, _>>()?,
                )
            }
            "TYPE" => {
                let k: Result<Vec<u8>, PathError> = rest
                    .iter()
                    .map(|w| match w.as_bytes() {
                        [c @ (b'F' | b'I' | b'U')] => Ok(*c),
                        _ => Err(err(line, format!("TYPE: `{w}` is not F, I or U"))),
                    })
                    .collect();
                kinds = Some(k?);
            }
            "COUNT" => {
                counts = Some(
                    rest.iter()
                        .map(|w| whole(w))
                        .collect::<Result<Vec<_>, _>>()?,
                )
            }
            "WIDTH" => width = Some(one(&rest)?),
            "HEIGHT" => height = Some(one(&rest)?),
            "POINTS" => points = Some(one(&rest)?),
            "DATA" => match rest.first().map(|w| w.to_ascii_lowercase()).as_deref() {
                Some("ascii") => break Data::Ascii,
                Some("binary") => break Data::Binary,
                Some("binary_compressed") => {
                    return Err(err(
                        line,
                        "DATA binary_compressed is not read: save the cloud as ascii or binary \
                         (pcl_convert_pcd_ascii_binary)",
                    ));
                }
                _ => return Err(err(line, "DATA must be ascii or binary")),
            },
            other => return Err(err(line, format!("unknown header line `{other}`"))),
        }
    };
    let names = names.ok_or_else(|| err(0, "no FIELDS line"))?;
    let n_fields = names.len();
    let sizes = sizes.ok_or_else(|| err(0, "no SIZE line"))?;
    let kinds = kinds.ok_or_else(|| err(0, "no TYPE line"))?;
    let counts = counts.unwrap_or_else(|| vec![1; n_fields]);
    if sizes.len() != n_fields || kinds.len() != n_fields || counts.len() != n_fields {
        return Err(err(
            0,
            format!("FIELDS names {n_fields} fields, but SIZE, TYPE or COUNT do not"),
        ));
    }
    let fields: Vec<Field> = (0..n_fields)
        .map(|i| Field {
            name: names[i].to_ascii_lowercase(),
            size: sizes[i],
            kind: kinds[i],
            count: counts[i],
        })
        .collect();
    for f in &fields {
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
    let n = match (points, width, height) {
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
            format!("{n} points is more than {MAX_POINTS}: a damaged header?"),
        ));
    }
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
    let mut values: Vec<[f64; 6]> = Vec::with_capacity(n.min(1 << 20));
    match data {
        Data::Ascii => {
            let text = std::str::from_utf8(&bytes[pos..])
                .map_err(|_| err(0, "the ascii data is not text"))?;
            let columns: usize = fields.iter().map(|f| f.count).sum();
            // Column of each field's first value.
            let mut first = Vec::with_capacity(n_fields);
            let mut c = 0;
            for f in &fields {
                first.push(c);
                c += f.count;
            }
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
        }
        Data::Binary => {
            let record: usize = fields.iter().map(|f| f.size * f.count).sum();
            let need = record
                .checked_mul(n)
                .ok_or_else(|| err(0, "the data size overflows"))?;
            let body = &bytes[pos..];
            if body.len() < need {
                return Err(err(
                    0,
                    format!(
                        "binary data holds {} bytes, {n} points need {need}: truncated",
                        body.len()
                    ),
                ));
            }
            let mut offset = Vec::with_capacity(n_fields);
            let mut o = 0;
            for f in &fields {
                offset.push(o);
                o += f.size * f.count;
            }
            for p in 0..n {
                let rec = &body[p * record..(p + 1) * record];
                let mut v = [0.0; 6];
                for (k, &i) in at.iter().enumerate() {
                    let b = &rec[offset[i]..offset[i] + fields[i].size];
                    v[k] = match b.len() {
                        4 => f64::from(f32::from_le_bytes(b.try_into().expect("four bytes"))),
                        _ => f64::from_le_bytes(b.try_into().expect("eight bytes")),
                    };
                }
                values.push(v);
            }
        }
    }
    if values.len() != n {
        return Err(err(
            0,
            format!("{} points, but POINTS says {n}", values.len()),
        ));
    }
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
    if out.is_empty() {
        return Err(err(0, format!("all {n} points are invalid (NaN)")));
    }
    Ok(PathFile {
        points: out,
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
}
