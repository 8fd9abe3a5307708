//! `armcheck derive`: exact closed forms of a serial arm.

use clap::Args;

use armcheck::symbolic::params::SymbolChoice;
use armcheck::symbolic::report::{DeriveOptions, derive_arm, parse_terms};

use crate::{Arm, Failure, Output};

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
    /// toml (an equations file the audit reads), latex (amsmath) or markdown; plain text when absent.
    #[arg(long)]
    pub(crate) format: Option<String>,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// Runs `derive`.
pub(crate) fn run(args: &DeriveArgs) -> Result<(), Failure> {
    let model = args.arm.load()?;
    let (terms, regressor) = parse_terms(&args.terms)?;
    let options = DeriveOptions {
        symbols: SymbolChoice::parse(&args.symbols)?,
        terms,
        regressor,
        ..DeriveOptions::default()
    };
    let d = derive_arm(&model, &options)?;
    if args.out.json {
        return crate::say(&(serde_json::to_string_pretty(&d)? + "\n"));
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
    crate::say(&text)
}
