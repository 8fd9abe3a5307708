//! URDF → [`ArmModel`]: the one validated, immutable description of a serial
//! arm that every dynamics model, the engine and the kinematics are built from.
//!
//! The chain runs from the root link to the tip link. Links hung off the chain
//! by fixed joints, or by moving joints on other branches (locked at a value),
//! are merged into the chain body they ride on, with their inertia transported.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

mod error;
mod summary;

pub use error::{ModelError, Place, WrongLength, check_len};
pub use summary::ArmSummary;
pub(crate) use summary::rows3;

pub mod inertia_rule;
mod urdf_check;

pub use urdf_check::MAX_XML_DEPTH;

/// Largest URDF read (bytes); larger files and texts are refused before parsing.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Most moving joints on the chain. The dense models build n × n matrices
/// and the Lyapunov solve n⁴ ones; 1,024 joints keep M at 8 MiB.
pub const MAX_DOF: usize = 1024;

/// Standard gravity, pointing down the world z axis (m/s²).
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Mass given to a moving link without `<inertial>` when
/// [`LoadOptions::allow_missing_inertial`] is set (kg).
pub const DEFAULT_MISSING_MASS: f64 = 1e-3;
/// Principal moment given to such a link, about its frame origin (kg·m²).
pub const DEFAULT_MISSING_INERTIA: f64 = 1e-6;

/// The kind of a moving joint on the chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// Rotation about the axis, within position limits.
    Revolute,
    /// Rotation about the axis, unlimited (one angle).
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// True for revolute and continuous joints.
    pub fn is_rotational(self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }
}

/// Position, velocity and effort limits of a joint (SI; ±∞ where unlimited).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Limits {
    /// Lowest position (rad or m).
    pub lower: f64,
    /// Highest position (rad or m).
    pub upper: f64,
    /// Largest speed (rad/s or m/s).
    pub velocity: f64,
    /// Largest torque or force (N·m or N).
    pub effort: f64,
}

/// Mass, centre of mass and rotational inertia of a rigid body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, in body-frame axes (kg·m²).
    pub inertia: Matrix3<f64>,
}

impl Inertial {
    /// A body with no mass.
    pub fn zero() -> Self {
        Inertial {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// The same body seen from a frame in which the body frame sits at `pose`.
    pub fn transformed(&self, pose: &Isometry3<f64>) -> Self {
        let r = pose.rotation.to_rotation_matrix();
        Inertial {
            mass: self.mass,
            com: (pose * nalgebra::Point3::from(self.com)).coords,
            inertia: r.matrix() * self.inertia * r.matrix().transpose(),
        }
    }

    /// The rigid union of two bodies given in the same frame.
    pub fn combined(&self, other: &Inertial) -> Self {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Inertial::zero();
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &Inertial| {
            let d = b.com - com;
            b.inertia + b.mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        };
        Inertial {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }

    /// Inertia about the body-frame origin (parallel-axis theorem), body axes.
    pub fn inertia_about_origin(&self) -> Matrix3<f64> {
        let c = self.com;
        self.inertia + self.mass * (Matrix3::identity() * c.dot(&c) - c * c.transpose())
    }
}

/// A moving joint of the chain and the body it carries.
#[derive(Debug, Clone)]
pub struct Joint {
    /// The URDF joint name.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Pose of the joint frame in the previous chain body's frame at q = 0
    /// (fixed joints between the two are folded in).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits (continuous joints: ±∞ position).
    pub limits: Limits,
    /// Viscous damping (N·m·s/rad or N·s/m), 0 when absent.
    pub damping: f64,
    /// Coulomb friction (N·m or N), 0 when absent; reported, not simulated.
    pub friction: f64,
}

impl Joint {
    /// Pose of the child body frame in the joint's parent frame at position `q`.
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        self.origin * self.motion(q)
    }

    /// The joint's own motion at position `q` (rotation about or slide along the axis).
    pub fn motion(&self, q: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(self.axis.into_inner() * q),
                UnitQuaternion::identity(),
            ),
            _ => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axis, q),
            ),
        }
    }
}

/// A rigid body of the chain: one URDF link plus everything merged into it.
#[derive(Debug, Clone)]
pub struct Body {
    /// The URDF link that defines the body frame.
    pub name: String,
    /// Merged mass properties in the body frame.
    pub inertial: Inertial,
    /// Other URDF links rigidly merged into this body.
    pub merged: Vec<String>,
}

