//! Our own pass over the parsed XML before urdf-rs sees it.
//!
//! urdf-rs reports errors without the element, link, joint or line
//! ("invalid float literal", "missing field `mass`"), reads `"1 abc 2 3"` as
//! `[1, 2, 3]`, accepts NaN and infinity, and recurses once per nested element
//! (a document nested 20,000 deep overflows its stack). This pass checks every
//! element and attribute urdf-rs would read, in the same shapes, and names the
//! element, the link or joint that holds it, and its line:column. urdf-rs is
//! only given documents that passed.

use roxmltree::{Document, Node};

use crate::model::ModelError;

/// Deepest element nesting accepted. A URDF needs 5 levels
/// (robot > link > visual > geometry > mesh); vendor extensions such as
/// `<gazebo>` plugins add a few more.
pub const MAX_XML_DEPTH: usize = 256;

/// The xacro namespace; an element or attribute in it means the file was not expanded.
const XACRO_NAMESPACE: &str = "http://www.ros.org/wiki/xacro";

/// The joint types a URDF may name.
const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// The URDF version that `<robot version>` declares (1.0 when absent or
/// malformed, as urdf-rs and urdfdom read it).
#[derive(Clone, Copy, PartialEq, PartialOrd)]
struct Version(u32, u32);

/// Where the pass is: the file, the document and the element that owns what is checked.
struct Checker<'a, 'input> {
    file: &'a str,
    doc: &'a Document<'input>,
    version: Version,
}

/// A checked `<robot>` passes; otherwise the first offence, with its place.
pub(super) fn check_document(doc: &Document, file: &str) -> Result<(), ModelError> {
    check_depth_and_xacro(doc, file)?;
    let root = doc.root_element();
    let version = root
        .attribute("version")
        .and_then(|v| {
            let (major, minor) = v.trim().split_once('.')?;
            Some(Version(major.parse().ok()?, minor.parse().ok()?))
        })
        .unwrap_or(Version(1, 0));
    let checker = Checker { file, doc, version };
    for child in root.children().filter(Node::is_element) {
        match child.tag_name().name() {
            "link" => checker.link(child)?,
            "joint" => checker.joint(child)?,
            "material" => checker.material(child, "<robot>")?,
            _ => {}
        }
    }
    Ok(())
}

/// The file name with `.xacro` replaced by `.urdf`, for the hint.
fn expanded_name(file: &str) -> String {
    let stem = file.strip_suffix(".xacro").unwrap_or(file);
    if stem.ends_with(".urdf") {
        stem.to_string()
    } else {
        format!("{stem}.urdf")
    }
}

/// The xacro error at byte `at` of the text, naming what gave it away.
pub(super) fn xacro_error(file: &str, line: u32, column: u32, found: &str) -> ModelError {
    ModelError::Xacro {
        file: file.to_string(),
        line,
        column,
        found: found.to_string(),
        expanded: expanded_name(file),
    }
}

/// Walks the document without recursion: rejects nesting deeper than
/// [`MAX_XML_DEPTH`] and any trace of unexpanded xacro.
fn check_depth_and_xacro(doc: &Document, file: &str) -> Result<(), ModelError> {
    for node in doc.root().descendants().filter(Node::is_element) {
        // Ancestors are counted up to one past the limit: O(elements × limit) at most.
        let depth = node
            .ancestors()
            .filter(Node::is_element)
            .take(MAX_XML_DEPTH + 1)
            .count();
        // Positions are looked up only for an error: each lookup scans the text.
        let pos = || doc.text_pos_at(node.range().start);
        if depth > MAX_XML_DEPTH {
            let pos = pos();
            return Err(ModelError::TooDeep {
                file: file.to_string(),
                line: pos.row,
                column: pos.col,
                limit: MAX_XML_DEPTH,
            });
        }
        if node.tag_name().namespace() == Some(XACRO_NAMESPACE) {
            let pos = pos();
            return Err(xacro_error(
                file,
                pos.row,
                pos.col,
                &format!("element <xacro:{}>", node.tag_name().name()),
            ));
        }
        for attr in node.attributes() {
            if attr.namespace() == Some(XACRO_NAMESPACE)
                || attr.value().contains("${")
                || attr.value().contains("$(")
            {
                let pos = doc.text_pos_at(attr.range().start);
                return Err(xacro_error(
                    file,
                    pos.row,
                    pos.col,
                    &format!("{}=\"{}\"", attr.name(), crate::quote::Shown(attr.value())),
                ));
            }
        }
    }
    Ok(())
}

