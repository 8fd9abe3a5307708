//! The `armcheck` command line: parses arguments, runs one command of
//! [`cli`] (one file each), reports its error. With `--json` every command
//! prints exactly one JSON document on stdout.

use std::path::Path;
use std::process::ExitCode;

mod cli;

use clap::{CommandFactory, Parser, Subcommand};

use cli::Failure;
use cli::print::{ClosedPipe, naming_urdf, report_error, usage_error};

#[derive(Parser)]
#[command(
    name = "armcheck",
    version,
    about = "Cross-check the dynamics of a robot arm described in URDF"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Parsed once per run: the size of the largest variant (simulate's options)
// costs nothing, and boxing it would only obscure the clap derive.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// The chain: joints, links, masses, inertias, warnings.
    Info(cli::info::InfoArgs),
    /// Tool frame position (and orientation) at joint positions q.
    Fk(cli::fk::FkArgs),
    /// Joint positions that put the tool at a target position.
    Ik(cli::ik::IkArgs),
    /// M(q), bias C(q,q̇)q̇ and gravity G(q) from one model or all.
    Dynamics(cli::dynamics::DynamicsArgs),
    /// Linearise about a goal and design the LQR: A, B, K, poles.
    Lqr(cli::lqr::LqrArgs),
    /// Closed-loop point-to-point move on the analytic and/or Rapier plant.
    Simulate(cli::simulate::SimulateArgs),
    /// Two readings of one robot (two files, or a file and an engine), body by body.
    Diff(cli::diff::DiffArgs),
    /// Every model against the others, and analytic against Rapier in closed loop.
    Crosscheck(cli::crosscheck::CrosscheckArgs),
    /// The paper's whole experiment: IK, audit, LQR vs printed K, LQR and PID on both plants, report.
    Reproduce(cli::reproduce::ReproduceArgs),
    /// Shell completions for bash, zsh, fish, elvish or powershell, on stdout.
    Completions(cli::completions::CompletionsArgs),
    /// Per-item verdicts (holds, holds-if, wrong) for a file of derived equations.
    Audit(cli::audit::AuditArgs),
    /// Is this URDF physically right? Inertials against geometry, units, joint conventions.
    Lint(cli::lint::LintArgs),
    /// One self-contained HTML page of the arm: geometry, centres of mass, inertia boxes, frames.
    View(cli::view::ViewArgs),
    /// Exact closed forms (M, C, G, b, fk) of a serial arm; `--format toml` is an equations file the audit reads.
    Derive(cli::derive::DeriveArgs),
    /// How far the URDF's models are from a measured torque log: residuals, friction, verdicts, figures.
    LogCheck(cli::log_check::LogCheckArgs),
    /// The inertial parameters and friction a measured torque log supports: base parameters, a physically consistent fit, validation.
    Identify(cli::identify::IdentifyArgs),
    /// A periodic exciting trajectory for identification within the URDF's limits: a CSV of t, q, q̇, q̈.
    Excite(cli::excite::ExciteArgs),
    /// A corpus of URDFs, each loaded, linted, crosschecked (and read by MuJoCo) in a child process under a budget: one JSON line each; `survey merge` joins shards into a table.
    Survey(cli::survey::SurveyArgs),
    /// One description of a survey (the child process `survey` starts).
    #[command(name = "survey-one", hide = true)]
    SurveyOne(cli::survey::SurveyOneArgs),
}

impl Command {
    /// Runs the command.
    fn run(&self) -> Result<ExitCode, Failure> {
        match self {
            Command::Info(args) => cli::info::run(args),
            Command::Fk(args) => cli::fk::run(args),
            Command::Ik(args) => cli::ik::run(args),
            Command::Dynamics(args) => cli::dynamics::run(args),
            Command::Lqr(args) => cli::lqr::run(args),
            Command::Simulate(args) => cli::simulate::run(args),
            Command::Diff(args) => cli::diff::run(args),
            Command::Crosscheck(args) => cli::crosscheck::run(args),
            Command::Reproduce(args) => cli::reproduce::run(args),
            Command::Completions(args) => cli::completions::run(args, &mut Cli::command()),
            Command::Audit(args) => cli::audit::run(args),
            Command::Lint(args) => cli::lint::run(args),
            Command::View(args) => cli::view::run(args),
            Command::Derive(args) => cli::derive::run(args),
            Command::LogCheck(args) => cli::log_check::run(args),
            Command::Identify(args) => cli::identify::run(args),
            Command::Excite(args) => cli::excite::run(args),
            Command::Survey(args) => cli::survey::run(args),
            Command::SurveyOne(args) => cli::survey::run_one(args),
        }
    }

    /// The URDF whose name an error is prefixed with (`None`: the command's
    /// errors name their own files), and whether the command prints JSON.
    fn urdf_and_json(&self) -> (Option<&Path>, bool) {
        match self {
            Command::Info(a) => (Some(&a.arm.urdf), a.out.json),
            Command::Fk(a) => (Some(&a.arm.urdf), a.out.json),
            Command::Ik(a) => (Some(&a.arm.urdf), a.out.json),
            Command::Dynamics(a) => (Some(&a.arm.urdf), a.out.json),
            Command::Lqr(a) => (Some(&a.arm.urdf), a.out.json),
            Command::Simulate(a) => (Some(&a.arm.urdf), a.out.json),
            Command::Crosscheck(a) => (Some(&a.arm.urdf), a.out.json),
            Command::Derive(a) => (Some(&a.arm.urdf), a.out.json),
            Command::Audit(a) => (a.urdf.as_deref(), a.out.json),
            Command::Diff(a) => (None, a.json),
            Command::Reproduce(a) => (None, a.json),
            Command::Completions(_) => (None, false),
            Command::Lint(a) => (None, a.json),
            Command::View(a) => (Some(&a.arm.urdf), false),
            Command::LogCheck(a) => (None, a.out.json),
            Command::Identify(a) => (None, a.out.json),
            Command::Excite(a) => (Some(&a.arm.urdf), a.out.json),
            Command::Survey(a) => (None, a.json),
            Command::SurveyOne(_) => (None, true),
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(&e),
    };
    let (urdf, json) = cli.command.urdf_and_json();
    match cli.command.run().map_err(|e| naming_urdf(e, urdf)) {
        Ok(code) => code,
        Err(e) if e.is::<ClosedPipe>() => ExitCode::SUCCESS,
        Err(e) => {
            report_error(json, &e.to_string());
            ExitCode::FAILURE
        }
    }
}
