//! The log reader on the real Panda log, on synthetic logs whose true
//! motion is known, and on bad input (each refusal names file, line, column
//! and value).

use std::f64::consts::PI;
use std::path::Path;

use armcheck::log::{JointLog, LogError, LogOptions, read_log, read_log_text};
use armcheck::{ArmModel, LoadOptions};
use proptest::prelude::*;

const PANDA_LOG: &str = "tests/fixtures/panda_gaz2019/exciting_traj_1.csv";

fn panda() -> ArmModel {
    let options = LoadOptions {
        tip: Some("panda_hand".into()),
        ..LoadOptions::default()
    };
    ArmModel::from_urdf_file(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/panda.urdf"),
        &options,
    )
    .unwrap()
}

fn panda_log_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(PANDA_LOG)
}

/// The joint motion of the synthetic logs: joint j moves as
/// a_j sin(2π f_j t) + c_j, well inside the Panda's limits.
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

/// A synthetic 7-joint CSV over `duration` s: steps of 1 ms jittered by
/// up to ±0.3 ms, every 10th row repeated (a stale read), torques
/// τ_j = 10 q_j. `velocities` adds qd columns; `scale` multiplies angles.
fn synthetic(duration: f64, velocities: bool, scale: f64) -> String {
    let mut header = vec!["t".to_string()];
    header.extend((1..=7).map(|i| format!("q{i}")));
    if velocities {
        header.extend((1..=7).map(|i| format!("qd{i}")));
    }
    header.extend((1..=7).map(|i| format!("tau{i}")));
    let mut out = header.join(",") + "\n";
    let mut t = 0.0;
    let mut k = 0u64;
    while t <= duration {
        let mut row = vec![format!("{t}")];
        row.extend((0..7).map(|j| format!("{}", scale * motion(j, t).0)));
        if velocities {
            row.extend((0..7).map(|j| format!("{}", scale * motion(j, t).1)));
        }
        row.extend((0..7).map(|j| format!("{}", 10.0 * motion(j, t).0)));
        let line = row.join(",");
        out += &line;
        out.push('\n');
        if k % 10 == 9 {
            // The stale read: the same sample again, a little later.
            let later = t + 2e-4;
            out += &line.replacen(&format!("{t}"), &format!("{later}"), 1);
            out.push('\n');
        }
        k += 1;
        // Jitter from a fixed sequence: steps 0.7 to 1.3 ms.
        t += 1e-3 + 3e-4 * ((k * 7919 % 13) as f64 / 6.0 - 1.0);
    }
    out
}

fn read(text: &str, options: &LogOptions) -> Result<JointLog, LogError> {
    read_log_text(text, "synthetic.csv", &panda(), options)
}

#[test]
fn the_panda_log_reads_with_its_counts() {
    let log = read_log(&panda_log_path(), &panda(), &LogOptions::default()).unwrap();
    let r = &log.report;
    // The log's README: 20,544 data rows, 1,255 of them repeat the previous sample.
    assert_eq!(r.raw_rows, 20_544);
    assert_eq!(r.dropped_stale, 1_255);
    // README: steps 0.7 ms to 8.8 ms, 1 ms typical (the file's decimals).
    assert!((r.raw_steps.min - 7e-4).abs() < 1e-9 && (r.raw_steps.max - 8.81e-3).abs() < 1e-9);
    assert!((r.resampled_dt - 1e-3).abs() < 1e-9);
    // No step reaches the 20 ms gap bound: one segment from 0 to 20.9991 s
    // (the first and last rows), so the grid has ⌊20.9991 / 1 ms⌋ + 1 = 21,000
    // samples, less 3 periods of 10 Hz = 300 samples at each end.
    assert!(r.gaps.is_empty() && r.segments.len() == 1);
    assert_eq!(r.trimmed, 300);
    assert_eq!(r.samples, 21_000 - 2 * 300);
    assert_eq!(log.t.len(), r.samples);
    assert_eq!(log.q.shape(), (20_400, 7));
    assert!((log.t[0] - 0.3).abs() < 1e-9);
    assert_eq!(r.velocities, "measured");
    assert_eq!(log.joint_names[3], "panda_joint4");
    assert_eq!(r.columns[1].column, "q1");
}

