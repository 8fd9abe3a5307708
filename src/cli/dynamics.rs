//! `armcheck dynamics`: M(q), bias C(q,q̇)q̇ and gravity G(q) from one model or all,
//! and with `--derivatives` ∂τ/∂(q, q̇), ∂q̈/∂(q, q̇) and M⁻¹.

use std::process::ExitCode;

use clap::Args;
use nalgebra::DVector;

use armcheck::registry::{self, Derivatives, DerivativesAt, ModelTerms};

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
    /// Also the derivatives: ∂τ/∂q, ∂τ/∂q̇ of inverse dynamics, ∂q̈/∂q, ∂q̈/∂q̇
    /// of forward dynamics and M⁻¹ (analytic in `recursive`, central
    /// differences of the model's own dynamics in the others).
    #[arg(long)]
    derivatives: bool,
    /// The acceleration the derivatives are taken at (default zero; τ is then
    /// inverse dynamics).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints, requires = "derivatives", conflicts_with = "tau")]
    qdd: Option<Joints>,
    /// The torque the derivatives are taken at instead (q̈ is then forward
    /// dynamics).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints, requires = "derivatives")]
    tau: Option<Joints>,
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
    let at = match (&args.qdd, &args.tau) {
        _ if !args.derivatives => None,
        (_, Some(tau)) => Some(DerivativesAt::Torque(tau.vector(&model, "--tau")?)),
        (Some(qdd), None) => Some(DerivativesAt::Acceleration(qdd.vector(&model, "--qdd")?)),
        (None, None) => Some(DerivativesAt::Acceleration(DVector::zeros(model.dof()))),
    };
    let (builders, skip) = match args.model.as_str() {
        "all" => (known, true),
        one => (vec![registry::by_name_in(&known, one)?], false),
    };
    let report = registry::evaluate_terms(&model, &builders, &q, &qd, at.as_ref(), skip)?;
    emit(&args.out, &report, |r| {
        let mut t = format!("q = [{}]  q̇ = [{}]\n", fmt_vec(&r.q), fmt_vec(&r.qd));
        for (n, entry) in &r.models {
            t += &format!("\n{n}:\n");
            match entry {
                ModelTerms::Unavailable { reason, .. } => {
                    t += &format!("  not available: {reason}\n");
                }
                ModelTerms::Terms(terms) => {
                    t += &matrix("M", &terms.m);
                    t += &format!(
                        "  bias    {}\n  gravity {}\n",
                        fmt_vec(&terms.bias),
                        fmt_vec(&terms.gravity)
                    );
                    if let Some(d) = &terms.derivatives {
                        t += &derivatives(d);
                    }
                }
            }
        }
        t
    })?;
    Ok(ExitCode::SUCCESS)
}

/// A matrix, its name on the first row, padded to 8 columns on screen
/// (a combining dot, as in q̇, takes none).
fn matrix(name: &str, rows: &[Vec<f64>]) -> String {
    let shown = name
        .chars()
        .filter(|c| !('\u{300}'..='\u{36f}').contains(c))
        .count();
    let pad = " ".repeat(8usize.saturating_sub(shown));
    let mut t = String::new();
    for (k, line) in rows.iter().enumerate() {
        if k == 0 {
            t += &format!("  {name}{pad}{}\n", fmt_vec(line));
        } else {
            t += &format!("  {:8}{}\n", "", fmt_vec(line));
        }
    }
    t
}

/// The derivatives block of one model.
fn derivatives(d: &Derivatives) -> String {
    let mut t = format!(
        "  at q̈ = [{}]  τ = [{}]\n",
        fmt_vec(&d.qdd),
        fmt_vec(&d.tau)
    );
    for (name, rows) in [
        ("∂τ/∂q", &d.dtau_dq),
        ("∂τ/∂q̇", &d.dtau_dqd),
        ("∂q̈/∂q", &d.dqdd_dq),
        ("∂q̈/∂q̇", &d.dqdd_dqd),
        ("M⁻¹", &d.minv),
    ] {
        t += &matrix(name, rows);
    }
    t
}
