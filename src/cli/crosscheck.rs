//! `armcheck crosscheck`: every model against the others, and analytic
//! against Rapier (and MuJoCo) in closed loop.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use armcheck::crosscheck::{self, TermOptions};

use super::Failure;
use super::args::{Arm, Joints, Output, parse_joints, positive, state_count};
use super::mujoco::MujocoArgs;
use super::print::{emit, fmt_vec};

/// Arguments of `crosscheck`.
#[derive(Args)]
pub(crate) struct CrosscheckArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    /// Random states for the terms (1 to 1,000,000).
    #[arg(long, default_value = "200", allow_hyphen_values = true, value_parser = state_count)]
    states: usize,
    /// Seed of the states.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Relative tolerance of the terms.
    #[arg(long = "tol", default_value = "1e-9", allow_hyphen_values = true, value_parser = positive)]
    tolerance: f64,
    /// Linearise the closed loop's LQR about this state, at rest or moving (its move goes to these positions): 2n values, positions then velocities.
    #[arg(long, value_name = "Q,QD", allow_hyphen_values = true, value_parser = parse_joints)]
    about: Option<Joints>,
    #[command(flatten)]
    mujoco: MujocoArgs,
    /// Write the figure of the closed-loop gap to the analytic plant here (SVG).
    #[arg(long = "figures", value_name = "DIR")]
    figures: Option<PathBuf>,
    /// Also write one self-contained HTML page: the study's move at its finest dt played with a time slider, the analytic plant solid, the others as ghosts, the plots.
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `crosscheck`; exit status 3 when a model disagrees.
pub(crate) fn run(args: &CrosscheckArgs) -> Result<ExitCode, Failure> {
    let mut options = TermOptions {
        states: args.states,
        seed: args.seed,
        tolerance: args.tolerance,
        #[cfg(feature = "mujoco")]
        mujoco: args.mujoco.plant()?.1,
        ..TermOptions::default()
    };
    let registry = args.mujoco.compiler.models()?;
    if let Some(dir) = &args.figures {
        armcheck::output::create_folder(dir)?;
    }
    let model = args.arm.load()?;
    options.about = args
        .about
        .as_ref()
        .map(|s| s.state(&model, "--about"))
        .transpose()?;
    let report = crosscheck::crosscheck(&model, &registry, &options)?;
    // The page is built (every number checked finite) before any file is written.
    let page = match &args.html {
        Some(_) => {
            let urdf = armcheck::view::UrdfText::read(args.arm.path())?;
            Some(armcheck::view::crosscheck_page(&urdf, &model, &report)?)
        }
        None => None,
    };
    if let Some(dir) = &args.figures {
        armcheck::output::gap_figure::write_gap_figure(dir, &report)?;
    }
    if let (Some(page), Some(html)) = (&page, &args.html) {
        super::view::write_page(page, html)?;
    }
    emit(&args.out, &report, |r| {
        let (terms, trajectory) = (&r.terms, &r.trajectory);
        let mut t = format!(
            "{} against '{}' at {} random states\n",
            r.urdf, r.reference, r.states
        );
        t += &format!(
            "{:<15} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}  verdict\n",
            "model", "M", "bias", "G", "τ (ID)", "q̈ (FD)", "tolerance"
        );
        for row in terms {
            match &row.errors {
                None => {
                    t += &format!(
                        "{:<15} not available: {}\n",
                        row.model,
                        row.reason.as_deref().unwrap_or("")
                    )
                }
                Some(e) => {
                    let verdict = match row.agrees {
                        Some(true) => "agrees",
                        Some(false) => "DISAGREES",
                        None => "not judged (see audit)",
                    };
                    t += &format!(
                        "{:<15} {:>10.1e} {:>10.1e} {:>10.1e} {:>10.1e} {:>10.1e} {:>10.1e}  {verdict}\n",
                        row.model,
                        e.mass,
                        e.bias,
                        e.gravity,
                        e.inverse_dynamics,
                        e.forward_dynamics,
                        row.tolerance
                    );
                }
            }
        }
        let judged: Vec<String> = terms
            .iter()
            .filter_map(|row| {
                let e = row.errors.as_ref()?.derivatives?;
                let mark = if !row.derivatives_judged {
                    " not judged: the differences' floor is above the cap"
                } else if e > row.derivative_tolerance {
                    " DISAGREES"
                } else {
                    ""
                };
                Some(format!(
                    "{} {:.1e} (tolerance {:.1e}, {}){mark}",
                    row.model,
                    e,
                    row.derivative_tolerance,
                    row.derivatives_by.unwrap_or("")
                ))
            })
            .collect();
        if let Some(states) = terms.iter().map(|r| r.derivative_states).max()
            && !judged.is_empty()
        {
            t += &format!(
                "derivatives (∂τ/∂q, ∂τ/∂q̇, ∂q̈/∂q, ∂q̈/∂q̇, M⁻¹) at {states} of the states: {}\n",
                judged.join("; ")
            );
        }
        if let Some(qd) = &trajectory.about_qd {
            t += &format!(
                "\nthe LQR linearised about q = [{}], q̇ = [{}]",
                fmt_vec(&trajectory.goal),
                fmt_vec(qd)
            );
        }
        t += &format!(
            "\nclosed loop (LQR, ω = {:.1} rad/s: max(10, 2 × gravity rate {:.1} /s); fastest pole {:.3e} /s), analytic vs Rapier over {:.3} s:\n",
            trajectory.omega, trajectory.gravity_rate, trajectory.fastest_pole, trajectory.duration
        );
        for (dt, e) in trajectory.dt.iter().zip(&trajectory.max_joint_error) {
            t += &format!("  dt {dt:>8.1e} s   max joint error {e:.3e}\n");
        }
        if let Some(stiff) = &trajectory.stiff_damping {
            t += &format!(
                "  reference: {} at the bandwidth's steps over the damping poles [{}] /s, which the plants step implicitly (RK4 would need dt ≤ {:.1e} s)\n",
                stiff.integrator.to_uppercase(),
                stiff
                    .poles
                    .iter()
                    .map(|p| format!("{p:.3e}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                stiff.explicit_dt
            );
        }
        #[allow(unused_mut)]
        let mut t = t
            + &format!(
                "  observed order {:.3} (expected 1: Rapier steps at first order), C = {:.3} rad/s → {}\n",
                trajectory.observed_order,
                trajectory.error_constant,
                if trajectory.converges {
                    "converges"
                } else {
                    "DOES NOT CONVERGE AT ORDER 1"
                }
            );
        if let Some(m) = &r.trajectory_mujoco {
            t += &format!(
                "  MuJoCo ({}): max joint errors {:.3e}, observed order {:.3} → {}\n",
                r.mujoco_integrator.unwrap_or("euler"),
                m.max_joint_error.iter().fold(0.0, |a: f64, b| a.max(*b)),
                m.observed_order,
                if m.converges {
                    "converges"
                } else {
                    "DOES NOT CONVERGE AT ORDER 1"
                }
            );
            if let Some(friction) = &m.friction {
                t += &format!("  {friction}\n");
            }
        }
        t
    })?;
    Ok(if report.agree {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}
