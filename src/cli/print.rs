//! Printing: standard output that may be a closed pipe, JSON or a table,
//! and errors on stderr (and as JSON under `--json`).

use std::path::Path;

use serde::Serialize;
use serde_json::json;

use armcheck::output::OutputError;

use super::Failure;
use super::args::Output;

/// Prints `value` as JSON, or `table` for people.
pub(crate) fn emit<T: Serialize>(
    out: &Output,
    value: &T,
    table: impl FnOnce(&T) -> String,
) -> Result<(), Failure> {
    if out.json {
        say(&(serde_json::to_string_pretty(value)? + "\n"))
    } else {
        say(&table(value))
    }
}

/// Writes `text` to standard output; a failed write is an error (a closed
/// pipe is [`ClosedPipe`], which ends the program quietly).
pub(crate) fn say(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(Box::new(ClosedPipe)),
        Err(e) => Err(format!("{OUTPUT_FAILED}: {e}").into()),
    }
}

/// How a failed write to standard output begins.
const OUTPUT_FAILED: &str = "cannot write the output";

/// Standard output was closed by its reader (`armcheck … | head`).
#[derive(Debug)]
pub(crate) struct ClosedPipe;

impl std::fmt::Display for ClosedPipe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("standard output was closed")
    }
}

impl std::error::Error for ClosedPipe {}

/// A row of numbers, each right-aligned in 12 columns.
pub(crate) use armcheck::number::columns as fmt_vec;

/// Whether `e` is about the output (`--out`, standard output) rather than
/// the arm: such an error names its own file, not the URDF.
fn about_output(e: &Failure) -> bool {
    e.is::<ClosedPipe>()
        || e.is::<OutputError>()
        || matches!(
            e.downcast_ref::<armcheck::output::plot::PlotError>(),
            Some(armcheck::output::plot::PlotError::Write { .. })
        )
        || e.to_string().starts_with(OUTPUT_FAILED)
}

/// `e` of a command that read `urdf`, prefixed with the file unless it
/// names it already or is about the output.
pub(crate) fn naming_urdf(e: Failure, urdf: Option<&Path>) -> Failure {
    match urdf {
        Some(path) if !about_output(&e) && !e.to_string().contains(&*path.to_string_lossy()) => {
            format!("{}: {e}", path.display()).into()
        }
        _ => e,
    }
}

/// Reports an error on stderr, and as one JSON document on stdout under
/// `--json`. Writes that fail are ignored: there is nowhere left to report.
pub(crate) fn report_error(json: bool, message: &str) {
    use std::io::Write;
    if json {
        let _ = writeln!(std::io::stdout(), "{}", json!({ "error": message }));
    }
    let _ = writeln!(std::io::stderr(), "armcheck: error: {message}");
}

/// Reports a command line clap refused (status 2); `--help` and
/// `--version` print and succeed.
pub(crate) fn usage_error(e: &clap::Error) -> std::process::ExitCode {
    if !e.use_stderr() {
        let _ = e.print();
        return std::process::ExitCode::SUCCESS;
    }
    if std::env::args().any(|a| a == "--json") {
        let text = e.to_string();
        let first = text.split("\n\n").next().unwrap_or(&text);
        report_error(true, first.trim_start_matches("error: ").trim_end());
    } else {
        let _ = e.print();
    }
    std::process::ExitCode::from(2)
}
