//! One reading of a URDF text: one roxmltree parse ([`UrdfDocument`]) gives
//! the document that `lint` reads and, checked ([`UrdfDocument::robot`]),
//! the positions, the checks of [`urdf_check`](super::urdf_check) and the
//! typed robot of urdf-rs (given the same text once) that [`ArmModel`] is
//! built from, any number of times ([`ArmModel::from_urdf`]).
//!
//! [`ArmModel`]: super::ArmModel
//! [`ArmModel::from_urdf`]: super::ArmModel::from_urdf

use std::collections::{HashMap, HashSet};

use super::{MAX_FILE_BYTES, ModelError, Place, urdf_check};

/// A URDF text parsed once as XML, with the name errors give it.
pub struct UrdfDocument<'t> {
    source: String,
    text: &'t str,
    xml: roxmltree::Document<'t>,
}

/// A URDF checked and read: the typed robot of urdf-rs, and what the XML
/// says that urdf-rs does not keep (positions for errors, which links carry
/// `<inertial>`, what is ignored). [`ArmModel::from_urdf`](super::ArmModel::from_urdf) builds arms from it.
pub struct UrdfRobot {
    pub(super) source: String,
    pub(super) robot: urdf_rs::Robot,
    pub(super) facts: XmlFacts,
}

impl UrdfRobot {
    /// urdf-rs's typed robot.
    pub fn robot(&self) -> &urdf_rs::Robot {
        &self.robot
    }

    /// The name the text was given (a file path, or a string's name).
    pub fn source(&self) -> &str {
        &self.source
    }
}

impl<'t> UrdfDocument<'t> {
    /// Parses `text` (at most [`MAX_FILE_BYTES`]) as XML; `source` names it
    /// in errors, which give the line and column.
    pub fn parse(text: &'t str, source: &str) -> Result<Self, ModelError> {
        if text.len() as u64 > MAX_FILE_BYTES {
            return Err(ModelError::TooLarge {
                file: source.to_string(),
                size: text.len() as u64,
                limit: MAX_FILE_BYTES,
            });
        }
        let xml = roxmltree::Document::parse(text).map_err(|e| {
            // An undeclared xacro prefix is an XML error; say what the file is.
            if let Some(at) = text.find("<xacro:") {
                let (line, column) = crate::quote::position_at(text, at);
                return urdf_check::xacro_error(source, line, column, "element <xacro:…>");
            }
            ModelError::xml(source, text, &e)
        })?;
        Ok(UrdfDocument {
            source: source.to_string(),
            text,
            xml,
        })
    }

    /// The name errors give the text.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The text.
    pub fn text(&self) -> &'t str {
        self.text
    }

    /// The parsed XML.
    pub fn xml(&self) -> &roxmltree::Document<'t> {
        &self.xml
    }

    /// The checked URDF: a `<robot>` whose every element and attribute that
    /// urdf-rs reads has the shape it expects (else the first offence, with
    /// its line and column), read by urdf-rs.
    pub fn robot(&self) -> Result<UrdfRobot, ModelError> {
        let mut facts = scan_xml(&self.xml, self.text, &self.source)?;
        let (text, bare) = urdf_check::texture_filenames(&self.xml, self.text);
        if bare > 0 {
            facts.ignored.push(format!(
                "{bare} <texture> element(s) without a filename: read as no image, as urdfdom reads them"
            ));
        }
        let robot = urdf_rs::read_from_string(&text).map_err(|e| ModelError::Urdf {
            file: self.source.clone(),
            message: e.to_string(),
        })?;
        Ok(UrdfRobot {
            source: self.source.clone(),
            robot,
            facts,
        })
    }
}

/// What the XML says that urdf-rs does not keep.
pub(super) struct XmlFacts {
    pub(super) links_with_inertial: HashSet<String>,
    pub(super) ignored: Vec<String>,
    /// Where each `<link>` and `<joint>` starts (the last one of a name),
    /// keyed `link NAME` or `joint NAME`, and their children that errors
    /// point at, keyed `link NAME/mass` and so on.
    places: HashMap<String, (u32, u32)>,
}

impl XmlFacts {
    /// Where `kind` (link or joint) `name`'s child element `child` starts,
    /// or the element itself when it has no such child.
    pub(super) fn place(&self, kind: &str, name: &str, child: &str) -> Place {
        let owner = format!("{kind} {name}");
        Place(
            self.places
                .get(&format!("{owner}/{child}"))
                .or_else(|| self.places.get(&owner))
                .copied(),
        )
    }
}

/// The checks and the facts of a parsed URDF.
fn scan_xml(doc: &roxmltree::Document, text: &str, source: &str) -> Result<XmlFacts, ModelError> {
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
    urdf_check::check_document(doc, source)?;
    let mut facts = XmlFacts {
        links_with_inertial: HashSet::new(),
        ignored: Vec::new(),
        places: HashMap::new(),
    };
    let mut counts: Vec<(&str, usize)> = Vec::new();
    // The joint elements armcheck ignores, and the joints that have each:
    // one warning per element kind (TALOS has 12 <mimic> joints).
    let mut ignored_in_joints: [(&str, Vec<&str>); 3] = [
        ("mimic", Vec::new()),
        ("safety_controller", Vec::new()),
        ("calibration", Vec::new()),
    ];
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
                for (sub, joints) in &mut ignored_in_joints {
                    if child.children().any(|n| n.has_tag_name(*sub)) {
                        joints.push(name);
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
    for (sub, joints) in ignored_in_joints {
        if !joints.is_empty() {
            facts.ignored.push(format!(
                "<{sub}> ignored on {} joint{}: '{}'",
                joints.len(),
                if joints.len() == 1 { "" } else { "s" },
                joints.join("', '")
            ));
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
