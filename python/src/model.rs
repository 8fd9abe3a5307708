//! `armcheck.Model`: one arm, one dynamics model of it, and its kernels.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use armcheck::model::{ArmSummary, read_bounded};
use armcheck::registry::{ModelBuilder, RECURSIVE};
use armcheck::{ArmModel, LoadOptions, models};
use nalgebra::Vector3;
use numpy::{AllowTypeChange, PyArrayDyn, PyArrayLike1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::cache::with_model;
use crate::errors::{Failure, guard};
use crate::input;
use crate::kernels::Kernel;
use crate::threads::for_each_piece;

/// Identities of models, never reused (they key the per-thread caches).
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

/// A robot arm read from URDF and one dynamics model of it (by default
/// `recursive`: RNEA, CRBA, ABA). Immutable; safe to share between threads.
#[pyclass(frozen, module = "armcheck", name = "Model")]
pub(crate) struct Model {
    id: u64,
    arm: Arc<ArmModel>,
    /// What `info()` returns (the CLI's `info --json`), and the names.
    summary: Arc<ArmSummary>,
    /// The URDF text and how it was loaded, for pickling.
    text: Arc<str>,
    options: LoadOptions,
    builder: ModelBuilder,
}

impl Model {
    /// The arm.
    pub(crate) fn arm(&self) -> &ArmModel {
        &self.arm
    }

    /// The URDF text the arm was read from.
    pub(crate) fn text(&self) -> &str {
        &self.text
    }

    /// The dynamics model.
    pub(crate) fn builder(&self) -> &ModelBuilder {
        &self.builder
    }

    /// `arm` with the model `builder`, built once here so that a model that
    /// does not fit the arm fails now rather than at the first call.
    fn new(
        arm: Arc<ArmModel>,
        summary: Arc<ArmSummary>,
        text: Arc<str>,
        options: LoadOptions,
        builder: ModelBuilder,
    ) -> Result<Self, Failure> {
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        with_model(id, &arm, &builder, |_, _| Ok(()))?;
        Ok(Model {
            id,
            arm,
            summary,
            text,
            options,
            builder,
        })
    }

    /// Loads URDF `text` (named `source` in errors).
    fn from_text(text: &str, source: &str, options: LoadOptions) -> Result<Self, Failure> {
        guard(|| {
            let arm = ArmModel::from_urdf_str(text, source, &options)?;
            let summary = ArmSummary::new(&arm);
            Model::new(
                Arc::new(arm),
                Arc::new(summary),
                text.into(),
                options,
                RECURSIVE,
            )
        })
    }

    /// `kernel` at the state or batch `args`: a 1-D result (or a matrix)
    /// for one state; for a batch, one per row, computed on the threads
    /// [`crate::threads`] sets, the GIL released.
    fn call<'py>(
        &self,
        py: Python<'py>,
        kernel: Kernel,
        args: &[(&'static str, &Bound<'py, PyAny>)],
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let arrays = input::arrays(args)?;
        let n = self.arm.dof();
        let views = input::views(&arrays);
        // A batch's checks read every value: detached, as its kernels.
        let states = if input::is_batch(&views) {
            py.detach(|| input::states(views, n))
        } else {
            input::states(views, n)
        }
        .map_err(|f| f.into_pyerr(py))?;
        let per_state = kernel.shape(n);
        let chunk: usize = per_state.iter().product();
        let mut dims = if states.batch {
            vec![states.count]
        } else {
            Vec::new()
        };
        dims.extend(per_state);
        let out = PyArrayDyn::<f64>::zeros(py, dims, false);
        // SAFETY: `out` was just created here and no other reference to it
        // exists until it is returned.
        let slice = unsafe { out.as_slice_mut() }.map_err(|e| {
            Failure::Internal(format!("a new array is not contiguous: {e}")).into_pyerr(py)
        })?;
        // States `first..` into `piece`, one model lookup for them all.
        let states_from = |first: usize, piece: &mut [f64]| {
            with_model(self.id, &self.arm, &self.builder, |dynamics, scratch| {
                for (i, one) in piece.chunks_exact_mut(chunk).enumerate() {
                    let k = first + i;
                    kernel
                        .at(dynamics, &self.arm, scratch, &states, k, one)
                        .map_err(|e| {
                            if states.batch {
                                Failure::AtState {
                                    state: k,
                                    source: Box::new(e.into()),
                                }
                            } else {
                                e.into()
                            }
                        })?;
                }
                Ok(())
            })
        };
        let done = if states.batch {
            py.detach(|| for_each_piece(slice, chunk, states_from))
        } else {
            states_from(0, slice)
        };
        done.map_err(|f| f.into_pyerr(py))?;
        Ok(out)
    }
}

