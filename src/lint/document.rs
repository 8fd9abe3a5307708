//! The raw URDF as lint needs it: every link's `<inertial>` (with its byte
//! range, for `--fix`), its collision and visual geometry, and every joint's
//! attributes as written. Numbers that do not parse or are not finite become
//! findings here; the element is then treated as absent.

use std::ops::Range;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use roxmltree::Node;

use super::{Finding, Severity};

/// A geometric primitive or mesh of a `<collision>` or `<visual>`.
#[derive(Debug, Clone)]
pub(crate) enum Shape {
    /// `<box size>`: full edge lengths (m).
    Box([f64; 3]),
    /// `<cylinder radius length>`, along its z axis (m).
    Cylinder { radius: f64, length: f64 },
    /// `<sphere radius>` (m).
    Sphere(f64),
    /// `<mesh filename scale>`.
    Mesh { filename: String, scale: [f64; 3] },
    /// Anything else (a capsule, an empty `<geometry>`): its tag.
    Other(String),
}

/// One `<collision>` or `<visual>` element.
#[derive(Debug, Clone)]
pub(crate) struct Geometry {
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    pub shape: Shape,
}

/// A link's `<inertial>` as written.
#[derive(Debug, Clone)]
pub(crate) struct RawInertial {
    /// Bytes of the whole `<inertial>…</inertial>` element in the text.
    pub range: Range<usize>,
    /// Leading whitespace of the line the element starts on.
    pub indent: String,
    /// `<origin xyz>`: the centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// `<origin rpy>` as written (rad).
    pub rpy: Vector3<f64>,
    /// `<mass value>` (kg), `None` when missing or unreadable.
    pub mass: Option<f64>,
    /// `<inertia>` in the inertial frame (kg·m²), `None` when missing or unreadable.
    pub inertia: Option<Matrix3<f64>>,
}

impl RawInertial {
    /// The inertial frame's rotation in the link frame.
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_euler_angles(self.rpy.x, self.rpy.y, self.rpy.z)
    }
}

/// A `<link>`.
#[derive(Debug, Clone)]
pub(crate) struct RawLink {
    pub name: String,
    pub inertial: Option<RawInertial>,
    pub collisions: Vec<Geometry>,
    pub visuals: Vec<Geometry>,
}

/// A joint's `<limit>` attributes, each `None` when absent.
#[derive(Debug, Clone, Default)]
pub(crate) struct RawLimit {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub effort: Option<f64>,
    pub velocity: Option<f64>,
}

/// A `<joint>`.
#[derive(Debug, Clone)]
pub(crate) struct RawJoint {
    pub name: String,
    /// The `type` attribute as written.
    pub kind: String,
    pub parent: String,
    pub child: String,
    /// `<origin>`: the child frame in the parent frame (identity when absent or unreadable).
    pub origin: Isometry3<f64>,
    /// `<axis xyz>` (default 1 0 0).
    pub axis: [f64; 3],
    pub limit: Option<RawLimit>,
    /// `<dynamics damping>`, `None` when absent.
    pub damping: Option<f64>,
    /// `<mimic joint multiplier offset>`.
    pub mimic: Option<(String, f64, f64)>,
}

impl RawJoint {
    /// True unless the joint is fixed.
    pub fn moves(&self) -> bool {
        self.kind != "fixed"
    }
}

/// Everything lint reads from the document.
#[derive(Debug, Default)]
pub(crate) struct RawRobot {
    pub links: Vec<RawLink>,
    pub joints: Vec<RawJoint>,
    /// Unreadable numbers and structural problems, found while reading.
    pub findings: Vec<Finding>,
}

