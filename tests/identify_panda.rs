//! `identify` on the real Panda log (Gaz et al. 2019, `tests/fixtures/panda_gaz2019/`),
//! with the default options: the acceptance test.

use std::path::Path;

use armcheck::identify::{Options, identify};
use armcheck::log::{LogOptions, read_log};
use armcheck::{ArmModel, LoadOptions};

const LOG: &str = "tests/fixtures/panda_gaz2019/exciting_traj_1.csv";

#[test]
fn the_consistent_fit_explains_the_panda_log_three_times_better_than_the_urdf() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(LOG);
    if !path.exists() {
        eprintln!("skipped: {} is not here", path.display());
        return;
    }
    let options = LoadOptions {
        tip: Some("panda_hand_tcp".into()),
        ..LoadOptions::default()
    };
    let arm = ArmModel::from_urdf_file(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/panda.urdf"),
        &options,
    )
    .unwrap();
    let log = read_log(&path, &arm, &LogOptions::default()).unwrap();
    let found = identify(
        &arm,
        &log.q,
        &log.qd,
        &log.qdd,
        &log.tau,
        &Options::default(),
    )
    .unwrap();
    let r = &found.validation.residual_rms;
    eprintln!(
        "samples {} (fit {}), rank {}, gap {:?}, condition {:.3e}, {:.3} s, solve {:?}",
        found.samples,
        found.fit_samples,
        found.rank,
        found.rank_gap,
        found.condition_number,
        found.seconds,
        found.consistent_fit
    );
    for j in 0..7 {
        eprintln!(
            "joint {}: nominal {:.4}  least squares {:.4}  consistent {:.4}  (torque RMS {:.4}, noise {:.4})",
            j + 1,
            r.nominal[j],
            r.least_squares[j],
            r.consistent[j],
            found.validation.torque_rms[j],
            found.noise_std[j]
        );
    }
    for l in &found.links {
        eprintln!(
            "{}: mass {:.4}, consistent {}, least squares consistent {}",
            l.name, l.mass, l.consistent, l.least_squares_consistent
        );
    }
    // The criterion, as stated: a third of the URDF's residual on joints 1–4.
    for j in 0..4 {
        assert!(
            r.consistent[j] <= r.nominal[j] / 3.0,
            "joint {}: consistent {} vs nominal {}",
            j + 1,
            r.consistent[j],
            r.nominal[j]
        );
    }
    assert!(
        found.links.iter().all(|l| l.consistent),
        "{:?}",
        found.links
    );
}

/// `armcheck identify --json` on the Panda log: the keys, and a URDF that loads back.
#[test]
fn the_cli_prints_the_stable_keys_and_writes_a_urdf_that_loads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join(LOG);
    if !path.exists() {
        eprintln!("skipped: {} is not here", path.display());
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("identified.urdf");
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
            .arg("identify")
            .arg(root.join("urdf/panda.urdf"))
            .arg(&path)
            .args(["--tip", "panda_hand_tcp", "--json"])
            .args(extra)
            .output()
            .unwrap()
    };
    let bad = run(&[
        "--validate-from",
        "1.5",
        "--write-urdf",
        out.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(!out.exists(), "nothing is written when identify fails");
    let good = run(&["--write-urdf", out.to_str().unwrap()]);
    assert_eq!(
        good.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&good.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&good.stdout).unwrap();
    for key in [
        "samples",
        "rank",
        "condition_number",
        "base_parameters",
        "friction",
        "links",
        "validation",
        "seconds",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for key in ["name", "value", "std_rel"] {
        assert!(
            v["base_parameters"][0].get(key).is_some(),
            "base_parameters[].{key}"
        );
    }
    for key in ["joint", "coulomb", "viscous", "offset"] {
        assert!(v["friction"][0].get(key).is_some(), "friction[].{key}");
    }
    for key in ["name", "mass", "com", "inertia", "consistent"] {
        assert!(v["links"][0].get(key).is_some(), "links[].{key}");
    }
    assert!(v["validation"].get("from").is_some());
    for key in ["nominal", "least_squares", "consistent"] {
        assert_eq!(
            v["validation"]["residual_rms"][key]
                .as_array()
                .map(Vec::len),
            Some(7),
            "{key}"
        );
    }
    let options = LoadOptions {
        tip: Some("panda_hand_tcp".into()),
        ..LoadOptions::default()
    };
    let back = ArmModel::from_urdf_file(&out, &options).unwrap();
    let links = v["links"].as_array().unwrap();
    for (k, link) in links.iter().enumerate() {
        // The written file gives back the reported masses (shortest round-trip decimals).
        let mass = link["mass"].as_f64().unwrap();
        assert!((back.bodies()[k + 1].inertial.mass - mass).abs() <= 1e-12 * mass.max(1e-9));
    }
}