#[test]
fn differentiated_velocities_match_the_measured_ones_on_the_panda_log() {
    // The same log without its qd columns: velocities then come from the
    // filtered positions. Both are filtered alike (zero phase), so they
    // differ only by the encoder-to-velocity estimate of the robot.
    let text = std::fs::read_to_string(panda_log_path()).unwrap();
    let without: String = text
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            [&f[..8], &f[15..]].concat().join(",") + "\n"
        })
        .collect();
    let measured = read_log(&panda_log_path(), &panda(), &LogOptions::default()).unwrap();
    let derived = read(&without, &LogOptions::default()).unwrap();
    assert_eq!(derived.report.velocities, "differentiated");
    assert_eq!(derived.report.samples, measured.report.samples);
    for j in 0..7 {
        let (m, d) = (measured.qd.column(j), derived.qd.column(j));
        let rel = (m - d).norm() / m.norm();
        // Measured 0.2 % to 1 % per joint; 3 % would mean a scale or a lag.
        assert!(rel < 0.03, "joint {}: {rel}", j + 1);
    }
}

#[test]
fn a_jittered_log_with_stale_rows_gives_the_true_motion_and_its_derivatives() {
    for velocities in [true, false] {
        let log = read(&synthetic(6.0, velocities, 1.0), &LogOptions::default()).unwrap();
        let r = &log.report;
        assert_eq!(r.dropped_stale, r.raw_rows / 11);
        // Linear interpolation over steps h ≤ 1.3 ms errs by at most h²/8·|f''|:
        // 1.25e-6 rad for q (|q̈| ≤ 5.9 rad/s²), 3.9e-6 rad/s for a logged q̇
        // (|q⃛| ≤ 18.6 rad/s³). The filter passes these 0.2–0.5 Hz motions whole
        // (1 − |H|² < 1e-10) and the interpolation error at most up to its cutoff,
        // so each difference multiplies that error by at most ωc = 2π·10 rad/s.
        let (q_tol, qd_tol, qdd_tol) = if velocities {
            (1.25e-6, 3.9e-6, 3.9e-6 * 62.8)
        } else {
            (1.25e-6, 1.25e-6 * 62.8, 1.25e-6 * 62.8 * 62.8)
        };
        for (k, &t) in log.t.iter().enumerate() {
            for j in 0..7 {
                let (q, qd, qdd) = motion(j, t);
                assert!((log.q[(k, j)] - q).abs() < q_tol, "q{j} at {t}");
                assert!((log.qd[(k, j)] - qd).abs() < qd_tol, "qd{j} at {t}");
                assert!((log.qdd[(k, j)] - qdd).abs() < qdd_tol, "qdd{j} at {t}");
                assert!((log.tau[(k, j)] - 10.0 * q).abs() < 10.0 * q_tol);
            }
        }
    }
}

