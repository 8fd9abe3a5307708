//! Failures of the module and the Python exceptions they become (the
//! classes are defined in `armcheck/_errors.py`), and the panic boundary:
//! no Rust panic crosses into Python as anything but
//! `armcheck.InternalError`.

use std::panic::{AssertUnwindSafe, catch_unwind};

use armcheck::ModelError;
use armcheck::dynamics::DynamicsError;
use armcheck::model::WrongLength;
use armcheck::registry::RegistryError;
use pyo3::prelude::*;
use pyo3::types::PyType;

/// Why a call failed, carried without the GIL (a batch computes detached)
/// and turned into a Python exception by [`Failure::into_pyerr`].
#[derive(Debug)]
pub(crate) enum Failure {
    /// The URDF could not be read or loaded.
    Model(ModelError),
    /// A dynamics model refused (wrong size, not available, unknown name, …).
    Dynamics(DynamicsError),
    /// No model has the name asked for.
    Registry(RegistryError),
    /// An argument of the wrong shape or length.
    Size(String),
    /// An input value that is not a finite number.
    NotFinite(String),
    /// A check refused its input (an equations file, an option).
    Check(String),
    /// A controller could not be designed, or its closed loop failed.
    Control(String),
    /// A bug: a Rust panic, or an invariant of the binding broken.
    Internal(String),
    /// A failure at one state of a batch.
    AtState {
        /// The state's row in the batch.
        state: usize,
        /// What failed there.
        source: Box<Failure>,
    },
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        Failure::Model(e)
    }
}

impl From<DynamicsError> for Failure {
    fn from(e: DynamicsError) -> Self {
        Failure::Dynamics(e)
    }
}

impl From<RegistryError> for Failure {
    fn from(e: RegistryError) -> Self {
        Failure::Registry(e)
    }
}

impl From<WrongLength> for Failure {
    fn from(e: WrongLength) -> Self {
        Failure::Size(e.to_string())
    }
}

impl Failure {
    /// The exception class (a name in `armcheck._errors`) and the message.
    fn class_and_message(&self) -> (&'static str, String) {
        match self {
            Failure::Model(e) => (
                match e {
                    ModelError::Io { .. } => "UrdfReadError",
                    ModelError::WrongLength(_) => "SizeError",
                    _ => "UrdfError",
                },
                e.to_string(),
            ),
            Failure::Dynamics(e) => (
                match e {
                    DynamicsError::WrongLength { .. } => "SizeError",
                    DynamicsError::DoesNotFit { .. } => "ModelDoesNotFitError",
                    DynamicsError::Unavailable { .. } => "UnavailableError",
                    _ => "DynamicsError",
                },
                e.to_string(),
            ),
            Failure::Registry(e) => ("UnknownModelError", registry_message(e)),
            Failure::Size(m) => ("SizeError", m.clone()),
            Failure::NotFinite(m) => ("NotFiniteError", m.clone()),
            Failure::Check(m) => ("CheckError", m.clone()),
            Failure::Control(m) => ("ControlError", m.clone()),
            Failure::Internal(m) => ("InternalError", m.clone()),
            Failure::AtState { state, source } => {
                let (class, message) = source.class_and_message();
                (class, format!("state {state} of the batch: {message}"))
            }
        }
    }

    /// The Python exception: the class of `armcheck._errors` that fits,
    /// with the library's message verbatim.
    pub(crate) fn into_pyerr(self, py: Python<'_>) -> PyErr {
        let (class, message) = self.class_and_message();
        match py
            .import("armcheck._errors")
            .and_then(|m| m.getattr(class))
            .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from))
        {
            Ok(class) => PyErr::from_type(class, (message,)),
            // The package's Python half is missing (the module imported alone).
            Err(e) => e,
        }
    }
}

/// How the package gets MuJoCo, for the messages of a build without it.
#[cfg(not(feature = "mujoco"))]
pub(crate) const HOW_TO_GET_MUJOCO: &str = "this armcheck package was built without MuJoCo; \
     build it with: pip install mujoco, then \
     pip install --config-settings=build-args='--features mujoco' './python[mujoco]' \
     (docs/guide/python.md)";

/// The library's message, and for `mujoco` in a build without it, how the
/// Python package gets it (the library's names the CLI's cargo feature).
fn registry_message(e: &RegistryError) -> String {
    #[cfg(not(feature = "mujoco"))]
    if let RegistryError::Unknown { name, .. } = e
        && name == "mujoco"
    {
        return format!("{e} ({HOW_TO_GET_MUJOCO})");
    }
    e.to_string()
}

/// `f()`, with a panic turned into [`Failure::Internal`] carrying its message.
pub(crate) fn guard<R>(f: impl FnOnce() -> Result<R, Failure>) -> Result<R, Failure> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".to_string());
        Err(Failure::Internal(format!(
            "internal error in armcheck (please report it): {what}"
        )))
    })
}

/// Panics inside the boundary, so that a test can see the panic arrive as
/// `armcheck.InternalError` (no input of the public API is known to panic).
#[pyfunction]
#[pyo3(name = "_raise_panic")]
pub(crate) fn raise_panic(py: Python<'_>) -> PyResult<()> {
    guard(|| -> Result<(), Failure> { panic!("a panic raised on purpose by _raise_panic") })
        .map_err(|f| f.into_pyerr(py))
}
