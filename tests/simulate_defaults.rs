//! `simulate` with its default options on every shipped arm and on the
//! example-robot-data arms of the new-user report (issue 22, items 1 and 2):
//! the LQR's weights and the PID's gains come from the arm, the time step is
//! shortened where the loop asks for it, and every run settles on both
//! plants.

use std::path::Path;
use std::process::{Command, Output};

use armcheck::model::JointKind;
use armcheck::{ArmModel, LoadOptions};
use serde_json::Value;

fn armcheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap()
}

fn json(args: &[&str]) -> Value {
    let out = armcheck(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The example-robot-data arms and the `--tip` each needs (the grippers'
/// fingers are leaves too).
const ERD: &[(&str, Option<&str>)] = &[
    ("tests/fixtures/erd/ur3.urdf", None),
    ("tests/fixtures/erd/xarm7.urdf", None),
    ("tests/fixtures/erd/so100.urdf", None),
    ("tests/fixtures/erd/panda.urdf", Some("panda_hand")),
    ("tests/fixtures/erd/tiago.urdf", Some("arm_tool_link")),
    ("tests/fixtures/erd/talos_left_arm.urdf", None),
];

/// The shipped arms, with the tip of the one that has fingers.
fn shipped() -> Vec<(String, Option<&'static str>)> {
    let mut arms: Vec<_> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
        .map(|p| {
            let name = format!("urdf/{}", p.file_name().unwrap().to_str().unwrap());
            let tip = name.contains("panda").then_some("panda_hand");
            (name, tip)
        })
        .collect();
    arms.sort();
    arms
}

/// The move of the test: from the middle of each joint's range (0 where
/// unlimited) a short step, 0.05 rad (5 mm on a prismatic joint) on arms of
/// up to three joints and shrinking as 3/n beyond, so that the move stays
/// near the goal the controllers are designed about on 48 joints as on 3.
fn short_move(model: &ArmModel) -> (String, String) {
    let n = model.dof();
    let scale = (3.0 / n as f64).min(1.0);
    let (mut from, mut to) = (Vec::new(), Vec::new());
    for j in model.joints() {
        let mid = 0.5 * (j.limits.lower + j.limits.upper);
        let mid = if mid.is_finite() { mid } else { 0.0 };
        let step = if j.kind == JointKind::Prismatic {
            0.005
        } else {
            0.05
        } * scale;
        // Step toward the middle of the range from whichever side has room.
        let start = if mid - step >= j.limits.lower {
            mid - step
        } else {
            mid
        };
        from.push(format!("{start}"));
        to.push(format!("{}", start + step));
    }
    (from.join(","), to.join(","))
}

/// Every moving joint of every run settles within the run.
fn assert_settles(arm: &str, v: &Value) {
    let duration = v["duration"].as_f64().unwrap();
    for plant in ["analytic", "rapier"] {
        for controller in ["lqr", "pid"] {
            let joints = v["metrics"][plant][controller]["joints"]
                .as_array()
                .unwrap_or_else(|| panic!("{arm}: no {plant}/{controller} run: {v}"));
            for (i, j) in joints.iter().enumerate() {
                if j["step"].as_f64().unwrap() == 0.0 {
                    continue;
                }
                let settled = j["settling_time_s"].as_f64();
                assert!(
                    settled.is_some_and(|t| t <= duration),
                    "{arm}: {plant}/{controller} joint {} never settles: {j}",
                    i + 1
                );
            }
        }
    }
}

fn simulate_with_defaults(arm: &str, tip: Option<&str>) -> Result<Value, String> {
    let model = ArmModel::from_urdf_file(
        arm,
        &LoadOptions {
            tip: tip.map(str::to_string),
            ..LoadOptions::default()
        },
    )
    .map_err(|e| e.to_string())?;
    let (from, to) = short_move(&model);
    let mut args = vec!["simulate", arm, "--from", &from, "--to", &to, "--json"];
    if let Some(t) = tip {
        args.extend(["--tip", t]);
    }
    let v = json(&args);
    assert_settles(arm, &v);
    let rule = v["weights"]["rule"].as_str().unwrap();
    let expected = if arm.ends_with("spherical_arm.urdf") {
        "paper"
    } else {
        "arm-scaled"
    };
    assert_eq!(rule, expected, "{arm}");
    let step = &v["step"];
    // The step used is the one asked for, or the stable one: dt·|λ| ≤ 0.5
    // (to rounding: dt = 0.5/|λ| when shortened).
    assert!(
        step["dt_pole"].as_f64().unwrap() <= 0.5 * (1.0 + 1e-12),
        "{arm}: {step}"
    );
    assert_eq!(step["dt"], v["dt"], "{arm}");
    Ok(v)
}

/// Runs every arm of `arms`; each must load, settle and say how.
fn every_arm_settles(arms: Vec<(String, Option<&str>)>) {
    let mut ran = Vec::new();
    for (arm, tip) in &arms {
        let v = simulate_with_defaults(arm, *tip).unwrap_or_else(|e| panic!("{arm}: {e}"));
        ran.push(format!(
            "{arm}: ω {} rad/s, dt {:.3e} s ({} pole {:.3e} /s)",
            v["weights"]["omega"],
            v["dt"].as_f64().unwrap(),
            v["step"]["controller"],
            v["step"]["fastest_pole"].as_f64().unwrap()
        ));
    }
    println!("{}", ran.join("\n"));
    assert_eq!(ran.len(), arms.len());
}

#[test]
fn every_shipped_arm_settles_under_the_default_options_on_both_plants() {
    every_arm_settles(shipped());
}

#[test]
fn the_example_robot_data_arms_settle_under_the_default_options_on_both_plants() {
    every_arm_settles(ERD.iter().map(|(a, t)| (a.to_string(), *t)).collect());
}

/// The UR5 command of `docs/guide/engines.md` (`--plant mujoco --mujoco-integrator rk4`),
/// which ran away at its defaults (fastest pole 1.7e5 /s under the paper's
/// weights). Without the feature the same move runs on the default plants.
#[test]
fn the_engine_guides_ur5_command_settles() {
    let mut args = vec![
        "simulate",
        "urdf/ur5.urdf",
        "--from",
        "0,0,0,0,0,0",
        "--to",
        "0.2,0.1,0,0,0,0",
        "--json",
    ];
    if cfg!(feature = "mujoco") {
        args.extend(["--plant", "mujoco", "--mujoco-integrator", "rk4"]);
    }
    let v = json(&args);
    let plant = if cfg!(feature = "mujoco") {
        "mujoco"
    } else {
        "analytic"
    };
    for controller in ["lqr", "pid"] {
        let joints = v["metrics"][plant][controller]["joints"]
            .as_array()
            .unwrap();
        for j in &joints[..2] {
            assert!(j["settling_time_s"].as_f64().is_some(), "{controller}: {j}");
        }
        // Joints 3 to 6 are asked not to move.
        for j in &joints[2..] {
            assert_eq!(j["step"].as_f64(), Some(0.0));
        }
    }
    assert_eq!(v["weights"]["rule"], "arm-scaled");
}

const UR5_MOVE: [&str; 6] = [
    "simulate",
    "urdf/ur5.urdf",
    "--from",
    "0,0,0,0,0,0",
    "--to",
    "0.2,0.1,0,0,0,0",
];

/// The paper's pattern of weights, given on the UR5.
const STIFF_Q: &str = "1e4,1e4,1e4,1e4,1e4,1e4,500,500,500,500,500,500";

/// Given weights that make the loop stiff: the step is shortened to the
/// stable one and the run settles; where that step would take more than the
/// cap, the error says so and names weights to try.
#[test]
fn stiff_given_weights_shorten_the_step_or_say_which_weights_to_try() {
    let mut args = UR5_MOVE.to_vec();
    args.extend([
        "--q-diag",
        STIFF_Q,
        "--controller",
        "lqr",
        "--plant",
        "analytic",
        "--duration",
        "0.02",
        "--json",
    ]);
    let v = json(&args);
    let step = &v["step"];
    assert_eq!(step["shortened"], true, "{step}");
    assert_eq!(step["requested_dt"], 1e-4);
    let pole = step["fastest_pole"].as_f64().unwrap();
    // The UR5's light wrist under these weights (tests/arms.rs measures 1.70e5 /s).
    assert!((1.6e5..1.8e5).contains(&pole), "{pole}");
    let dt = v["dt"].as_f64().unwrap();
    assert!((dt * pole - 0.5).abs() < 1e-12, "{dt}");
    assert_eq!(v["weights"]["rule"], "given");

    let mut args = UR5_MOVE.to_vec();
    args.extend(["--q-diag", STIFF_Q, "--duration", "1000"]);
    let out = armcheck(&args);
    assert_eq!(out.status.code(), Some(1));
    let message = String::from_utf8_lossy(&out.stderr);
    for needed in [
        "fastest closed-loop pole is 1.708e5 /s",
        "more than the 1e8 allowed",
        "drop --q-diag and --r-diag",
        "--q-diag 1.1961e5",
        "--r-diag ",
    ] {
        assert!(message.contains(needed), "'{needed}' not in: {message}");
    }
}

/// The xArm7's damping (d/M up to 1.5e4 /s on its wrist) overwhelmed the
/// fixed Kp = M ω² (joints 1, 2 never settled in 3 s); the rules now count
/// it in. The default rule (computed torque, whose gains at the goal are the
/// decoupled rule's) cancels it: Kd + D = 2ζω M(goal) and
/// Kp = ω² M(goal), entry by entry, so that every joint alone reads ω and
/// ζ. The per-joint rule (`--pid-rule per-joint`, the old default) gives
/// the joints whose damping exceeds 2ζ M_ii ω Kd = 0 and Kp = d ω / (2ζ).
/// A joint asked not to move is "no move", and a PID-only run prints no
/// LQR gain.
#[test]
fn the_pid_rule_counts_the_urdf_damping_in() {
    let args = [
        "simulate",
        "tests/fixtures/erd/xarm7.urdf",
        "--from",
        "0,0,0,0,0,0,0",
        "--to",
        "0.1,0.1,0,0,0,0,0",
        "--controller",
        "pid",
        "--plant",
        "analytic",
    ];
    let out = armcheck(&args);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("LQR"), "{text}");
    assert!(!text.contains("never"), "{text}");
    assert!(text.contains("computed torque"), "{text}");
    assert_eq!(text.matches("no move").count(), 5, "{text}");
    let mut json_args = args.to_vec();
    json_args.push("--json");
    let v = json(&json_args);
    let gains = &v["gains"];
    assert_eq!(gains["k"], Value::Array(Vec::new()));
    assert!(v["weights"].is_null());
    assert_eq!(gains["pid_rule"], "computed-torque");
    let matrix = |key: &str| -> Vec<Vec<f64>> {
        gains[key]
            .as_array()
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
    };
    let (kp, ki, kd) = (
        matrix("kp_matrix"),
        matrix("ki_matrix"),
        matrix("kd_matrix"),
    );
    // The xArm7's URDF damping per joint (its <dynamics damping>).
    let info: Value = json(&["info", "tests/fixtures/erd/xarm7.urdf", "--json"]);
    let d: Vec<f64> = info["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["damping"].as_f64().unwrap())
        .collect();
    assert_eq!(d[0], 10.0);
    let (w, z) = (10.0, 0.8);
    for i in 0..7 {
        // The old keys are the matrices' diagonals.
        assert_eq!(gains["kp"][i].as_f64().unwrap(), kp[i][i]);
        assert_eq!(gains["kd"][i].as_f64().unwrap(), kd[i][i]);
        for j in 0..7 {
            // Kp = ω² M and Kd + D = 2ζω M: (Kd + D) ω / (2ζ) = Kp, and
            // Ki = Kp ω / 10, to rounding of entries up to 1.6e2.
            let damped = kd[i][j] + if i == j { d[i] } else { 0.0 };
            assert!(
                (damped * w / (2.0 * z) - kp[i][j]).abs() < 1e-12 * 200.0,
                "{i},{j}"
            );
            assert!(
                (ki[i][j] - kp[i][j] * w / 10.0).abs() < 1e-12 * 200.0,
                "{i},{j}"
            );
        }
        assert!((gains["pid_joint_omega"][i].as_f64().unwrap() - w).abs() < 1e-12);
        assert!((gains["pid_joint_zeta"][i].as_f64().unwrap() - z).abs() < 1e-12);
    }
    // M couples joints 1 and 2 here: the gains are not diagonal.
    assert!(kp[0][1].abs() > 1e-3, "{:?}", kp[0]);
    // Joint 1: M11 = 0.138 kg·m² at this goal, d = 10 N·m·s > 2ζ M11 ω = 2.2:
    // the decoupled rule cancels the excess, Kd_11 < 0.
    assert!(kd[0][0] < 0.0);
    let damped_joints = |v: &Value| -> Vec<u64> {
        v["gains"]["pid_damped_joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j.as_u64().unwrap())
            .collect()
    };
    assert_eq!(damped_joints(&v), [1, 2, 3, 5, 6, 7]);
    // The per-joint rule: Kd = 0, Kp = d ω / (2ζ) = 10 · 10 / 1.6 = 62.5 exactly.
    json_args.extend(["--pid-rule", "per-joint"]);
    let v = json(&json_args);
    assert_eq!(v["gains"]["pid_rule"], "per-joint");
    assert_eq!(v["gains"]["kp"][0], 62.5);
    assert_eq!(v["gains"]["kd"][0], 0.0);
    assert_eq!(v["gains"]["kp_matrix"][0][1], 0.0);
    assert_eq!(damped_joints(&v), [1, 2, 3, 5, 6, 7]);
    // Both rules settle every moving joint.
    for v in [
        &v,
        &json(&args.iter().copied().chain(["--json"]).collect::<Vec<_>>()),
    ] {
        for j in v["metrics"]["analytic"]["pid"]["joints"]
            .as_array()
            .unwrap()
        {
            if j["step"].as_f64().unwrap() != 0.0 {
                assert!(j["settling_time_s"].as_f64().is_some(), "{j}");
            }
        }
    }
}

/// A PID rule cannot go with given gains.
#[test]
fn the_pid_rule_cannot_go_with_given_gains() {
    let out = armcheck(&[
        "simulate",
        "urdf/planar_2link.urdf",
        "--from",
        "0,0",
        "--to",
        "0.1,0.1",
        "--kp",
        "1,1",
        "--ki",
        "1,1",
        "--kd",
        "1,1",
        "--pid-rule",
        "per-joint",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("--pid-rule shapes the PID rule"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A default run with files writes at most about 10 MB of CSV in all.
#[test]
fn the_default_csv_stride_keeps_a_move_within_its_budget() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    let v = json(&[
        "simulate",
        "urdf/planar_2link.urdf",
        "--from",
        "0,0",
        "--to",
        "0.1,0.1",
        "--out",
        out_dir.to_str().unwrap(),
        "--json",
    ]);
    // 4 runs of 30,001 samples at most 25 · 7 bytes a row: 21.0 MB, so
    // every 3rd sample.
    assert_eq!(v["every"], 3);
    let mut bytes = 0;
    for entry in std::fs::read_dir(&out_dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "csv") {
            let csv = std::fs::read_to_string(&path).unwrap();
            // Samples 0, 3, …, 30000: 10,001 rows and the header.
            assert_eq!(csv.lines().count(), 1 + 10_001, "{}", path.display());
            bytes += csv.len();
        }
    }
    assert!(
        bytes > 0 && bytes <= armcheck::scenario::CSV_BUDGET,
        "{bytes}"
    );
}

/// `simulate --out` writes a torque figure beside each response figure,
/// and a prismatic joint gets metres (m, m/s, N) on axes of its own
/// (issue 22, item 9): here a revolute shoulder carrying a prismatic slide.
#[test]
fn simulate_writes_the_torque_figure_and_puts_prismatic_joints_on_their_own_axes() {
    const SLIDER: &str = r#"<robot name="slider">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia ixx="0.03" iyy="0.03" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="slide"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.002" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
  <joint name="extend" type="prismatic"><parent link="arm"/><child link="slide"/><origin xyz="0 0 0.4"/><axis xyz="1 0 0"/><limit lower="0" upper="0.3" effort="50" velocity="1"/></joint>
</robot>
"#;
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("slider.urdf");
    std::fs::write(&urdf, SLIDER).unwrap();
    let out = dir.path().join("run");
    let v = json(&[
        "simulate",
        urdf.to_str().unwrap(),
        "--from",
        "0,0.1",
        "--to",
        "0.2,0.15",
        "--duration",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    let files: Vec<String> = v["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    for controller in ["lqr", "pid"] {
        let response =
            std::fs::read_to_string(out.join(format!("{controller}_response.svg"))).unwrap();
        let torques =
            std::fs::read_to_string(out.join(format!("{controller}_torques.svg"))).unwrap();
        assert!(
            files
                .iter()
                .any(|f| f.ends_with(&format!("{controller}_torques.svg"))),
            "{files:?}"
        );
        for axis in [
            "joint angle θ (rad)",
            "joint position d (m)",
            "joint velocity θ̇ (rad/s)",
            "joint velocity ḋ (m/s)",
        ] {
            assert!(response.contains(axis), "{controller}: no axis '{axis}'");
        }
        for axis in ["joint torque τ (N·m)", "joint force f (N)"] {
            assert!(torques.contains(axis), "{controller}: no axis '{axis}'");
        }
        // The legend names the slide d2 and f2.
        assert!(response.contains("d2 analytic") && torques.contains("f2 rapier"));
    }
}

/// TIAGo's short move of `every_arm_settles`, PID only, on the analytic
/// plant, under `rule`: each joint's (settling time, overshoot %).
fn tiago_pid(rule: &str) -> Vec<(f64, f64)> {
    let arm = "tests/fixtures/erd/tiago.urdf";
    let model = ArmModel::from_urdf_file(
        arm,
        &LoadOptions {
            tip: Some("arm_tool_link".into()),
            ..LoadOptions::default()
        },
    )
    .unwrap();
    let (from, to) = short_move(&model);
    let v = json(&[
        "simulate",
        arm,
        "--tip",
        "arm_tool_link",
        "--from",
        &from,
        "--to",
        &to,
        "--controller",
        "pid",
        "--plant",
        "analytic",
        "--pid-rule",
        rule,
        "--json",
    ]);
    v["metrics"]["analytic"]["pid"]["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| {
            (
                j["settling_time_s"].as_f64().unwrap_or(f64::INFINITY),
                j["overshoot_pct"].as_f64().unwrap_or(f64::NAN),
            )
        })
        .collect()
}

/// Issue 22 item 2. Under gains fixed at M(goal) (`--pid-rule decoupled`)
/// TIAGo's light wrist joints 6 and 8 overshoot by 40 % and 73 % and
/// joint 6 settles at 3.02 s, past the default 3 s run: away from the goal
/// the arm is M(q) q̈ + C q̇ = M(goal) v, not q̈ = v. The default rule
/// schedules the same gains with M(q) (computed torque), and every joint
/// then has the one designed loop s³ + 16 s² + 100 s + 100: measured 2.148 to
/// 2.151 s and 15.57 to 15.63 % on all eight joints (the design's 2.2 s and
/// 16 %, to the 2 % band's discreteness).
#[test]
fn tiagos_wrist_settles_as_designed_under_the_default_pid() {
    let scheduled = tiago_pid("computed-torque");
    for (j, (settle, overshoot)) in scheduled.iter().enumerate() {
        // Every joint within 1 % of the others' 2.15 s and 16 %: the loop is
        // the same linear one on every joint; a joint whose modes moved (as
        // joint 6's under the fixed gains) misses by 40 % or more.
        assert!((settle - 2.15).abs() < 0.02, "joint {}: {settle} s", j + 1);
        assert!(
            (overshoot - 15.6).abs() < 0.2,
            "joint {}: {overshoot} %",
            j + 1
        );
    }
    let fixed = tiago_pid("decoupled");
    assert!(
        fixed[5].0 > 3.0,
        "joint 6 under M(goal) gains: {:?}",
        fixed[5]
    );
    assert!(fixed[5].1 > 35.0 && fixed[7].1 > 70.0, "{fixed:?}");
}
