//! Shared test helpers: the arms under test, the models built from them (one
//! place), and seeded random states.
#![allow(dead_code)] // each test binary uses a different subset

use std::path::PathBuf;

use armcheck::dynamics::Dynamics;
pub use armcheck::dynamics::RandomState;
use armcheck::models;
use armcheck::rng::SplitMix64;
use armcheck::sim::Trajectory;
use armcheck::{ArmModel, LoadOptions};
use nalgebra::DVector;

/// A 4-DoF arm that exercises what the shipped URDFs do not: a prismatic
/// joint on a skew axis, a continuous joint, inertial frames rotated by
/// `<inertial><origin rpy>`, products of inertia, and a fixed joint mid-chain
/// (its child link is merged into the body before it).
pub const MIXED_ARM_URDF: &str = r#"<?xml version="1.0"?>
<robot name="mixed_arm">
  <link name="base"/>
  <link name="turret">
    <inertial>
      <origin xyz="0.01 -0.02 0.1" rpy="0.3 -0.2 0.5"/>
      <mass value="3.0"/>
      <inertia ixx="0.03" ixy="0.002" ixz="-0.001" iyy="0.025" iyz="0.0015" izz="0.02"/>
    </inertial>
  </link>
  <link name="slider">
    <inertial>
      <origin xyz="0.05 0.01 -0.02" rpy="-0.4 0.1 0.9"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.008"/>
    </inertial>
  </link>
  <link name="bracket">
    <inertial>
      <origin xyz="0.0 0.04 0.02" rpy="0.7 0.2 -0.3"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="0" iyy="0.0015" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="wheel">
    <inertial>
      <origin xyz="0.1 0.0 0.03" rpy="0 0.6 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.002" ixy="0" ixz="0.0002" iyy="0.009" iyz="0" izz="0.009"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <origin xyz="0.03 0.02 0.01" rpy="1.1 -0.5 0.2"/>
      <mass value="0.5"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/><child link="turret"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" velocity="3" effort="50"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="turret"/><child link="slider"/>
    <origin xyz="0.1 0 0.2" rpy="0.2 0.1 -0.3"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-3.2" upper="3.2" velocity="1" effort="200"/>
  </joint>
  <joint name="mount" type="fixed">
    <parent link="slider"/><child link="bracket"/>
    <origin xyz="0.12 0.03 0" rpy="0.5 -0.4 0.2"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="bracket"/><child link="wheel"/>
    <origin xyz="0 0.08 0.05" rpy="-0.3 0 0.6"/>
    <axis xyz="0 1 0"/>
    <limit velocity="5" effort="20"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="wheel"/><child link="hand"/>
    <origin xyz="0.2 0 0" rpy="0 0.3 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.2" upper="3.2" velocity="3" effort="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="hand"/><child link="tip"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"#;

/// Loads `urdf/NAME` from the repository.
pub fn load_urdf(name: &str) -> ArmModel {
    let path: PathBuf = [env!("CARGO_MANIFEST_DIR"), "urdf", name].iter().collect();
    ArmModel::from_urdf_file(&path, &LoadOptions::default()).expect("shipped URDF loads")
}

/// Every arm the dynamics tests run on.
pub fn arms() -> Vec<ArmModel> {
    vec![
        load_urdf("spherical_arm.urdf"),
        load_urdf("ur5.urdf"),
        ArmModel::from_urdf_str(MIXED_ARM_URDF, "<mixed arm>", &LoadOptions::default())
            .expect("the inline arm loads"),
    ]
}

/// Every dynamics model of the library's registry that applies to `arm` and
/// is exact (Rapier, whose terms carry κ²ε, and the equations as printed are
/// judged elsewhere). Add a model to the registry and every invariant test
/// runs on it.
pub fn models(arm: &ArmModel) -> Vec<Box<dyn Dynamics>> {
    models::ALL
        .iter()
        .filter(|b| b.judged() && **b != models::RAPIER)
        .filter_map(|b| b.build(arm).ok())
        .collect()
}

/// `n` values uniform in [lo, hi).
pub fn random_vector(rng: &mut SplitMix64, n: usize, lo: f64, hi: f64) -> DVector<f64> {
    DVector::from_fn(n, |_, _| rng.uniform(lo, hi))
}

/// `count` states of `arm` from seed `seed` (the library's [`RandomState`]).
pub fn random_states(seed: u64, arm: &ArmModel, count: usize) -> Vec<RandomState> {
    RandomState::many(arm, seed, count)
}

/// The step sizes of the trajectory convergence studies (a factor 8 in dt).
pub const CONVERGENCE_STEPS: [f64; 4] = [2e-3, 1e-3, 5e-4, 2.5e-4];

/// Largest |q_a − q_b| over the common samples of two runs (rad or m).
pub fn max_joint_error(a: &Trajectory, b: &Trajectory) -> f64 {
    a.max_position_gap(b)
}

/// Moves this test process into a scratch working folder (once), so that
/// MuJoCo, which writes `MUJOCO_LOG.TXT` into the working folder when it has
/// no handler for a warning, never leaves one in the source tree. Every MuJoCo
/// test calls it first; the tests name every file by an absolute path.
pub fn in_scratch_dir() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let dir = std::env::temp_dir().join("armcheck-mujoco-tests");
        std::fs::create_dir_all(&dir).unwrap();
        std::env::set_current_dir(&dir).unwrap();
    });
}
