//! `armcheck derive`: exact closed forms of a serial arm.

use std::process::ExitCode;

use clap::Args;

use armcheck::symbolic::base::{DEFAULT_SEED, DEFAULT_STATES};
use armcheck::symbolic::params::SymbolChoice;
use armcheck::symbolic::report::{DeriveOptions, derive_arm, parse_terms};

use super::Failure;
use super::args::{Arm, Output};
use super::print::say;

/// Arguments of `derive`.
#[derive(Args)]
pub(crate) struct DeriveArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    /// Which quantities are symbols: all, none, or a list of mass, com, inertia, length, gravity.
    #[arg(long, default_value = "all")]
    pub(crate) symbols: String,
    /// Which terms: a list of M, C, G, b, fk, regressor (Y with τ = Y π, and the base parameters).
    #[arg(long, default_value = "M,C,G,b")]
    pub(crate) terms: String,
    /// With regressor: random states over which Y is stacked for the base parameters' rank.
    #[arg(long, default_value_t = DEFAULT_STATES)]
    pub(crate) states: usize,
    /// With regressor: the seed of those states.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub(crate) seed: u64,
    /// toml (an equations file the audit reads), latex (amsmath) or markdown; plain text when absent.
    #[arg(long)]
    pub(crate) format: Option<String>,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `derive`.
pub(crate) fn run(args: &DeriveArgs) -> Result<ExitCode, Failure> {
    let model = args.arm.load()?;
    let (terms, regressor) = parse_terms(&args.terms)?;
    let options = DeriveOptions {
        symbols: SymbolChoice::parse(&args.symbols)?,
        terms,
        regressor,
        base_states: args.states,
        base_seed: args.seed,
    };
    let d = derive_arm(&model, &options)?;
    if args.out.json {
        say(&(serde_json::to_string_pretty(&d)? + "\n"))?;
        return Ok(ExitCode::SUCCESS);
    }
    let text = match args.format.as_deref() {
        None => d.text(),
        Some("toml") => d.toml(),
        Some("latex") => d.latex(),
        Some("markdown") => d.markdown(),
        Some(other) => {
            return Err(format!("--format is toml, latex or markdown, not '{other}'").into());
        }
    };
    say(&text)?;
    Ok(ExitCode::SUCCESS)
}
