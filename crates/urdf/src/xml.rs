//! A URDF's XML as the importer reads it (the ROS URDF specification, `robot`, `link` and
//! `joint` elements): the robot's name, each link with its `<collision>` elements, each joint
//! with its type, origin, parent, child, axis, `<limit>` and `<mimic>`. Elements the importer
//! does not use (inertia, visuals, materials, transmissions, Gazebo tags) are skipped. Every
//! error names the element's line. Numbers are checked for finiteness later, by the tree.

use roxmltree::{Document, Node};

use crate::ImportError;

/// An `<origin>`: translation (m) and roll, pitch, yaw (rad).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Origin {
    /// `xyz`, metres.
    pub xyz: [f64; 3],
    /// `rpy`, radians.
    pub rpy: [f64; 3],
}

/// A `<geometry>` (metres).
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// `<box size>`.
    Box {
        /// Edge lengths.
        size: [f64; 3],
    },
    /// `<cylinder radius length>` along z.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length.
        length: f64,
    },
    /// `<capsule radius length>` along z (length without the caps).
    Capsule {
        /// Radius.
        radius: f64,
        /// Length.
        length: f64,
    },
    /// `<sphere radius>`.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// `<mesh filename scale>`.
    Mesh {
        /// The file, as written (`package://...`, relative or `file://`).
        filename: String,
        /// Per-axis scale, when given.
        scale: Option<[f64; 3]>,
    },
}

/// A `<collision>` element.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Its origin in the link frame.
    pub origin: Origin,
    /// Its geometry.
    pub geometry: Geometry,
}

/// A `<link>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Its name.
    pub name: String,
    /// Its `<collision>` elements.
    pub collision: Vec<Collision>,
}

/// A `<limit>` (radians or metres, and per second).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// `lower` (0 when left out, as the specification says).
    pub lower: f64,
    /// `upper` (0 when left out).
    pub upper: f64,
    /// `velocity`, when given.
    pub velocity: Option<f64>,
}

/// A `<mimic>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    /// The joint followed.
    pub joint: String,
    /// `multiplier` (1 when left out).
    pub multiplier: f64,
    /// `offset` (0 when left out).
    pub offset: f64,
}

/// A `<joint>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Its name.
    pub name: String,
    /// Its `type` attribute.
    pub kind: String,
    /// Its origin in the parent link's frame.
    pub origin: Origin,
    /// The parent link's name.
    pub parent: String,
    /// The child link's name.
    pub child: String,
    /// Its axis in the joint frame (1, 0, 0 when left out).
    pub axis: [f64; 3],
    /// Its `<limit>`, when given.
    pub limit: Option<Limit>,
    /// Its `<mimic>`, when given.
    pub mimic: Option<Mimic>,
}

/// The robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Its name.
    pub name: String,
    /// Its links, in file order.
    pub links: Vec<Link>,
    /// Its joints, in file order.
    pub joints: Vec<Joint>,
}

/// An error at `node`'s line.
fn at(node: &Node, problem: impl std::fmt::Display) -> ImportError {
    let line = node.document().text_pos_at(node.range().start).row;
    ImportError::Xml(format!("line {line}: {problem}"))
}

/// Attribute `name` of `node`, required.
fn attr<'a>(node: &Node<'a, '_>, name: &str) -> Result<&'a str, ImportError> {
    node.attribute(name)
        .ok_or_else(|| at(node, format!("<{}> has no {name}", node.tag_name().name())))
}

/// A number attribute, `default` when left out.
fn number(node: &Node, name: &str, default: Option<f64>) -> Result<f64, ImportError> {
    match (node.attribute(name), default) {
        (Some(v), _) => v.trim().parse().map_err(|_| {
            at(
                node,
                format!(
                    "<{}> {name}=\"{v}\" is not a number",
                    node.tag_name().name()
                ),
            )
        }),
        (None, Some(d)) => Ok(d),
        (None, None) => Err(at(
            node,
            format!("<{}> has no {name}", node.tag_name().name()),
        )),
    }
}

/// A three-number attribute, `default` when left out.
fn triple(node: &Node, name: &str, default: [f64; 3]) -> Result<[f64; 3], ImportError> {
    let Some(v) = node.attribute(name) else {
        return Ok(default);
    };
    let parts: Vec<f64> = v
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    match (parts.as_slice(), v.split_whitespace().count()) {
        (&[a, b, c], 3) => Ok([a, b, c]),
        _ => Err(at(
            node,
            format!(
                "<{}> {name}=\"{v}\" is not three numbers",
                node.tag_name().name()
            ),
        )),
    }
}

