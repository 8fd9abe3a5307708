//! `simulate --follow`: the trajectory `excite` writes, tracked by computed
//! torque on the plants, logged, and identified back (issue 24 item 6).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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

/// A fresh folder for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("armcheck-follow-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The URDF damping given to the Panda's joints (N·m·s/rad): the plant
/// applies it, the controller cancels it, identify finds it as viscous
/// friction.
const DAMPING: [f64; 7] = [0.6, 0.5, 0.4, 0.3, 0.2, 0.15, 0.1];

/// urdf/panda.urdf (no `<dynamics>`) with [`DAMPING`] on its arm joints.
fn damped_panda(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string("urdf/panda.urdf").unwrap();
    let mut out = String::new();
    for line in text.lines() {
        out.push_str(line);
        out.push('\n');
        for (j, d) in DAMPING.iter().enumerate() {
            if line.contains(&format!("<joint name=\"panda_joint{}\"", j + 1)) {
                out.push_str(&format!("    <dynamics damping=\"{d}\"/>\n"));
            }
        }
    }
    assert_eq!(out.matches("<dynamics").count(), 7);
    let path = dir.join("panda_damped.urdf");
    std::fs::write(&path, out).unwrap();
    path
}

/// The identification rounds' trajectory: 3 harmonics, a 2 s period, four
/// periods.
const ROUND_SHAPE: &[&str] = &[
    "--period",
    "2",
    "--harmonics",
    "3",
    "--iterations",
    "100",
    "--periods",
    "4",
];

/// The plants' tracking trajectory: 2 harmonics, one 1 s period.
const SHORT_SHAPE: &[&str] = &["--period", "1", "--harmonics", "2", "--iterations", "20"];

