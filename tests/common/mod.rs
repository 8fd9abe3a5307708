//! Shared test fixtures: the paper's arm, a mixed chain, seeded random joint vectors.
#![allow(dead_code)] // each test crate uses a subset

use armcheck::rng::SplitMix64;
use armcheck::{ArmModel, LoadOptions};
use nalgebra::DVector;

/// The paper's arm (Table I, Table II).
pub fn spherical_model() -> ArmModel {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/spherical_arm.urdf");
    ArmModel::from_urdf_file(path, &LoadOptions::default()).expect("the paper's arm loads")
}

/// A 6-DoF chain unlike the paper's: a prismatic joint, a continuous joint,
/// non-unit and skew axes, rotated joint origins and a rotated, offset tool frame.
pub const MIXED_CHAIN: &str = r#"<?xml version="1.0"?>
<robot name="mixed_chain">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l3"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l4"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l5"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l6"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="10"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.05 0 0.2" rpy="0.4 -0.2 0.1"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-0.2" upper="0.3" velocity="1" effort="10"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.1 0.02 0" rpy="1.5708 0 0.2"/><axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="2.5" velocity="1" effort="10"/>
  </joint>
  <joint name="j4" type="continuous">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0.15 0 0.03" rpy="0 0.7 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="l4"/><child link="l5"/>
    <origin xyz="0 0.1 0" rpy="-0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" velocity="1" effort="10"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="l5"/><child link="l6"/>
    <origin xyz="0.08 0 0" rpy="0 0 0.9"/><axis xyz="0.3 0.3 0.9"/>
    <limit lower="-2.5" upper="2.5" velocity="1" effort="10"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="l6"/><child link="tool"/>
    <origin xyz="0.05 0.01 0.02" rpy="0.2 0.3 0.1"/>
  </joint>
</robot>"#;

/// [`MIXED_CHAIN`] loaded.
pub fn mixed_model() -> ArmModel {
    ArmModel::from_urdf_str(MIXED_CHAIN, "mixed_chain", &LoadOptions::default())
        .expect("the mixed chain loads")
}

/// Uniform joint positions inside the limits (±π where a joint has none).
pub fn random_q(model: &ArmModel, rng: &mut SplitMix64) -> DVector<f64> {
    DVector::from_iterator(
        model.dof(),
        model.joints.iter().map(|j| {
            let lo = j.limits.lower.max(-std::f64::consts::PI);
            let hi = j.limits.upper.min(std::f64::consts::PI);
            rng.uniform(lo, hi)
        }),
    )
}
