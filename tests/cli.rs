//! The command-line contract of DESIGN.md: one JSON document with `--json`,
//! the documented keys, negative joint values, errors with a non-zero exit.

use std::process::{Command, Output};

use serde_json::Value;

const ARM: &str = "urdf/spherical_arm.urdf";

fn armcheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .output()
        .unwrap()
}

/// Runs a command with `--json`, asserts success, parses its one document.
fn json(args: &[&str]) -> Value {
    let mut all = args.to_vec();
    all.push("--json");
    let out = armcheck(&all);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is exactly one JSON document")
}

#[test]
fn info_lists_the_chain() {
    let v = json(&["info", ARM]);
    assert_eq!(v["dof"], 3);
    let joints: Vec<&str> = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["name"].as_str().unwrap())
        .collect();
    assert_eq!(joints, ["joint1", "joint2", "joint3"]);
    assert_eq!(
        v["links"].as_array().unwrap().len(),
        4,
        "base plus three moving bodies"
    );
    assert_eq!(v["tip"], "tool");
}

#[test]
fn fk_takes_negative_values() {
    let v = json(&["fk", ARM, "--q", "-0.3,0.5,1.2"]);
    let p: Vec<f64> = v["position"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // Eq. (2): r = a3 C23 + a2 C2, z = a3 S23 + a2 S2 + a1.
    let (t1, t2, t3) = (-0.3f64, 0.5f64, 1.2f64);
    let r = 0.15 * (t2 + t3).cos() + 0.15 * t2.cos();
    let expected = [
        t1.cos() * r,
        t1.sin() * r,
        0.15 * (t2 + t3).sin() + 0.15 * t2.sin() + 0.25,
    ];
    for (a, b) in p.iter().zip(expected) {
        assert!((a - b).abs() < 1e-12, "{p:?} vs {expected:?}");
    }
}

#[test]
fn dynamics_reports_every_model() {
    let v = json(&[
        "dynamics",
        ARM,
        "--q",
        "-0.3,0.5,1.2",
        "--qd",
        "1,-1,0.5",
        "--model",
        "all",
    ]);
    let models = v["models"].as_object().unwrap();
    for name in [
        "closed-form",
        "paper-printed",
        "lagrange-euler",
        "recursive",
        "rapier",
    ] {
        let m = &models[name];
        assert!(
            m.get("M").is_some() || m["available"] == false && m["reason"].is_string(),
            "{name}: {m}"
        );
    }
    let cf = &models["closed-form"];
    assert_eq!(cf["M"].as_array().unwrap().len(), 3);
    assert_eq!(cf["gravity"][0], 0.0, "G11 = 0 (eq. 28)");
}

#[test]
fn errors_exit_non_zero_and_name_the_culprit() {
    let out = armcheck(&["fk", ARM, "--q", "0.1,0.2"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--q has 2 values") && err.contains("3 moving joints"),
        "{err}"
    );

    let out = armcheck(&["info", "no/such.urdf", "--json"]);
    assert!(!out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).expect("an error is one JSON document too");
    assert!(v["error"].as_str().unwrap().contains("no/such.urdf"));
}
