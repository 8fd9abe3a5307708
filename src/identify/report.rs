//! What `armcheck identify` reports: the identification of a measured log,
//! what the log's reader did, and the URDF with the consistent fit.

use std::path::Path;

use serde::Serialize;
use thiserror::Error;

use super::urdf::{WriteError, write_urdf};
use super::{Identification, IdentifyError, Options, identify};
use crate::log::{JointLog, LogError, LogOptions, LogReport, read_log};
use crate::model::{ArmModel, UrdfDocument};

/// The document `armcheck identify --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdentifyReport {
    /// The identification (its keys at the top level).
    #[serde(flatten)]
    pub found: Identification,
    /// What the log's reader did.
    pub log: LogReport,
    /// Where the URDF with the fit was written, if it was.
    pub urdf_written: Option<String>,
    /// What writing that URDF had to say (links kept apart, …).
    pub urdf_notes: Vec<String>,
    /// The log as read (resampled, filtered), for a page (not in the JSON).
    #[serde(skip)]
    pub joint_log: JointLog,
}

/// Why [`identify_log`] failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum IdentifyLogError {
    /// The log was refused.
    #[error(transparent)]
    Log(#[from] LogError),
    /// The identification was refused.
    #[error(transparent)]
    Identify(#[from] IdentifyError),
    /// The URDF with the fit could not be made.
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// Reads the log at `log` for `arm` (read from `doc`) and identifies its
/// parameters; with `fitted`, also `doc` with the consistent fit's
/// inertials and joint friction (its text; the report's notes say what was
/// kept apart). `urdf_written` is left `None` for the caller who writes it.
pub fn identify_log(
    doc: &UrdfDocument,
    arm: &ArmModel,
    log: &Path,
    log_options: &LogOptions,
    options: &Options,
    fitted: bool,
) -> Result<(IdentifyReport, Option<String>), IdentifyLogError> {
    let log = read_log(log, arm, log_options)?;
    let found = identify(arm, &log.q, &log.qd, &log.qdd, &log.tau, options)?;
    let (text, urdf_notes) = if fitted {
        let (pi, friction) = &found.consistent_parameters;
        let (text, notes) = write_urdf(doc, arm, pi, friction)?;
        (Some(text), notes)
    } else {
        (None, Vec::new())
    };
    let report = IdentifyReport {
        found,
        log: log.report.clone(),
        urdf_written: None,
        urdf_notes,
        joint_log: log,
    };
    Ok((report, text))
}
