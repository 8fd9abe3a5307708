//! `log-check`: the models against the real Panda log, against synthetic
//! logs whose torques and friction are known, and the command's contract.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use armcheck::dynamics::{Dynamics, recursive::Recursive};
use armcheck::log::check::{COULOMB_WIDTH, Friction, ModelCheck, Verdict, check_log, fit_friction};
use armcheck::log::{LogOptions, read_log_text};
use armcheck::registry::RECURSIVE;
use armcheck::{ArmModel, LoadOptions, models};
use nalgebra::DVector;
use serde_json::Value;

const PANDA_URDF: &str = "urdf/panda.urdf";
const PANDA_LOG: &str = "tests/fixtures/panda_gaz2019/exciting_traj_1.csv";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn panda() -> ArmModel {
    let options = LoadOptions {
        tip: Some("panda_hand".into()),
        ..LoadOptions::default()
    };
    ArmModel::from_urdf_file(root().join(PANDA_URDF), &options).unwrap()
}

fn armcheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .current_dir(root())
        .args(args)
        .output()
        .unwrap()
}

fn panda_json(extra: &[&str]) -> Value {
    let mut args = vec![
        "log-check",
        PANDA_URDF,
        PANDA_LOG,
        "--tip",
        "panda_hand",
        "--json",
    ];
    args.extend(extra);
    let out = armcheck(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON document")
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

#[test]
fn the_panda_log_against_the_urdf() {
    let v = panda_json(&[]);
    // The reader's counts (the log's README: 1,255 stale rows; 21 s at 1 ms less 2 × 0.3 s).
    assert_eq!(v["samples"], 20_400);
    assert_eq!(v["dropped_stale"], 1_255);
    assert!((number(&v["resampled_dt"]) - 1e-3).abs() < 1e-9);
    assert_eq!(v["cutoff_hz"], 10.0);
    // The closed forms fit only the paper's arm: listed, not run.
    assert_eq!(v["models"]["closed-form"]["available"], false);
    let joints = |model: &str| v["models"][model]["joints"].as_array().unwrap().clone();
    let recursive = joints("recursive");
    assert_eq!(recursive.len(), 7);
    for j in &recursive {
        for key in [
            "name",
            "torque_rms",
            "residual_rms",
            "residual_max",
            "explained",
            "residual_rms_after_friction",
        ] {
            assert!(!j[key].is_null(), "{key}");
        }
        for key in ["coulomb", "viscous", "offset"] {
            assert!(j["friction"][key].is_number(), "friction.{key}");
        }
        // A least-squares fit that may set every term to zero cannot leave more.
        assert!(number(&j["residual_rms_after_friction"]) <= number(&j["residual_rms"]));
        assert!(number(&j["residual_max"]) >= number(&j["residual_rms"]));
        let worst = &j["worst"];
        // The worst 0.5 s is at least as bad as the whole log on average.
        assert!(number(&worst["residual_rms"]) >= number(&j["residual_rms"]));
        assert!((number(&worst["end_s"]) - number(&worst["start_s"]) - 0.499).abs() < 1e-6);
    }
    // The URDF has no friction and its gravity load is largest on joints 2
    // and 4 (the shoulder and the elbow carry the arm): they have the two
    // largest residuals.
    let rms: Vec<f64> = recursive
        .iter()
        .map(|j| number(&j["residual_rms"]))
        .collect();
    let mut order: Vec<usize> = (0..7).collect();
    order.sort_by(|&a, &b| rms[b].total_cmp(&rms[a]));
    let mut top = [order[0] + 1, order[1] + 1];
    top.sort();
    assert_eq!(top, [2, 4], "residual RMS per joint: {rms:?}");
    // Still, the URDF explains most of the big joints' torque: the gravity
    // it models is most of what they carry (> 90 % of the variance).
    for j in [1, 3] {
        assert!(number(&recursive[j]["explained"]) > 0.9, "joint {}", j + 1);
    }
    // Models of the same URDF, one physics: their residuals agree to rounding
    // (crosscheck holds them to 1e-9 of each term's scale; MuJoCo, with its
    // feature, measured 1e-15 here).
    let others: &[&str] = if cfg!(feature = "mujoco") {
        &["lagrange-euler", "rapier", "mujoco"]
    } else {
        &["lagrange-euler", "rapier"]
    };
    for &other in others {
        for (a, b) in recursive.iter().zip(joints(other)) {
            let (x, y) = (number(&a["residual_rms"]), number(&b["residual_rms"]));
            assert!((x - y).abs() <= 1e-9 * x, "{other}: {x} vs {y}");
        }
    }
}

/// Joint j moves as a_j sin(2π f_j t) + c_j (slow: the filter passes it whole).
fn motion(j: usize, t: f64) -> (f64, f64, f64) {
    let (a, f) = (0.3 + 0.05 * j as f64, 0.2 + 0.05 * j as f64);
    let c = -0.2 * (j % 2) as f64 - 1.2 * f64::from(u8::from(j == 3));
    let w = 2.0 * PI * f;
    (
        a * (w * t).sin() + c,
        a * w * (w * t).cos(),
        -a * w * w * (w * t).sin(),
    )
}

/// A 1 ms log of the Panda moving as [`motion`], its torques the URDF's
/// inverse dynamics plus `friction(j, t, q̇)`.
fn synthetic(friction: impl Fn(usize, f64, f64) -> f64) -> String {
    let arm = panda();
    let mut model = Recursive::new(&arm);
    let mut out = String::from("t");
    for prefix in ["q", "qd", "tau"] {
        for i in 1..=7 {
            out += &format!(",{prefix}{i}");
        }
    }
    out.push('\n');
    let mut tau = DVector::zeros(7);
    for k in 0..6000 {
        let t = k as f64 * 1e-3;
        let s: Vec<(f64, f64, f64)> = (0..7).map(|j| motion(j, t)).collect();
        let q = DVector::from_iterator(7, s.iter().map(|m| m.0));
        let qd = DVector::from_iterator(7, s.iter().map(|m| m.1));
        let qdd = DVector::from_iterator(7, s.iter().map(|m| m.2));
        model.inverse_dynamics(&q, &qd, &qdd, &mut tau).unwrap();
        let mut row = vec![format!("{t}")];
        row.extend(q.iter().chain(qd.iter()).map(|x| format!("{x}")));
        row.extend((0..7).map(|j| format!("{}", tau[j] + friction(j, t, qd[j]))));
        out += &row.join(",");
        out.push('\n');
    }
    out
}

fn recursive_joints(text: &str) -> Vec<armcheck::log::check::JointCheck> {
    let arm = panda();
    let log = read_log_text(text, "synthetic.csv", &arm, &LogOptions::default()).unwrap();
    let report = check_log(&arm, &log, &[RECURSIVE]);
    match &report.models[0].1 {
        ModelCheck::Ran { joints, .. } => joints.clone(),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_log_made_by_the_urdf_holds_on_every_joint() {
    for j in recursive_joints(&synthetic(|_, _, _| 0.0)) {
        // The only error is the reader's q̈: central differences of the filtered
        // logged q̇ err by dt²/6·|q⁗| ≤ (1 ms)²/6 · 58 rad/s⁴ ≈ 1e-5 rad/s², times
        // inertias under 3 kg·m²: 3e-5 N·m (measured: at most 2.7e-6).
        assert!(j.residual_rms < 3e-5, "{}: {}", j.name, j.residual_rms);
        // Against torques whose spread is at least 0.02 N·m (joint 7's):
        // (3e-5 / 0.02)² ≈ 2.3e-6.
        assert!(j.explained > 1.0 - 3e-6, "{}: {}", j.name, j.explained);
        assert_eq!(j.verdict, Verdict::Holds);
    }
}

#[test]
fn viscous_friction_and_an_offset_added_to_the_log_are_found() {
    // Linear in q̇, so the zero-phase filter passes them exactly as it passes q̇.
    let truth = |j: usize| (0.5 + 0.1 * j as f64, 0.3 - 0.1 * j as f64);
    for (j, check) in recursive_joints(&synthetic(|j, _, qd| truth(j).0 * qd + truth(j).1))
        .iter()
        .enumerate()
    {
        let (fv, f0) = truth(j);
        // The model's own error is below 3e-5 N·m (the test above); against
        // columns of order 1 (q̇ ~ 1 rad/s, tanh, 1) it moves the fit by as much.
        assert!(
            (check.friction.viscous - fv).abs() < 1e-4,
            "{}: {:?}",
            check.name,
            check.friction
        );
        assert!(
            (check.friction.offset - f0).abs() < 1e-4,
            "{}: {:?}",
            check.name,
            check.friction
        );
        assert!(
            check.friction.coulomb.abs() < 1e-4,
            "{}: {:?}",
            check.name,
            check.friction
        );
        assert!(check.residual_rms_after_friction < 3e-5);
    }
}

#[test]
fn the_worst_stretch_is_where_the_log_departs_from_the_model() {
    // 1 N·m more on joint 3 from 2.0 to 2.5 s: the worst 0.5 s window is
    // that one, to within the filter's smearing of the step's edges
    // (a few ms at 10 Hz) and the grid step.
    let joints = recursive_joints(&synthetic(|j, t, _| {
        if j == 2 && (2.0..2.5).contains(&t) {
            1.0
        } else {
            0.0
        }
    }));
    let worst = joints[2].worst;
    assert!((worst.start_s - 2.0).abs() < 5e-3, "{worst:?}");
    assert!((worst.end_s - 2.499).abs() < 5e-3, "{worst:?}");
    // Nearly the whole step's RMS, 1 N·m, inside it.
    assert!(
        worst.residual_rms > 0.95 && worst.residual_rms < 1.0,
        "{worst:?}"
    );
    // The other joints see nothing of it.
    assert!(joints[3].residual_rms < 3e-5);
}

#[test]
fn the_friction_fit_recovers_a_known_friction_exactly() {
    let truth = Friction {
        coulomb: 0.7,
        viscous: -0.25,
        offset: 0.1,
    };
    // Velocities through zero, slowly enough that the smooth step is sampled.
    let qd: Vec<f64> = (0..4001)
        .map(|k| 0.8 * (k as f64 * 2e-3 - 4.0).sin())
        .collect();
    let r: Vec<f64> = qd.iter().map(|&v| truth.torque(v)).collect();
    let (fit, left) = fit_friction(&qd, &r);
    // Exact data, three well-conditioned columns: rounding only.
    for (a, b) in [(fit.coulomb, 0.7), (fit.viscous, -0.25), (fit.offset, 0.1)] {
        assert!((a - b).abs() < 1e-10, "{fit:?}");
    }
    assert!(left < 1e-10);
    assert!(
        (truth.torque(3.0 * COULOMB_WIDTH) - (0.7 * (3.0_f64).tanh() - 0.75 * COULOMB_WIDTH + 0.1))
            .abs()
            < 1e-15
    );
    // A joint that never moves: the minimum-norm fit, no NaN.
    let (still, _) = fit_friction(&[0.0; 100], &[0.5; 100]);
    assert!((still.offset - 0.5).abs() < 1e-12 && still.coulomb == 0.0);
}

#[test]
fn figures_are_written_one_per_joint_and_nothing_on_a_bad_log() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figures");
    let target = out.to_str().unwrap();
    let ok = armcheck(&[
        "log-check",
        PANDA_URDF,
        PANDA_LOG,
        "--tip",
        "panda_hand",
        "--model",
        "recursive",
        "--out",
        target,
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 7);
    assert_eq!(names[3], "joint4_panda_joint4.svg");
    let svg = std::fs::read_to_string(out.join(&names[3])).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("residual") && svg.contains("recursive"));

    // A log with a NaN: an error naming file, line and column; no folder.
    let bad_dir = dir.path().join("never");
    let log = dir.path().join("nan.csv");
    let text = std::fs::read_to_string(root().join(PANDA_LOG)).unwrap();
    let broken = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 99 {
                let mut f: Vec<&str> = l.split(',').collect();
                f[16] = "nan";
                f.join(",")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&log, broken).unwrap();
    let failed = armcheck(&[
        "log-check",
        PANDA_URDF,
        log.to_str().unwrap(),
        "--tip",
        "panda_hand",
        "--out",
        bad_dir.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(failed.status.code(), Some(1));
    let message: Value = serde_json::from_slice(&failed.stdout).unwrap();
    let message = message["error"].as_str().unwrap();
    assert!(
        message.contains("nan.csv: line 100, column `tau2`: 'nan' is not a finite number"),
        "{message}"
    );
    assert!(!bad_dir.exists());
    assert!(std::fs::read_dir(dir.path()).unwrap().all(|e| {
        !e.unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with(".armcheck")
    }));
}

#[test]
fn a_urdf_whose_joints_do_not_match_the_log_is_refused() {
    // UR5 has six joints; the Panda log has q7 and tau7.
    let out = armcheck(&["log-check", "urdf/ur5.urdf", PANDA_LOG]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("exciting_traj_1.csv: column 8 `q7` is for a joint the URDF's chain does not have; the chain has 6"), "{err}");
    // Unknown model names list the known ones.
    let out = armcheck(&[
        "log-check",
        PANDA_URDF,
        PANDA_LOG,
        "--tip",
        "panda_hand",
        "--model",
        "nope",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains(&models::names().join(", ")));
    // The reader's options reach it: a bad mapping is the reader's error, a
    // malformed one a usage error.
    let mapped = armcheck(&[
        "log-check",
        PANDA_URDF,
        PANDA_LOG,
        "--tip",
        "panda_hand",
        "--columns",
        "tau9=tau1",
    ]);
    assert_eq!(mapped.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&mapped.stderr)
            .contains("--columns tau9=tau1: `tau9` is not a key")
    );
    let malformed = armcheck(&["log-check", PANDA_URDF, PANDA_LOG, "--columns", "tau1"]);
    assert_eq!(malformed.status.code(), Some(2));
    let nyquist = armcheck(&[
        "log-check",
        PANDA_URDF,
        PANDA_LOG,
        "--tip",
        "panda_hand",
        "--cutoff",
        "600",
    ]);
    assert!(
        String::from_utf8_lossy(&nyquist.stderr)
            .contains("--cutoff = 600: must be below half the sampling rate, 500.000 Hz at the median step 1.000000 ms")
    );
    assert!(Path::new(&root().join(PANDA_LOG)).exists());
}
