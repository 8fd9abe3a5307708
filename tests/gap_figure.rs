//! The cross-check's gap figure: the closed-loop joint-angle gap of Rapier
//! (and MuJoCo, with the feature) to the analytic plant on a log axis.

mod common;

use armcheck::crosscheck::{self, TermOptions};
use armcheck::output::gap_figure::{GAP_FIGURE, GAP_FLOOR, write_gap_figure};
use armcheck::output::plot::PlotError;
use armcheck::{ArmModel, LoadOptions};

fn planar() -> ArmModel {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/planar_2link.urdf");
    ArmModel::from_urdf_file(path, &LoadOptions::default()).unwrap()
}

#[test]
fn the_figure_draws_each_engine_and_floors_exact_zeros() {
    common::in_scratch_dir();
    let arm = planar();
    let options = TermOptions {
        states: 2,
        ..TermOptions::default()
    };
    let mut report = crosscheck::crosscheck(&arm, &[], &options).unwrap();
    let gap = &report.trajectory.gap;
    // Both plants start at the same state: the first gap is exactly 0, which
    // a log axis cannot show; the figure must still be written.
    assert_eq!(gap[0], (0.0, 0.0));
    // One sample per step of the smallest dt over the 1 s run, plus t = 0.
    let dt = *report.trajectory.dt.last().unwrap();
    assert_eq!(
        gap.len(),
        (report.trajectory.duration / dt).round() as usize + 1
    );
    // Its largest gap is the study's error at that dt.
    let largest = gap.iter().map(|g| g.1).fold(0.0, f64::max);
    assert_eq!(largest, *report.trajectory.max_joint_error.last().unwrap());
    let dir = tempfile::tempdir().unwrap();
    let path = write_gap_figure(&dir.path().join("figs"), &report).unwrap();
    assert_eq!(path, dir.path().join("figs").join(GAP_FIGURE));
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.contains(&format!("Rapier, dt = {dt:.3e} s")), "legend");
    // The title names the file, not its path, so that it fits the figure
    // (issue 22, item 9); ω rounded as the text prints it.
    assert!(
        svg.contains(
            "planar_2link.urdf: closed-loop gap to the analytic plant (LQR, ω = 10.0 rad/s)"
        ),
        "title"
    );
    assert!(
        !svg.contains(env!("CARGO_MANIFEST_DIR")),
        "the path in the title"
    );
    assert!(
        svg.contains(&format!("below {GAP_FLOOR:e} drawn at it")),
        "axis"
    );
    assert_eq!(
        svg.contains("MuJoCo (euler)"),
        cfg!(feature = "mujoco"),
        "MuJoCo's curve with the feature only"
    );
    // A gap that is not a number is refused, and names the series.
    report.trajectory.gap[1].1 = f64::NAN;
    match write_gap_figure(dir.path(), &report) {
        Err(PlotError::NotFinite { label, index, .. }) => {
            assert!(label.starts_with("Rapier"), "{label}");
            assert_eq!(index, 1);
        }
        other => panic!("expected NotFinite, got {other:?}"),
    }
}

#[test]
fn crosscheck_writes_the_figure_where_figures_says() {
    common::in_scratch_dir();
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args([
            "crosscheck",
            concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/planar_2link.urdf"),
            "--states",
            "2",
            "--json",
            "--figures",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(dir.path().join(GAP_FIGURE)).unwrap();
    assert!(svg.starts_with("<svg"));
}
