//! `armcheck reproduce`: the paper's whole experiment (IK, audit, LQR vs
//! printed K, LQR and PID on both plants) and its report.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use armcheck::audit::Verdict;
use armcheck::output::OutputDir;
use armcheck::output::report;
use armcheck::output::reproduce::{ReproduceOptions, Reproduction, reproduce};
use armcheck::scenario::limit_violations;

use super::Failure;
use super::args::{arm_or_paper, positive, sample_stride};
use super::print::say;

/// Arguments of `reproduce`.
#[derive(Args)]
pub(crate) struct ReproduceArgs {
    /// A URDF of the paper's arm form: three revolute joints with Table II's structure (default: the shipped arm).
    urdf: Option<PathBuf>,
    /// Where the report, figures and runs go.
    #[arg(long = "out", value_name = "DIR", default_value = "out/reproduce")]
    out_dir: PathBuf,
    /// Write every N-th sample of each run to its CSV (and the last); 1 writes all.
    #[arg(long, value_name = "N", default_value = "1", allow_hyphen_values = true, value_parser = sample_stride)]
    every: usize,
    /// Time step of both plants (s).
    #[arg(long, default_value = "1e-4", allow_hyphen_values = true, value_parser = positive)]
    dt: f64,
    /// Length of each run (s).
    #[arg(long, default_value = "3", allow_hyphen_values = true, value_parser = positive)]
    duration: f64,
    /// Clamp torques at the URDF's effort limits (the paper does not).
    #[arg(long)]
    saturation: bool,
    /// Also write one self-contained HTML page: the report beside the Table IV move in 3-D.
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    /// Print one JSON document on stdout instead of the summary.
    #[arg(long)]
    pub(crate) json: bool,
}

/// Runs `reproduce`.
pub(crate) fn run(args: &ReproduceArgs) -> Result<ExitCode, Failure> {
    let started = std::time::Instant::now();
    let progress = |stage: &str| {
        if !args.json && std::io::stderr().is_terminal() {
            eprintln!("[{:>5.2} s] {stage}", started.elapsed().as_secs_f64());
        }
    };
    progress("loading the paper's arm and auditing its printed equations");
    let staged = OutputDir::new(&args.out_dir)?;
    let model = arm_or_paper(args.urdf.as_deref())?;
    let options = ReproduceOptions {
        dt: args.dt,
        duration: args.duration,
        saturation: args.saturation,
        every: args.every,
        progress: super::progress::bars(false),
    };
    let Reproduction {
        document,
        experiment: e,
        audit: audit_report,
    } = reproduce(&model, staged, &options, &progress)?;
    if let Some(html) = &args.html {
        let urdf = match &args.urdf {
            Some(path) => armcheck::view::UrdfText::read(path)?,
            None => armcheck::view::UrdfText::paper_arm(),
        };
        let runs = armcheck::view::run_motions(&e.runs);
        let markdown = std::fs::read_to_string(args.out_dir.join("report.md"))?;
        let page = armcheck::view::report_page(&urdf, &model, &runs, &markdown)?;
        super::view::write_page(&page, html)?;
    }
    if args.json {
        say(&(serde_json::to_string_pretty(&document)? + "\n"))?;
    } else {
        say(&format!("{}\n", report::metrics_markdown(&e)))?;
        say(&e.gains.text())?;
        say(&format!(
            "K: ours vs (44) differ by {:.3} (relative); (44) implies an inertia {:.0}× this arm's. Audit: {} hold, {} hold-if, {} wrong.\n",
            e.gain.relative_difference,
            e.gain.implied_inertia[1][1] / e.gain.inertia_at_goal[1][1],
            audit_report.count(Verdict::Holds),
            audit_report.count(Verdict::HoldsIf),
            audit_report.count(Verdict::Wrong)
        ))?;
        for v in limit_violations(&e.runs) {
            say(&format!("{}\n", v.text()))?;
        }
        say(&format!(
            "report: {}\n",
            args.out_dir.join("report.md").display()
        ))?;
    }
    progress("done");
    Ok(ExitCode::SUCCESS)
}
