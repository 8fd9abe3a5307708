//! `armcheck audit`: per-item verdicts (holds, holds-if, wrong) for a file
//! of derived equations.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use armcheck::audit::equations::Equations;
use armcheck::audit::{self, AuditOptions, Verdict};
use armcheck::paper;
use armcheck::registry;

use super::Failure;
use super::args::{Output, arm_or_paper, positive, state_count};
use super::print::emit;

/// Arguments of `audit`.
#[derive(Args)]
pub(crate) struct AuditArgs {
    /// The URDF (default: the paper's arm).
    pub(crate) urdf: Option<PathBuf>,
    /// The equations file (default: the paper's printed equations).
    #[arg(long, value_name = "FILE")]
    equations: Option<PathBuf>,
    /// Relative tolerance of "holds", of each term's scale.
    #[arg(long = "tol", default_value = "1e-6", allow_hyphen_values = true, value_parser = positive)]
    tolerance: f64,
    /// Random states per item (1 to 1,000,000).
    #[arg(long, default_value = "1000", allow_hyphen_values = true, value_parser = state_count)]
    states: usize,
    /// Seed of the random states.
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    /// Reference dynamics model.
    #[arg(long, default_value = "recursive")]
    reference: String,
    /// Exit with status 3 when an item is wrong.
    #[arg(long)]
    strict: bool,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `audit`; exit status 3 under `--strict` when an item is wrong.
pub(crate) fn run(args: &AuditArgs) -> Result<ExitCode, Failure> {
    let options = AuditOptions {
        tolerance: args.tolerance,
        states: args.states,
        seed: args.seed,
        reference: registry::by_name(&args.reference)?,
        ..AuditOptions::default()
    };
    let model = arm_or_paper(args.urdf.as_deref())?;
    let eq = match (&args.equations, &args.urdf) {
        (Some(path), _) => Equations::from_file(path, model.dof())?,
        (None, None) => Equations::from_str(paper::EQUATIONS, paper::EQUATIONS_NAME, model.dof())?,
        (None, Some(path)) => {
            return Err(format!(
                "{}: give --equations FILE (the equations to audit); without a URDF, audit judges the paper's printed equations on the paper's arm",
                path.display()
            )
            .into());
        }
    };
    let report = audit::audit_with_progress(
        &model,
        &eq,
        &options,
        &super::progress::counter("audit items"),
    )?;
    emit(&args.out, &report, |r| {
        let mut t = format!(
            "{} on {}\nreference model '{}', {} states per item, {} random arms of the same shape, tolerance {:e} of each term's scale\n\n",
            r.equations, r.urdf, r.reference, r.states, r.families, r.tolerance
        );
        t += &format!(
            "{:<16} {:<10} {:>11} {:>11}  condition / note\n",
            "item", "verdict", "max abs", "max rel"
        );
        for i in &r.items {
            let extra = i.condition.as_deref().or(i.note.as_deref()).unwrap_or("");
            t += &format!(
                "{:<16} {:<10} {:>11.3e} {:>11.3e}  {}\n",
                i.id,
                i.verdict.word(),
                i.max_abs_error,
                i.max_rel_error,
                extra
            );
            if let (Some(d), Some(c)) = (&i.difference, &i.correct) {
                t += &format!(
                    "{:<16} yours − correct = {d}\n{:<16} correct = {c}\n",
                    "", ""
                );
            }
        }
        t += &format!(
            "\n{} hold, {} hold only under a condition, {} wrong\n",
            r.count(Verdict::Holds),
            r.count(Verdict::HoldsIf),
            r.count(Verdict::Wrong)
        );
        t
    })?;
    Ok(if args.strict && report.count(Verdict::Wrong) > 0 {
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
    })
}