/// Options for [`ArmModel::from_urdf_file`].
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// The tip link; `None` picks the default tip (see [`ArmModel`]).
    pub tip: Option<String>,
    /// Gravity in the root frame (m/s²).
    pub gravity: Vector3<f64>,
    /// Give moving links without `<inertial>` a small default
    /// ([`DEFAULT_MISSING_MASS`], [`DEFAULT_MISSING_INERTIA`]) instead of failing.
    pub allow_missing_inertial: bool,
    /// Positions of moving joints off the chain (default 0), by joint name.
    pub locks: Vec<(String, f64)>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            tip: None,
            gravity: Vector3::from(DEFAULT_GRAVITY),
            allow_missing_inertial: false,
            locks: Vec::new(),
        }
    }
}

/// A validated serial arm in SI units.
///
/// `bodies[0]` is the fixed base (the root link and what is fixed to it);
/// `bodies[i + 1]` is carried by `joints[i]`. The default tip is the leaf link
/// that ends the longest chain of moving joints; when several leaves tie, the
/// load fails and lists them.
#[derive(Debug, Clone)]
pub struct ArmModel {
    /// The robot name in the URDF.
    pub name: String,
    /// Where the description came from (a file path or `<string>`).
    pub source: String,
    /// Moving joints in chain order, root first.
    pub joints: Vec<Joint>,
    /// The base and one body per joint.
    pub bodies: Vec<Body>,
    /// The tip link's name.
    pub tip: String,
    /// Pose of the tip link frame in the last body's frame.
    pub tool: Isometry3<f64>,
    /// Gravity in the root frame (m/s²).
    pub gravity: Vector3<f64>,
    /// What was ignored or assumed while loading.
    pub warnings: Vec<String>,
    /// Positions of the moving joints off the chain that the load locked
    /// ([`LoadOptions::locks`]); every other one is at 0.
    pub locks: Vec<(String, f64)>,
    /// The URDF text the model was read from, whatever its source (a file or
    /// a string), for readers that compile the description themselves (MuJoCo).
    pub description: std::sync::Arc<str>,
}

impl ArmModel {
    /// Loads and validates a URDF file.
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        options: &LoadOptions,
    ) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = read_bounded(path, &file)?;
        Self::from_urdf_str(&text, &file, options)
    }

    /// Loads and validates URDF text; `source` names it in errors.
    pub fn from_urdf_str(
        text: &str,
        source: &str,
        options: &LoadOptions,
    ) -> Result<Self, ModelError> {
        if text.len() as u64 > MAX_FILE_BYTES {
            return Err(ModelError::TooLarge {
                file: source.to_string(),
                size: text.len() as u64,
                limit: MAX_FILE_BYTES,
            });
        }
        let xml = scan_xml(text, source)?;
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Urdf {
            file: source.to_string(),
            message: e.to_string(),
        })?;
        Builder::new(&robot, &xml, source, options)?.build(text)
    }

    /// Number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The same arm under another gravity vector.
    #[must_use]
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Self {
        self.gravity = gravity;
        self
    }

    /// Total moving mass (kg), base excluded.
    pub fn moving_mass(&self) -> f64 {
        self.bodies[1..].iter().map(|b| b.inertial.mass).sum()
    }

    /// Checks that a joint vector has one value per moving joint.
    pub fn check_len(&self, what: &str, len: usize) -> Result<(), WrongLength> {
        check_len(what, len, self.dof())
    }
}

/// Reads a regular file of at most [`MAX_FILE_BYTES`] as UTF-8 text
/// (through [`crate::input::read_text`]); `file` names it in errors.
pub fn read_bounded(path: &Path, file: &str) -> Result<String, ModelError> {
    use crate::input::ReadError;
    let file = file.to_string();
    crate::input::read_text(path, MAX_FILE_BYTES).map_err(|e| match e {
        ReadError::Io { source, .. } => ModelError::Io { file, source },
        ReadError::NotAFile { kind, .. } => ModelError::NotAFile {
            file,
            kind: kind.to_string(),
        },
        ReadError::TooLarge { size, limit, .. } => ModelError::TooLarge { file, size, limit },
        ReadError::NotText { at, .. } => ModelError::Io {
            file,
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("not UTF-8 text (byte {at})"),
            ),
        },
    })
}

/// What the XML says that urdf-rs does not keep.
struct XmlFacts {
    links_with_inertial: HashSet<String>,
    ignored: Vec<String>,
    /// Where each `<link>` and `<joint>` starts (the last one of a name),
    /// keyed `link NAME` or `joint NAME`, and their children that errors
    /// point at, keyed `link NAME/mass` and so on.
    places: HashMap<String, (u32, u32)>,
}

