//! `armcheck._armcheck`, the compiled half of the Python package `armcheck`
//! (the other half is `python/armcheck/`: the free functions, the
//! exceptions, the stubs).
//!
//! A `Model` (`model.rs`) is one arm (an [`armcheck::ArmModel`]) and one
//! dynamics model of it from the registry ([`armcheck::models`]). Its
//! kernels (`kernels.rs`) take one state (vectors of `nq` values) or
//! a batch (`N × nq` arrays); a batch runs on all cores with rayon, the GIL
//! released, through the same per-state function as a single call, so the
//! results are bit-identical.

use pyo3::prelude::*;

mod cache;
mod checks;
mod errors;
mod input;
mod kernels;
mod model;
mod pages;
mod survey;
mod threads;

/// The module `armcheck._armcheck`.
#[pymodule]
fn _armcheck(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::Model>()?;
    m.add_function(wrap_pyfunction!(model::load, m)?)?;
    m.add_function(wrap_pyfunction!(model::loads, m)?)?;
    m.add_function(wrap_pyfunction!(model::model_names, m)?)?;
    m.add_function(wrap_pyfunction!(threads::set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(threads::get_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(checks::audit, m)?)?;
    m.add_function(wrap_pyfunction!(checks::crosscheck, m)?)?;
    m.add_function(wrap_pyfunction!(checks::lint, m)?)?;
    m.add_function(wrap_pyfunction!(checks::derive, m)?)?;
    m.add_function(wrap_pyfunction!(checks::diff, m)?)?;
    m.add_function(wrap_pyfunction!(checks::log_check, m)?)?;
    m.add_function(wrap_pyfunction!(checks::identify, m)?)?;
    m.add_function(wrap_pyfunction!(checks::reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(checks::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(checks::follow, m)?)?;
    m.add_function(wrap_pyfunction!(pages::view, m)?)?;
    m.add_function(wrap_pyfunction!(errors::raise_panic, m)?)?;
    m.add_function(wrap_pyfunction!(survey::survey_options, m)?)?;
    m.add_function(wrap_pyfunction!(survey::survey_corpus, m)?)?;
    m.add_function(wrap_pyfunction!(survey::survey_one, m)?)?;
    m.add_function(wrap_pyfunction!(survey::survey_timed_out, m)?)?;
    Ok(())
}
