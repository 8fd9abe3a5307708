//! The checks, returning what the CLI's `--json` prints: each gives the
//! library's report serialised as JSON text, which `armcheck.Result` (in
//! `armcheck/_result.py`) wraps with the same keys and values.

use std::path::PathBuf;

use armcheck::audit::equations::Equations;
use armcheck::audit::{AuditOptions, audit as run_audit};
use armcheck::crosscheck::{TermOptions, crosscheck as run_crosscheck};
use armcheck::lint::{LintOptions, lint_file};
use armcheck::symbolic::params::SymbolChoice;
use armcheck::symbolic::report::{DeriveOptions, derive_arm, parse_terms};
use armcheck::{models, paper};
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

/// A report as JSON text.
pub(crate) fn json(report: &impl Serialize) -> Result<String, Failure> {
    serde_json::to_string(report).map_err(|e| Failure::Internal(e.to_string()))
}