/// Whom a reading problem concerns.
#[derive(Clone, Copy)]
enum Owner<'s> {
    Link(&'s str),
    Joint(&'s str),
}

struct Reader<'t, 'i> {
    doc: &'t roxmltree::Document<'i>,
    findings: Vec<Finding>,
}

impl<'t, 'i> Reader<'t, 'i> {
    fn unreadable(&mut self, owner: Owner, node: Node, attr: &str, text: &str, why: &str) {
        let pos = self.doc.text_pos_at(node.range().start);
        let mut f = Finding::new(
            "urdf.number",
            Severity::Error,
            format!(
                "line {}:{}: <{} {attr}=\"{text}\"> {why}; the element is ignored",
                pos.row,
                pos.col,
                node.tag_name().name()
            ),
        );
        match owner {
            Owner::Link(l) => f.link = Some(l.to_string()),
            Owner::Joint(j) => f.joint = Some(j.to_string()),
        }
        self.findings.push(f);
    }

    /// `count` finite numbers separated by whitespace; `default` when the attribute is absent.
    fn numbers<const N: usize>(
        &mut self,
        owner: Owner,
        node: Node,
        attr: &str,
        default: Option<[f64; N]>,
    ) -> Option<[f64; N]> {
        let Some(text) = node.attribute(attr) else {
            return default;
        };
        let mut out = [0.0; N];
        let mut tokens = text.split_whitespace();
        for slot in &mut out {
            match tokens.next().map(str::parse::<f64>) {
                Some(Ok(v)) if v.is_finite() => *slot = v,
                Some(Ok(_)) => {
                    self.unreadable(owner, node, attr, text, "is not finite");
                    return None;
                }
                _ => {
                    let why = format!("is not {N} number(s)");
                    self.unreadable(owner, node, attr, text, &why);
                    return None;
                }
            }
        }
        if tokens.next().is_some() {
            let why = format!("has more than {N} number(s)");
            self.unreadable(owner, node, attr, text, &why);
            return None;
        }
        Some(out)
    }

    fn number(&mut self, owner: Owner, node: Node, attr: &str) -> Option<f64> {
        self.numbers::<1>(owner, node, attr, None).map(|[v]| v)
    }

    /// An `<origin>` child; identity when absent, `None` when unreadable.
    fn origin(&mut self, owner: Owner, parent: Node) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let Some(node) = child(parent, "origin") else {
            return Some((Vector3::zeros(), Vector3::zeros()));
        };
        let xyz = self.numbers(owner, node, "xyz", Some([0.0; 3]))?;
        let rpy = self.numbers(owner, node, "rpy", Some([0.0; 3]))?;
        Some((Vector3::from(xyz), Vector3::from(rpy)))
    }

    fn inertial(&mut self, link: &str, node: Node, text: &str) -> RawInertial {
        let owner = Owner::Link(link);
        let (com, rpy) = self.origin(owner, node).unwrap_or_default();
        let mass = child(node, "mass").and_then(|m| self.number(owner, m, "value"));
        let inertia = child(node, "inertia").and_then(|t| {
            let mut v = [0.0; 6];
            for (slot, attr) in v.iter_mut().zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]) {
                *slot = self.numbers::<1>(owner, t, attr, Some([0.0]))?[0];
            }
            let [xx, xy, xz, yy, yz, zz] = v;
            Some(Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz))
        });
        let range = node.range();
        let line_start = text[..range.start].rfind('\n').map_or(0, |i| i + 1);
        let indent = text[line_start..range.start]
            .chars()
            .take_while(|c| c.is_whitespace())
            .collect();
        RawInertial {
            range,
            indent,
            com,
            rpy,
            mass,
            inertia,
        }
    }

    fn geometry(&mut self, link: &str, node: Node) -> Option<Geometry> {
        let owner = Owner::Link(link);
        let (xyz, rpy) = self.origin(owner, node)?;
        let origin = Isometry3::from_parts(
            Translation3::from(xyz),
            UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
        );
        let shape_node = child(node, "geometry").and_then(|g| g.children().find(Node::is_element));
        let shape = match shape_node {
            None => Shape::Other("geometry".to_string()),
            Some(s) => match s.tag_name().name() {
                "box" => Shape::Box(self.numbers(owner, s, "size", None)?),
                "cylinder" => Shape::Cylinder {
                    radius: self.number(owner, s, "radius")?,
                    length: self.number(owner, s, "length")?,
                },
                "sphere" => Shape::Sphere(self.number(owner, s, "radius")?),
                "mesh" => Shape::Mesh {
                    filename: s.attribute("filename").unwrap_or_default().to_string(),
                    scale: self.numbers(owner, s, "scale", Some([1.0; 3]))?,
                },
                other => Shape::Other(other.to_string()),
            },
        };
        Some(Geometry { origin, shape })
    }

    fn link(&mut self, node: Node, text: &str) -> RawLink {
        let name = node.attribute("name").unwrap_or_default().to_string();
        let inertial = child(node, "inertial").map(|i| self.inertial(&name, i, text));
        let mut geometries = |tag: &str| -> Vec<Geometry> {
            node.children()
                .filter(|n| n.has_tag_name(tag))
                .map(|g| {
                    // An unreadable element (already a finding) still counts, so
                    // that the link's other shapes are not measured as the whole.
                    self.geometry(&name, g).unwrap_or(Geometry {
                        origin: Isometry3::identity(),
                        shape: Shape::Other("geometry with unreadable numbers".to_string()),
                    })
                })
                .collect()
        };
        let collisions = geometries("collision");
        let visuals = geometries("visual");
        RawLink {
            name,
            inertial,
            collisions,
            visuals,
        }
    }

    fn joint(&mut self, node: Node) -> RawJoint {
        let name = node.attribute("name").unwrap_or_default().to_string();
        let owner = Owner::Joint(&name);
        let link_of = |tag: &str| {
            child(node, tag)
                .and_then(|n| n.attribute("link"))
                .unwrap_or_default()
                .to_string()
        };
        let origin = self
            .origin(owner, node)
            .map_or_else(Isometry3::identity, |(xyz, rpy)| {
                Isometry3::from_parts(
                    Translation3::from(xyz),
                    UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
                )
            });
        let axis = child(node, "axis")
            .and_then(|a| self.numbers(owner, a, "xyz", Some([1.0, 0.0, 0.0])))
            .unwrap_or([1.0, 0.0, 0.0]);
        let limit = child(node, "limit").map(|l| RawLimit {
            lower: self.numbers::<1>(owner, l, "lower", None).map(|[v]| v),
            upper: self.numbers::<1>(owner, l, "upper", None).map(|[v]| v),
            effort: self.numbers::<1>(owner, l, "effort", None).map(|[v]| v),
            velocity: self.numbers::<1>(owner, l, "velocity", None).map(|[v]| v),
        });
        let damping = child(node, "dynamics")
            .and_then(|d| self.numbers::<1>(owner, d, "damping", None).map(|[v]| v));
        let mimic = child(node, "mimic").map(|m| {
            let multiplier = self
                .numbers(owner, m, "multiplier", Some([1.0]))
                .unwrap_or([1.0]);
            let offset = self
                .numbers(owner, m, "offset", Some([0.0]))
                .unwrap_or([0.0]);
            (
                m.attribute("joint").unwrap_or_default().to_string(),
                multiplier[0],
                offset[0],
            )
        });
        RawJoint {
            kind: node.attribute("type").unwrap_or_default().to_string(),
            parent: link_of("parent"),
            child: link_of("child"),
            name,
            origin,
            axis,
            limit,
            damping,
            mimic,
        }
    }
}

fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|n| n.has_tag_name(tag))
}

/// Reads the links and joints of a parsed `<robot>` document.
pub(crate) fn read(doc: &roxmltree::Document, text: &str) -> RawRobot {
    let mut reader = Reader {
        doc,
        findings: Vec::new(),
    };
    let mut robot = RawRobot::default();
    for node in doc.root_element().children().filter(Node::is_element) {
        match node.tag_name().name() {
            "link" => robot.links.push(reader.link(node, text)),
            "joint" => robot.joints.push(reader.joint(node)),
            _ => {}
        }
    }
    robot.findings = reader.findings;
    robot
}