/// The child element `tag` of `node`, if any.
fn child<'a, 'i>(node: &Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|c| c.has_tag_name(tag))
}

fn origin(parent: &Node) -> Result<Origin, ImportError> {
    match child(parent, "origin") {
        None => Ok(Origin::default()),
        Some(o) => Ok(Origin {
            xyz: triple(&o, "xyz", [0.0; 3])?,
            rpy: triple(&o, "rpy", [0.0; 3])?,
        }),
    }
}

fn geometry(collision: &Node) -> Result<Geometry, ImportError> {
    let g = child(collision, "geometry")
        .ok_or_else(|| at(collision, "<collision> has no <geometry>"))?;
    let shape = g
        .children()
        .find(Node::is_element)
        .ok_or_else(|| at(&g, "<geometry> is empty"))?;
    Ok(match shape.tag_name().name() {
        "box" => Geometry::Box {
            size: shape
                .attribute("size")
                .map(|_| triple(&shape, "size", [0.0; 3]))
                .transpose()?
                .ok_or_else(|| at(&shape, "<box> has no size"))?,
        },
        "cylinder" => Geometry::Cylinder {
            radius: number(&shape, "radius", None)?,
            length: number(&shape, "length", None)?,
        },
        "capsule" => Geometry::Capsule {
            radius: number(&shape, "radius", None)?,
            length: number(&shape, "length", None)?,
        },
        "sphere" => Geometry::Sphere {
            radius: number(&shape, "radius", None)?,
        },
        "mesh" => Geometry::Mesh {
            filename: attr(&shape, "filename")?.to_string(),
            scale: shape
                .attribute("scale")
                .map(|_| triple(&shape, "scale", [1.0; 3]))
                .transpose()?,
        },
        other => return Err(at(&shape, format!("<{other}> is not a URDF geometry"))),
    })
}

fn link(node: &Node) -> Result<Link, ImportError> {
    let collision = node
        .children()
        .filter(|c| c.has_tag_name("collision"))
        .map(|c| {
            Ok(Collision {
                origin: origin(&c)?,
                geometry: geometry(&c)?,
            })
        })
        .collect::<Result<_, ImportError>>()?;
    Ok(Link {
        name: attr(node, "name")?.to_string(),
        collision,
    })
}

fn joint(node: &Node) -> Result<Joint, ImportError> {
    let name = attr(node, "name")?.to_string();
    let end = |tag: &str| {
        let e = child(node, tag).ok_or_else(|| at(node, format!("joint {name} has no <{tag}>")))?;
        attr(&e, "link").map(str::to_string)
    };
    let limit = child(node, "limit")
        .map(|l| {
            Ok(Limit {
                lower: number(&l, "lower", Some(0.0))?,
                upper: number(&l, "upper", Some(0.0))?,
                velocity: l
                    .attribute("velocity")
                    .map(|_| number(&l, "velocity", None))
                    .transpose()?,
            })
        })
        .transpose()?;
    let mimic = child(node, "mimic")
        .map(|m| {
            Ok(Mimic {
                joint: attr(&m, "joint")?.to_string(),
                multiplier: number(&m, "multiplier", Some(1.0))?,
                offset: number(&m, "offset", Some(0.0))?,
            })
        })
        .transpose()?;
    Ok(Joint {
        kind: attr(node, "type")?.to_string(),
        origin: origin(node)?,
        parent: end("parent")?,
        child: end("child")?,
        axis: child(node, "axis")
            .map_or(Ok([1.0, 0.0, 0.0]), |a| triple(&a, "xyz", [1.0, 0.0, 0.0]))?,
        limit,
        mimic,
        name,
    })
}

/// The deepest nesting of elements a URDF may have (a URDF nests four deep; the XML parser
/// recurses per level, and tens of thousands of levels overflow its stack).
pub const MAX_XML_DEPTH: usize = 256;

/// The index just past the first `end` at or after `from` (the text's end when none).
fn past(bytes: &[u8], from: usize, end: &[u8]) -> usize {
    bytes[from.min(bytes.len())..]
        .windows(end.len())
        .position(|w| w == end)
        .map_or(bytes.len(), |i| from + i + end.len())
}

