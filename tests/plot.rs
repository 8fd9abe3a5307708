//! SVG figures of trajectories: content of the files and clear errors for bad input.

use std::path::{Path, PathBuf};

use armcheck::output::plot::{PlotError, Series, plot_response, plot_torques};
use armcheck::sim::Trajectory;
use nalgebra::DVector;

const GOAL: [f64; 3] = [0.6, -0.4, 1.2];

/// A directory under the system temporary directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("armcheck-plot-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// Names of all entries, sorted.
    fn entries(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Exponential approach q(t) = g + (q0 − g) e^(−t/T) of three joints from
/// zero to `GOAL`, with the velocity q̇ = −(q0 − g)/T e^(−t/T) and a PD-like
/// torque τ = 20 (g − q) − 4 q̇, sampled every 10 ms for 3 s.
fn approach(time_constant: f64) -> Trajectory {
    let goal = DVector::from_column_slice(&GOAL);
    let mut run = Trajectory::default();
    for k in 0..=300 {
        let t = 0.01 * k as f64;
        let decay = (-t / time_constant).exp();
        let q = goal.map(|g| g * (1.0 - decay));
        let qd = goal.map(|g| g * decay / time_constant);
        run.tau.push(20.0 * (&goal - &q) - 4.0 * &qd);
        run.t.push(t);
        run.q.push(q);
        run.qd.push(qd);
    }
    run
}

fn two_series<'a>(analytic: &'a Trajectory, rapier: &'a Trajectory) -> [Series<'a>; 2] {
    [
        Series {
            label: "analytic",
            trajectory: analytic,
        },
        Series {
            label: "rapier",
            trajectory: rapier,
        },
    ]
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

/// The trimmed contents of every `<text>` element of `svg`, in order.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .map(|rest| {
            let content = &rest[rest.find('>').unwrap() + 1..rest.find("</text>").unwrap()];
            content.trim().to_string()
        })
        .collect()
}

/// How often `text` is the whole content of a `<text>` element of `svg`.
fn count_text(svg: &str, text: &str) -> usize {
    texts(svg).iter().filter(|t| *t == text).count()
}

#[test]
fn response_figure_is_an_svg_with_title_axes_and_one_legend_entry_per_joint_and_series() {
    let dir = TempDir::new("response");
    let (analytic, rapier) = (approach(0.30), approach(0.33));
    let path = dir.file("lqr_response.svg");
    plot_response(
        &path,
        "LQR response",
        &two_series(&analytic, &rapier),
        Some(&GOAL),
    )
    .unwrap();

    let svg = read(&path);
    assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(80)]);
    assert!(svg.trim_end().ends_with("</svg>"));
    assert_eq!(count_text(&svg, "LQR response"), 1);
    for axis in [
        "time t (s)",
        "joint angle θ (rad)",
        "joint velocity θ̇ (rad/s)",
    ] {
        assert_eq!(count_text(&svg, axis), 1, "axis label {axis}");
    }
    for joint in 1..=3 {
        for label in ["analytic", "rapier"] {
            let entry = format!("θ{joint} {label}");
            assert_eq!(count_text(&svg, &entry), 1, "legend entry {entry}");
        }
    }
    assert_eq!(count_text(&svg, "goal"), 1);
    // Only the figure is left: the temporary file was renamed onto it.
    assert_eq!(dir.entries(), ["lqr_response.svg"]);
}

#[test]
fn torque_figure_names_torques_and_escapes_the_title() {
    let dir = TempDir::new("torques");
    let (analytic, rapier) = (approach(0.30), approach(0.33));
    let path = dir.file("pid_torques.svg");
    plot_torques(
        &path,
        "PID torques <3 & more",
        &two_series(&analytic, &rapier),
    )
    .unwrap();

    let svg = read(&path);
    assert!(svg.starts_with("<svg"));
    assert_eq!(count_text(&svg, "PID torques &lt;3 &amp; more"), 1);
    assert_eq!(count_text(&svg, "joint torque τ (N·m)"), 1);
    assert_eq!(count_text(&svg, "τ2 rapier"), 1);
    assert_eq!(count_text(&svg, "goal"), 0, "no goal lines were asked for");
    assert_eq!(dir.entries(), ["pid_torques.svg"]);
}

#[test]
fn a_second_figure_replaces_the_first() {
    let dir = TempDir::new("replace");
    let run = approach(0.3);
    let path = dir.file("figure.svg");
    let series = [Series {
        label: "analytic",
        trajectory: &run,
    }];
    plot_response(&path, "first", &series, None).unwrap();
    plot_response(&path, "second", &series, None).unwrap();
    let svg = read(&path);
    assert!(count_text(&svg, "second") == 1 && count_text(&svg, "first") == 0);
    assert_eq!(dir.entries(), ["figure.svg"]);
}

