//! URDF text builders for the rejection tests (urdf_rejections, bad_input):
//! small arms written inline, loaded as `bad.urdf`.
#![allow(dead_code)] // each test crate uses a subset

use armcheck::{ArmModel, LoadOptions, ModelError};

pub const FILE: &str = "bad.urdf";

pub const INERTIAL: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

/// A link with a valid unit-mass inertial.
pub fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{INERTIAL}</link>"#)
}

/// A link with the given `<inertial>` body.
pub fn link_with(name: &str, inertial: &str) -> String {
    format!(r#"<link name="{name}"><inertial>{inertial}</inertial></link>"#)
}

/// A joint about z with limits ±1 and extra XML inside.
pub fn joint_with(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
           <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
           <limit lower="-1" upper="1" velocity="1" effort="1"/>{extra}</joint>"#
    )
}

pub fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    joint_with(name, kind, parent, child, "")
}

pub fn robot(parts: &[String]) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"t\">\n{}\n</robot>\n",
        parts.join("\n")
    )
}

pub fn load_with(text: &str, options: &LoadOptions) -> Result<ArmModel, ModelError> {
    ArmModel::from_urdf_str(text, FILE, options)
}

pub fn load(text: &str) -> Result<ArmModel, ModelError> {
    load_with(text, &LoadOptions::default())
}

/// The error and its message, which must name the file and every `culprits`.
pub fn rejected(text: &str, options: &LoadOptions, culprits: &[&str]) -> ModelError {
    let err = load_with(text, options).expect_err("the URDF must be rejected");
    let msg = err.to_string();
    for c in std::iter::once(&FILE).chain(culprits) {
        assert!(msg.contains(c), "message {msg:?} does not name {c:?}");
    }
    err
}

/// A valid two-joint arm: base → j1 → a → j2 → b.
pub fn good_parts() -> Vec<String> {
    vec![
        r#"<link name="base"/>"#.to_string(),
        link("a"),
        link("b"),
        joint("j1", "revolute", "base", "a"),
        joint("j2", "revolute", "a", "b"),
    ]
}
