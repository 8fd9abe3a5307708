//! `armcheck lqr`: linearise about a goal and design the LQR: A, B, K, poles.

use std::process::ExitCode;

use clap::Args;
use nalgebra::Vector3;

use armcheck::paper::Branch;
use armcheck::scenario::{LqrReport, design_lqr};

use super::Failure;
use super::args::{Arm, Design, Joints, Output, joints_or_ik, parse_joints, parse_vec3};
use super::mujoco::MujocoCompiler;
use super::print::{emit, fmt_vec};

/// Arguments of `lqr`.
#[derive(Args)]
pub(crate) struct LqrArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    #[command(flatten)]
    goal: Goal,
    #[command(flatten)]
    design: Design,
    #[command(flatten)]
    mujoco: MujocoCompiler,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// The goal of a design: a tool position or joint positions.
#[derive(Args)]
#[group(required = true, multiple = false)]
struct Goal {
    /// Goal tool position in the root frame, in metres, solved by IK.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
    goal: Option<Vector3<f64>>,
    /// Goal joint positions (rad, or m for prismatic joints).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    goal_q: Option<Joints>,
    /// Linearise about this state, at rest or moving, from the model's derivatives: 2n values, positions then velocities.
    #[arg(long, value_name = "Q,QD", allow_hyphen_values = true, value_parser = parse_joints)]
    about: Option<Joints>,
}

/// Runs `lqr`.
pub(crate) fn run(args: &LqrArgs) -> Result<ExitCode, Failure> {
    let registry = args.mujoco.models()?;
    let model = args.arm.load()?;
    let goal = &args.goal;
    let about = goal
        .about
        .as_ref()
        .map(|s| s.state(&model, "--about"))
        .transpose()?;
    let q = match &about {
        Some((q, _)) => q.clone(),
        None => joints_or_ik(
            &model,
            goal.goal_q.as_ref(),
            goal.goal.as_ref(),
            Branch::ElbowDown,
            "--goal",
        )?,
    };
    let mut setup = args.design.setup(&model, q.clone(), q, &registry)?;
    setup.about_qd = about.map(|(_, qd)| qd);
    let d = design_lqr(&model, &setup)?;
    let report = LqrReport::new(&setup, &d);
    emit(&args.out, &report, |r| {
        let moving = if args.goal.about.is_some() {
            format!(", q̇* = [{}]", fmt_vec(&r.about_qd))
        } else {
            String::new()
        };
        let mut t = format!(
            "LQR about q* = [{}]{moving} ({} model)\nK =\n",
            fmt_vec(&r.goal_q),
            r.model
        );
        for row in &r.k {
            t += &format!("  {}\n", fmt_vec(row));
        }
        let poles: Vec<String> = r
            .poles
            .iter()
            .map(|p| format!("{:.3}{:+.3}i", p[0], p[1]))
            .collect();
        t + &format!(
            "poles: {}\nCARE residual {:.2e} (relative {:.2e})\n",
            poles.join(", "),
            r.care_residual,
            r.care_relative_residual
        )
    })?;
    Ok(ExitCode::SUCCESS)
}
