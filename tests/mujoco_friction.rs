//! MuJoCo's closed loop on arms with `<dynamics friction>` (feature
//! `mujoco`; issue 22, item 3): MuJoCo turns the friction into
//! `frictionloss`, which armcheck's plants do not have, so the convergence
//! study runs MuJoCo without it and reports the friction's effect apart.
#![cfg(feature = "mujoco")]

use std::process::{Command, Output};

/// `armcheck crosscheck ARM --states 20 --json` in a scratch folder (MuJoCo
/// may leave its log file where it runs), ARM relative to the crate.
fn crosscheck(arm: &str) -> Output {
    let scratch = tempfile::tempdir().unwrap();
    let path = format!("{}/{arm}", env!("CARGO_MANIFEST_DIR"));
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .current_dir(scratch.path())
        .args(["crosscheck", &path, "--states", "20", "--json"])
        .output()
        .unwrap()
}

#[test]
fn the_study_compares_like_with_like_and_sizes_the_friction_apart() {
    // The xArm7 (Coulomb friction 1 N·m on all seven joints), which gave
    // order 0.000 and "DOES NOT CONVERGE" with no reason.
    let out = crosscheck("tests/fixtures/erd/xarm7.urdf");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let m = &v["trajectory_mujoco"];
    assert_eq!(m["converges"], true, "{m}");
    // Euler's first order, within the study's ±0.2 (measured 1.000).
    let order = m["observed_order"].as_f64().unwrap();
    assert!((order - 1.0).abs() < 0.05, "{order}");
    let f = &m["friction"];
    assert_eq!(f["joints"].as_array().unwrap().len(), 7, "{f}");
    assert!(f["coulomb"].as_array().unwrap().iter().all(|c| c == 1.0));
    // The friction run is at the study's smallest step, and the study's gap
    // there is the one it is set against.
    let dt = m["dt"].as_array().unwrap();
    assert_eq!(f["dt"], *dt.last().unwrap());
    let errors = m["max_joint_error"].as_array().unwrap();
    assert_eq!(f["without_friction"], *errors.last().unwrap());
    // Its size: the arm stops short of the goal by centiradians (measured
    // 2.8e-2 rad), hundreds of times the frictionless gap at the study's
    // smallest step (8.1e-5 rad at 2.3e-4 s, first order in dt: the study
    // steps over the wrist's damping pole at the bandwidth; 7.7e-6 rad at
    // 2.1e-5 s when RK4's stability set the step).
    let with = f["max_joint_error"].as_f64().unwrap();
    let without = f["without_friction"].as_f64().unwrap();
    assert!((1e-2..1e-1).contains(&with), "{with}");
    assert!(with > 1e2 * without, "{with} against {without}");
    assert!(f["final_joint_error"].as_f64().unwrap() > 1e-2);
    // An arm without friction has no such entry.
    let plain = crosscheck("urdf/ur5.urdf");
    let v: serde_json::Value = serde_json::from_slice(&plain.stdout).unwrap();
    assert!(v["trajectory_mujoco"]["friction"].is_null(), "{v}");
}
