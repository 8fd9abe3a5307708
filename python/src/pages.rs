//! The HTML pages: `html=PATH` of the checks (the CLI's `--html`) and
//! `armcheck.view` (`armcheck view`). Each page is built by the library's
//! [`armcheck::view`] from the inputs the CLI gives it, so that it is the
//! page the command writes for the same input.

use std::path::{Path, PathBuf};

use armcheck::output::write_atomic;
use armcheck::view::{Page, UrdfText, ViewError, view_page};
use nalgebra::DVector;
use numpy::{AllowTypeChange, PyArrayLike1};
use pyo3::prelude::*;

use crate::errors::{Failure, guard};
use crate::model::Model;

/// The URDF `model` was read from, as the CLI reads its file
/// ([`UrdfText::read`]): the text, the file's name, its folder (relative
/// mesh paths).
pub(crate) fn urdf_of(model: &Model) -> UrdfText {
    let source = model.arm().source().to_string();
    UrdfText {
        text: model.text().to_string(),
        base: Path::new(&source)
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default(),
        source,
    }
}

/// A page's failure (nothing is written then).
pub(crate) fn failure(e: ViewError) -> Failure {
    match e {
        ViewError::Model(e) => Failure::Model(e),
        ViewError::WrongLength(e) => e.into(),
        other => Failure::Check(other.to_string()),
    }
}

/// Writes `page` to `out` atomically, its warnings on stderr, as the CLI's
/// `write_page` (without its "page written" line).
pub(crate) fn write(page: &Page, out: &Path) -> Result<(), Failure> {
    let html = page.html().map_err(failure)?;
    for w in &page.warnings {
        eprintln!("armcheck: warning: {w}");
    }
    write_atomic(out, html.as_bytes()).map_err(|e| Failure::Check(e.to_string()))
}

/// Builds the page with `build` when `html` asks for one (before any other
/// file is written, as the CLI does), for [`write`] after the check.
pub(crate) fn build_if(
    html: &Option<PathBuf>,
    build: impl FnOnce() -> Result<Page, ViewError>,
) -> Result<Option<Page>, Failure> {
    html.as_ref().map(|_| build().map_err(failure)).transpose()
}

/// Writes `page` (built by [`build_if`]) to `html`.
pub(crate) fn write_if(page: Option<Page>, html: &Option<PathBuf>) -> Result<(), Failure> {
    match (page, html) {
        (Some(page), Some(out)) => write(&page, out),
        _ => Ok(()),
    }
}

/// `armcheck view`: the arm of `model` (loaded from a file) posed at `q`
/// (default zeros), one self-contained HTML page written to `out`.
#[pyfunction]
#[pyo3(name = "_view", signature = (model, out, q, package_paths))]
pub(crate) fn view(
    py: Python<'_>,
    model: &Model,
    out: PathBuf,
    q: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
    package_paths: Vec<PathBuf>,
) -> PyResult<()> {
    let arm = model.arm();
    let q = match q {
        Some(q) => {
            let q = q.as_slice()?;
            armcheck::model::check_len("q", q.len(), arm.dof())
                .map_err(|e| Failure::from(e).into_pyerr(py))?;
            DVector::from_column_slice(q)
        }
        None => DVector::zeros(arm.dof()),
    };
    let packages = armcheck::lint::package_search_path(&package_paths);
    py.detach(|| {
        guard(|| {
            let path = PathBuf::from(arm.source());
            let page = view_page(&path, arm, &q, packages).map_err(failure)?;
            write(&page, &out)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}