impl Checker<'_, '_> {
    fn error(&self, node: Node, owner: &str, message: String) -> ModelError {
        let pos = self.doc.text_pos_at(node.range().start);
        ModelError::Element {
            file: self.file.to_string(),
            line: pos.row,
            column: pos.col,
            owner: owner.to_string(),
            element: node.tag_name().name().to_string(),
            message,
        }
    }

    /// The one child element `tag` of `node`, if any; two are an error.
    fn at_most_one<'n, 'i>(
        &self,
        node: Node<'n, 'i>,
        tag: &str,
        owner: &str,
    ) -> Result<Option<Node<'n, 'i>>, ModelError> {
        let mut found = node.children().filter(|n| n.has_tag_name(tag));
        let first = found.next();
        if let Some(second) = found.next() {
            let pos = self.doc.text_pos_at(second.range().start);
            return Err(self.error(
                node,
                owner,
                format!(
                    "has two <{tag}> elements (the second at line {}:{}); it takes at most one",
                    pos.row, pos.col
                ),
            ));
        }
        Ok(first)
    }

    /// The one child element `tag` of `node`, which must be there.
    fn exactly_one<'n, 'i>(
        &self,
        node: Node<'n, 'i>,
        tag: &str,
        owner: &str,
    ) -> Result<Node<'n, 'i>, ModelError> {
        self.at_most_one(node, tag, owner)?
            .ok_or_else(|| self.error(node, owner, format!("needs a <{tag}> element")))
    }