impl XmlFacts {
    /// Where `kind` (link or joint) `name`'s child element `child` starts,
    /// or the element itself when it has no such child.
    fn place(&self, kind: &str, name: &str, child: &str) -> Place {
        let owner = format!("{kind} {name}");
        Place(
            self.places
                .get(&format!("{owner}/{child}"))
                .or_else(|| self.places.get(&owner))
                .copied(),
        )
    }
}

fn scan_xml(text: &str, source: &str) -> Result<XmlFacts, ModelError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        // An undeclared xacro prefix is an XML error; say what the file is.
        if let Some(at) = text.find("<xacro:") {
            let (line, column) = crate::quote::position_at(text, at);
            return urdf_check::xacro_error(source, line, column, "element <xacro:…>");
        }
        ModelError::xml(source, text, &e)
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(ModelError::Urdf {
            file: source.to_string(),
            message: format!(
                "the top element is <{}>, not <robot>",
                root.tag_name().name()
            ),
        });
    }
    urdf_check::check_document(&doc, source)?;
    let mut facts = XmlFacts {
        links_with_inertial: HashSet::new(),
        ignored: Vec::new(),
        places: HashMap::new(),
    };
    let mut counts: Vec<(&str, usize)> = Vec::new();
    // (key, byte offset, whether a later element of the key replaces it)
    let mut offsets: Vec<(String, usize, bool)> = Vec::new();
    for child in root.children().filter(|n| n.is_element()) {
        let tag = child.tag_name().name();
        if let ("link" | "joint", Some(name)) = (tag, child.attribute("name")) {
            offsets.push((format!("{tag} {name}"), child.range().start, true));
            for sub in child.descendants().filter(|n| n.is_element()) {
                let key = format!("{tag} {name}/{}", sub.tag_name().name());
                offsets.push((key, sub.range().start, false));
            }
        }
        match tag {
            "link" => {
                if child.children().any(|n| n.has_tag_name("inertial"))
                    && let Some(name) = child.attribute("name")
                {
                    facts.links_with_inertial.insert(name.to_string());
                }
                // One line a link, each file once: a visual and a collision
                // mesh are usually the same file.
                let mut files: Vec<&str> = Vec::new();
                for geom in child.descendants().filter(|n| n.has_tag_name("mesh")) {
                    let file = geom.attribute("filename").unwrap_or("?");
                    if !files.contains(&file) {
                        files.push(file);
                    }
                }
                if !files.is_empty() {
                    facts.ignored.push(format!(
                        "link '{}': {} '{}' ignored (dynamics uses the inertials only)",
                        child.attribute("name").unwrap_or("?"),
                        if files.len() == 1 { "mesh" } else { "meshes" },
                        files.join("', '")
                    ));
                }
            }
            "joint" => {
                let name = child.attribute("name").unwrap_or("?");
                for sub in ["mimic", "safety_controller", "calibration"] {
                    if child.children().any(|n| n.has_tag_name(sub)) {
                        facts
                            .ignored
                            .push(format!("joint '{name}': <{sub}> ignored"));
                    }
                }
            }
            "material" => {}
            other => match counts.iter_mut().find(|(t, _)| *t == other) {
                Some((_, n)) => *n += 1,
                None => counts.push((other, 1)),
            },
        }
    }
    for (tag, n) in counts {
        facts
            .ignored
            .push(format!("{n} <{tag}> element(s) ignored"));
    }
    facts.places = line_columns(text, offsets);
    Ok(facts)
}

/// The line and column (from 1, columns in characters) of each key's byte
/// offset into `text`, in one pass over the text. A key seen twice keeps
/// its first offset, or its last where the entry says it replaces.
fn line_columns(
    text: &str,
    mut offsets: Vec<(String, usize, bool)>,
) -> HashMap<String, (u32, u32)> {
    offsets.sort_by_key(|o| o.1);
    let mut places = HashMap::new();
    let (mut line, mut column) = (1u32, 1u32);
    let mut chars = text.char_indices().peekable();
    for (key, offset, replaces) in offsets {
        while let Some(&(i, c)) = chars.peek() {
            if i >= offset {
                break;
            }
            if c == '\n' {
                line = line.saturating_add(1);
                column = 1;
            } else {
                column = column.saturating_add(1);
            }
            chars.next();
        }
        if replaces {
            places.insert(key, (line, column));
        } else {
            places.entry(key).or_insert((line, column));
        }
    }
    places
}

/// One URDF joint as the tree walk needs it.
struct Edge<'a> {
    joint: &'a urdf_rs::Joint,
    child: &'a str,
}

