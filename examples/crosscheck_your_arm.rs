//! Every dynamics model against `recursive`, term by term, and the analytic
//! plant against the Rapier multibody in closed loop.
//!
//! `cargo run --release --example crosscheck_your_arm [-- ARM.urdf]`.

use armcheck::crosscheck::{TermOptions, crosscheck};
use armcheck::{ArmModel, LoadOptions, models};

fn main() -> std::process::ExitCode {
    armcheck::exit_status(run())
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let options = LoadOptions::default();
    let arm = match std::env::args().nth(1) {
        Some(path) => ArmModel::from_urdf_file(&path, &options)?,
        None => ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "paper arm", &options)?,
    };
    let report = crosscheck(&arm, models::ALL, &TermOptions::default())?;
    for row in &report.terms {
        match (&row.errors, row.agrees) {
            (Some(e), agrees) => println!(
                "{:<15} M {:.1e}  b {:.1e}  G {:.1e}  ID {:.1e}  FD {:.1e}  {}",
                row.model,
                e.mass,
                e.bias,
                e.gravity,
                e.inverse_dynamics,
                e.forward_dynamics,
                match agrees {
                    Some(true) => "agrees",
                    Some(false) => "DISAGREES",
                    None => "not judged",
                }
            ),
            (None, _) => println!(
                "{:<15} n/a: {}",
                row.model,
                row.reason.as_deref().unwrap_or("")
            ),
        }
    }
    let t = &report.trajectory;
    println!(
        "closed loop vs Rapier: order {:.2} over dt = [{}] s",
        t.observed_order,
        armcheck::number::list(&t.dt)
    );
    println!(
        "{}",
        if report.agree {
            "all agree"
        } else {
            "DISAGREEMENT"
        }
    );
    Ok(())
}
