//! An LQR point-to-point move on both plants (the analytic model under RK4,
//! and the Rapier multibody), with the metrics of each run.
//!
//! `cargo run --release --example lqr_move [-- ARM.urdf]`: from the middle of
//! the joint ranges (0 where unlimited) to 0.3 rad (3 cm) away on every joint,
//! with the weights `simulate` takes by default (the paper's on the paper's
//! arm, the arm's own on any other) and the time step shortened if the loop
//! asks for it.

use armcheck::number::sig;
use armcheck::scenario::{ControllerKind, MoveSetup, PlantKind, choose_step, run_moves};
use armcheck::{ArmModel, LoadOptions};
use nalgebra::DVector;

fn main() -> std::process::ExitCode {
    armcheck::exit_status(run())
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let options = LoadOptions::default();
    let arm = match std::env::args().nth(1) {
        Some(path) => ArmModel::from_urdf_file(&path, &options)?,
        None => ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "paper arm", &options)?,
    };
    let mid = |lo: f64, hi: f64| {
        if (lo + hi).is_finite() {
            0.5 * (lo + hi)
        } else {
            0.0
        }
    };
    let start = DVector::from_iterator(
        arm.dof(),
        arm.joints()
            .iter()
            .map(|j| mid(j.limits.lower, j.limits.upper)),
    );
    let step = DVector::from_iterator(
        arm.dof(),
        arm.joints()
            .iter()
            .map(|j| if j.kind.is_rotational() { 0.3 } else { 0.03 }),
    );
    let mut setup = MoveSetup::new(start.clone(), start + step);
    setup.duration = 2.0;
    armcheck::paper::default_weights(&arm, &mut setup)?;
    let controllers = [ControllerKind::Lqr];
    let step = choose_step(&arm, &setup, &controllers)?;
    setup.dt = step.dt;
    println!("LQR weights: {}", setup.weight_rule.text());
    println!("{}", step.text());
    let runs = run_moves(
        &arm,
        &setup,
        &[PlantKind::Analytic, PlantKind::Rapier],
        &controllers,
    )?;
    for run in &runs {
        for (j, m) in run.metrics.joints.iter().enumerate() {
            println!(
                "{:<8} joint {}: settles in {}, overshoot {}, peak torque {} {}",
                run.plant.name(),
                j + 1,
                m.settling_time_s
                    .map_or("never".into(), |t| format!("{} s", sig(t, 3))),
                m.overshoot_pct
                    .map_or("none".into(), |p| format!("{} %", sig(p, 3))),
                sig(m.peak_torque_nm, 3),
                if arm.joints()[j].kind == armcheck::model::JointKind::Prismatic {
                    "N"
                } else {
                    "N·m"
                }
            );
        }
    }
    Ok(())
}
