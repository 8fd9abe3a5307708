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
        // Every model applies to the paper's arm.
        assert_eq!(m["M"].as_array().unwrap().len(), 3, "{name}: {m}");
    }
    assert_eq!(models["closed-form"]["gravity"][0], 0.0, "G11 = 0 (eq. 28)");
    let ur5 = json(&["dynamics", "urdf/ur5.urdf", "--q", "0,0,0,0,0,0"]);
    let cf = &ur5["models"]["closed-form"];
    assert_eq!(
        cf["available"], false,
        "the closed form fits only the paper's arm"
    );
    assert!(cf["reason"].as_str().unwrap().contains("6 moving joints"));
}

/// A JSON n × n array of rows.
fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// Largest |a − b| over two matrices, relative to b's largest entry.
fn gap(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let scale = b.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a
        .iter()
        .flatten()
        .zip(b.iter().flatten())
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / scale
}

#[test]
fn dynamics_derivatives_of_every_model_agree_and_keep_the_old_keys() {
    let state = ["--q", "-0.3,0.5,1.2", "--qd", "1,-1,0.5"];
    let mut args = vec!["dynamics", ARM];
    args.extend(state);
    args.extend(["--qdd", "0.2,-0.4,1", "--derivatives", "--model", "all"]);
    let v = json(&args);
    let models = v["models"].as_object().unwrap();
    let reference = &models["recursive"]["derivatives"];
    let keys = ["dtau_dq", "dtau_dqd", "dqdd_dq", "dqdd_dqd", "Minv"];
    // The analytic derivatives against the other analytic models' central
    // differences (errors about 4e-11 of the scale, 1e-6 leaves margin).
    // Rapier's are there too, but its terms' rounding on this arm's ideal
    // rods (κ²ε ≈ 5e-3, its q̈ off by 3e-5) divided by the step is no
    // derivative: they are not compared.
    for name in ["closed-form", "lagrange-euler", "rapier"] {
        let m = &models[name];
        assert_eq!(
            m["M"].as_array().unwrap().len(),
            3,
            "{name}: the old keys stay"
        );
        for key in keys {
            let got = rows(&m["derivatives"][key]);
            if name != "rapier" {
                let g = gap(&got, &rows(&reference[key]));
                assert!(g <= 1e-6, "{name}: {key} off by {g:e}");
            }
        }
    }
    // M⁻¹ M = 1.
    let (minv, mass) = (rows(&reference["Minv"]), rows(&models["recursive"]["M"]));
    for (i, row) in minv.iter().enumerate() {
        for j in 0..3 {
            let x: f64 = row.iter().zip(&mass).map(|(a, m)| a * m[j]).sum();
            assert!(
                (x - f64::from(u8::from(i == j))).abs() < 1e-9,
                "M⁻¹M[{i}][{j}] = {x}"
            );
        }
    }
    // At the torque the acceleration gave, --tau lands on the same state.
    let tau: Vec<String> = reference["tau"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap().to_string())
        .collect();
    let tau = tau.join(",");
    let mut args = vec!["dynamics", ARM];
    args.extend(state);
    args.extend(["--tau", &tau, "--derivatives", "--model", "recursive"]);
    let by_tau = json(&args);
    let d = &by_tau["models"]["recursive"]["derivatives"];
    for (a, b) in d["qdd"].as_array().unwrap().iter().zip([0.2, -0.4, 1.0]) {
        assert!((a.as_f64().unwrap() - b).abs() < 1e-9, "q̈ {a} against {b}");
    }
    assert!(gap(&rows(&d["dqdd_dq"]), &rows(&reference["dqdd_dq"])) < 1e-9);
    // Without --derivatives there is no derivatives key.
    let mut args = vec!["dynamics", ARM];
    args.extend(state);
    assert!(
        json(&args)["models"]["recursive"]
            .get("derivatives")
            .is_none()
    );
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

#[test]
fn ik_reproduces_table_iv() {
    let v = json(&[
        "ik",
        ARM,
        "--target",
        "0.15,0.25,0.2",
        "--branch",
        "elbow-down",
    ]);
    let q: Vec<f64> = v["q"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // Table IV prints 4 decimals: 1.0304, -0.3373, 0.3349.
    for (a, b) in q.iter().zip([1.0304, -0.3373, 0.3349]) {
        assert!((a - b).abs() <= 0.5e-4, "{q:?}");
    }
    let out = armcheck(&["ik", ARM, "--target", "1,0,0"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("outside the reachable shell"));
}

#[test]
fn lqr_reports_the_design() {
    let v = json(&["lqr", ARM, "--goal", "0.15,0.25,0.2"]);
    assert_eq!(v["K"].as_array().unwrap().len(), 3);
    assert_eq!(v["A"].as_array().unwrap().len(), 6);
    assert_eq!(v["B"][0].as_array().unwrap().len(), 3);
    assert!(v["care_residual"].as_f64().unwrap() < 1e-9);
    // Every pole in the left half-plane.
    assert!(
        v["poles"]
            .as_array()
            .unwrap()
            .iter()
            .all(|p| p[0].as_f64().unwrap() < 0.0)
    );
}

#[test]
fn simulate_reports_metrics_per_plant_and_controller() {
    let v = json(&[
        "simulate",
        ARM,
        "--from",
        "0.7854,-1.628,1.6264",
        "--to",
        "1.0304,-0.3373,0.3349",
        "--duration",
        "0.5",
    ]);
    for plant in ["analytic", "rapier"] {
        for controller in ["lqr", "pid"] {
            let m = &v["metrics"][plant][controller];
            assert!(
                m["joints"][0]["peak_torque_nm"].as_f64().unwrap() > 0.0,
                "{plant}/{controller}: {m}"
            );
            assert!(m["joints"][0].get("settling_time_s").is_some());
            assert!(m["joints"][0].get("overshoot_pct").is_some());
        }
    }
}

#[test]
fn crosscheck_agrees_on_the_paper_arm() {
    let v = json(&["crosscheck", ARM, "--states", "50"]);
    assert_eq!(v["agree"], true);
    assert!(v["terms"].as_array().unwrap().len() >= 4);
    let order = v["trajectory"]["observed_order"].as_f64().unwrap();
    assert!((0.8..=1.2).contains(&order), "{order}");
}

#[test]
fn reproduce_writes_every_file_it_lists() {
    let dir = std::env::temp_dir().join(format!("armcheck-reproduce-{}", std::process::id()));
    let v = json(&["reproduce", "--out", dir.to_str().unwrap()]);
    for key in ["lqr", "pid", "audit", "files"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let files = v["files"].as_array().unwrap();
    assert!(files.len() >= 10);
    for f in files {
        let path = f.as_str().unwrap();
        let meta = std::fs::metadata(path).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert!(meta.len() > 0, "{path} is empty");
    }
    let written: Value =
        serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(written["files"], v["files"]);
    assert!(
        std::fs::read_to_string(dir.join("report.md"))
            .unwrap()
            .contains("![LQR")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn crosscheck_passes_on_every_shipped_arm() {
    let arms: [(&str, Option<&str>); 6] = [
        ("urdf/spherical_arm.urdf", None),
        ("urdf/ur5.urdf", None),
        ("urdf/puma560.urdf", None),
        ("urdf/panda.urdf", Some("panda_hand_tcp")),
        ("urdf/planar_2link.urdf", None),
        ("urdf/test_rotated_inertials.urdf", None),
    ];
    for (urdf, tip) in arms {
        let mut args = vec!["crosscheck", urdf, "--states", "30"];
        if let Some(t) = tip {
            args.extend(["--tip", t]);
        }
        let v = json(&args);
        assert_eq!(v["agree"], true, "{urdf}: {}", v["terms"]);
        let order = v["trajectory"]["observed_order"].as_f64().unwrap();
        // Rapier's step is first order; 0.8–1.2 as in the engine tests.
        assert!((0.8..=1.2).contains(&order), "{urdf}: order {order}");
    }
}
