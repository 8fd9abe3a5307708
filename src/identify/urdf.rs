//! The URDF with identified parameters: each chain body's `<inertial>`, and
//! each chain joint's `<dynamics damping friction>`.
//!
//! A chain body is its link plus the links merged into it. The identified
//! body goes into the chain link; links merged through fixed joints lose
//! their `<inertial>` (their mass is now the chain link's), and links on
//! moving joints off the chain (locked, such as gripper fingers) keep theirs,
//! their share subtracted from the chain link's (unless what is left would be
//! unphysical: then they lose theirs too, and a note says so). The shares come from the
//! loader itself (the URDF loaded with and without them), so the transforms
//! are the loader's. The written text is loaded back and every body's
//! parameters compared with the identified ones. The rest of the file is
//! kept byte for byte.
//!
//! URDF friction is Coulomb friction with a hard sign, and there is no
//! offset: the smooth sign's width and the offsets are not written.

use thiserror::Error;

use super::consistent::{com_and_inertia, is_consistent};
use super::regressor::{PER_BODY, parameters_of};
use crate::model::{ArmModel, LoadOptions, ModelError, UrdfDocument};
use crate::spatial::RigidInertia;

/// Why the URDF could not be written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum WriteError {
    /// The document lacks an element the model names (it is not the URDF the model was read from).
    #[error("{file}: {message}")]
    Xml {
        /// The URDF.
        file: String,
        /// What is missing.
        message: String,
    },
    /// A variant or the result does not load.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A link would be unphysical once the links kept apart are taken out of its body.
    #[error(
        "link {link}: the identified body less the links kept apart ({kept:?}) is not physically consistent (mass {mass} kg)"
    )]
    Inconsistent {
        /// The chain link.
        link: String,
        /// The links whose share was subtracted.
        kept: Vec<String>,
        /// The mass left.
        mass: f64,
    },
    /// The written URDF does not give back the identified body.
    #[error("link {link}: the written URDF gives parameter {index} = {written}, not {identified}")]
    RoundTrip {
        /// The chain link.
        link: String,
        /// Which of the ten parameters.
        index: usize,
        /// What the written file gives.
        written: f64,
        /// What was identified.
        identified: f64,
    },
}

/// One text edit: replace `range` by `text`.
type Edit = (std::ops::Range<usize>, String);

fn apply(text: &str, mut edits: Vec<Edit>) -> String {
    edits.sort_by_key(|e| std::cmp::Reverse(e.0.start));
    let mut out = text.to_string();
    for (range, replacement) in edits {
        out.replace_range(range, &replacement);
    }
    out
}

/// The range of a line's leading white space plus `node`, so a removal leaves no blank line.
fn whole_line(text: &str, range: std::ops::Range<usize>) -> std::ops::Range<usize> {
    let start = text[..range.start].trim_end_matches([' ', '\t']).len();
    let start = if text[..start].ends_with('\n') {
        start - 1
    } else {
        range.start
    };
    start..range.end
}

fn inertial_xml(p: &[f64], indent: &str) -> String {
    let (c, i) = com_and_inertia(p);
    format!(
        "<inertial>\n{indent}  <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n{indent}  <mass value=\"{}\"/>\n{indent}  <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n{indent}</inertial>",
        c.x,
        c.y,
        c.z,
        p[0],
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)]
    )
}

fn indent_of(text: &str, at: usize) -> String {
    let line = text[..at].rfind('\n').map_or(0, |i| i + 1);
    text[line..at]
        .chars()
        .take_while(|c| c.is_whitespace())
        .collect()
}

fn child_of<'a, 'input>(
    node: roxmltree::Node<'a, 'input>,
    tag: &str,
) -> Option<roxmltree::Node<'a, 'input>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn body_parameters(model: &ArmModel, k: usize) -> [f64; PER_BODY] {
    parameters_of(&RigidInertia::from_inertial(&model.bodies()[k].inertial))
}

