//! `armcheck fk`: the tool frame at joint positions q.

use std::process::ExitCode;

use clap::Args;

use armcheck::kinematics::ToolFrame;

use super::Failure;
use super::args::{Arm, Joints, Output, parse_joints};
use super::print::{emit, fmt_vec};

/// Arguments of `fk`.
#[derive(Args)]
pub(crate) struct FkArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    /// Joint positions, root first (rad, or m for prismatic joints).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    q: Joints,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `fk`.
pub(crate) fn run(args: &FkArgs) -> Result<ExitCode, Failure> {
    let model = args.arm.load()?;
    let report = ToolFrame::at(&model, &args.q.vector(&model, "--q")?)?;
    emit(&args.out, &report, |r| {
        format!(
            "tip '{}' at q = [{}]\nposition (m): {}\nrotation:\n  {}\n  {}\n  {}\n",
            r.tip,
            fmt_vec(&r.q),
            fmt_vec(&r.position),
            fmt_vec(&r.rotation[0]),
            fmt_vec(&r.rotation[1]),
            fmt_vec(&r.rotation[2])
        )
    })?;
    Ok(ExitCode::SUCCESS)
}