struct Builder<'a> {
    robot: &'a urdf_rs::Robot,
    xml: &'a XmlFacts,
    file: String,
    options: &'a LoadOptions,
    links: HashMap<&'a str, &'a urdf_rs::Link>,
    children: HashMap<&'a str, Vec<Edge<'a>>>,
    parent: HashMap<&'a str, &'a urdf_rs::Joint>,
    root: &'a str,
    warnings: Vec<String>,
    /// The links merged into the body being built, with their own tensors,
    /// judged when the body is closed ([`inertia_rule`]).
    parts: Vec<(&'a str, Matrix3<f64>)>,
}

impl<'a> Builder<'a> {
    fn new(
        robot: &'a urdf_rs::Robot,
        xml: &'a XmlFacts,
        file: &str,
        options: &'a LoadOptions,
    ) -> Result<Self, ModelError> {
        let file = file.to_string();
        if robot.links.is_empty() {
            return Err(ModelError::NoLinks { file });
        }
        let mut links = HashMap::new();
        for link in &robot.links {
            if links.insert(link.name.as_str(), link).is_some() {
                return Err(ModelError::DuplicateLink {
                    file,
                    at: xml.place("link", &link.name, ""),
                    link: link.name.clone(),
                });
            }
        }
        let mut children: HashMap<&str, Vec<Edge>> = HashMap::new();
        let mut parent: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        for joint in &robot.joints {
            for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
                if !links.contains_key(link.as_str()) {
                    return Err(ModelError::MissingLink {
                        file,
                        at: xml.place("joint", &joint.name, role),
                        joint: joint.name.clone(),
                        role,
                        link: link.clone(),
                    });
                }
            }
            if let Some(first) = parent.insert(joint.child.link.as_str(), joint) {
                return Err(ModelError::SeveralParents {
                    file,
                    at: xml.place("joint", &joint.name, "child"),
                    link: joint.child.link.clone(),
                    joints: vec![first.name.clone(), joint.name.clone()],
                });
            }
            children
                .entry(joint.parent.link.as_str())
                .or_default()
                .push(Edge {
                    joint,
                    child: joint.child.link.as_str(),
                });
        }
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !parent.contains_key(l))
            .collect();
        let root = match roots.as_slice() {
            [one] => *one,
            [] => {
                return Err(ModelError::Cycle {
                    file,
                    at: robot
                        .links
                        .first()
                        .map_or(Place::default(), |l| xml.place("link", &l.name, "")),
                    link: robot
                        .links
                        .first()
                        .map(|l| l.name.clone())
                        .unwrap_or_default(),
                });
            }
            many => {
                return Err(ModelError::SeveralRoots {
                    file,
                    roots: many.iter().map(|s| s.to_string()).collect(),
                });
            }
        };
        let builder = Builder {
            robot,
            xml,
            file,
            options,
            links,
            children,
            parent,
            root,
            warnings: xml.ignored.clone(),
            parts: Vec::new(),
        };
        builder.check_cycles()?;
        Ok(builder)
    }

    /// With one parent per link and one root, a link not reached from the root lies on a cycle.
    fn check_cycles(&self) -> Result<(), ModelError> {
        let mut seen = HashSet::from([self.root]);
        let mut stack = vec![self.root];
        while let Some(link) = stack.pop() {
            for edge in self.children.get(link).into_iter().flatten() {
                if seen.insert(edge.child) {
                    stack.push(edge.child);
                }
            }
        }
        match self
            .robot
            .links
            .iter()
            .find(|l| !seen.contains(l.name.as_str()))
        {
            Some(link) => Err(ModelError::Cycle {
                file: self.file.clone(),
                at: self.xml.place("link", &link.name, ""),
                link: link.name.clone(),
            }),
            None => Ok(()),
        }
    }

    fn is_moving(joint: &urdf_rs::Joint) -> bool {
        !matches!(joint.joint_type, urdf_rs::JointType::Fixed)
    }

    /// For every link reached from the root, without recursion: the number of
    /// moving joints above it, the number of joints above it, and the body it
    /// rides on (the child link of the nearest moving joint above, or the root).
    fn depths(&self) -> HashMap<&'a str, (usize, usize, &'a str)> {
        let mut depth = HashMap::from([(self.root, (0, 0, self.root))]);
        let mut stack = vec![self.root];
        while let Some(link) = stack.pop() {
            let (moving, all, body) = depth[link];
            for edge in self.children.get(link).into_iter().flatten() {
                let entry = if Self::is_moving(edge.joint) {
                    (moving + 1, all + 1, edge.child)
                } else {
                    (moving, all + 1, body)
                };
                depth.insert(edge.child, entry);
                stack.push(edge.child);
            }
        }
        depth
    }

    /// The `--tip`, or the default: the leaf that ends the longest chain of
    /// moving joints. Leaves that differ only by fixed joints (they ride on
    /// one body) are one candidate: the deepest is taken, with a warning.
    fn choose_tip(&mut self) -> Result<&'a str, ModelError> {
        if let Some(tip) = &self.options.tip {
            return self
                .links
                .get_key_value(tip.as_str())
                .map(|(k, _)| *k)
                .ok_or_else(|| ModelError::UnknownTip {
                    file: self.file.clone(),
                    tip: tip.clone(),
                });
        }
        let depth = self.depths();
        let leaves: Vec<(&str, (usize, usize, &str))> = self
            .robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !self.children.contains_key(l))
            .filter_map(|l| depth.get(l).map(|d| (l, *d)))
            .filter(|(_, (moving, _, _))| *moving > 0)
            .collect();
        let deepest = leaves.iter().map(|(_, d)| d.0).max().unwrap_or(0);
        let candidates: Vec<(&str, usize, &str)> = leaves
            .iter()
            .filter(|(_, d)| d.0 == deepest)
            .map(|(l, d)| (*l, d.1, d.2))
            .collect();
        let Some(&(_, _, body)) = candidates.first() else {
            return Err(ModelError::NoMovingJoint {
                file: self.file.clone(),
                tip: self.root.to_string(),
            });
        };
        if candidates.iter().any(|c| c.2 != body) {
            let leaves: Vec<&str> = candidates.iter().map(|c| c.0).collect();
            let branch = self.branch_point(&leaves);
            return Err(ModelError::AmbiguousTip {
                file: self.file.clone(),
                candidates: leaves.iter().map(|l| l.to_string()).collect(),
                branch: branch.to_string(),
                below: self.moving_below(branch),
            });
        }
        // The first of the deepest, in document order.
        let most = candidates.iter().map(|c| c.1).max().unwrap_or(0);
        let tip = candidates
            .iter()
            .find(|c| c.1 == most)
            .map_or(body, |c| c.0);
        if candidates.len() > 1 {
            let others: Vec<&str> = candidates
                .iter()
                .map(|c| c.0)
                .filter(|l| *l != tip)
                .collect();
            self.warnings.push(format!(
                "default tip '{tip}': the leaf links {others:?} differ from it only by fixed joints on body '{body}'; took the deepest (choose another with --tip)"
            ));
        }
        Ok(tip)
    }

    /// The deepest link on every one of `leaves`' chains from the root.
    fn branch_point(&self, leaves: &[&'a str]) -> &'a str {
        let chains: Vec<Vec<&'a str>> = leaves
            .iter()
            .map(|leaf| {
                std::iter::once(self.root)
                    .chain(self.path_to(leaf).iter().map(|j| j.child.link.as_str()))
                    .collect()
            })
            .collect();
        let mut branch = self.root;
        for (k, link) in chains.first().into_iter().flatten().enumerate() {
            if chains.iter().all(|c| c.get(k) == Some(link)) {
                branch = link;
            } else {
                break;
            }
        }
        branch
    }

    /// The moving joints in the subtree below `link`, document order.
    fn moving_below(&self, link: &'a str) -> Vec<String> {
        let mut inside = HashSet::from([link]);
        let mut stack = vec![link];
        while let Some(l) = stack.pop() {
            for edge in self.children.get(l).into_iter().flatten() {
                if inside.insert(edge.child) {
                    stack.push(edge.child);
                }
            }
        }
        self.robot
            .joints
            .iter()
            .filter(|j| Self::is_moving(j) && inside.contains(j.parent.link.as_str()))
            .map(|j| j.name.clone())
            .collect()
    }

    /// The joints from the root to `tip`, root first.
    fn path_to(&self, tip: &'a str) -> Vec<&'a urdf_rs::Joint> {
        let mut path = Vec::new();
        let mut link = tip;
        while let Some(j) = self.parent.get(link) {
            path.push(*j);
            link = j.parent.link.as_str();
        }
        path.reverse();
        path
    }

    /// A link's mass properties in its frame; its tensor is kept in
    /// `parts` for the judgement of the body it joins.
    fn link_inertial(
        &mut self,
        name: &'a str,
        moving_primary: bool,
    ) -> Result<Inertial, ModelError> {
        let link = self.links[name];
        if !self.xml.links_with_inertial.contains(name) {
            if !moving_primary {
                return Ok(Inertial::zero());
            }
            if !self.options.allow_missing_inertial {
                return Err(ModelError::MissingInertial {
                    file: self.file.clone(),
                    at: self.xml.place("link", name, ""),
                    link: name.to_string(),
                });
            }
            return Ok(Inertial {
                mass: DEFAULT_MISSING_MASS,
                com: Vector3::zeros(),
                inertia: Matrix3::identity() * DEFAULT_MISSING_INERTIA,
            });
        }
        let i = &link.inertial;
        let m = i.mass.value;
        if !m.is_finite() || m < 0.0 || (moving_primary && m <= 0.0) {
            return Err(ModelError::BadMass {
                file: self.file.clone(),
                at: self.xml.place("link", name, "mass"),
                link: name.to_string(),
                mass: m,
            });
        }
        let t = &i.inertia;
        let local = Matrix3::new(
            t.ixx, t.ixy, t.ixz, //
            t.ixy, t.iyy, t.iyz, //
            t.ixz, t.iyz, t.izz,
        );
        if !local.iter().all(|v| v.is_finite()) {
            return Err(self.bad_inertia(
                name,
                inertia_rule::Violation {
                    flaw: inertia_rule::Flaw::NotDefinite,
                    moments: inertia_rule::principal_moments(&local),
                    size: f64::NAN,
                    relative: f64::NAN,
                }
                .describe(),
            ));
        }
        self.parts.push((name, local));
        let pose = pose_to_isometry(&i.origin);
        Ok(Inertial {
            mass: m,
            com: Vector3::zeros(),
            inertia: local,
        }
        .transformed(&pose))
    }

    /// The unit axis. Far from 1 it is scaled by its largest component before
    /// the norm is taken, so that `0 1e300 1e300` (whose plain norm overflows) and
    /// `1e-200 0 0` (whose square underflows) are the directions they state;
    /// only an axis with no non-zero component is zero-length.
    fn axis(&self, joint: &urdf_rs::Joint) -> Result<Unit<Vector3<f64>>, ModelError> {
        let [x, y, z] = joint.axis.xyz.0;
        let v = Vector3::new(x, y, z);
        let largest = v.amax();
        if !(largest > 0.0 && largest.is_finite()) {
            return Err(ModelError::ZeroAxis {
                file: self.file.clone(),
                at: self.xml.place("joint", &joint.name, "axis"),
                joint: joint.name.clone(),
                axis: [x, y, z],
            });
        }
        // Scale only where the plain norm could overflow or underflow, so
        // that ordinary axes normalise exactly as before.
        let v = if (1e-150..1e150).contains(&largest) {
            v
        } else {
            v / largest
        };
        Ok(Unit::new_normalize(v))
    }

    fn kind(&self, joint: &urdf_rs::Joint) -> Result<JointKind, ModelError> {
        use urdf_rs::JointType as T;
        match joint.joint_type {
            T::Revolute => Ok(JointKind::Revolute),
            T::Continuous => Ok(JointKind::Continuous),
            T::Prismatic => Ok(JointKind::Prismatic),
            ref other => Err(ModelError::UnsupportedJoint {
                file: self.file.clone(),
                at: self.xml.place("joint", &joint.name, ""),
                joint: joint.name.clone(),
                kind: format!("{other:?}").to_lowercase(),
            }),
        }
    }

    fn lock_value(&self, joint: &urdf_rs::Joint) -> f64 {
        self.options
            .locks
            .iter()
            .find(|(n, _)| *n == joint.name)
            .map_or(0.0, |(_, v)| *v)
    }

    /// Pose of a joint's child frame in its parent frame, moving joints off the chain at their lock value.
    fn off_chain_transform(&self, joint: &urdf_rs::Joint) -> Result<Isometry3<f64>, ModelError> {
        let origin = pose_to_isometry(&joint.origin);
        if !Self::is_moving(joint) {
            return Ok(origin);
        }
        let q = self.lock_value(joint);
        let axis = self.axis(joint)?;
        let j = Joint {
            name: joint.name.clone(),
            kind: self.kind(joint)?,
            origin,
            axis,
            limits: Limits {
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                velocity: f64::INFINITY,
                effort: f64::INFINITY,
            },
            damping: 0.0,
            friction: 0.0,
        };
        Ok(j.transform(q))
    }

    /// Merges into `body` every link hanging off `link` except along `skip`,
    /// depth first in document order, without recursion (a branch may hold
    /// thousands of links).
    fn absorb_subtree(
        &mut self,
        body: &mut Body,
        link: &'a str,
        pose: Isometry3<f64>,
        skip: Option<&'a str>,
    ) -> Result<(), ModelError> {
        // Each entry: a link, its pose in the body frame, the edge to skip, the next edge to visit.
        let mut stack = vec![(link, pose, skip, 0usize)];
        while let Some(top) = stack.last_mut() {
            let (link, pose, skip) = (top.0, top.1, top.2);
            let edges = self.children.get(link).map_or(&[][..], Vec::as_slice);
            let next = edges
                .iter()
                .enumerate()
                .skip(top.3)
                .find(|(_, e)| Some(e.joint.name.as_str()) != skip)
                .map(|(k, e)| (k, e.joint, e.child));
            let Some((k, joint, child)) = next else {
                stack.pop();
                continue;
            };
            top.3 = k + 1;
            if Self::is_moving(joint) {
                self.warnings.push(format!(
                    "joint '{}' is off the chain: locked at {} and link '{}' counted as rigidly attached mass",
                    joint.name,
                    self.lock_value(joint),
                    child
                ));
            }
            let child_pose = pose * self.off_chain_transform(joint)?;
            let inertial = self.link_inertial(child, false)?;
            body.inertial = body.inertial.combined(&inertial.transformed(&child_pose));
            body.merged.push(child.to_string());
            stack.push((child, child_pose, None, 0));
        }
        Ok(())
    }

    fn build(mut self, text: &str) -> Result<ArmModel, ModelError> {
        let g = self.options.gravity;
        if g.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::BadGravity {
                file: self.file.clone(),
                gravity: [g.x, g.y, g.z],
            });
        }
        for (name, value) in &self.options.locks {
            if !self.robot.joints.iter().any(|j| &j.name == name) {
                return Err(ModelError::UnknownJoint {
                    file: self.file.clone(),
                    joint: name.clone(),
                });
            }
            if !value.is_finite() {
                return Err(ModelError::BadLock {
                    file: self.file.clone(),
                    joint: name.clone(),
                    value: *value,
                });
            }
        }
        let tip = self.choose_tip()?;
        let path = self.path_to(tip);
        let count = path.iter().filter(|j| Self::is_moving(j)).count();
        if count > MAX_DOF {
            return Err(ModelError::TooManyJoints {
                file: self.file.clone(),
                tip: tip.to_string(),
                count,
                limit: MAX_DOF,
            });
        }
        if let Some(j) = path
            .iter()
            .find(|j| Self::is_moving(j) && self.options.locks.iter().any(|(n, _)| *n == j.name))
        {
            return Err(ModelError::LockOnChain {
                file: self.file.clone(),
                joint: j.name.clone(),
                tip: tip.to_string(),
            });
        }
        if !path.iter().any(|j| Self::is_moving(j)) {
            return Err(ModelError::NoMovingJoint {
                file: self.file.clone(),
                tip: tip.to_string(),
            });
        }
        let mut joints = Vec::new();
        let mut bodies = Vec::new();
        // The base: the root link and every fixed link up to the first moving joint.
        let mut body = Body {
            name: self.root.to_string(),
            inertial: self.link_inertial(self.root, false)?,
            merged: Vec::new(),
        };
        let mut pose = Isometry3::identity();
        let mut link = self.root;
        for &joint in &path {
            if Self::is_moving(joint) {
                // Close the current body: everything off the chain at `link`.
                self.absorb_subtree(&mut body, link, pose, Some(joint.name.as_str()))?;
                self.judge_body(&body, !bodies.is_empty())?;
                bodies.push(body);
                let origin = pose * pose_to_isometry(&joint.origin);
                joints.push(self.chain_joint(joint, origin)?);
                let child = joint.child.link.as_str();
                body = Body {
                    name: child.to_string(),
                    inertial: self.link_inertial(child, true)?,
                    merged: Vec::new(),
                };
                pose = Isometry3::identity();
                link = child;
            } else {
                // A fixed joint on the chain: the child joins the current body.
                self.absorb_subtree(&mut body, link, pose, Some(joint.name.as_str()))?;
                pose *= pose_to_isometry(&joint.origin);
                link = joint.child.link.as_str();
                let inertial = self.link_inertial(link, false)?;
                body.inertial = body.inertial.combined(&inertial.transformed(&pose));
                body.merged.push(link.to_string());
            }
        }
        self.absorb_subtree(&mut body, link, pose, None)?;
        self.judge_body(&body, true)?;
        bodies.push(body);
        self.check_finite(&joints, &bodies, &pose)?;
        Ok(ArmModel {
            name: self.robot.name.clone(),
            source: self.file.clone(),
            joints,
            bodies,
            tip: tip.to_string(),
            tool: pose,
            gravity: self.options.gravity,
            warnings: self.warnings,
            locks: self.options.locks.clone(),
            description: text.into(),
        })
    }

    fn bad_inertia(&self, link: &str, reason: String) -> ModelError {
        ModelError::BadInertia {
            file: self.file.clone(),
            at: self.xml.place("link", link, "inertia"),
            link: link.to_string(),
            reason,
        }
    }

    /// Judges the tensors of the links merged into `body` against its merged
    /// tensor, and that tensor itself when the body `moves` (the rule of
    /// [`inertia_rule`]); a negligible flaw becomes a warning.
    fn judge_body(&mut self, body: &Body, moves: bool) -> Result<(), ModelError> {
        use inertia_rule::Verdict;
        let merged = &body.inertial.inertia;
        for (link, own) in std::mem::take(&mut self.parts) {
            match inertia_rule::judge_link(&own, merged) {
                Verdict::Holds => {}
                Verdict::Warning(v) => self.warnings.push(format!(
                    "link '{link}': inertia {}; {}",
                    v.describe(),
                    v.why_tiny(&body.name)
                )),
                Verdict::Error(v) => return Err(self.bad_inertia(link, v.describe())),
            }
        }
        if moves
            && let Verdict::Error(v) | Verdict::Warning(v) = inertia_rule::judge_moving_body(merged)
        {
            let reason = if body.merged.is_empty() {
                v.describe()
            } else {
                format!(
                    "merged with links {:?}, as the dynamics sees it, is {}",
                    body.merged,
                    v.describe()
                )
            };
            return Err(self.bad_inertia(&body.name, reason));
        }
        Ok(())
    }

    /// Every number is finite as it enters; their sums and products can still
    /// overflow (two masses of 1e308 kg, an origin at 1e308 m composed twice).
    fn check_finite(
        &self,
        joints: &[Joint],
        bodies: &[Body],
        tool: &Isometry3<f64>,
    ) -> Result<(), ModelError> {
        let pose_ok = |p: &Isometry3<f64>| {
            p.translation.vector.iter().all(|v| v.is_finite())
                && p.rotation.coords.iter().all(|v| v.is_finite())
        };
        let overflow = |what: String| ModelError::Overflow {
            file: self.file.clone(),
            what,
        };
        if let Some(j) = joints.iter().find(|j| !pose_ok(&j.origin)) {
            return Err(overflow(format!("the origin of joint '{}'", j.name)));
        }
        if let Some(b) = bodies.iter().find(|b| {
            let i = &b.inertial;
            !(i.mass.is_finite()
                && i.com.iter().all(|v| v.is_finite())
                && i.inertia.iter().all(|v| v.is_finite()))
        }) {
            return Err(overflow(format!(
                "the merged inertial of link '{}'",
                b.name
            )));
        }
        if !pose_ok(tool) {
            return Err(overflow("the tool pose".to_string()));
        }
        Ok(())
    }

    fn chain_joint(
        &self,
        joint: &urdf_rs::Joint,
        origin: Isometry3<f64>,
    ) -> Result<Joint, ModelError> {
        let kind = self.kind(joint)?;
        let axis = self.axis(joint)?;
        let l = &joint.limit;
        let (lower, upper) = match kind {
            JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            // urdf-rs's default when <limit> or its bounds are absent: probably unset (lint warns).
            _ if l.lower == 0.0 && l.upper == 0.0 => (f64::NEG_INFINITY, f64::INFINITY),
            _ => (l.lower, l.upper),
        };
        if lower > upper {
            return Err(ModelError::BadLimits {
                file: self.file.clone(),
                at: self.xml.place("joint", &joint.name, "limit"),
                joint: joint.name.clone(),
                lower,
                upper,
            });
        }
        let positive_or_inf = |v: f64| if v > 0.0 { v } else { f64::INFINITY };
        let (damping, friction) = joint
            .dynamics
            .as_ref()
            .map_or((0.0, 0.0), |d| (d.damping, d.friction));
        for (what, value) in [("damping", damping), ("friction", friction)] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(ModelError::BadDynamics {
                    file: self.file.clone(),
                    at: self.xml.place("joint", &joint.name, "dynamics"),
                    joint: joint.name.clone(),
                    what,
                    value,
                });
            }
        }
        Ok(Joint {
            name: joint.name.clone(),
            kind,
            origin,
            axis,
            limits: Limits {
                lower,
                upper,
                velocity: positive_or_inf(l.velocity),
                effort: positive_or_inf(l.effort),
            },
            damping,
            friction,
        })
    }
}

/// URDF `<origin xyz rpy>` as an isometry (rpy: fixed-axis roll, pitch, yaw).
pub fn pose_to_isometry(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [r, p, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, yaw),
    )
}
