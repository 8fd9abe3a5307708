//! `excite`: the trajectory keeps within the URDF's limits at every instant,
//! starts at rest, and its base regressor is better conditioned than random
//! trajectories of the same limits.

mod common;

use armcheck::identify::excite::{ExciteOptions, excite};
use armcheck::{ArmModel, LoadOptions};

fn panda() -> ArmModel {
    let options = LoadOptions {
        tip: Some("panda_hand_tcp".into()),
        ..LoadOptions::default()
    };
    ArmModel::from_urdf_str(include_str!("../urdf/panda.urdf"), "panda.urdf", &options).unwrap()
}

#[test]
fn the_panda_trajectory_keeps_its_limits_and_beats_random_ones() {
    let arm = panda();
    let options = ExciteOptions {
        harmonics: 4,
        iterations: 150,
        samples: 120,
        acceleration: vec![5.0],
        ..ExciteOptions::default()
    };
    let e = excite(&arm, &options).expect("excites");
    eprintln!(
        "condition {:.4e}, random {:?}, {} improvements, {:.2} s",
        e.condition_number, e.random_condition_numbers, e.improvements, e.seconds
    );
    // Every instant on a grid 100 times finer than the period's 64·H design grid,
    // checked against the limits without the margin (the margin is 5 %; the
    // design's bound on what lies between grid points makes even 0 % hold).
    let steps = 64 * options.harmonics * 100;
    for k in 0..=steps {
        let t = options.period * k as f64 / steps as f64;
        let (q, qd, qdd) = e.at(t);
        for (j, joint) in arm.joints().iter().enumerate() {
            let l = joint.limits;
            assert!(
                q[j] >= l.lower && q[j] <= l.upper,
                "{} q {} at {t}",
                joint.name,
                q[j]
            );
            assert!(
                qd[j].abs() <= l.velocity,
                "{} qd {} at {t}",
                joint.name,
                qd[j]
            );
            assert!(qdd[j].abs() <= 5.0, "{} qdd {} at {t}", joint.name, qdd[j]);
        }
    }
    // At rest at both ends of the period (rounding of sums of ~10 terms of O(1)).
    for t in [0.0, options.period] {
        let (_, qd, qdd) = e.at(t);
        assert!(
            qd.iter().chain(&qdd).all(|v| v.abs() < 1e-12),
            "{qd:?} {qdd:?}"
        );
    }
    // The optimised condition number against the random draws: seeded, so
    // deterministic; measured 56.8 against the median 96.3 (1.70×) and the
    // best draw 77.8 (0.73×, where the search starts), asserted ≥ 1.5× and
    // ≤ 0.8×. (The 2.02× measured before counted as +inf a draw whose
    // stacked R had turned NaN by an underflow in the QR, now fixed.)
    assert!(e.random_condition_numbers.iter().all(|c| c.is_finite()));
    let factor = e.random_condition_number / e.condition_number;
    eprintln!("random / optimised = {factor:.2}");
    assert!(factor >= 1.5, "only {factor}");
    let best = e.random_condition_numbers[0];
    assert!(
        e.condition_number <= 0.8 * best,
        "{} against {best}",
        e.condition_number
    );
}

#[test]
fn bad_options_are_refused() {
    let arm = panda();
    let bad = |o: ExciteOptions| excite(&arm, &o).is_err();
    assert!(bad(ExciteOptions {
        harmonics: 1,
        ..ExciteOptions::default()
    }));
    assert!(bad(ExciteOptions {
        period: -1.0,
        ..ExciteOptions::default()
    }));
    assert!(bad(ExciteOptions {
        acceleration: vec![1.0, 2.0],
        ..ExciteOptions::default()
    }));
    assert!(bad(ExciteOptions {
        margin: 1.0,
        ..ExciteOptions::default()
    }));
}

/// The command line reads every option and writes the CSV it reports: an
/// acceleration limit per joint or one for all (`--acc-limit` once panicked
/// in clap on its list type), and a header of t, q, q̇, q̈ with one row per
/// `--dt` over the period.
#[test]
fn the_command_writes_the_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("excite.csv");
    for limit in ["5", "5,5,5,5,5,5,5"] {
        let out = common::armcheck(&[
            "excite",
            "urdf/panda.urdf",
            "--tip",
            "panda_hand",
            "--harmonics",
            "2",
            "--iterations",
            "5",
            "--samples",
            "40",
            "--period",
            "2",
            "--dt",
            "0.01",
            "--acc-limit",
            limit,
            "-o",
            csv.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header.len(), 1 + 3 * 7);
        assert_eq!(
            (header[0], header[1], header[8], header[15]),
            ("t", "q1", "qd1", "qdd1")
        );
        // 2 s at 0.01 s: 200 or 201 rows, as the period's end is included or not.
        let rows = lines.count();
        assert!((200..=201).contains(&rows), "{rows} rows");
    }
}
