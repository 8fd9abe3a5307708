//! MuJoCo's options reach it on every path that builds it (feature
//! `mujoco`): `--lock` (from the ArmModel) and `--mujoco-compiler` in the
//! registry's `mujoco` model (`dynamics`, `lqr`, `simulate --model`,
//! `crosscheck`), and an ArmModel read from a string goes to MuJoCo.
#![cfg(feature = "mujoco")]

mod common;

use armcheck::dynamics::Dynamics;
use armcheck::dynamics::recursive::Recursive;
use armcheck::engine::mujoco::{MujocoArm, MujocoDynamics, MujocoOptions};
use armcheck::model::UrdfDocument;
use armcheck::{ArmModel, LoadOptions, models};
use nalgebra::{DMatrix, DVector};

/// Two chain joints about y, a heavy off-chain arm on `side` (1.5 kg, centre
/// of mass 0.3 m from its vertical axis, so its lock moves G and M) and a tool fixed to the last link (a body that
/// MuJoCo's `fusestatic` merges).
const BRANCHED: &str = r#"<?xml version="1.0"?>
<robot name="branched">
  <link name="base"/>
  <link name="link1">
    <inertial><origin xyz="0 0 0.1"/><mass value="2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="tool">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0006"/></inertial>
  </link>
  <link name="side_arm">
    <inertial><origin xyz="0 0.3 0"/><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="link2"/><child link="tool"/>
    <origin xyz="0.4 0 0" rpy="0 0.3 0"/>
  </joint>
  <joint name="side" type="revolute">
    <parent link="link1"/><child link="side_arm"/>
    <origin xyz="0.05 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
</robot>"#;

/// The lock of the off-chain joint in the tests.
const SIDE_LOCK: f64 = 0.7;

fn branched(lock: f64) -> ArmModel {
    let options = LoadOptions {
        tip: Some("tool".into()),
        locks: vec![("side".into(), lock)],
        ..LoadOptions::default()
    };
    ArmModel::from_urdf_str(BRANCHED, "<branched>", &options).expect("the branched arm loads")
}

/// Largest |M_a − M_b| and |G_a − G_b| over 20 random states, each relative
/// to the largest |entry| of b's.
fn gaps(a: &mut dyn Dynamics, b: &mut dyn Dynamics, arm: &ArmModel) -> (f64, f64) {
    let n = arm.dof();
    let (mut ma, mut mb) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    let (mut ga, mut gb) = (DVector::zeros(n), DVector::zeros(n));
    let (mut dm, mut sm, mut dg, mut sg) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for s in common::random_states(3, arm, 20) {
        a.mass_matrix(&s.q, &mut ma).unwrap();
        b.mass_matrix(&s.q, &mut mb).unwrap();
        a.gravity(&s.q, &mut ga).unwrap();
        b.gravity(&s.q, &mut gb).unwrap();
        dm = dm.max((&ma - &mb).amax());
        sm = sm.max(mb.amax());
        dg = dg.max((&ga - &gb).amax());
        sg = sg.max(gb.amax());
    }
    (dm / sm, dg / sg)
}

#[test]
fn a_nonzero_lock_reaches_mujoco_from_a_string_model() {
    common::in_scratch_dir();
    let locked = branched(SIDE_LOCK);
    let mut mujoco = MujocoDynamics::new(&locked, &MujocoOptions::default())
        .expect("an ArmModel read from a string compiles in MuJoCo");
    let (m, g) = gaps(&mut mujoco, &mut Recursive::new(&locked), &locked);
    eprintln!("locked at {SIDE_LOCK}: M {m:.1e}, G {g:.1e}");
    // Two exact f64 rigid-body algorithms on the same numbers: 1e-9 relative
    // leaves room for rounding only.
    assert!(m < 1e-9 && g < 1e-9, "M {m:e}, G {g:e}");
    // The test can fail: the same arm with the side arm at 0 is far away.
    let at_zero = branched(0.0);
    let (m0, g0) = gaps(&mut Recursive::new(&at_zero), &mut mujoco, &locked);
    eprintln!("recursive at lock 0 vs MuJoCo locked: M {m0:.1e}, G {g0:.1e}");
    assert!(m0 > 1e-3 && g0 > 1e-3, "M {m0:e}, G {g0:e}");
}

#[test]
fn the_registry_model_reads_with_the_compiler_settings_and_the_lock() {
    common::in_scratch_dir();
    let locked = branched(SIDE_LOCK);
    let fuse_off = MujocoOptions {
        compiler: vec![("fusestatic".into(), "false".into())],
        ..MujocoOptions::default()
    };
    for builders in [models::ALL.to_vec(), models::with_mujoco(&fuse_off)] {
        let mut mujoco = models::by_name_in(&builders, "mujoco")
            .unwrap()
            .build(&locked)
            .unwrap();
        let (m, g) = gaps(mujoco.as_mut(), &mut Recursive::new(&locked), &locked);
        // As above: rounding only.
        assert!(m < 1e-9 && g < 1e-9, "M {m:e}, G {g:e}");
    }
    // boundmass=2 raises link2 (1.4 kg with the tool merged) to 2 kg: the
    // registry's model must then differ, which it can only if the setting
    // reached MuJoCo.
    let heavy = MujocoOptions {
        compiler: vec![("boundmass".into(), "2".into())],
        ..MujocoOptions::default()
    };
    let mut mujoco = models::by_name_in(&models::with_mujoco(&heavy), "mujoco")
        .unwrap()
        .build(&locked)
        .unwrap();
    let (_, g) = gaps(mujoco.as_mut(), &mut Recursive::new(&locked), &locked);
    assert!(g > 0.1, "G {g:e}");
}