#[pymethods]
impl Model {
    /// Number of position variables (one per moving joint).
    #[getter]
    fn nq(&self) -> usize {
        self.arm.dof()
    }

    /// Number of velocity variables (equal to `nq`: every joint has one).
    #[getter]
    fn nv(&self) -> usize {
        self.arm.dof()
    }

    /// The robot's name in the URDF.
    #[getter]
    fn name(&self) -> &str {
        &self.summary.name
    }

    /// The moving joints in chain order, root first (the order of q).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.summary.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// The tip link (the chain is root → tip).
    #[getter]
    fn tip(&self) -> &str {
        &self.summary.tip
    }

    /// The dynamics model's name (`recursive`, `lagrange-euler`, …).
    #[getter]
    fn model_name(&self) -> &'static str {
        self.builder.name()
    }

    /// The arm as `armcheck info --json` prints it (a dict).
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(self.summary.as_ref())
            .map_err(|e| Failure::Internal(e.to_string()).into_pyerr(py))?;
        py.import("json")?.call_method1("loads", (json,))
    }

    /// The same arm with another dynamics model (see `model_names()`).
    fn model(&self, py: Python<'_>, name: &str) -> PyResult<Model> {
        guard(|| {
            Model::new(
                self.arm.clone(),
                self.summary.clone(),
                self.text.clone(),
                self.options.clone(),
                models::by_name(name)?,
            )
        })
        .map_err(|f| f.into_pyerr(py))
    }

    /// τ = M(q) a + C(q, v) v + G(q) (inverse dynamics, RNEA).
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Kernel::Rnea, &[("q", q), ("v", v), ("a", a)])
    }

    /// The joint-space mass matrix M(q), full and symmetric (CRBA).
    fn crba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Kernel::Crba, &[("q", q)])
    }

    /// q̈ = M(q)⁻¹ (τ − C(q, v) v − G(q)) (forward dynamics, ABA).
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Kernel::Aba, &[("q", q), ("v", v), ("tau", tau)])
    }

    /// G(q), the generalized gravity (Pinocchio's `computeGeneralizedGravity`).
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Kernel::Gravity, &[("q", q)])
    }

    /// C(q, v) v + G(q) (Pinocchio's `nonLinearEffects`).
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Kernel::NonlinearEffects, &[("q", q), ("v", v)])
    }

    /// A Coriolis matrix C(q, v) with C(q, v) v the bias (Pinocchio's
    /// `computeCoriolisMatrix`), where the model gives one.
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Kernel::CoriolisMatrix, &[("q", q), ("v", v)])
    }

    /// ∂τ/∂q and ∂τ/∂v of RNEA(q, v, a), stacked 2 × nq × nq (one state) or
    /// batch × 2 × nq × nq (Pinocchio's `computeRNEADerivatives`; ∂τ/∂a is
    /// `crba(q)`). Analytic in the recursive model, central differences of
    /// `rnea` in the others.
    fn rnea_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Kernel::RneaDerivatives, &[("q", q), ("v", v), ("a", a)])
    }

    /// ∂q̈/∂q, ∂q̈/∂v and ∂q̈/∂τ = M⁻¹ of ABA(q, v, τ), stacked 3 × nq × nq
    /// (one state) or batch × 3 × nq × nq (Pinocchio's
    /// `computeABADerivatives`). Analytic in the recursive model, central
    /// differences of `aba` in the others.
    fn aba_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(
            py,
            Kernel::AbaDerivatives,
            &[("q", q), ("v", v), ("tau", tau)],
        )
    }

    /// M(q)⁻¹, full and symmetric (Pinocchio's `computeMinverse`, which
    /// fills the upper triangle only); O(n²) in the recursive model.
    fn minverse<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Kernel::Minverse, &[("q", q)])
    }

    /// The tool frame's pose in the root frame, 4 × 4 homogeneous.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Kernel::Fk, &[("q", q)])
    }

    /// The tool frame's geometric Jacobian, 6 × nq, rows `[linear; angular]`
    /// in world axes (Pinocchio's `LOCAL_WORLD_ALIGNED` frame Jacobian).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.call(py, Kernel::Jacobian, &[("q", q)])
    }

    /// Pickles as the URDF text, the load options and the model's name.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let unpickle = py.import("armcheck")?.getattr("_unpickle")?;
        let locks: Vec<(String, f64)> = self.options.locks.clone();
        let gravity: Vec<f64> = self.options.gravity.iter().copied().collect();
        let args = (
            self.text.as_ref(),
            self.summary.source.as_str(),
            self.options.tip.clone(),
            locks,
            gravity,
            self.options.allow_missing_inertial,
            self.builder.name(),
        );
        PyTuple::new(py, [unpickle, args.into_pyobject(py)?.into_any()])
    }

    fn __repr__(&self) -> String {
        format!(
            "armcheck.Model(name={:?}, nq={}, tip={:?}, model={:?}, source={:?})",
            self.summary.name,
            self.arm.dof(),
            self.summary.tip,
            self.builder.name(),
            self.summary.source
        )
    }
}

