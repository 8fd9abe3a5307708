//! The checks, returning what the CLI's `--json` prints: each gives the
//! library's report serialised as JSON text, which `armcheck.Result` (in
//! `armcheck/_result.py`) wraps with the same keys and values.

use std::path::PathBuf;

use armcheck::audit::equations::Equations;
use armcheck::audit::{AuditOptions, audit as run_audit};
use armcheck::{models, paper};
use pyo3::prelude::*;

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
            serde_json::to_string(&report).map_err(|e| Failure::Internal(e.to_string()))
        })
    })
    .map_err(|f| f.into_pyerr(py))
}
