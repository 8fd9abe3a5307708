//! `armcheck log-check`: how far models of the URDF are from a measured
//! torque log; the numbers are [`armcheck::log::check`], the figures
//! [`armcheck::output::log_figure`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use armcheck::log::JointLog;
use armcheck::log::check::{LogCheckReport, ModelCheck, check_log};
use armcheck::output::OutputDir;
use armcheck::output::log_figure::{Curve, plot_log_joint};
use armcheck::registry;

use super::Failure;
use super::args::{Arm, Output};
use super::log::LogArgs;
use super::print::say;

/// Arguments of `log-check`.
#[derive(Args)]
pub(crate) struct LogCheckArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    #[command(flatten)]
    log: LogArgs,
    /// recursive, lagrange-euler, rapier, mujoco (feature), …, or all (each model that applies).
    #[arg(long, default_value = "all")]
    model: String,
    /// Write one figure per joint here (SVG): torques against time, residual against velocity.
    #[arg(long = "out", value_name = "DIR")]
    out_dir: Option<PathBuf>,
    /// Also write one self-contained HTML page: the arm along the log (time slider), per joint the measured and model torques, the verdicts.
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `log-check`: exit 0 whenever it ran (verdicts are data).
pub(crate) fn run(args: &LogCheckArgs) -> Result<ExitCode, Failure> {
    let arm = args.arm.load()?;
    let registry = registry::by_name_or_all(&args.model)?;
    // Refuse an unusable --out before the work.
    let out_dir = args.out_dir.as_deref().map(OutputDir::new).transpose()?;
    let log = args.log.read(&arm)?;
    let report = check_log(&arm, &log, &registry);
    // The page is built (every number checked finite) before any file is written.
    let page = match &args.html {
        Some(_) => {
            let urdf = armcheck::view::UrdfText::read(args.arm.path())?;
            Some(armcheck::view::log_check_page(
                &urdf,
                &arm,
                &log,
                &report,
                Vec::new(),
            )?)
        }
        None => None,
    };
    if let Some(dir) = out_dir {
        write_figures(&dir, &log, &report)?;
        let files = dir.finish()?;
        let line = format!("figures: {} written", files.len());
        if args.out.json {
            eprintln!("{line}");
        } else {
            say(&(line + "\n"))?;
        }
    }
    if let (Some(page), Some(html)) = (&page, &args.html) {
        super::view::write_page(page, html)?;
    }
    if args.out.json {
        say(&(serde_json::to_string_pretty(&report)? + "\n"))?;
    } else {
        say(&table(&report))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn write_figures(dir: &OutputDir, log: &JointLog, report: &LogCheckReport) -> Result<(), Failure> {
    let ran: Vec<(&str, &nalgebra::DMatrix<f64>)> = report
        .models
        .iter()
        .filter_map(|(name, check)| match check {
            ModelCheck::Ran { predicted, .. } => Some((name.as_str(), predicted)),
            ModelCheck::Unavailable { .. } => None,
        })
        .collect();
    for (j, joint) in log.joint_names.iter().enumerate() {
        let columns: Vec<Vec<f64>> = ran
            .iter()
            .map(|(_, p)| p.column(j).iter().copied().collect())
            .collect();
        let curves: Vec<Curve> = ran
            .iter()
            .zip(&columns)
            .map(|((label, _), values)| Curve { label, values })
            .collect();
        let measured: Vec<f64> = log.tau.column(j).iter().copied().collect();
        let velocity: Vec<f64> = log.qd.column(j).iter().copied().collect();
        plot_log_joint(
            &dir.file(&format!("joint{}_{joint}.svg", j + 1)),
            &format!("{joint}: measured and model torque; residual against velocity"),
            &log.t,
            &measured,
            &curves,
            &velocity,
        )?;
    }
    Ok(())
}

/// The human table: the reader's counts, then per model a row per joint.
fn table(report: &LogCheckReport) -> String {
    let r = &report.log;
    let mut s = format!(
        "{}: {} rows, {} stale dropped, resampled at {:.4} ms to {} samples ({} segment(s)), {} Hz zero-phase Butterworth (order {}), {:.3} s trimmed per edge, velocities {}\n",
        r.file,
        r.raw_rows,
        r.dropped_stale,
        r.resampled_dt * 1e3,
        r.samples,
        r.segments.len(),
        r.cutoff_hz,
        r.filter_order,
        r.trimmed_s,
        r.velocities
    );
    let th = &report.thresholds;
    s += &format!(
        "verdict: holds if residual RMS <= {} x torque RMS; holds-if with the friction fit (Coulomb tanh(qd/{}) + viscous + offset); worst stretch over {} s\n",
        th.holds_relative, th.coulomb_width, th.window_s
    );
    for (name, check) in &report.models {
        match check {
            ModelCheck::Unavailable { reason, .. } => {
                s += &format!("\n{name}: not available: {reason}\n")
            }
            ModelCheck::Ran { joints, .. } => {
                s += &format!(
                    "\n{name}\n{:<14} {:>9} {:>16} {:>16} {:>9} {:>8} {:>8} {:>8} {:>16} {:>15}  verdict\n",
                    "joint",
                    "tau rms",
                    "residual rms",
                    "residual max",
                    "explained",
                    "coulomb",
                    "viscous",
                    "offset",
                    "after friction",
                    "worst stretch"
                );
                for j in joints {
                    s += &format!(
                        "{:<14} {:>9.3} {:>9.3} ({:>4.0}%) {:>9.3} ({:>4.0}%) {:>8.1}% {:>8.3} {:>8.3} {:>8.3} {:>9.3} ({:>4.0}%) {:>6.2}-{:<6.2}s  {}\n",
                        j.name,
                        j.torque_rms,
                        j.residual_rms,
                        100.0 * j.residual_rms_relative,
                        j.residual_max,
                        100.0 * j.residual_max_relative,
                        100.0 * j.explained,
                        j.friction.coulomb,
                        j.friction.viscous,
                        j.friction.offset,
                        j.residual_rms_after_friction,
                        100.0 * j.residual_rms_after_friction_relative,
                        j.worst.start_s,
                        j.worst.end_s,
                        j.verdict.word()
                    );
                }
            }
        }
    }
    s
}