/// An exciting trajectory of `urdf`'s Panda of the given shape, written as
/// `dir/excite.csv`.
fn excitation(dir: &Path, urdf: &Path, shape: &[&str]) -> PathBuf {
    let csv = dir.join("excite.csv");
    let mut args = vec!["excite", s(urdf), "--tip", "panda_hand"];
    args.extend_from_slice(shape);
    args.extend_from_slice(&["--csv", s(&csv)]);
    let out = armcheck(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    csv
}

/// What one follow-and-identify round gives.
struct Round {
    /// The worst joint's RMS tracking error (rad).
    tracking_rms: f64,
    /// The worst base parameter's relative error, and the median's.
    worst: (f64, String),
    median: f64,
    /// Per joint, the consistent fit's validation residual RMS over the
    /// joint's torque RMS.
    residual: Vec<f64>,
    viscous: Vec<f64>,
    consistent: bool,
}

/// The analytic plant, as `round` takes a plant: `--plant` and its options.
const ANALYTIC: [&str; 1] = ["analytic"];

/// Follows `csv` on `plant` (its name, then its options, after `--plant`)
/// at `dt`, logs every 0.5 ms, and identifies the log.
fn round(dir: &Path, urdf: &Path, csv: &Path, plant: &[&str], dt: f64) -> Round {
    let name = plant[0];
    let every = format!("{}", (5e-4 / dt).round());
    let out = dir.join(format!("run-{name}-{dt}"));
    let dt = format!("{dt}");
    let mut args = vec![
        "simulate",
        s(urdf),
        "--tip",
        "panda_hand",
        "--follow",
        s(csv),
        "--dt",
        &dt,
        "--every",
        &every,
        "--out",
        s(&out),
        "--json",
        "--plant",
    ];
    args.extend(plant);
    let v = json(&args);
    assert_eq!(v["controller"]["law"], "computed-torque");
    let tracking_rms = v["tracking"][name]["worst_rms"].as_f64().unwrap();
    let log = out.join(format!("run_{name}_follow.csv"));
    assert!(log.is_file());
    let id = json(&[
        "identify",
        s(urdf),
        "--tip",
        "panda_hand",
        s(&log),
        "--json",
    ]);
    // The truth is the URDF: each base parameter's `urdf` value is its
    // combination of the URDF's inertials (tests/identify.rs holds those
    // combinations against derive's).
    let base = id["base_parameters"].as_array().unwrap();
    let largest = base
        .iter()
        .map(|b| b["urdf"].as_f64().unwrap().abs())
        .fold(0.0, f64::max);
    let mut errors: Vec<(f64, String)> = base
        .iter()
        .map(|b| {
            let (got, want) = (b["value"].as_f64().unwrap(), b["urdf"].as_f64().unwrap());
            let scale = want.abs().max(1e-3 * largest);
            (
                (got - want).abs() / scale,
                b["name"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    errors.sort_by(|a, b| b.0.total_cmp(&a.0));
    let validation = &id["validation"];
    let residual = validation["residual_rms"]["consistent"]
        .as_array()
        .unwrap()
        .iter()
        .zip(validation["torque_rms"].as_array().unwrap())
        .map(|(r, t)| r.as_f64().unwrap() / t.as_f64().unwrap())
        .collect();
    Round {
        tracking_rms,
        median: errors[errors.len() / 2].0,
        worst: errors[0].clone(),
        residual,
        viscous: id["friction"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["viscous"].as_f64().unwrap())
            .collect(),
        consistent: id["links"]
            .as_array()
            .unwrap()
            .iter()
            .all(|l| l["consistent"] == true),
    }
}

/// excite → simulate --follow → identify on an arm whose parameters are
/// known (the Panda's URDF, with damping), on `plant` (as [`round`] takes
/// it) at two plant steps, held to the figures measured on the analytic
/// plant.
///
/// What limits the recovery is the zero-order hold: each torque is held
/// over a plant step, so the motion about sample k answers to the torques
/// of the steps around it, on average τ_k − τ̇ dt/2, while the log pairs it
/// with τ_k. That bias, τ̇ dt/2 ≈ τ ω dt/2 (ω up to 3 × π rad/s here: 4.7e-5
/// of the torque at dt = 1e-5 s), is first order in dt; the filtered
/// differences identify takes of the 0.5 ms log add O(h²) ≈ 1e-6 and the
/// 10 Hz filter, at 1.5 Hz, below 1e-12. Measured (this trajectory,
/// condition number 996; the analytic and MuJoCo's RK4 plants alike): the
/// worst base parameter's relative error 0.42 at dt = 1e-4 s (MX2), 0.19 at
/// 5e-5 s, 0.079 at 2e-5 s and 0.044 at 1e-5 s (XZ3, an inertia product of
/// 5e-3 kg·m² the trajectory moves little; relative to the largest
/// parameter it is 2e-5), the median 6.6e-3, 3.8e-3, 1.6e-3, 7.2e-4: first
/// order over the whole range (error / dt within ±12 %); the bounds below
/// are at 2e-5 and 1e-5 s.
fn identifies_the_arm_back_on(plant: &[&str]) -> Round {
    let dir = scratch(&format!("round-{}", plant[0]));
    let urdf = damped_panda(&dir);
    let csv = excitation(&dir, &urdf, ROUND_SHAPE);
    let coarse = round(&dir, &urdf, &csv, plant, 2e-5);
    let fine = round(&dir, &urdf, &csv, plant, 1e-5);
    for (dt, r) in [(2e-5, &coarse), (1e-5, &fine)] {
        eprintln!(
            "{} dt {dt}: tracking rms {:.3e} rad, worst parameter {:.3e} ({}), median {:.3e}, residual/torque {:.2e}, viscous {:?}",
            plant[0],
            r.tracking_rms,
            r.worst.0,
            r.worst.1,
            r.median,
            r.residual.iter().fold(0.0f64, |m, &x| m.max(x)),
            r.viscous
        );
        assert!(r.consistent, "dt {dt}: an inconsistent link");
    }
    // First order in dt: halving it halves the tracking error (the same
    // hold delay, ∝ q⃛ dt / (2ω²) through the loop) and the parameters' bias,
    // to within the ±25 % that the bias's spread over parameters leaves
    // (measured 2.00, 1.79 and 2.26).
    let ratio = coarse.tracking_rms / fine.tracking_rms;
    assert!((1.8..2.2).contains(&ratio), "tracking error ratio {ratio}");
    let ratio = coarse.worst.0 / fine.worst.0;
    assert!((1.5..2.5).contains(&ratio), "worst error ratio {ratio}");
    let ratio = coarse.median / fine.median;
    assert!((1.5..2.5).contains(&ratio), "median error ratio {ratio}");
    // At dt = 1e-5 s: measured 0.044 and 7.2e-4; the bounds (set at 0.041
    // and 6.4e-4 measured before, with 1.5× room for the excitation's search
    // on another machine's rounding) leave 1.4× and 1.25×.
    assert!(fine.worst.0 < 0.063, "worst {:?}", fine.worst);
    assert!(fine.median < 9e-4, "median {}", fine.median);
    // Tracking: measured 1.23e-5 rad (the worst joint's RMS).
    assert!(fine.tracking_rms < 1.8e-5, "{}", fine.tracking_rms);
    // The consistent fit predicts the unseen 40 % to the bias's size (2× the
    // 4.7e-5 estimate): at most 9.45e-5 of a joint's torque RMS measured
    // (joint 7; 2.1e-4 at dt = 2e-5 s).
    for (j, r) in fine.residual.iter().enumerate() {
        assert!(*r < 1e-4, "joint {}: residual / torque {r}", j + 1);
    }
    // The damping, found as viscous friction: measured within 1.12e-3
    // N·m·s/rad (joint 2) of the URDF's, 0.22 % of it.
    for (j, (v, d)) in fine.viscous.iter().zip(DAMPING).enumerate() {
        assert!(
            (v - d).abs() < 2e-3,
            "joint {}: viscous {v}, damping {d}",
            j + 1
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    fine
}

#[test]
fn an_excitation_followed_and_logged_identifies_the_arm_back() {
    identifies_the_arm_back_on(&ANALYTIC);
}

/// Both default plants follow the reference, to a tracking error of the
/// hold's size at the default dt = 1e-4 s (measured ≤ 1.3e-4 rad max on
/// either plant; the trajectory's joints move by up to 1.9 rad).
#[test]
fn both_plants_follow_at_the_default_step() {
    let dir = scratch("plants");
    let urdf = PathBuf::from("urdf/panda.urdf");
    let csv = excitation(&dir, &urdf, SHORT_SHAPE);
    let v = json(&[
        "simulate",
        s(&urdf),
        "--tip",
        "panda_hand",
        "--follow",
        s(&csv),
        "--json",
    ]);
    assert_eq!(v["duration"].as_f64(), Some(1.0));
    for plant in ["analytic", "rapier"] {
        let t = &v["tracking"][plant];
        let joints = t["joints"].as_array().unwrap();
        assert_eq!(joints.len(), 7);
        assert_eq!(joints[0]["name"], "panda_joint1");
        let worst = t["worst_max"].as_f64().unwrap();
        assert!(worst > 0.0 && worst < 5e-4, "{plant}: {t}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A reference that does not fit the arm, or whose time runs backwards, is
/// refused with the file, line and joints named, and nothing is written.
#[test]
fn a_reference_that_does_not_fit_is_refused_and_nothing_is_written() {
    let dir = scratch("errors");
    let csv = dir.join("panda.csv");
    let out = armcheck(&[
        "excite",
        "urdf/panda.urdf",
        "--tip",
        "panda_hand",
        "--period",
        "1",
        "--harmonics",
        "2",
        "--iterations",
        "5",
        "--dt",
        "0.01",
        "--csv",
        s(&csv),
    ]);
    assert!(out.status.success());
    let refused = |urdf: &str, file: &Path, extra: &[&str], words: &[&str]| {
        let target = dir.join("out");
        let mut args = vec!["simulate", urdf, "--follow", s(file), "--out", s(&target)];
        args.extend(extra);
        let out = armcheck(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        for w in words {
            assert!(err.contains(w), "{args:?}: missing '{w}' in: {err}");
        }
        assert!(!target.exists(), "{args:?} left {}", target.display());
    };
    // A 7-joint reference on the 6-joint UR5: its column q7 names a joint the chain lacks.
    refused(
        "urdf/ur5.urdf",
        &csv,
        &[],
        &[
            "column 8 `q7`",
            "joint 7",
            "6 moving joints",
            "shoulder_pan_joint",
        ],
    );
    // A 6-joint reference on the Panda: no q7.
    let text = std::fs::read_to_string(&csv).unwrap();
    let keep: Vec<usize> = {
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        (0..header.len())
            .filter(|&c| !header[c].ends_with('7'))
            .collect()
    };
    let six: String = text
        .lines()
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&c| cells[c]).collect::<Vec<_>>().join(",") + "\n"
        })
        .collect();
    let six_csv = dir.join("six.csv");
    std::fs::write(&six_csv, six).unwrap();
    refused(
        "urdf/panda.urdf",
        &six_csv,
        &["--tip", "panda_hand"],
        &["no column `q7`", "panda_joint7", "7 moving joints"],
    );
    // Time that goes back on line 5 (data row 4).
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let row = |l: &str| l.split_once(',').unwrap().1.to_string();
    lines[4] = format!("0.005,{}", row(&lines[4]));
    let back = dir.join("back.csv");
    std::fs::write(&back, lines.join("\n")).unwrap();
    refused(
        "urdf/panda.urdf",
        &back,
        &["--tip", "panda_hand"],
        &["line 5", "time 0.005 s does not come after 0.02 s"],
    );
    // A run longer than the reference, and a controller that does not track.
    refused(
        "urdf/panda.urdf",
        &csv,
        &["--tip", "panda_hand", "--duration", "2"],
        &["lasts 1 s", "--duration 2 s"],
    );
    refused(
        "urdf/panda.urdf",
        &csv,
        &["--tip", "panda_hand", "--controller", "lqr"],
        &["computed torque", "--controller lqr"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// With the `mujoco` feature: MuJoCo's RK4 plant follows as the analytic
/// plant does (its dynamics match the recursive model's to ~1e-13, and both
/// step by RK4 with the torque held): measured, the joints' RMS errors agree
/// to 4 digits (9.201e-5 rad on joint 1 on both, 4 periods of 2 s).
#[cfg(feature = "mujoco")]
#[test]
fn mujocos_rk4_plant_follows_as_the_analytic_plant_does() {
    let dir = scratch("mujoco");
    let csv = excitation(&dir, Path::new("urdf/panda.urdf"), SHORT_SHAPE);
    let follow = |plant: &[&str]| {
        let mut args = vec![
            "simulate",
            "urdf/panda.urdf",
            "--tip",
            "panda_hand",
            "--follow",
            s(&csv),
            "--json",
        ];
        args.extend(plant);
        json(&args)
    };
    let analytic = follow(&["--plant", "analytic"]);
    let mujoco = follow(&["--plant", "mujoco", "--mujoco-integrator", "rk4"]);
    let rms = |v: &Value, plant: &str| -> Vec<f64> {
        v["tracking"][plant]["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j["rms"].as_f64().unwrap())
            .collect()
    };
    for (a, m) in rms(&analytic, "analytic")
        .iter()
        .zip(rms(&mujoco, "mujoco"))
    {
        // 1 %: the errors themselves are 1e-5 to 1e-4 rad, their difference
        // the two models' rounding over 10,000 steps.
        assert!((a - m).abs() <= 0.01 * a, "analytic {a} vs mujoco {m}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// MuJoCo's RK4 plant, as [`round`] takes it (the options of the test
/// above).
#[cfg(feature = "mujoco")]
const MUJOCO_RK4: [&str; 3] = ["mujoco", "--mujoco-integrator", "rk4"];

/// With the `mujoco` feature: the identification round of
/// [`an_excitation_followed_and_logged_identifies_the_arm_back`] on MuJoCo's
/// RK4 plant passes the analytic plant's bounds, and gives the analytic
/// plant's figures. MuJoCo applies the URDF damping itself (the MJCF made
/// from the model carries it as joint damping; the plant leaves dampers on)
/// and no Coulomb friction: the damped Panda has no `<dynamics friction>`,
/// so every `frictionloss` is 0 and the log holds no friction identify's
/// Coulomb term would have to find. Measured, MuJoCo's figures equal the
/// analytic plant's to a few 1e-9 relative at every dt from 1e-4 to 1e-5 s
/// (at 1e-5 s: worst parameter 0.044, median 7.2e-4, residual 9.45e-5 of
/// the torque, viscous within 1.12e-3; the largest gap 3.2e-9), as their
/// dynamics agree to ~1e-13 and both step by RK4 with the torque held.
#[cfg(feature = "mujoco")]
#[test]
fn an_excitation_followed_on_mujoco_and_logged_identifies_the_arm_back() {
    use armcheck::engine::mujoco::{MujocoArm, MujocoIntegrator, MujocoOptions};
    use armcheck::{ArmModel, LoadOptions};
    // What MuJoCo's plant holds of the URDF's joints.
    let dir = scratch("mujoco-analytic");
    let urdf = damped_panda(&dir);
    let options = LoadOptions {
        tip: Some("panda_hand".into()),
        ..LoadOptions::default()
    };
    let model = ArmModel::from_urdf_file(&urdf, &options).unwrap();
    let plant = MujocoArm::new(
        &model,
        &MujocoOptions {
            integrator: MujocoIntegrator::Rk4,
            ..MujocoOptions::default()
        },
    )
    .unwrap();
    let joints = plant.joints();
    assert_eq!(joints.len(), DAMPING.len());
    for (j, d) in joints.iter().zip(DAMPING) {
        assert_eq!((j.damping, j.frictionloss), (d, 0.0), "{}", j.name);
    }
    let mujoco = identifies_the_arm_back_on(&MUJOCO_RK4);
    // The same log, to rounding, as the analytic plant's: its figures at
    // dt = 1e-5 s to 1e-6 relative, 300× the measured 3.2e-9 (the two
    // plants' rounding through 800,000 steps and a least-squares fit of
    // condition number 996); a plant that dropped the damping or added
    // friction would be off by its share of the torque, 1e-2 or more.
    let csv = excitation(&dir, &urdf, ROUND_SHAPE);
    let analytic = round(&dir, &urdf, &csv, &ANALYTIC, 1e-5);
    assert_eq!(mujoco.worst.1, analytic.worst.1);
    let pairs = [
        (mujoco.tracking_rms, analytic.tracking_rms),
        (mujoco.worst.0, analytic.worst.0),
        (mujoco.median, analytic.median),
    ]
    .into_iter()
    .chain(mujoco.residual.iter().copied().zip(analytic.residual))
    .chain(mujoco.viscous.iter().copied().zip(analytic.viscous));
    let mut largest = 0.0f64;
    for (k, (m, a)) in pairs.enumerate() {
        let gap = (m - a).abs() / a.abs();
        largest = largest.max(gap);
        assert!(gap <= 1e-6, "figure {k}: mujoco {m}, analytic {a}");
    }
    eprintln!("mujoco against analytic: largest relative gap {largest:.2e}");
    let _ = std::fs::remove_dir_all(&dir);
}
