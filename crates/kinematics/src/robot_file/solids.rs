//! The robot file's collision solids (`[[solid]]`, their side joints and hulls, and
//! `[collision]`; docs/robot-file.md), read and checked.

use nalgebra::Vector3;
use serde::Deserialize;

use super::{RobotFile, RobotFileError, Transform, finite, invalid, transform};
use crate::side::{MAX_SIDE_JOINTS, MAX_SIDE_MULTIPLIER, SideJoint};
use crate::solids::{FRAME_NAMES, Solid, Solids};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Collision {
    self_pairs: Vec<[String; 2]>,
    source: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SolidEntry {
    name: String,
    frame: String,
    a_mm: [f64; 3],
    b_mm: [f64; 3],
    radius_mm: f64,
    #[serde(default)]
    hull_mm: Vec<[f64; 3]>,
    #[serde(default)]
    side: Vec<SideEntry>,
}

/// One side joint of a solid (docs/robot-file.md, "Side joints").
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SideEntry {
    translation_mm: [f64; 3],
    ypr_deg: [f64; 3],
    axis: usize,
    multiplier: f64,
    #[serde(default)]
    offset_deg: f64,
}

/// Largest coordinate and radius of a collision solid, mm.
const MAX_SOLID_MM: f64 = 1e5;

/// How far a hull point may lie outside its capsule, mm: the rounding of written numbers.
const HULL_SLACK_MM: f64 = 1e-6;

/// Most points of one solid's hull.
pub const MAX_HULL_POINTS: usize = 4096;

/// A solid's hull: at most [`MAX_HULL_POINTS`] finite points, none outside its capsule (the
/// capsule must bound the hull for the sweep's proofs to hold).
fn check_hull(key: &str, solid: &Solid) -> Result<(), RobotFileError> {
    let key = format!("{key}.hull_mm");
    if solid.hull_mm.len() > MAX_HULL_POINTS {
        return Err(invalid(
            key,
            format!(
                "{} points, more than {MAX_HULL_POINTS}",
                solid.hull_mm.len()
            ),
        ));
    }
    for (i, p) in solid.hull_mm.iter().enumerate() {
        finite(&format!("{key}[{i}]"), p.as_slice())?;
        let d = crate::solids::segment_distance(p, &solid.a_mm, &solid.b_mm);
        if d > solid.radius_mm + HULL_SLACK_MM {
            return Err(invalid(
                format!("{key}[{i}]"),
                format!(
                    "lies {d:.3} mm from the segment, outside the capsule's radius {} mm: the \
                     capsule must hold every point of the hull",
                    solid.radius_mm
                ),
            ));
        }
    }
    Ok(())
}

/// A solid's side joints: each a finite transform, an axis 1 to 6, a finite gear of at most
/// [`MAX_SIDE_MULTIPLIER`].
fn side_joints(key: &str, entries: &[SideEntry]) -> Result<Vec<SideJoint>, RobotFileError> {
    let mut out = Vec::with_capacity(entries.len());
    for (i, e) in entries.iter().enumerate() {
        let key = format!("{key}.side[{i}]");
        let origin = transform(
            &key,
            &Transform {
                translation_mm: e.translation_mm,
                ypr_deg: e.ypr_deg,
            },
        )?;
        if !(1..=6).contains(&e.axis) {
            return Err(invalid(
                format!("{key}.axis"),
                format!("{} is not an axis 1 to 6", e.axis),
            ));
        }
        finite(&format!("{key}.offset_deg"), &[e.offset_deg])?;
        if !e.multiplier.is_finite() || e.multiplier.abs() > MAX_SIDE_MULTIPLIER {
            return Err(invalid(
                format!("{key}.multiplier"),
                format!("{} is not within +-{MAX_SIDE_MULTIPLIER}", e.multiplier),
            ));
        }
        out.push(SideJoint {
            origin,
            axis: e.axis - 1,
            multiplier: e.multiplier,
            offset_rad: e.offset_deg.to_radians(),
        });
    }
    Ok(out)
}

/// One `[[solid]]` entry (its name checked by the caller), validated.
fn solid(key: &str, e: &SolidEntry) -> Result<Solid, RobotFileError> {
    let frame = FRAME_NAMES
        .iter()
        .position(|f| *f == e.frame)
        .ok_or_else(|| {
            invalid(
                format!("{key}.frame"),
                format!(
                    "\"{}\" is not one of {}",
                    e.frame,
                    FRAME_NAMES.map(|f| format!("\"{f}\"")).join(", ")
                ),
            )
        })?;
    for (k, v) in [("a_mm", &e.a_mm[..]), ("b_mm", &e.b_mm[..])] {
        finite(&format!("{key}.{k}"), v)?;
        if let Some(x) = v.iter().find(|x| x.abs() > MAX_SOLID_MM) {
            return Err(invalid(
                format!("{key}.{k}"),
                format!("{x} mm is larger than {MAX_SOLID_MM} mm"),
            ));
        }
    }
    if !(e.radius_mm > 0.0 && e.radius_mm <= MAX_SOLID_MM) {
        return Err(invalid(
            format!("{key}.radius_mm"),
            format!("{} is not in (0, {MAX_SOLID_MM}] mm", e.radius_mm),
        ));
    }
    let solid = Solid {
        name: e.name.clone(),
        frame,
        side: side_joints(key, &e.side)?,
        a_mm: Vector3::from(e.a_mm),
        b_mm: Vector3::from(e.b_mm),
        radius_mm: e.radius_mm,
        hull_mm: e.hull_mm.iter().map(|p| Vector3::from(*p)).collect(),
    };
    check_hull(key, &solid)?;
    Ok(solid)
}

/// `[collision] self_pairs` as indices into `solids`: each names two different solids.
fn self_pairs(names: &[[String; 2]], solids: &[Solid]) -> Result<Vec<[usize; 2]>, RobotFileError> {
    let mut self_pairs = Vec::with_capacity(names.len());
    for (i, [x, y]) in names.iter().enumerate() {
        let index = |name: &str| {
            solids.iter().position(|s| s.name == name).ok_or_else(|| {
                invalid(
                    format!("collision.self_pairs[{i}]"),
                    format!("no solid is named \"{name}\""),
                )
            })
        };
        let pair = [index(x)?, index(y)?];
        if pair[0] == pair[1] {
            return Err(invalid(
                format!("collision.self_pairs[{i}]"),
                format!("pairs \"{x}\" with itself"),
            ));
        }
        self_pairs.push(pair);
    }
    Ok(self_pairs)
}

/// The `[[solid]]` entries and the `[collision]` section, validated.
pub(super) fn solids(file: &RobotFile) -> Result<Option<Solids>, RobotFileError> {
    let Some(c) = &file.collision else {
        if file.solid.is_empty() {
            return Ok(None);
        }
        return Err(invalid(
            "collision",
            "missing: [[solid]] entries need a [collision] section (self_pairs, source)",
        ));
    };
    if file.solid.is_empty() {
        return Err(invalid("solid", "[collision] is given but no [[solid]]"));
    }
    let mut solids: Vec<Solid> = Vec::with_capacity(file.solid.len());
    for (i, e) in file.solid.iter().enumerate() {
        let key = format!("solid[{i}]");
        if solids.iter().any(|s| s.name == e.name) || e.name.is_empty() {
            return Err(invalid(
                format!("{key}.name"),
                format!("\"{}\" is empty or used twice", e.name),
            ));
        }
        solids.push(solid(&key, e)?);
    }
    let sides: usize = solids.iter().map(|s| s.side.len()).sum();
    if sides > MAX_SIDE_JOINTS {
        return Err(invalid(
            "solid",
            format!("{sides} side joints in all, more than {MAX_SIDE_JOINTS}"),
        ));
    }
    let self_pairs = self_pairs(&c.self_pairs, &solids)?;
    Ok(Some(Solids {
        solids,
        self_pairs,
        source: c.source.clone(),
    }))
}