/// The options of `load`/`loads` from their Python arguments.
fn options(
    tip: Option<String>,
    lock: Option<&Bound<'_, PyAny>>,
    gravity: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
    allow_missing_inertial: bool,
) -> PyResult<LoadOptions> {
    let mut options = LoadOptions {
        tip,
        allow_missing_inertial,
        ..LoadOptions::default()
    };
    if let Some(lock) = lock {
        let pairs = if lock.hasattr("items")? {
            lock.call_method0("items")?
        } else {
            lock.clone()
        };
        for pair in pairs.try_iter()? {
            options.locks.push(pair?.extract::<(String, f64)>()?);
        }
    }
    if let Some(gravity) = gravity {
        let g = gravity.as_slice()?;
        let py = gravity.py();
        armcheck::model::check_len("gravity", g.len(), 3)
            .map_err(|e| Failure::Size(format!("{e} (gravity is a 3-vector)")).into_pyerr(py))?;
        options.gravity = Vector3::new(g[0], g[1], g[2]);
    }
    Ok(options)
}

/// Loads the URDF file `path`.
#[pyfunction]
#[pyo3(signature = (path, tip = None, lock = None, gravity = None, allow_missing_inertial = false))]
pub(crate) fn load(
    py: Python<'_>,
    path: PathBuf,
    tip: Option<String>,
    lock: Option<&Bound<'_, PyAny>>,
    gravity: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
    allow_missing_inertial: bool,
) -> PyResult<Model> {
    let options = options(tip, lock, gravity, allow_missing_inertial)?;
    let file = path.display().to_string();
    read_bounded(&path, &file)
        .map_err(Failure::from)
        .and_then(|text| Model::from_text(&text, &file, options))
        .map_err(|f| f.into_pyerr(py))
}

/// Loads URDF text; `source` names it in error messages.
#[pyfunction]
#[pyo3(signature = (text, tip = None, lock = None, gravity = None, allow_missing_inertial = false, source = "<string>"))]
pub(crate) fn loads(
    py: Python<'_>,
    text: &str,
    tip: Option<String>,
    lock: Option<&Bound<'_, PyAny>>,
    gravity: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
    allow_missing_inertial: bool,
    source: &str,
) -> PyResult<Model> {
    let options = options(tip, lock, gravity, allow_missing_inertial)?;
    Model::from_text(text, source, options).map_err(|f| f.into_pyerr(py))
}

/// The names `Model.model` accepts, in report order.
#[pyfunction]
pub(crate) fn model_names() -> Vec<&'static str> {
    models::names()
}
