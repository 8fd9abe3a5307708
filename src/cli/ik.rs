//! `armcheck ik`: joint positions that put the tool at a target position.

use std::process::ExitCode;

use clap::Args;
use nalgebra::Vector3;

use armcheck::paper::{Branch, position_ik};

use super::Failure;
use super::args::{Arm, Joints, Output, parse_joints, parse_vec3, units_hint};
use super::print::{emit, fmt_vec};

/// Arguments of `ik`.
#[derive(Args)]
pub(crate) struct IkArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    /// Target tool position in the root frame, in metres.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
    target: Vector3<f64>,
    /// Elbow branch of the closed form (the paper's arm): elbow-down (Table IV) or elbow-up.
    #[arg(long, default_value = "elbow-down")]
    branch: Branch,
    /// Start of the numerical solver, in rad or m (arms without a closed form; default zeros).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    q0: Option<Joints>,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `ik`.
pub(crate) fn run(args: &IkArgs) -> Result<ExitCode, Failure> {
    let model = args.arm.load()?;
    let q0 = args
        .q0
        .as_ref()
        .map(|v| v.vector(&model, "--q0"))
        .transpose()?;
    let report = position_ik(&model, &args.target, args.branch, q0.as_ref())
        .map_err(|e| units_hint(&model, &args.target, "--target", e))?;
    emit(&args.out, &report, |r| {
        format!(
            "target (m): {}\nq ({}{}): {}\nposition error (m): {:.3e}\n",
            fmt_vec(&r.target),
            r.method,
            r.branch.map_or(String::new(), |b| format!(", {b}")),
            fmt_vec(&r.q),
            r.position_error
        )
    })?;
    Ok(ExitCode::SUCCESS)
}
