//! Load a URDF, then RNEA, CRBA and ABA — what `buildModelFromUrdf` → `rnea`
//! is in Pinocchio.
//!
//! `cargo run --release --example rnea [-- ARM.urdf]` (default: the paper's arm).

use armcheck::dynamics::{Dynamics, recursive::Recursive};
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{DMatrix, DVector};

fn main() -> std::process::ExitCode {
    armcheck::exit_status(run())
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let options = LoadOptions::default();
    let arm = match std::env::args().nth(1) {
        Some(path) => ArmModel::from_urdf_file(&path, &options)?,
        None => ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "paper arm", &options)?,
    };
    let n = arm.dof();
    let mut model = Recursive::new(&arm);
    let (q, v, a) = (
        DVector::from_element(n, 0.3),
        DVector::from_element(n, 0.5),
        DVector::zeros(n),
    );
    let (mut tau, mut m, mut qdd) = (DVector::zeros(n), DMatrix::zeros(n, n), DVector::zeros(n));
    model.inverse_dynamics(&q, &v, &a, &mut tau)?; // RNEA
    model.mass_matrix(&q, &mut m)?; // CRBA
    model.forward_dynamics(&q, &v, &tau, &mut qdd)?; // ABA: back to a = 0
    println!(
        "{} ({} joints)\ntau = {}\nM = {}|ABA(RNEA(a)) - a| = {:.1e}",
        arm.name(),
        n,
        tau.transpose(),
        m,
        qdd.norm()
    );
    Ok(())
}
