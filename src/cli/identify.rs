//! `armcheck identify`: the inertial parameters and friction a measured
//! torque log supports; the numbers are [`armcheck::identify`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use armcheck::identify::report::{IdentifyReport, identify_log};
use armcheck::identify::{DEFAULT_FRICTION_WIDTH, DEFAULT_PRIOR, DEFAULT_VALIDATE_FROM, Options};
use armcheck::model::{ArmModel, UrdfDocument};

use super::Failure;
use super::args::{Arm, Output, positive};
use super::log::LogArgs;
use super::print::say;

/// Arguments of `identify`.
#[derive(Args)]
pub(crate) struct IdentifyArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    #[command(flatten)]
    log: LogArgs,
    /// Fit joint friction (Coulomb with a smooth sign, viscous, offset): on or off.
    #[arg(long, default_value = "on", value_parser = ["on", "off"])]
    friction: String,
    /// Width w of the Coulomb friction's smooth sign tanh(q̇/w) (rad/s).
    #[arg(long, default_value_t = DEFAULT_FRICTION_WIDTH, allow_hyphen_values = true, value_parser = positive)]
    friction_width: f64,
    /// Weight of the prior toward the URDF's parameters in the physically consistent fit (≥ 0).
    #[arg(long, value_name = "WEIGHT", default_value_t = DEFAULT_PRIOR, allow_hyphen_values = true)]
    prior: f64,
    /// Validate on the log from this share on (0 < F ≤ 1); fit on what is before.
    #[arg(long, value_name = "F", default_value_t = DEFAULT_VALIDATE_FROM, allow_hyphen_values = true)]
    validate_from: f64,
    /// Write the URDF with the consistent fit's inertials and <dynamics damping friction> here.
    #[arg(long, value_name = "OUT.urdf")]
    write_urdf: Option<PathBuf>,
    /// Also write one self-contained HTML page: the arm along the log (time slider), the fit's bodies beside the URDF's, per joint the measured and the three fits' torques on the validation part, the residuals.
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `identify`.
pub(crate) fn run(args: &IdentifyArgs) -> Result<ExitCode, Failure> {
    // One reading of the file: the arm, and the document --write-urdf edits.
    let file = args.arm.path().display().to_string();
    let text = armcheck::model::read_bounded(args.arm.path(), &file)?;
    let doc = UrdfDocument::parse(&text, &file)?;
    let arm = ArmModel::from_urdf(&doc.robot()?, &args.arm.options())?;
    let options = Options {
        friction: args.friction == "on",
        friction_width: args.friction_width,
        prior: args.prior,
        validate_from: args.validate_from,
    };
    let (mut report, fitted) = identify_log(
        &doc,
        &arm,
        args.log.path(),
        &args.log.options(),
        &options,
        args.write_urdf.is_some(),
    )?;
    // The page is built (every number checked finite) before any file is written.
    let page = match &args.html {
        Some(_) => {
            let urdf = armcheck::view::UrdfText {
                text: text.clone(),
                source: file.clone(),
                base: args
                    .arm
                    .path()
                    .parent()
                    .map(std::path::Path::to_path_buf)
                    .unwrap_or_default(),
            };
            Some(armcheck::view::identify_page(
                &urdf,
                &arm,
                &report,
                Vec::new(),
            )?)
        }
        None => None,
    };
    if let (Some(path), Some(text)) = (&args.write_urdf, fitted) {
        armcheck::output::write_atomic(path, text.as_bytes())?;
        report.urdf_written = Some(path.display().to_string());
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

fn table(report: &IdentifyReport) -> String {
    let (found, log) = (&report.found, &report.log);
    let (written, notes) = (report.urdf_written.as_deref(), &report.urdf_notes);
    let mut s = format!(
        "{}: {} samples ({} fitted, {} validated from {}), resampled at {:.4} ms, filtered at {} Hz\n",
        log.file,
        found.samples,
        found.fit_samples,
        found.validation.samples,
        found.validation.from,
        log.resampled_dt * 1e3,
        log.cutoff_hz
    );
    s += &format!(
        "rank {} ({}; threshold {:.3e}, gap {}), condition number {:.4e}\n",
        found.rank,
        found.rank_rule,
        found.rank_threshold,
        found.rank_gap.map_or("none".into(), |g| format!("{g:.3e}")),
        found.condition_number
    );
    s += "\nbase parameters (weighted least squares)\n";
    s += &format!(
        "{:<8} {:>14} {:>10} {:>14}  {}\n",
        "name", "value", "std_rel", "URDF", "combination"
    );
    for b in &found.base_parameters {
        s += &format!(
            "{:<8} {:>14.6e} {:>10.2e} {:>14.6e}  {}\n",
            b.name, b.value, b.std_rel, b.urdf, b.expr
        );
    }
    if !found.friction.is_empty() {
        s += &format!(
            "\nfriction: coulomb·tanh(qd/{}) + viscous·qd + offset\n",
            found.friction_width
        );
        for f in &found.friction {
            s += &format!(
                "{:<16} coulomb {:>10.4} viscous {:>10.4} offset {:>10.4}\n",
                f.joint, f.coulomb, f.viscous, f.offset
            );
        }
    }
    s += &format!(
        "\nconsistent fit (barrier method, geometric prior {}): {} Newton steps, {} (gap {:.1e})\n",
        found.consistent_fit.prior,
        found.consistent_fit.iterations,
        if found.consistent_fit.converged {
            "converged"
        } else {
            "not converged"
        },
        found.consistent_fit.gap
    );
    for l in &found.links {
        s += &format!(
            "{:<20} mass {:>9.4} kg  com ({:.4}, {:.4}, {:.4}) m  {}\n",
            l.name,
            l.mass,
            l.com[0],
            l.com[1],
            l.com[2],
            if l.consistent {
                "consistent"
            } else {
                "NOT consistent"
            }
        );
    }
    let r = &found.validation.residual_rms;
    s += &format!(
        "\nvalidation residual RMS (N·m), samples {}..\n",
        found.validation.first_sample
    );
    s += &format!(
        "{:<6} {:>10} {:>14} {:>11}\n",
        "joint", "nominal", "least squares", "consistent"
    );
    for j in 0..r.nominal.len() {
        s += &format!(
            "{:<6} {:>10.4} {:>14.4} {:>11.4}\n",
            j + 1,
            r.nominal[j],
            r.least_squares[j],
            r.consistent[j]
        );
    }
    if let Some(w) = written {
        s += &format!("\nwritten: {w}\n");
        for n in notes {
            s += &format!("  note: {n}\n");
        }
    }
    s += &format!("{:.3} s\n", found.seconds);
    s
}
