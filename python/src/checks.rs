//! The checks, returning what the CLI's `--json` prints: each gives the
//! library's report serialised as JSON text, which `armcheck.Result` (in
//! `armcheck/_result.py`) wraps with the same keys and values.

use std::path::PathBuf;

use armcheck::audit::equations::Equations;
use armcheck::audit::{AuditOptions, audit as run_audit};
use armcheck::crosscheck::{TermOptions, crosscheck as run_crosscheck};
use armcheck::diff::{Against, DiffError, DiffOptions, NameMap, diff_file};
use armcheck::identify::Options;
use armcheck::identify::report::identify_log;
use armcheck::lint::{LintOptions, lint_file};
use armcheck::log::check::{ModelCheck, check_log};
use armcheck::log::{LogOptions, read_log};
use armcheck::model::UrdfDocument;
use armcheck::output::OutputDir;
use armcheck::output::reproduce::{ReproduceOptions, reproduce as run_reproduce};
use armcheck::registry;
use armcheck::symbolic::params::SymbolChoice;
use armcheck::symbolic::report::{DeriveOptions, derive_arm, parse_terms};
use armcheck::{ArmModel, LoadOptions};
use armcheck::{models, paper};
use nalgebra::DMatrix;
use pyo3::prelude::*;
use serde::Serialize;

use crate::errors::{Failure, guard};
use crate::model::Model;

