//! The survey of a corpus, one description at a time, for a driver that
//! runs the descriptions as its own tasks (Ray, `python/examples/ray_survey.py`):
//! the corpus in the CLI's order, one description's row as the CLI writes
//! it, and the row of one whose budget ran out. The budget and the memory
//! cap are the driver's (a task is killed, not a thread); a panic is caught
//! here and is the row's failure, as in the CLI.

use std::path::PathBuf;

use armcheck::survey::{self, Description, Row, SurveyOptions, corpus};
use pyo3::prelude::*;

use crate::checks::json;
use crate::errors::{Failure, guard};

/// The options of a survey, as JSON text (what each row records).
#[pyfunction]
#[pyo3(name = "_survey_options", signature = (package_paths, budget, memory_mib))]
pub(crate) fn survey_options(
    py: Python<'_>,
    package_paths: Vec<PathBuf>,
    budget: Option<f64>,
    memory_mib: Option<u64>,
) -> PyResult<String> {
    let options = SurveyOptions {
        package_paths: armcheck::lint::package_search_path(&package_paths),
        budget: budget.unwrap_or(survey::DEFAULT_BUDGET),
        memory_mib: memory_mib.unwrap_or(survey::DEFAULT_MEMORY_MIB),
    };
    if !(options.budget > 0.0 && options.budget.is_finite()) {
        return Err(
            Failure::Check(survey::SurveyError::Budget(options.budget).to_string()).into_pyerr(py),
        );
    }
    json(&options).map_err(|f| f.into_pyerr(py))
}

/// The descriptions under `paths` in the survey's order, as JSON text (a list).
#[pyfunction]
#[pyo3(name = "_survey_corpus")]
pub(crate) fn survey_corpus(py: Python<'_>, paths: Vec<PathBuf>) -> PyResult<String> {
    guard(|| {
        let found = corpus::discover(&paths).map_err(|e| Failure::Check(e.to_string()))?;
        json(&found)
    })
    .map_err(|f| f.into_pyerr(py))
}

/// The row of one description (JSON text of one element of `_survey_corpus`)
/// with `options` (JSON text of `_survey_options`), as JSON text.
#[pyfunction]
#[pyo3(name = "_survey_one")]
pub(crate) fn survey_one(py: Python<'_>, description: &str, options: &str) -> PyResult<String> {
    let (d, options) = parse(description, options).map_err(|f| f.into_pyerr(py))?;
    py.detach(|| guard(|| json(&survey::survey_one(&d, &options))))
        .map_err(|f| f.into_pyerr(py))
}

/// The row of a description whose budget ran out after `seconds`, as JSON text.
#[pyfunction]
#[pyo3(name = "_survey_timed_out")]
pub(crate) fn survey_timed_out(
    py: Python<'_>,
    description: &str,
    options: &str,
    seconds: f64,
) -> PyResult<String> {
    let (d, options) = parse(description, options).map_err(|f| f.into_pyerr(py))?;
    json(&Row::timed_out(&d, &options, seconds)).map_err(|f| f.into_pyerr(py))
}

fn parse(description: &str, options: &str) -> Result<(Description, SurveyOptions), Failure> {
    let d = serde_json::from_str(description)
        .map_err(|e| Failure::Check(format!("not a survey description: {e}")))?;
    let o = serde_json::from_str(options)
        .map_err(|e| Failure::Check(format!("not survey options: {e}")))?;
    Ok((d, o))
}