/// Whether the elements of `text` nest deeper than `limit`, found by a scan of its tags
/// (comments, CDATA, processing instructions and quoted attribute values skipped) that stops
/// as soon as they do.
fn nests_deeper_than(text: &str, limit: usize) -> bool {
    let b = text.as_bytes();
    let (mut i, mut depth) = (0, 0usize);
    while let Some(k) = b[i..].iter().position(|&c| c == b'<') {
        let at = i + k;
        let rest = &b[at..];
        i = if rest.starts_with(b"<!--") {
            past(b, at, b"-->")
        } else if rest.starts_with(b"<![CDATA[") {
            past(b, at, b"]]>")
        } else if rest.starts_with(b"<?") {
            past(b, at, b"?>")
        } else if rest.starts_with(b"<!") || rest.starts_with(b"</") {
            depth = depth.saturating_sub(usize::from(rest.starts_with(b"</")));
            past(b, at, b">")
        } else {
            let (mut j, mut quote) = (at + 1, None);
            while j < b.len() && (quote.is_some() || b[j] != b'>') {
                match (quote, b[j]) {
                    (None, q @ (b'"' | b'\'')) => quote = Some(q),
                    (Some(q), c) if c == q => quote = None,
                    _ => {}
                }
                j += 1;
            }
            if b.get(j.wrapping_sub(1)) != Some(&b'/') {
                depth += 1;
                if depth > limit {
                    return true;
                }
            }
            j + 1
        };
        if i >= b.len() {
            break;
        }
    }
    false
}

/// Reads a URDF's text.
pub fn parse(text: &str) -> Result<Robot, ImportError> {
    if nests_deeper_than(text, MAX_XML_DEPTH) {
        return Err(ImportError::Xml(format!(
            "its elements nest more than {MAX_XML_DEPTH} deep (a URDF nests four deep; docs/limits.md)"
        )));
    }
    let doc = Document::parse(text).map_err(|e| ImportError::Xml(e.to_string()))?;
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        return Err(at(
            &root,
            format!(
                "the root element is <{}>, not <robot>",
                root.tag_name().name()
            ),
        ));
    }
    let elements = |tag: &'static str| root.children().filter(move |c| c.has_tag_name(tag));
    Ok(Robot {
        name: root.attribute("name").unwrap_or("robot").to_string(),
        links: elements("link")
            .map(|l| link(&l))
            .collect::<Result<_, _>>()?,
        joints: elements("joint")
            .map(|j| joint(&j))
            .collect::<Result<_, _>>()?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nesting_is_counted_past_comments_quotes_and_empty_elements() {
        let urdf = "<?xml version=\"1.0\"?><!-- <a><b> --><robot name='a>b'><link name=\"l\"/>\
                    <joint><origin xyz=\"0 0 0\"/></joint><![CDATA[<x><y>]]></robot>";
        assert!(!nests_deeper_than(urdf, 2));
        assert!(nests_deeper_than(urdf, 1));
        let deep = "<a>".repeat(30_000) + &"</a>".repeat(30_000);
        assert!(nests_deeper_than(&deep, MAX_XML_DEPTH));
        let e = parse(&deep).unwrap_err().to_string();
        assert!(e.contains("nest more than 256 deep"), "{e}");
    }

    #[test]
    fn a_joint_and_a_link_read_with_their_defaults_and_errors_name_the_line() {
        let text = "<robot name=\"r\">\n<link name=\"a\"><collision><geometry><mesh filename=\"m.stl\" scale=\"1 2 3\"/></geometry></collision></link>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><limit lower=\"-1\" upper=\"1\"/><mimic joint=\"k\"/></joint>\n</robot>";
        let r = parse(text).unwrap();
        assert_eq!(r.joints[0].axis, [1.0, 0.0, 0.0]);
        assert_eq!(
            r.joints[0].limit,
            Some(Limit {
                lower: -1.0,
                upper: 1.0,
                velocity: None
            })
        );
        assert_eq!(
            r.joints[0].mimic.as_ref().map(|m| (m.multiplier, m.offset)),
            Some((1.0, 0.0))
        );
        assert_eq!(
            r.links[0].collision[0].geometry,
            Geometry::Mesh {
                filename: "m.stl".into(),
                scale: Some([1.0, 2.0, 3.0])
            }
        );
        let bad = text.replace("upper=\"1\"", "upper=\"one\"");
        assert!(
            parse(&bad)
                .unwrap_err()
                .to_string()
                .contains("line 4: <limit> upper=\"one\" is not a number")
        );
        let bad = text.replace("<child link=\"b\"/>", "");
        assert!(
            parse(&bad)
                .unwrap_err()
                .to_string()
                .contains("joint j has no <child>")
        );
        assert!(
            parse("<model/>")
                .unwrap_err()
                .to_string()
                .contains("not <robot>")
        );
        assert!(parse("<robot").is_err());
    }
}