#[test]
fn degrees_are_converted_and_suspected() {
    let text = synthetic(2.0, true, 180.0 / PI);
    let log = read(
        &text,
        &LogOptions {
            degrees: true,
            ..LogOptions::default()
        },
    )
    .unwrap();
    for j in 0..7 {
        let (q, qd, _) = motion(j, log.t[0]);
        assert!((log.q[(0, j)] - q).abs() < 1.25e-6 && (log.qd[(0, j)] - qd).abs() < 3.9e-6);
    }
    match read(&text, &LogOptions::default()) {
        Err(LogError::LooksLikeDegrees {
            line,
            column,
            value,
            ..
        }) => {
            // Joint 2 starts at −0.2 rad, −11.46°: the first value beyond ±2π.
            assert_eq!((line, column.as_str()), (2, "q2"));
            assert!((value - (-0.2_f64).to_degrees()).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn joint_names_with_suffixes_and_a_mapping_find_the_columns() {
    let text = synthetic(2.0, false, 1.0);
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let renamed: Vec<String> = header
        .iter()
        .map(|h| match h.strip_prefix("q") {
            Some(i) => format!("panda_joint{i}_pos"),
            None => match h.strip_prefix("tau") {
                Some(i) if i != "3" => format!("panda_joint{i}_effort"),
                _ => h.replace("tau3", "torque_c"),
            },
        })
        .collect();
    let body: Vec<&str> = lines.collect();
    let text = renamed.join(",") + "\n" + &body.join("\n");
    match read(&text, &LogOptions::default()) {
        Err(e @ LogError::MissingColumn { .. }) => {
            let m = e.to_string();
            assert!(
                m.contains("synthetic.csv")
                    && m.contains("`tau3`")
                    && m.contains("`panda_joint3_effort`"),
                "{m}"
            );
        }
        other => panic!("{other:?}"),
    }
    let options = LogOptions {
        columns: vec![("tau3".into(), "torque_c".into())],
        ..LogOptions::default()
    };
    let log = read(&text, &options).unwrap();
    assert_eq!(column_of(&log, "tau3"), "torque_c");
    assert_eq!(column_of(&log, "q2"), "panda_joint2_pos");
}

/// The header name the log's quantity `key` was read from.
fn column_of<'a>(log: &'a JointLog, key: &str) -> &'a str {
    let found = log.report.columns.iter().find(|c| c.key == key);
    &found
        .unwrap_or_else(|| panic!("no column for {key}"))
        .column
}

/// `text` with line `line` (1 is the header) replaced by `f(old)`.
fn edit(text: &str, line: usize, f: impl Fn(&str) -> String) -> String {
    text.lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == line { f(l) } else { l.to_string() } + "\n")
        .collect()
}

#[test]
fn bad_logs_are_refused_with_where_and_what() {
    let good = synthetic(2.0, true, 1.0);
    let header = good.lines().next().unwrap().to_string();
    let cases: Vec<(String, LogOptions, &str)> = vec![
        (
            edit(&good, 1, |h| h.replace("qd5", "qd2")),
            LogOptions::default(),
            "columns 10 and 13 are both called `qd2`",
        ),
        (
            edit(&good, 1, |h| h.replace("tau6", "torque6")),
            LogOptions::default(),
            "no column for the torque of joint 6 (panda_joint6)",
        ),
        (
            edit(&good, 1, |h| h.replace("qd4", "speed4")),
            LogOptions::default(),
            "velocities are logged for panda_joint1, panda_joint2, panda_joint3, panda_joint5",
        ),
        (
            edit(&good, 1, |h| h.to_string() + ",q8"),
            LogOptions::default(),
            "column 23 `q8` is for a joint the URDF's chain does not have; the chain has 7",
        ),
        (
            edit(&good, 5, |l| l.replacen(',', ",0,", 1)),
            LogOptions::default(),
            "line 5 has 23 fields, the header 22",
        ),
        (
            edit(&good, 7, |l| {
                let mut f: Vec<&str> = l.split(',').collect();
                f[3] = "nan";
                f.join(",")
            }),
            LogOptions::default(),
            "line 7, column `q3`: 'nan' is not a finite number",
        ),
        (
            edit(&good, 9, |l| {
                let mut f: Vec<&str> = l.split(',').collect();
                f[0] = "0.001";
                f.join(",")
            }),
            LogOptions::default(),
            "line 9: time 0.001 s does not come after",
        ),
        (
            good.lines().take(200).collect::<Vec<_>>().join("\n"),
            LogOptions::default(),
            "the longest stretch without a gap has",
        ),
        (
            good.clone(),
            LogOptions {
                cutoff_hz: Some(600.0),
                ..LogOptions::default()
            },
            "--cutoff = 600: must be below half the sampling rate",
        ),
        (
            good.clone(),
            LogOptions {
                columns: vec![("q9".into(), "q1".into())],
                ..LogOptions::default()
            },
            "--columns q9=q1: `q9` is not a key",
        ),
        (
            header.clone() + "\n",
            LogOptions::default(),
            "no data rows under the header",
        ),
    ];
    for (text, options, expected) in cases {
        let message = read(&text, &options).unwrap_err().to_string();
        assert!(message.starts_with("synthetic.csv: "), "{message}");
        assert!(
            message.contains(expected),
            "{message}\n  wanted: {expected}"
        );
    }
}

/// `csv` with every data row after `after` seconds moved `by` seconds later.
fn shift_after(csv: &str, after: f64, by: f64) -> String {
    csv.lines()
        .enumerate()
        .map(|(i, l)| {
            let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
            if i > 0 {
                let t: f64 = f[0].parse().unwrap();
                if t > after {
                    f[0] = format!("{}", t + by);
                }
            }
            f.join(",") + "\n"
        })
        .collect()
}

#[test]
fn a_gap_splits_the_log_and_a_short_stretch_is_dropped() {
    let good = synthetic(4.0, true, 1.0);
    // Shift every row after t = 1.5 s by 0.1 s: a gap past the 20 ms bound.
    let shifted = shift_after(&good, 1.5, 0.1);
    let log = read(&shifted, &LogOptions::default()).unwrap();
    let r = &log.report;
    assert_eq!(r.gaps.len(), 1);
    assert!((r.gaps[0].length_s - 0.1).abs() < 2e-3);
    assert_eq!(r.segments.len(), 2);
    assert_eq!(r.samples, r.segments[0].samples + r.segments[1].samples);
    // The grid restarts after the gap: the time jumps once by more than 0.1 s.
    let jumps = log.t.windows(2).filter(|w| w[1] - w[0] > 0.05).count();
    assert_eq!(jumps, 1);
    // Past the gap the motion is the true one shifted by 0.1 s.
    let k = log.t.iter().position(|&t| t > 2.0).unwrap();
    assert!((log.q[(k, 0)] - motion(0, log.t[k] - 0.1).0).abs() < 1.25e-6);
    // With the gap after 0.3 s, the first 0.3 s is too short for 2 × 0.3 s of trim.
    let early = shift_after(&shifted, 0.3, 0.5);
    let log = read(&early, &LogOptions::default()).unwrap();
    assert_eq!(log.report.dropped_segments.len(), 1);
    assert_eq!(log.report.segments.len(), 2);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Any text, and any CSV of numbers under a valid header, is read or
    /// refused with an error: never a panic.
    #[test]
    fn any_text_is_read_or_refused(
        text in ".{0,400}",
        cells in proptest::collection::vec(
            prop_oneof![
                proptest::num::f64::ANY.prop_map(|v| v.to_string()),
                (-1e3f64..1e3).prop_map(|v| v.to_string()),
                Just("nan".to_string()),
                Just(String::new()),
            ],
            0..22 * 40,
        ),
    ) {
        let _ = read(&text, &LogOptions::default());
        let header = synthetic(0.0, true, 1.0).lines().next().unwrap().to_string();
        let rows: Vec<String> = cells.chunks(22).map(|c| c.join(",")).collect();
        let _ = read(&(header + "\n" + &rows.join("\n")), &LogOptions::default());
    }

    /// Increasing times with steps from 1e-300 s to a second, values in range:
    /// reaches resampling and filtering, and still never panics.
    #[test]
    fn any_increasing_log_is_read_or_refused(
        rows in proptest::collection::vec(
            (
                prop_oneof![1e-300f64..1e-290, 1e-6f64..3e-3, 0.0f64..1.0],
                proptest::collection::vec(-3.0f64..3.0, 21),
            ),
            1..400,
        ),
        cutoff in prop_oneof![Just(10.0), 1e-3f64..1e4],
    ) {
        let mut text = synthetic(0.0, true, 1.0).lines().next().unwrap().to_string();
        let mut t = 0.0;
        for (step, values) in rows {
            t += step;
            text += &format!("\n{t},{}", values.iter().map(f64::to_string).collect::<Vec<_>>().join(","));
        }
        let options = LogOptions { cutoff_hz: Some(cutoff), ..LogOptions::default() };
        if let Ok(log) = read(&text, &options) {
            prop_assert_eq!(log.t.len(), log.report.samples);
            prop_assert!(log.qdd.iter().all(|v| v.is_finite()));
        }
    }
}