/// Plots `series` over an existing file and returns the error; checks that
/// the message names the file and that the old file is untouched.
fn plot_error(series: &[Series], goal: Option<&[f64]>) -> PlotError {
    let dir = TempDir::new(&format!("error-{}", series.len()));
    let path = dir.file("bad.svg");
    std::fs::write(&path, "old").unwrap();
    let error = plot_response(&path, "bad", series, goal).unwrap_err();
    assert!(error.to_string().contains("bad.svg"), "{error}");
    assert_eq!(read(&path), "old");
    assert_eq!(dir.entries(), ["bad.svg"]);
    error
}

#[test]
fn bad_input_gives_an_error_naming_the_series_and_leaves_the_old_file() {
    let good = approach(0.3);
    let series = |trajectory| {
        [
            Series {
                label: "analytic",
                trajectory,
            },
            Series {
                label: "broken",
                trajectory,
            },
        ]
    };

    assert!(matches!(plot_error(&[], None), PlotError::NoSeries { .. }));

    let empty = Trajectory::default();
    let error = plot_error(
        &[Series {
            label: "broken",
            trajectory: &empty,
        }],
        None,
    );
    assert!(
        matches!(&error, PlotError::EmptySeries { label, .. } if label == "broken"),
        "{error}"
    );

    let mut short = good.clone();
    short.qd.pop();
    let error = plot_error(
        &[
            Series {
                label: "analytic",
                trajectory: &good,
            },
            Series {
                label: "broken",
                trajectory: &short,
            },
        ],
        None,
    );
    assert!(
        matches!(&error, PlotError::LengthMismatch { label, signal: "qd", times: 301, samples: 300, .. } if label == "broken"),
        "{error}"
    );

    let mut two_joints = good.clone();
    two_joints.q[7] = DVector::from_column_slice(&[0.0, 0.0]);
    let error = plot_error(
        &[
            Series {
                label: "analytic",
                trajectory: &good,
            },
            Series {
                label: "broken",
                trajectory: &two_joints,
            },
        ],
        None,
    );
    assert!(
        matches!(
            &error,
            PlotError::JointCount {
                signal: "q",
                index: 7,
                found: 2,
                expected: 3,
                ..
            }
        ),
        "{error}"
    );

    let error = plot_error(&series(&good), Some(&[0.6, -0.4]));
    assert!(
        matches!(
            error,
            PlotError::GoalJointCount {
                found: 2,
                expected: 3,
                ..
            }
        ),
        "{error}"
    );

    let mut blown_up = good.clone();
    blown_up.qd[250][1] = f64::NAN;
    let error = plot_error(
        &[Series {
            label: "broken",
            trajectory: &blown_up,
        }],
        None,
    );
    assert!(
        matches!(
            error,
            PlotError::NotFinite {
                signal: "qd",
                index: 250,
                ..
            }
        ),
        "{error}"
    );

    let mut no_joints = Trajectory::default();
    no_joints.t.push(0.0);
    no_joints.q.push(DVector::zeros(0));
    no_joints.qd.push(DVector::zeros(0));
    let error = plot_error(
        &[Series {
            label: "broken",
            trajectory: &no_joints,
        }],
        None,
    );
    assert!(
        matches!(
            error,
            PlotError::JointCount {
                found: 0,
                expected: 1,
                ..
            }
        ),
        "{error}"
    );
}

#[test]
fn a_missing_directory_is_a_write_error_naming_the_file() {
    let dir = TempDir::new("missing");
    let run = approach(0.3);
    let path = dir.file("no/such/dir/figure.svg");
    let error = plot_torques(
        &path,
        "torques",
        &[Series {
            label: "analytic",
            trajectory: &run,
        }],
    )
    .unwrap_err();
    assert!(matches!(error, PlotError::Write { .. }), "{error}");
    assert!(
        error.to_string().contains("no/such/dir/figure.svg"),
        "{error}"
    );
    assert!(dir.entries().is_empty());
}

#[test]
fn a_single_sample_and_a_constant_signal_still_draw() {
    // Degenerate ranges (one time, all values equal) are widened rather than
    // handed to the chart as empty intervals.
    let dir = TempDir::new("single");
    let mut run = Trajectory::default();
    run.t.push(0.0);
    run.q.push(DVector::from_column_slice(&GOAL));
    run.qd.push(DVector::zeros(3));
    run.tau.push(DVector::zeros(3));
    let series = [Series {
        label: "analytic",
        trajectory: &run,
    }];
    plot_response(&dir.file("a.svg"), "one sample", &series, Some(&GOAL)).unwrap();
    plot_torques(&dir.file("b.svg"), "one sample", &series).unwrap();
    assert!(read(&dir.file("a.svg")).starts_with("<svg"));
    assert!(read(&dir.file("b.svg")).starts_with("<svg"));
}
