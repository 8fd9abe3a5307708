//! `armcheck completions`: shell completions on stdout.

use std::process::ExitCode;

use clap::Args;

use super::Failure;
use super::print::say;

/// Arguments of `completions`.
#[derive(Args)]
pub(crate) struct CompletionsArgs {
    /// The shell.
    shell: clap_complete::Shell,
}

/// Runs `completions` for the command line `command`.
pub(crate) fn run(
    args: &CompletionsArgs,
    command: &mut clap::Command,
) -> Result<ExitCode, Failure> {
    let mut text = Vec::new();
    clap_complete::generate(args.shell, command, "armcheck", &mut text);
    say(&String::from_utf8_lossy(&text))?;
    Ok(ExitCode::SUCCESS)
}