#[test]
fn fusestatic_false_keeps_the_fixed_tool_as_its_own_body() {
    common::in_scratch_dir();
    let locked = branched(SIDE_LOCK);
    // What MuJoCo's own URDF importer makes of the file (diff --engine mujoco).
    let names = |options: &MujocoOptions| -> Vec<String> {
        let urdf = UrdfDocument::parse(BRANCHED, "<branched>")
            .unwrap()
            .robot()
            .unwrap();
        let mut arm = MujocoArm::from_urdf(&urdf, &locked, options).unwrap();
        let bodies = arm.bodies_at(&[0.0, 0.0]).unwrap();
        bodies.into_iter().map(|b| b.name).collect()
    };
    // MuJoCo's URDF default fuses the fixed tool into link2 (and the
    // off-chain side arm, fixed in MuJoCo's copy, into link1).
    let fused = names(&MujocoOptions::default());
    assert!(!fused.iter().any(|n| n == "tool"), "{fused:?}");
    let kept = names(&MujocoOptions {
        compiler: vec![("fusestatic".into(), "false".into())],
        ..MujocoOptions::default()
    });
    for body in ["tool", "side_arm", "link2"] {
        assert!(kept.iter().any(|n| n == body), "{body}: {kept:?}");
    }
}

fn armcheck(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_command_line_passes_lock_and_compiler_to_dynamics_and_crosscheck() {
    common::in_scratch_dir();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("branched.urdf");
    std::fs::write(&file, BRANCHED).unwrap();
    let file = file.to_str().unwrap();
    let lock = format!("side={SIDE_LOCK}");
    let out = armcheck(&[
        "dynamics",
        file,
        "--tip",
        "tool",
        "--lock",
        &lock,
        "--q",
        "0.3,-0.5",
        "--qd",
        "0.2,0.1",
        "--mujoco-compiler",
        "fusestatic=false",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for term in ["M", "bias", "gravity"] {
        let flat = |model: &str| -> Vec<f64> {
            let t = &v["models"][model][term];
            let rows: Vec<serde_json::Value> = match t.as_array() {
                Some(a) if a.first().is_some_and(|x| x.is_array()) => a.clone(),
                _ => vec![t.clone()],
            };
            rows.iter()
                .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
                .collect()
        };
        let (mj, rec) = (flat("mujoco"), flat("recursive"));
        let scale = rec.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let gap = mj
            .iter()
            .zip(&rec)
            .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
        // Rounding only, as in the library tests.
        assert!(gap <= 1e-9 * scale, "{term}: {mj:?} vs {rec:?}");
    }
    // A compiler setting reaches the crosscheck's mujoco row: boundmass
    // makes it disagree (exit 3); without it the row agrees.
    let row = |extra: &[&str]| {
        let mut args = vec!["crosscheck", file, "--tip", "tool", "--lock", &lock];
        args.extend_from_slice(&["--states", "5", "--json"]);
        args.extend_from_slice(extra);
        let out = armcheck(&args);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let row = v["terms"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["model"] == "mujoco")
            .cloned()
            .expect("a mujoco row");
        (out.status.code(), row["agrees"].clone())
    };
    assert_eq!(row(&[]), (Some(0), serde_json::json!(true)));
    assert_eq!(
        row(&["--mujoco-compiler", "boundmass=2"]),
        (Some(3), serde_json::json!(false))
    );
}

#[test]
fn an_edited_model_is_what_mujoco_simulates() {
    common::in_scratch_dir();
    let locked = branched(SIDE_LOCK);
    // As an audit family scales a body, and a joint given damping: MuJoCo
    // compiles the model, so it follows the edit.
    let heavier = locked
        .edit()
        .body(2, |b| b.inertial.mass *= 2.0)
        .build()
        .unwrap();
    let mut mujoco = MujocoDynamics::new(&heavier, &MujocoOptions::default()).unwrap();
    let (m, g) = gaps(&mut mujoco, &mut Recursive::new(&heavier), &heavier);
    // As above: rounding only.
    assert!(m < 1e-9 && g < 1e-9, "M {m:e}, G {g:e}");
    // The test can fail: against the unedited arm it is far away.
    let (m0, g0) = gaps(&mut mujoco, &mut Recursive::new(&locked), &locked);
    assert!(m0 > 1e-3 && g0 > 1e-3, "M {m0:e}, G {g0:e}");
    let damped = locked.edit().joint(0, |j| j.damping = 0.5).build().unwrap();
    let plant = MujocoArm::new(&damped, &MujocoOptions::default()).unwrap();
    assert_eq!(plant.joints()[0].damping, 0.5);
    // A new gravity is the model's, which MuJoCo takes from it.
    let moon = locked
        .edit()
        .gravity(nalgebra::Vector3::new(0.0, 0.0, -1.62))
        .build()
        .unwrap();
    let mut mujoco = MujocoDynamics::new(&moon, &MujocoOptions::default()).unwrap();
    let (m, g) = gaps(&mut mujoco, &mut Recursive::new(&moon), &moon);
    // As above: rounding only.
    assert!(m < 1e-9 && g < 1e-9, "M {m:e}, G {g:e}");
}
