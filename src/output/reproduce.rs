//! `armcheck reproduce` in one call: the paper's printed equations audited
//! on the arm, its whole closed-loop experiment, and the report written.

use nalgebra::DVector;
use thiserror::Error;

use super::OutputDir;
use super::csv::CsvFolder;
use super::report::{ReportError, write_reproduction};
use crate::audit::equations::{Equations, EquationsError};
use crate::audit::{AuditError, AuditOptions, AuditReport, audit};
use crate::model::ArmModel;
use crate::paper::experiment::{ExperimentError, PaperExperiment, paper_experiment};
use crate::paper::{EQUATIONS, EQUATIONS_NAME, NotSpherical, SphericalArm};
use crate::scenario::{MoveSetup, ProgressHook, Recording};

/// How the experiment runs.
#[derive(Clone)]
pub struct ReproduceOptions {
    /// Time step of both plants (s).
    pub dt: f64,
    /// Length of each run (s).
    pub duration: f64,
    /// Clamp torques at the URDF's effort limits (the paper does not).
    pub saturation: bool,
    /// Write every `every`-th sample of each run to its CSV (and the last).
    pub every: usize,
    /// Told as the runs advance.
    pub progress: Option<ProgressHook>,
}

/// What [`reproduce`] computed and wrote.
pub struct Reproduction {
    /// The report's document (`armcheck reproduce --json`).
    pub document: serde_json::Value,
    /// The experiment's runs and gains.
    pub experiment: PaperExperiment,
    /// The audit of the printed equations.
    pub audit: AuditReport,
}

/// Why [`reproduce`] failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReproduceError {
    /// The arm is not of the paper's form.
    #[error(transparent)]
    NotSpherical(#[from] NotSpherical),
    /// The printed equations could not be read for the arm.
    #[error(transparent)]
    Equations(#[from] EquationsError),
    /// The audit failed.
    #[error(transparent)]
    Audit(#[from] AuditError),
    /// The experiment failed.
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// The report could not be written.
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// Audits the printed equations on `model` (refused unless it has the
/// paper's form, before anything is computed), runs the experiment with its
/// runs streamed into `staged`, and writes the report there; `stage(what)`
/// is told before the runs and before the writing.
pub fn reproduce(
    model: &ArmModel,
    staged: OutputDir,
    options: &ReproduceOptions,
    stage: &dyn Fn(&str),
) -> Result<Reproduction, ReproduceError> {
    SphericalArm::from_model(model)?;
    let eq = Equations::from_str(EQUATIONS, EQUATIONS_NAME, model.dof())?;
    let audit_report = audit(model, &eq, &AuditOptions::default())?;
    stage("LQR and PID on the analytic and Rapier plants");
    let mut base = MoveSetup::new(DVector::zeros(3), DVector::zeros(3));
    base.dt = options.dt;
    base.duration = options.duration;
    base.saturation = options.saturation;
    base.recording = Recording {
        decimate: true,
        csv: Some(
            CsvFolder {
                dir: staged.staging().to_path_buf(),
                every: options.every,
            }
            .into(),
        ),
        progress: options.progress.clone(),
    };
    let experiment = paper_experiment(model, &base)?;
    stage("writing the report");
    let document = write_reproduction(staged, &experiment, &audit_report)?;
    Ok(Reproduction {
        document,
        experiment,
        audit: audit_report,
    })
}