/// The URDF `doc` that `model` was read from, with the chain bodies' parameters `pi` (10 per body,
/// body frames) and joint friction `friction` (Coulomb, viscous, offset per
/// joint; negative Coulomb or viscous values are written as 0, and listed in
/// the second return value). The variants and the result are loaded with the
/// model's own tip, gravity and locks.
pub fn write_urdf(
    doc: &UrdfDocument,
    model: &ArmModel,
    pi: &[f64],
    friction: &[f64],
) -> Result<(String, Vec<String>), WriteError> {
    let options = &LoadOptions {
        tip: Some(model.tip().to_string()),
        gravity: model.gravity(),
        locks: model.locks().to_vec(),
        ..LoadOptions::default()
    };
    let file = model.source().to_string();
    let text = doc.text();
    let root = doc.xml().root_element();
    let element = |tag: &str, name: &str| {
        root.children().find(|c| {
            c.is_element() && c.tag_name().name() == tag && c.attribute("name") == Some(name)
        })
    };
    // The joint whose child a link is, by type.
    let parent_joint_fixed = |link: &str| {
        root.children()
            .filter(|c| c.is_element() && c.tag_name().name() == "joint")
            .find(|j| child_of(*j, "child").and_then(|c| c.attribute("link")) == Some(link))
            .is_some_and(|j| j.attribute("type") == Some("fixed"))
    };
    let n = model.dof();
    let mut fixed_removals: Vec<Edit> = Vec::new();
    let mut moving_removals: Vec<Vec<Edit>> = vec![Vec::new(); n];
    let mut kept_apart: Vec<Vec<String>> = vec![Vec::new(); n];
    for k in 1..=n {
        for link in &model.bodies()[k].merged {
            let Some(inertial) = element("link", link).and_then(|l| child_of(l, "inertial")) else {
                continue;
            };
            let edit = (whole_line(text, inertial.range()), String::new());
            if parent_joint_fixed(link) {
                fixed_removals.push(edit);
            } else {
                moving_removals[k - 1].push(edit);
                kept_apart[k - 1].push(link.clone());
            }
        }
    }
    // Shares of the links kept apart: the body with them less the body without.
    let with = ArmModel::from_urdf_str(&apply(text, fixed_removals.clone()), &file, options)?;
    let all: Vec<Edit> = fixed_removals
        .iter()
        .chain(moving_removals.iter().flatten())
        .cloned()
        .collect();
    let without = ArmModel::from_urdf_str(&apply(text, all), &file, options)?;
    let mut edits = fixed_removals;
    let mut notes = Vec::new();
    for k in 1..=n {
        let (a, b) = (body_parameters(&with, k), body_parameters(&without, k));
        let mut own: Vec<f64> = (0..PER_BODY)
            .map(|i| pi[PER_BODY * (k - 1) + i] - (a[i] - b[i]))
            .collect();
        let link = &model.bodies()[k].name;
        if !is_consistent(&own) {
            // The identified body cannot hold the links kept apart: they lose their inertial too.
            own = pi[PER_BODY * (k - 1)..PER_BODY * k].to_vec();
            if !is_consistent(&own) {
                return Err(WriteError::Inconsistent {
                    link: link.clone(),
                    kept: Vec::new(),
                    mass: own[0],
                });
            }
            edits.extend(moving_removals[k - 1].iter().cloned());
            notes.push(format!(
                "{link}: the identified body less {:?} would be unphysical, so their <inertial> is removed and the whole body is {link}'s",
                kept_apart[k - 1]
            ));
        }
        let node = element("link", link).ok_or_else(|| WriteError::Xml {
            file: file.clone(),
            message: format!("no <link name=\"{link}\">"),
        })?;
        match child_of(node, "inertial") {
            Some(i) => edits.push((
                i.range(),
                inertial_xml(&own, &indent_of(text, i.range().start)),
            )),
            None => {
                let indent = indent_of(text, node.range().start);
                let inner = format!("{indent}  ");
                let body = format!(
                    "<link name=\"{link}\">\n{inner}{}\n{indent}</link>",
                    inertial_xml(&own, &inner)
                );
                edits.push((node.range(), body));
            }
        }
    }
    for (j, joint) in model.joints().iter().enumerate() {
        let mut value = |what: &str, x: f64| {
            if x < 0.0 {
                notes.push(format!(
                    "{} {what} {x} is negative: written as 0",
                    joint.name
                ));
                0.0
            } else {
                x
            }
        };
        let coulomb = value("Coulomb friction", friction[3 * j]);
        let viscous = value("viscous friction", friction[3 * j + 1]);
        let node = element("joint", &joint.name).ok_or_else(|| WriteError::Xml {
            file: file.clone(),
            message: format!("no <joint name=\"{}\">", joint.name),
        })?;
        let dynamics = format!("<dynamics damping=\"{viscous}\" friction=\"{coulomb}\"/>");
        match child_of(node, "dynamics") {
            Some(d) => edits.push((d.range(), dynamics)),
            None => {
                let end = node.range().end;
                let close = text[..end].rfind("</").unwrap_or(end);
                let indent = indent_of(text, node.range().start);
                edits.push((close..close, format!("  {dynamics}\n{indent}")));
            }
        }
        if friction[3 * j + 2] != 0.0 {
            notes.push(format!(
                "{} offset {} N·m is not written (URDF has no offset)",
                joint.name,
                friction[3 * j + 2]
            ));
        }
    }
    let out = apply(text, edits);
    let back = ArmModel::from_urdf_str(&out, &file, options)?;
    for k in 1..=n {
        let got = body_parameters(&back, k);
        let want = &pi[PER_BODY * (k - 1)..PER_BODY * k];
        let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..PER_BODY {
            // Shortest round-trip decimals and a few additions: a few ε of the body's largest parameter.
            if (got[i] - want[i]).abs() > 1e-12 * scale.max(1e-300) {
                return Err(WriteError::RoundTrip {
                    link: model.bodies()[k].name.clone(),
                    index: i,
                    written: got[i],
                    identified: want[i],
                });
            }
        }
    }
    Ok((out, notes))
}
