//! The [`Dynamics`] interface and its implementations: independent models of
//! the same [`crate::ArmModel`].

use nalgebra::{DMatrix, DVector};

pub mod closed_form;
pub mod lagrange_euler;
pub mod paper_printed;
pub mod recursive;
pub mod three_dof;
use thiserror::Error;

/// Why a dynamics query failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DynamicsError {
    /// The model cannot give this quantity.
    #[error("model '{model}' does not provide {what}")]
    Unavailable {
        model: &'static str,
        what: &'static str,
    },
    /// The mass matrix could not be factorised at this configuration.
    #[error("model '{model}': the mass matrix is not positive definite at q = {q:?}")]
    NotPositiveDefinite { model: &'static str, q: Vec<f64> },
    /// The model does not fit the arm.
    #[error("model '{model}' does not fit this arm: {reason}")]
    DoesNotFit { model: &'static str, reason: String },
    /// A vector or matrix of the wrong size.
    #[error("model '{model}': {what} has {got} entries; the chain has {expected} moving joints")]
    WrongLength {
        model: &'static str,
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// No model has this name.
    #[error("no dynamics model is called '{name}'; the models are {MODEL_NAMES:?}")]
    Unknown { name: String },
    /// The physics engine refused the query.
    #[error("model '{model}': {reason}")]
    Engine { model: &'static str, reason: String },
}

/// Rigid-body dynamics τ = M(q) q̈ + C(q, q̇) q̇ + G(q) of one arm.
///
/// All vectors are in chain order, one entry per moving joint. Outputs are
/// written into caller-owned buffers of the right size so that the hot paths
/// need not allocate; implementations keep their scratch space inside.
pub trait Dynamics {
    /// The model's name, as `--model` spells it.
    fn name(&self) -> &'static str;

    /// Number of moving joints.
    fn dof(&self) -> usize;

    /// The joint-space mass matrix M(q).
    fn mass_matrix(&mut self, q: &DVector<f64>, m: &mut DMatrix<f64>) -> Result<(), DynamicsError>;

    /// The bias b = C(q, q̇) q̇ (Coriolis and centrifugal; no gravity).
    fn bias(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError>;

    /// The gravity torques G(q) = ∂V/∂q.
    fn gravity(&mut self, q: &DVector<f64>, g: &mut DVector<f64>) -> Result<(), DynamicsError>;

    /// Inverse dynamics τ = M q̈ + b + G.
    fn inverse_dynamics(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError>;

    /// Forward dynamics q̈ = M⁻¹ (τ − b − G).
    fn forward_dynamics(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError>;

    /// A Coriolis matrix C(q, q̇) with C q̇ = b, where the model can give one.
    fn coriolis_matrix(
        &mut self,
        _q: &DVector<f64>,
        _qd: &DVector<f64>,
        _c: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        Err(DynamicsError::Unavailable {
            model: self.name(),
            what: "a Coriolis matrix",
        })
    }
}

/// Checks that a vector (or a matrix dimension) has one entry per joint.
pub(crate) fn check_len(
    model: &'static str,
    what: &'static str,
    got: usize,
    expected: usize,
) -> Result<(), DynamicsError> {
    if got == expected {
        Ok(())
    } else {
        Err(DynamicsError::WrongLength {
            model,
            what,
            expected,
            got,
        })
    }
}

/// Checks that an output matrix is dof × dof.
pub(crate) fn check_square(
    model: &'static str,
    m: &DMatrix<f64>,
    dof: usize,
) -> Result<(), DynamicsError> {
    check_len(model, "the output matrix rows", m.nrows(), dof)?;
    check_len(model, "the output matrix columns", m.ncols(), dof)
}

/// Every model name `--model` accepts, in report order (`mujoco` with the
/// feature of that name).
pub const MODEL_NAMES: &[&str] = &[
    "closed-form",
    "paper-printed",
    "lagrange-euler",
    "recursive",
    "rapier",
    #[cfg(feature = "mujoco")]
    "mujoco",
];

/// Builds the model called `name` for an arm.
pub fn build(name: &str, model: &crate::ArmModel) -> Result<Box<dyn Dynamics>, DynamicsError> {
    match name {
        "closed-form" => Ok(Box::new(closed_form::ClosedForm::from_model(model)?)),
        "paper-printed" => Ok(Box::new(paper_printed::PaperPrinted::from_model(model)?)),
        "lagrange-euler" => Ok(Box::new(lagrange_euler::LagrangeEuler::new(model))),
        "recursive" => Ok(Box::new(recursive::Recursive::new(model))),
        "rapier" => crate::engine::RapierDynamics::new(model)
            .map(|d| Box::new(d) as Box<dyn Dynamics>)
            .map_err(|e| DynamicsError::Engine {
                model: "rapier",
                reason: e.to_string(),
            }),
        #[cfg(feature = "mujoco")]
        "mujoco" => crate::engine::mujoco::MujocoDynamics::new(model, &Default::default())
            .map(|d| Box::new(d) as Box<dyn Dynamics>)
            .map_err(|e| DynamicsError::Engine {
                model: "mujoco",
                reason: e.to_string(),
            }),
        other => Err(DynamicsError::Unknown {
            name: other.to_string(),
        }),
    }
}

/// A boxed model is a model, so plants and controllers can hold any of them.
impl<D: Dynamics + ?Sized> Dynamics for Box<D> {
    fn name(&self) -> &'static str {
        (**self).name()
    }

    fn dof(&self) -> usize {
        (**self).dof()
    }

    fn mass_matrix(&mut self, q: &DVector<f64>, m: &mut DMatrix<f64>) -> Result<(), DynamicsError> {
        (**self).mass_matrix(q, m)
    }

    fn bias(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).bias(q, qd, b)
    }

    fn gravity(&mut self, q: &DVector<f64>, g: &mut DVector<f64>) -> Result<(), DynamicsError> {
        (**self).gravity(q, g)
    }

    fn inverse_dynamics(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).inverse_dynamics(q, qd, qdd, tau)
    }

    fn forward_dynamics(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).forward_dynamics(q, qd, tau, qdd)
    }

    fn coriolis_matrix(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        c: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).coriolis_matrix(q, qd, c)
    }
}

/// M, b and G of one model at one state, as `armcheck dynamics` reports them.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Terms {
    /// Mass matrix, rows.
    #[serde(rename = "M")]
    pub m: Vec<Vec<f64>>,
    /// b = C(q, q̇) q̇.
    pub bias: Vec<f64>,
    /// G(q).
    pub gravity: Vec<f64>,
}

impl Terms {
    /// Evaluates a model at (q, q̇).
    pub fn evaluate(
        dynamics: &mut dyn Dynamics,
        q: &DVector<f64>,
        qd: &DVector<f64>,
    ) -> Result<Self, DynamicsError> {
        let n = dynamics.dof();
        let mut m = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        let mut g = DVector::zeros(n);
        dynamics.mass_matrix(q, &mut m)?;
        dynamics.bias(q, qd, &mut b)?;
        dynamics.gravity(q, &mut g)?;
        Ok(Terms {
            m: m.row_iter().map(|r| r.iter().copied().collect()).collect(),
            bias: b.iter().copied().collect(),
            gravity: g.iter().copied().collect(),
        })
    }
}
