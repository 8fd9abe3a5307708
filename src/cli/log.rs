//! The arguments that say how a measured log is read, for every command
//! that reads one (`log-check`, `identify`).

use std::path::PathBuf;

use clap::Args;

use armcheck::ArmModel;
use armcheck::log::{DEFAULT_CUTOFF_HZ, DEFAULT_MAX_GAP_S, JointLog, LogOptions, read_log};

use super::Failure;
use super::args::positive;

/// A log and how to read it (flatten it after the `Arm`: the log is the
/// second positional argument).
#[derive(Args)]
pub(crate) struct LogArgs {
    /// The log: CSV with a header of t, q1…, optionally qd1…, and tau1… (or the URDF's joint names with _pos, _vel, _tau/_eff/_effort).
    pub(crate) log: PathBuf,
    /// Columns by other names: KEY=NAME,… with keys t, q1…, qd1…, tau1…, e.g. --columns t=time,tau2=j2_torque.
    #[arg(long, value_name = "KEY=NAME,…", value_parser = parse_columns)]
    columns: Option<Mapping>,
    /// Positions and velocities of rotational joints are in degrees.
    #[arg(long)]
    degrees: bool,
    /// Cutoff of the zero-phase low-pass filter before differentiating (Hz).
    #[arg(long, default_value_t = DEFAULT_CUTOFF_HZ, allow_hyphen_values = true, value_parser = positive)]
    cutoff: f64,
    /// Longest step between rows bridged by interpolation (s); a longer one splits the log.
    #[arg(long, default_value_t = DEFAULT_MAX_GAP_S, allow_hyphen_values = true, value_parser = positive)]
    max_gap: f64,
}

impl LogArgs {
    /// The reader's options.
    pub(crate) fn options(&self) -> LogOptions {
        LogOptions {
            columns: self.columns.clone().map(|m| m.0).unwrap_or_default(),
            degrees: self.degrees,
            cutoff_hz: Some(self.cutoff),
            max_gap_s: self.max_gap,
            ..LogOptions::default()
        }
    }

    /// The log's path.
    pub(crate) fn path(&self) -> &std::path::Path {
        &self.log
    }

    /// Reads the log for the chain of `arm`.
    pub(crate) fn read(&self, arm: &ArmModel) -> Result<JointLog, Failure> {
        Ok(read_log(&self.log, arm, &self.options())?)
    }
}

/// `--columns` entries.
#[derive(Clone, Debug)]
struct Mapping(Vec<(String, String)>);

fn parse_columns(s: &str) -> Result<Mapping, String> {
    s.split(',')
        .map(|entry| {
            entry
                .split_once('=')
                .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
                .filter(|(k, v)| !k.is_empty() && !v.is_empty())
                .ok_or_else(|| format!("'{entry}' is not KEY=NAME"))
        })
        .collect::<Result<_, _>>()
        .map(Mapping)
}
