//! The arguments of a kernel: any float64 array-like, one state (a vector of
//! `nq` values) or a batch (`N × nq`, any strides), checked once, up front,
//! for shape and finiteness, then read in place (no copy of the batch).
//! The views are taken with the GIL ([`views`]); the checks need none
//! ([`states`]), so that a batch's pass over all its values runs detached.

use armcheck::model::check_len;
use numpy::ndarray::{ArrayView2, ArrayViewD, Axis, Ix1, Ix2};
use numpy::{AllowTypeChange, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods};
use pyo3::prelude::*;

use crate::errors::Failure;

/// An argument's name and its array.
pub(crate) type Arg<'py> = (&'static str, Bound<'py, PyArrayDyn<f64>>);

/// The arguments as float64 arrays (lists, tuples, integer arrays are
/// converted; a float64 array is used as it is), each with its name.
pub(crate) fn arrays<'py>(args: &[(&'static str, &Bound<'py, PyAny>)]) -> PyResult<Vec<Arg<'py>>> {
    args.iter()
        .map(|&(name, obj)| {
            if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
                return Ok((name, array.clone()));
            }
            let converted: PyArrayLikeDyn<'py, f64, AllowTypeChange> = obj.extract()?;
            let array: &Bound<'py, PyArrayDyn<f64>> = &converted;
            Ok((name, array.clone()))
        })
        .collect()
}

/// An argument's name and its view, read in place.
pub(crate) type View<'a> = (&'static str, ArrayViewD<'a, f64>);

/// Each argument's view.
pub(crate) fn views<'a>(arrays: &'a [Arg<'_>]) -> Vec<View<'a>> {
    arrays
        .iter()
        .map(|(name, array)| {
            // SAFETY: this module never writes to its inputs (its only writes
            // go to the result array it creates), so no mutable Rust borrow of
            // this array exists while the view lives. rust-numpy's dynamic
            // borrow checking (which costs more than a small kernel) would not
            // guard against writes from Python either.
            (*name, unsafe { array.as_array() })
        })
        .collect()
}

/// Checked arguments: one row per state, one view per argument.
pub(crate) struct States<'a> {
    /// Each argument, `count × nq` (a single state is one row).
    pub(crate) views: Vec<ArrayView2<'a, f64>>,
    /// The number of states.
    pub(crate) count: usize,
    /// Whether the arguments were 2-D (the result then has a leading axis).
    pub(crate) batch: bool,
}

/// Whether the arguments are a batch (2-D), as [`states`] decides.
pub(crate) fn is_batch(arrays: &[View<'_>]) -> bool {
    arrays.first().is_some_and(|(_, view)| view.ndim() == 2)
}

/// Checks `arrays` against a chain of `n` moving joints: all 1-D with `n`
/// values, or all 2-D with the same number of rows and `n` columns, every
/// value finite.
pub(crate) fn states(arrays: Vec<View<'_>>, n: usize) -> Result<States<'_>, Failure> {
    let batch = is_batch(&arrays);
    let Some((first, first_ndim)) = arrays.first().map(|(name, view)| (*name, view.ndim())) else {
        return Err(Failure::Internal("a kernel without arguments".into()));
    };
    let mut views = Vec::with_capacity(arrays.len());
    for (name, view) in arrays {
        let view = match (view.ndim(), batch) {
            (1, false) => view
                .into_dimensionality::<Ix1>()
                .map_err(|e| Failure::Internal(e.to_string()))?
                .insert_axis(Axis(0)),
            (2, true) => view
                .into_dimensionality::<Ix2>()
                .map_err(|e| Failure::Internal(e.to_string()))?,
            (1 | 2, _) => {
                return Err(Failure::Size(format!(
                    "{name} is {}-D but {first} is {}-D: give every argument as one state (nq values) or every argument as a batch (N × nq)",
                    view.ndim(),
                    first_ndim
                )));
            }
            (d, _) => {
                return Err(Failure::Size(format!(
                    "{name} has shape {:?} ({d}-D): give one state (nq = {n} values) or a batch (N × {n})",
                    view.shape()
                )));
            }
        };
        let rows = views.first().map_or(view.nrows(), ArrayView2::nrows);
        if view.nrows() != rows {
            return Err(Failure::Size(format!(
                "{name} has {} rows but {first} has {rows}: a batch gives every argument one row per state",
                view.nrows()
            )));
        }
        if batch {
            check_len(&format!("each row of {name}"), view.ncols(), n)?;
        } else {
            check_len(name, view.ncols(), n)?;
        }
        // The fast pass finds whether; the indexed one, rarely run, where.
        let found = if view.iter().all(|v| v.is_finite()) {
            None
        } else {
            view.indexed_iter().find(|(_, v)| !v.is_finite())
        };
        if let Some(((row, col), value)) = found {
            let at = if batch {
                format!("{name}[{row}, {col}]")
            } else {
                format!("{name}[{col}]")
            };
            return Err(Failure::NotFinite(format!(
                "{at} is {value}: every input must be a finite number"
            )));
        }
        views.push(view);
    }
    let count = views.first().map_or(0, ArrayView2::nrows);
    Ok(States {
        views,
        count,
        batch,
    })
}