    /// A required attribute.
    fn required<'n>(
        &self,
        node: Node<'n, '_>,
        attr: &str,
        owner: &str,
    ) -> Result<&'n str, ModelError> {
        node.attribute(attr)
            .ok_or_else(|| self.error(node, owner, format!("needs the attribute {attr}")))
    }

    /// The `N` finite numbers of attribute `attr`, separated by white space;
    /// `None` when the attribute is absent.
    fn numbers<const N: usize>(
        &self,
        node: Node,
        attr: &str,
        owner: &str,
    ) -> Result<Option<[f64; N]>, ModelError> {
        let Some(text) = node.attribute(attr) else {
            return Ok(None);
        };
        let mut values = [0.0; N];
        let mut count = 0;
        let (text, full) = (crate::quote::Shown(text), text);
        for token in full.split_whitespace() {
            let token = crate::quote::Shown(token);
            let value: f64 = token.0.parse().map_err(|_| {
                self.error(
                    node,
                    owner,
                    format!("{attr}=\"{text}\": '{token}' is not a number"),
                )
            })?;
            if !value.is_finite() {
                return Err(self.error(
                    node,
                    owner,
                    format!("{attr}=\"{text}\": {token} is not a finite number"),
                ));
            }
            if count < N {
                values[count] = value;
            }
            count += 1;
        }
        if count != N {
            let what = if N == 1 {
                "one number".to_string()
            } else {
                format!("{N} numbers")
            };
            return Err(self.error(
                node,
                owner,
                format!("{attr}=\"{text}\" has {count} number(s); it needs {what}"),
            ));
        }
        Ok(Some(values))
    }

    /// An optional attribute holding one finite number.
    fn number(&self, node: Node, attr: &str, owner: &str) -> Result<Option<f64>, ModelError> {
        Ok(self.numbers::<1>(node, attr, owner)?.map(|[v]| v))
    }

    /// A required attribute holding one finite number.
    fn required_number(&self, node: Node, attr: &str, owner: &str) -> Result<f64, ModelError> {
        self.number(node, attr, owner)?
            .ok_or_else(|| self.error(node, owner, format!("needs the attribute {attr}")))
    }

    /// `<origin xyz rpy>` (and `quat_xyzw` from URDF 1.1 on).
    fn origin(&self, parent: Node, owner: &str) -> Result<(), ModelError> {
        let Some(origin) = self.at_most_one(parent, "origin", owner)? else {
            return Ok(());
        };
        self.numbers::<3>(origin, "xyz", owner)?;
        let rpy = self.numbers::<3>(origin, "rpy", owner)?;
        if self.version >= Version(1, 1) {
            let quat = self.numbers::<4>(origin, "quat_xyzw", owner)?;
            if rpy.is_some() && quat.is_some() {
                return Err(self.error(
                    origin,
                    owner,
                    "gives both rpy and quat_xyzw; use one or the other".to_string(),
                ));
            }
        }
        Ok(())
    }

    fn link(&self, link: Node) -> Result<(), ModelError> {
        let name = self.required(link, "name", "<robot>")?;
        let owner = format!("link '{name}'");
        if let Some(inertial) = self.at_most_one(link, "inertial", &owner)? {
            self.origin(inertial, &owner)?;
            let mass = self.exactly_one(inertial, "mass", &owner)?;
            self.required_number(mass, "value", &owner)?;
            let inertia = self.exactly_one(inertial, "inertia", &owner)?;
            for attr in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
                self.required_number(inertia, attr, &owner)?;
            }
        }
        for shape in link
            .children()
            .filter(|n| n.has_tag_name("visual") || n.has_tag_name("collision"))
        {
            self.origin(shape, &owner)?;
            self.geometry(self.exactly_one(shape, "geometry", &owner)?, &owner)?;
            if shape.has_tag_name("visual")
                && let Some(material) = self.at_most_one(shape, "material", &owner)?
            {
                self.material(material, &owner)?;
            }
        }
        Ok(())
    }

    /// From URDF 1.2 on, shape dimensions must be positive (urdf-rs rejects others).
    fn dimensions<const N: usize>(
        &self,
        shape: Node,
        attr: &str,
        owner: &str,
    ) -> Result<(), ModelError> {
        let values = self
            .numbers::<N>(shape, attr, owner)?
            .ok_or_else(|| self.error(shape, owner, format!("needs the attribute {attr}")))?;
        if self.version >= Version(1, 2) && values.iter().any(|v| *v <= 0.0) {
            return Err(self.error(shape, owner, format!("{attr}={values:?} must be positive")));
        }
        Ok(())
    }

    fn geometry(&self, geometry: Node, owner: &str) -> Result<(), ModelError> {
        let shapes: Vec<Node> = geometry.children().filter(Node::is_element).collect();
        let [shape] = shapes.as_slice() else {
            return Err(self.error(
                geometry,
                owner,
                format!(
                    "holds {} elements; it needs exactly one of <box>, <cylinder>, <capsule>, <sphere>, <mesh>",
                    shapes.len()
                ),
            ));
        };
        let shape = *shape;
        match shape.tag_name().name() {
            "box" => self.dimensions::<3>(shape, "size", owner)?,
            "cylinder" | "capsule" => {
                self.dimensions::<1>(shape, "radius", owner)?;
                self.dimensions::<1>(shape, "length", owner)?;
            }
            "sphere" => self.dimensions::<1>(shape, "radius", owner)?,
            "mesh" => {
                self.required(shape, "filename", owner)?;
                self.numbers::<3>(shape, "scale", owner)?;
            }
            other => {
                return Err(self.error(
                    shape,
                    owner,
                    format!(
                        "<{other}> is not a geometry; use <box>, <cylinder>, <capsule>, <sphere> or <mesh>"
                    ),
                ));
            }
        }
        Ok(())
    }

    fn material(&self, material: Node, owner: &str) -> Result<(), ModelError> {
        self.required(material, "name", owner)?;
        if let Some(color) = self.at_most_one(material, "color", owner)? {
            self.required(color, "rgba", owner)?;
            self.numbers::<4>(color, "rgba", owner)?;
        }
        // A `<texture/>` without a filename is no image: urdfdom and
        // Pinocchio read the material without one (the reader fills the
        // attribute in for urdf-rs, [`texture_filenames`]).
        self.at_most_one(material, "texture", owner)?;
        Ok(())
    }

    fn joint(&self, joint: Node) -> Result<(), ModelError> {
        let name = self.required(joint, "name", "<robot>")?;
        let owner = format!("joint '{name}'");
        let kind = self.required(joint, "type", &owner)?;
        if !JOINT_TYPES.contains(&kind) {
            return Err(self.error(
                joint,
                &owner,
                format!(
                    "type=\"{kind}\" is not a joint type ({})",
                    JOINT_TYPES.join(", ")
                ),
            ));
        }
        self.origin(joint, &owner)?;
        for role in ["parent", "child"] {
            let end = self.exactly_one(joint, role, &owner)?;
            self.required(end, "link", &owner)?;
        }
        if let Some(axis) = self.at_most_one(joint, "axis", &owner)? {
            self.required(axis, "xyz", &owner)?;
            self.numbers::<3>(axis, "xyz", &owner)?;
        }
        if let Some(limit) = self.at_most_one(joint, "limit", &owner)? {
            let since_1_2 = ["acceleration", "deceleration", "jerk"];
            let lower = self.number(limit, "lower", &owner)?;
            let upper = self.number(limit, "upper", &owner)?;
            for attr in ["effort", "velocity"].into_iter().chain(since_1_2) {
                let value = self.number(limit, attr, &owner)?;
                // From URDF 1.2 on, negative rates are errors (urdf-rs rejects them).
                if let Some(v) = value
                    && v < 0.0
                    && self.version >= Version(1, 2)
                {
                    return Err(self.error(limit, &owner, format!("{attr}=\"{v}\" is negative")));
                }
            }
            // urdf-rs rejects these from URDF 1.2 on; before, the model's own check names them.
            if let (Some(lower), Some(upper)) = (lower, upper)
                && lower > upper
                && self.version >= Version(1, 2)
            {
                return Err(self.error(
                    limit,
                    &owner,
                    format!("lower=\"{lower}\" is above upper=\"{upper}\""),
                ));
            }
            if self.version < Version(1, 2) {
                self.required(limit, "velocity", &owner)?;
            }
        }
        if let Some(calibration) = self.at_most_one(joint, "calibration", &owner)? {
            self.number(calibration, "rising", &owner)?;
            self.number(calibration, "falling", &owner)?;
        }
        if let Some(dynamics) = self.at_most_one(joint, "dynamics", &owner)? {
            self.number(dynamics, "damping", &owner)?;
            self.number(dynamics, "friction", &owner)?;
        }
        if let Some(mimic) = self.at_most_one(joint, "mimic", &owner)? {
            self.required(mimic, "joint", &owner)?;
            self.number(mimic, "multiplier", &owner)?;
            self.number(mimic, "offset", &owner)?;
        }
        if let Some(safety) = self.at_most_one(joint, "safety_controller", &owner)? {
            for attr in ["soft_lower_limit", "soft_upper_limit", "k_position"] {
                self.number(safety, attr, &owner)?;
            }
            self.required_number(safety, "k_velocity", &owner)?;
        }
        Ok(())
    }
}

/// `text` with `filename=""` written into each `<texture>` that has no
/// `filename` (urdf-rs requires the attribute; URDF's readers, urdfdom and
/// so Pinocchio, take such a texture as no image), and how many there were.
/// The text is borrowed when there are none.
pub(super) fn texture_filenames<'t>(
    doc: &Document,
    text: &'t str,
) -> (std::borrow::Cow<'t, str>, usize) {
    const OPEN: &str = "<texture";
    let at: Vec<usize> = doc
        .descendants()
        .filter(|n| n.has_tag_name("texture") && n.attribute("filename").is_none())
        .map(|n| n.range().start + OPEN.len())
        .filter(|&end| text.get(end - OPEN.len()..end) == Some(OPEN))
        .collect();
    if at.is_empty() {
        return (std::borrow::Cow::Borrowed(text), 0);
    }
    let mut filled = String::with_capacity(text.len() + at.len() * 12);
    let mut from = 0;
    for &end in &at {
        filled.push_str(&text[from..end]);
        filled.push_str(" filename=\"\"");
        from = end;
    }
    filled.push_str(&text[from..]);
    (std::borrow::Cow::Owned(filled), at.len())
}