/// The audit of `equations` (a TOML file; `None`: the paper's printed
/// equations, which fit the paper's arm) on `model`'s arm, as JSON text.
#[pyfunction]
#[pyo3(name = "_audit", signature = (model, equations, tol, states, families, family_states, seed, reference))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn audit(
    py: Python<'_>,
    model: &Model,
    equations: Option<PathBuf>,
    tol: f64,
    states: usize,
    families: usize,
    family_states: usize,
    seed: u64,
    reference: &str,
) -> PyResult<String> {
    let arm = model.arm();
    py.detach(|| {
        guard(|| {
            let dof = arm.dof();
            let eq = match &equations {
                Some(path) => Equations::from_file(path, dof),
                None => Equations::from_str(paper::EQUATIONS, paper::EQUATIONS_NAME, dof),
            }
            .map_err(|e| Failure::Check(e.to_string()))?;
            let options = AuditOptions {
                tolerance: tol,
                states,
                families,
                family_states,
                seed,
                reference: models::by_name(reference)?,
            };
            let report =
                run_audit(arm, &eq, &options).map_err(|e| Failure::Check(e.to_string()))?;
            json(&report)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// Every model of the registry against `reference` at `states` random
/// states, and the closed-loop trajectories, as JSON text (`armcheck
/// crosscheck --json`).
#[pyfunction]
#[pyo3(name = "_crosscheck", signature = (model, states, seed, tol, reference))]
pub(crate) fn crosscheck(
    py: Python<'_>,
    model: &Model,
    states: usize,
    seed: u64,
    tol: f64,
    reference: &str,
) -> PyResult<String> {
    let arm = model.arm();
    py.detach(|| {
        guard(|| {
            let options = TermOptions {
                states,
                seed,
                tolerance: tol,
                reference: models::by_name(reference)?,
                about: None,
            };
            let report = run_crosscheck(arm, models::ALL, &options)
                .map_err(|e| Failure::Check(e.to_string()))?;
            json(&report)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// The linter's findings on the URDF file `path`, as JSON text (`armcheck
/// lint --json`); `package_paths` then `ROS_PACKAGE_PATH`'s folders are
/// searched for `package://` meshes, as the CLI does.
#[pyfunction]
#[pyo3(name = "_lint", signature = (path, package_paths, tip, density))]
pub(crate) fn lint(
    py: Python<'_>,
    path: PathBuf,
    package_paths: Vec<PathBuf>,
    tip: Option<String>,
    density: (f64, f64),
) -> PyResult<String> {
    let options = LintOptions {
        tip,
        package_paths: armcheck::lint::package_search_path(&package_paths),
        density,
    };
    py.detach(|| {
        guard(|| {
            let (report, _) =
                lint_file(&path, &options).map_err(|e| Failure::Check(e.to_string()))?;
            json(&report)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// The exact closed forms of `terms` with `symbols` as symbols, as JSON
/// text (`armcheck derive --json`) and as the text `armcheck derive
/// [--format FORMAT]` prints.
#[pyfunction]
#[pyo3(name = "_derive", signature = (model, terms, symbols, states, seed, format))]
pub(crate) fn derive(
    py: Python<'_>,
    model: &Model,
    terms: &str,
    symbols: &str,
    states: usize,
    seed: u64,
    format: Option<&str>,
) -> PyResult<(String, String)> {
    let arm = model.arm();
    py.detach(|| {
        guard(|| {
            let check = |e: armcheck::symbolic::SymbolicError| Failure::Check(e.to_string());
            let (terms, regressor) = parse_terms(terms).map_err(check)?;
            let options = DeriveOptions {
                symbols: SymbolChoice::parse(symbols).map_err(check)?,
                terms,
                regressor,
                base_states: states,
                base_seed: seed,
            };
            let d = derive_arm(arm, &options).map_err(check)?;
            let text = match format {
                None => d.text(),
                Some("toml") => d.toml(),
                Some("latex") => d.latex(),
                Some("markdown") => d.markdown(),
                Some(other) => {
                    return Err(Failure::Check(format!(
                        "format is toml, latex or markdown, not '{other}'"
                    )));
                }
            };
            Ok((json(&d)?, text))
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// `a` against the URDF or MJCF file `b`, body by body, as JSON text
/// (`armcheck diff A B --json`). The engines' own readers (`--engine`) are
/// not in the wheel: `engine` names one to be told so.
#[pyfunction]
#[pyo3(name = "_diff", signature = (a, b, engine, tip, map, states, tol, seed))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn diff(
    py: Python<'_>,
    a: PathBuf,
    b: Option<PathBuf>,
    engine: Option<String>,
    tip: Option<String>,
    map: Vec<(String, String)>,
    states: usize,
    tol: f64,
    seed: u64,
) -> PyResult<String> {
    py.detach(|| {
        guard(|| {
            let against = match (&b, engine) {
                (Some(path), None) => Against::File(path),
                (None, Some(engine)) => {
                    return Err(Failure::Check(format!(
                        "engine '{engine}': the wheel reads no engine's importer (mujoco and rapier3d-urdf are cargo features of the CLI); give a second file b"
                    )));
                }
                _ => {
                    return Err(Failure::Check(
                        "give either a second file b or engine, not both and not neither".into(),
                    ));
                }
            };
            let options = DiffOptions {
                tip,
                map: NameMap(map),
                states,
                seed,
                tol,
            };
            let report = diff_file(&a, &against, &options).map(|d| d.report).map_err(|e| match e {
                DiffError::Model(e) => Failure::Model(e),
                other => Failure::Check(other.to_string()),
            })?;
            json(&report)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// How a log is read (the CLI's `LogArgs`).
fn log_options(
    columns: Vec<(String, String)>,
    degrees: bool,
    cutoff: f64,
    max_gap: f64,
) -> LogOptions {
    LogOptions {
        columns,
        degrees,
        cutoff_hz: Some(cutoff),
        max_gap_s: max_gap,
        ..LogOptions::default()
    }
}

/// `reference` (a model name, or `all`) along the CSV log `log` of
/// `model`'s arm, as JSON text (`armcheck log-check --json`), and per model
/// that ran its predicted torques (samples × nq, row-major) with the log's
/// times and measured torques.
#[pyfunction]
#[pyo3(name = "_log_check", signature = (model, log, columns, degrees, cutoff, max_gap, models))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(crate) fn log_check(
    py: Python<'_>,
    model: &Model,
    log: PathBuf,
    columns: Vec<(String, String)>,
    degrees: bool,
    cutoff: f64,
    max_gap: f64,
    models: &str,
) -> PyResult<(String, Vec<f64>, Vec<f64>, Vec<(String, Vec<f64>)>)> {
    let arm = model.arm();
    let options = log_options(columns, degrees, cutoff, max_gap);
    py.detach(|| {
        guard(|| {
            let registry = registry::by_name_or_all(models)?;
            let log = read_log(&log, arm, &options).map_err(|e| Failure::Check(e.to_string()))?;
            let report = check_log(arm, &log, &registry);
            let predicted = report
                .models
                .iter()
                .filter_map(|(name, check)| match check {
                    ModelCheck::Ran { predicted, .. } => Some((name.clone(), row_major(predicted))),
                    ModelCheck::Unavailable { .. } => None,
                })
                .collect();
            Ok((
                json(&report)?,
                log.t.clone(),
                row_major(&log.tau),
                predicted,
            ))
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// `m`'s entries row by row.
fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

/// The inertial parameters and friction the CSV log `log` supports for
/// `model`'s arm, as JSON text (`armcheck identify --json`), and with
/// `fitted` the URDF with the consistent fit.
#[pyfunction]
#[pyo3(name = "_identify", signature = (model, log, columns, degrees, cutoff, max_gap, friction, friction_width, prior, validate_from, fitted))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn identify(
    py: Python<'_>,
    model: &Model,
    log: PathBuf,
    columns: Vec<(String, String)>,
    degrees: bool,
    cutoff: f64,
    max_gap: f64,
    friction: bool,
    friction_width: f64,
    prior: f64,
    validate_from: f64,
    fitted: bool,
) -> PyResult<(String, Option<String>)> {
    let arm = model.arm();
    let log_options = log_options(columns, degrees, cutoff, max_gap);
    let options = Options {
        friction,
        friction_width,
        prior,
        validate_from,
    };
    py.detach(|| {
        guard(|| {
            let doc = UrdfDocument::parse(model.text(), arm.source())?;
            let (report, text) = identify_log(&doc, arm, &log, &log_options, &options, fitted)
                .map_err(|e| Failure::Check(e.to_string()))?;
            Ok((json(&report)?, text))
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// The paper's whole experiment on `model`'s arm (`None`: the paper's
/// shipped arm) with its report, runs and figures written into `out`, as
/// JSON text (`armcheck reproduce --json`).
#[pyfunction]
#[pyo3(name = "_reproduce", signature = (model, out, dt, duration, saturation, every))]
pub(crate) fn reproduce(
    py: Python<'_>,
    model: Option<&Model>,
    out: PathBuf,
    dt: f64,
    duration: f64,
    saturation: bool,
    every: usize,
) -> PyResult<String> {
    let arm = model.map(Model::arm);
    py.detach(|| {
        guard(|| {
            for (name, value) in [("dt", dt), ("duration", duration)] {
                if !(value.is_finite() && value > 0.0) {
                    return Err(Failure::Check(format!(
                        "{name} = {value} must be positive and finite"
                    )));
                }
            }
            if every == 0 {
                return Err(Failure::Check(
                    "every = 0: write every N-th sample, N >= 1".into(),
                ));
            }
            let shipped;
            let arm = match arm {
                Some(arm) => arm,
                None => {
                    shipped = ArmModel::from_urdf_str(
                        paper::ARM_URDF,
                        paper::ARM_URDF_NAME,
                        &LoadOptions::default(),
                    )?;
                    &shipped
                }
            };
            let staged = OutputDir::new(&out).map_err(|e| Failure::Check(e.to_string()))?;
            let options = ReproduceOptions {
                dt,
                duration,
                saturation,
                every,
                progress: None,
            };
            let done = run_reproduce(arm, staged, &options, &|_| {})
                .map_err(|e| Failure::Check(e.to_string()))?;
            json(&done.document)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// A report as JSON text.
pub(crate) fn json(report: &impl Serialize) -> Result<String, Failure> {
    serde_json::to_string(report).map_err(|e| Failure::Internal(e.to_string()))
}
