//! A fatal MuJoCo error (`mju_error`) becomes an armcheck error instead of
//! MuJoCo's default handler (print on stdout, wait for Enter, exit).
#![cfg(feature = "mujoco")]

mod common;

use armcheck::engine::mujoco::{MujocoArm, MujocoDynamics, MujocoError, MujocoIntegrator};
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{DMatrix, DVector};

const URDF: &str = r#"<robot name="two">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="b"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/></joint>
</robot>"#;

/// The same arm in MJCF with an arena of `memory` bytes. Measured with
/// MuJoCo 4.0.1: 256 is too small for the compiler's own forward pass, 400
/// compiles and runs mj_forward and an Euler step but not an RK4 step
/// (mj_stackAlloc raises mju_error in mj_rne), 1M is plenty.
fn mjcf(memory: &str) -> String {
    format!(
        r#"<mujoco><size memory="{memory}"/><worldbody>
  <body name="a"><joint name="j1" axis="0 0 1"/>
    <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
    <body name="b" pos="0 0 1"><joint name="j2" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/></body></body>
</worldbody></mujoco>"#
    )
}

/// The MJCF arm at rest at q = (0.3, 0.2), moving, ready to step with RK4.
fn rk4_arm(memory: &str) -> MujocoArm {
    let model = ArmModel::from_urdf_str(URDF, "<two>", &LoadOptions::default()).unwrap();
    let names = ["j1".to_string(), "j2".to_string()];
    let mut arm = MujocoArm::from_mjcf(&mjcf(memory), "two.xml", &model, &names).unwrap();
    arm.prepare_plant(1e-3, MujocoIntegrator::Rk4).unwrap();
    arm.set_state(&[0.3, 0.2], &[0.3, 0.2], &[0.0, 0.0])
        .unwrap();
    arm
}

#[test]
fn an_engine_error_in_a_step_is_returned_and_the_model_stays_failed() {
    common::in_scratch_dir();
    let (mut q, mut qd) = (DVector::zeros(2), DVector::zeros(2));
    rk4_arm("1M").step(&mut q, &mut qd).expect("enough memory");
    assert!(q[0] > 0.3, "the arm moved: {q}");
    let mut small = rk4_arm("400");
    for _ in 0..2 {
        match small.step(&mut q, &mut qd) {
            Err(MujocoError::Engine { file, message }) => {
                assert_eq!(file, "two.xml");
                assert!(message.contains("mj_stackAlloc"), "{message}");
            }
            other => panic!("expected MuJoCo's error, got {other:?}"),
        }
    }
    // Rigid-body queries of the failed model fail the same way.
    let mut dynamics = MujocoDynamics::from_arm(small);
    let mut m = DMatrix::zeros(2, 2);
    assert!(matches!(
        dynamics.mass_matrix_into(&[0.0, 0.0], &mut m),
        Err(MujocoError::Engine { .. })
    ));
}

/// The plant's one-call step runs MuJoCo under the same guard; the
/// benchmark's unguarded reference step refuses a model that failed.
#[test]
fn the_plants_step_is_guarded_and_the_raw_step_refuses_a_failed_model() {
    common::in_scratch_dir();
    let (mut q, mut qd) = (DVector::zeros(2), DVector::zeros(2));
    let mut small = rk4_arm("400");
    for _ in 0..2 {
        match small.step_with_torque(&[0.1, 0.0], &mut q, &mut qd) {
            Err(MujocoError::Engine { file, message }) => {
                assert_eq!(file, "two.xml");
                assert!(message.contains("mj_stackAlloc"), "{message}");
            }
            other => panic!("expected MuJoCo's error, got {other:?}"),
        }
    }
    assert_eq!(
        (q.as_slice(), qd.as_slice()),
        (&[0.0; 2][..], &[0.0; 2][..])
    );
    assert!(matches!(
        small.bench_raw_step(),
        Err(MujocoError::Engine { .. })
    ));
}

/// Here the error comes from the compiler's own forward pass, which MuJoCo's
/// compiler catches itself: the error still reaches the user as one JSON
/// document and exit status 1, with stdin closed (no prompt waits).
#[test]
fn diff_reports_an_engine_error_with_exit_status_1() {
    common::in_scratch_dir();
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("two.urdf"), dir.path().join("two.xml"));
    std::fs::write(&a, URDF).unwrap();
    std::fs::write(&b, mjcf("256")).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(["diff", a.to_str().unwrap(), b.to_str().unwrap(), "--json"])
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
    let error = v["error"].as_str().unwrap();
    assert!(
        error.contains("mj_stackAlloc") && error.contains("two.xml"),
        "{error}"
    );
}
