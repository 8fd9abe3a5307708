//! `armcheck dynamics`: M(q), bias C(q,q̇)q̇ and gravity G(q) from one model or all.

use std::process::ExitCode;

use clap::Args;
use nalgebra::DVector;

use armcheck::registry::{self, ModelTerms};

use super::Failure;
use super::args::{Arm, Joints, Output, parse_joints};
use super::mujoco::MujocoCompiler;
use super::print::{emit, fmt_vec};

/// Arguments of `dynamics`.
#[derive(Args)]
pub(crate) struct DynamicsArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    /// Joint positions, root first (rad, or m for prismatic joints).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    q: Joints,
    /// Joint velocities, root first (rad/s or m/s; default zero).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    qd: Option<Joints>,
    /// closed-form, paper-printed, lagrange-euler, recursive, rapier, mujoco (feature), or all.
    #[arg(long, default_value = "all")]
    model: String,
    #[command(flatten)]
    mujoco: MujocoCompiler,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `dynamics`.
pub(crate) fn run(args: &DynamicsArgs) -> Result<ExitCode, Failure> {
    let known = args.mujoco.models()?;
    let model = args.arm.load()?;
    let q = args.q.vector(&model, "--q")?;
    let qd = match &args.qd {
        Some(v) => v.vector(&model, "--qd")?,
        None => DVector::zeros(model.dof()),
    };
    let (builders, skip) = match args.model.as_str() {
        "all" => (known, true),
        one => (vec![registry::by_name_in(&known, one)?], false),
    };
    let report = registry::evaluate_terms(&model, &builders, &q, &qd, skip)?;
    emit(&args.out, &report, |r| {
        let mut t = format!("q = [{}]  q̇ = [{}]\n", fmt_vec(&r.q), fmt_vec(&r.qd));
        for (n, entry) in &r.models {
            t += &format!("\n{n}:\n");
            match entry {
                ModelTerms::Unavailable { reason, .. } => {
                    t += &format!("  not available: {reason}\n");
                }
                ModelTerms::Terms(terms) => {
                    for (k, line) in terms.m.iter().enumerate() {
                        let head = if k == 0 { "M      " } else { "       " };
                        t += &format!("  {head} {}\n", fmt_vec(line));
                    }
                    t += &format!(
                        "  bias    {}\n  gravity {}\n",
                        fmt_vec(&terms.bias),
                        fmt_vec(&terms.gravity)
                    );
                }
            }
        }
        t
    })?;
    Ok(ExitCode::SUCCESS)
}
