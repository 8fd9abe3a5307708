//! Controllers designed from an [`crate::ArmModel`]: linearisation about an
//! equilibrium, the continuous algebraic Riccati equation, LQR and PID, and
//! the [`Controller`] trait they implement (a torque law of the [`State`]).

use nalgebra::DVector;
use thiserror::Error;

use crate::dynamics::DynamicsError;
use crate::model::ArmModel;

pub mod computed_torque;
pub mod linearize;
pub mod lqr;
pub mod lyapunov;
pub mod pid;
pub mod riccati;
pub mod weights;

pub use computed_torque::{ComputedTorque, Hold, Reference};
pub use linearize::{Linearization, linearize_about, linearize_analytic, linearize_numeric};
pub use lqr::{Lqr, LqrWeights};
pub use pid::{Pid, PidGains, PidRule, PidTuning};
pub use riccati::{CareError, CareSolution, solve_care};
pub use weights::ArmWeights;

/// Joint positions and velocities, chain order.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Joint positions (rad or m).
    pub q: DVector<f64>,
    /// Joint velocities (rad/s or m/s).
    pub qd: DVector<f64>,
}

impl State {
    /// A state at rest at `q`.
    pub fn at_rest(q: DVector<f64>) -> Self {
        let n = q.len();
        State {
            q,
            qd: DVector::zeros(n),
        }
    }
}

/// A torque law u = f(t, x).
pub trait Controller {
    /// Short name for reports (`lqr`, `pid`).
    fn name(&self) -> &str;
    /// Writes the joint torques for time `t` and state `x` into `tau`.
    fn torque(&mut self, t: f64, x: &State, tau: &mut DVector<f64>);
    /// Forgets internal state (integrators, filters) before a new run.
    fn reset(&mut self) {}
}

/// Why a controller could not be designed.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ControlError {
    /// A dynamics query failed.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The Riccati equation has no usable solution.
    #[error(transparent)]
    Care(#[from] CareError),
    /// A matrix (or a model) of the wrong shape.
    #[error("{what} has size {got}, expected {expected}")]
    WrongSize {
        /// What was checked.
        what: &'static str,
        /// What was expected.
        expected: String,
        /// What was given.
        got: String,
    },
    /// A value that must be finite and non-negative (or positive) is not.
    #[error("{what} of joint {joint} is {value}, which is not allowed")]
    BadValue {
        /// What was checked.
        what: &'static str,
        /// The joint.
        joint: usize,
        /// The offending value.
        value: f64,
    },
    /// A joint vector of the wrong length.
    #[error(transparent)]
    WrongLength(#[from] crate::model::WrongLength),
    /// The mass matrix at the equilibrium is not positive definite.
    #[error("the mass matrix at q = {q:?} is not positive definite")]
    MassNotPositiveDefinite {
        /// The configuration (rad or m).
        q: Vec<f64>,
    },
    /// The arm's weights R = M(q*)⁻² ([`ArmWeights`]) are not positive
    /// definite in f64: M(q*) is too ill-conditioned (R's condition number
    /// is its square), which comes from the arm's inertias.
    #[error(
        "the arm's LQR weights R = M(q*)⁻² at q = {} are not positive definite in f64: M(q*) has condition number {} (R's is its square); the moving links' masses run from {} kg (link '{}') to {} kg (link '{}')",
        crate::number::list(q), crate::number::Num(*condition), crate::number::Num(lightest.1),
        lightest.0, crate::number::Num(heaviest.1), heaviest.0
    )]
    IllConditionedMass {
        /// The configuration (rad or m).
        q: Vec<f64>,
        /// The condition number of M(q*).
        condition: f64,
        /// The lightest moving link and its mass (kg).
        lightest: (String, f64),
        /// The heaviest moving link and its mass (kg).
        heaviest: (String, f64),
    },
}

/// Checks that a vector has `expected` entries.
pub(crate) fn check_len(
    what: &'static str,
    v: &DVector<f64>,
    expected: usize,
) -> Result<(), ControlError> {
    Ok(crate::model::check_len(what, v.len(), expected)?)
}

/// Per-joint torque limits |τ_i| ≤ limit_i (N·m or N), applied by clamping.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueLimits {
    limits: DVector<f64>,
}

impl TorqueLimits {
    /// Limits given per joint; each must be positive (∞ means unlimited).
    pub fn new(limits: DVector<f64>) -> Result<Self, ControlError> {
        if let Some((joint, &value)) = limits
            .iter()
            .enumerate()
            .find(|(_, l)| l.is_nan() || **l <= 0.0)
        {
            return Err(ControlError::BadValue {
                what: "the torque limit",
                joint,
                value,
            });
        }
        Ok(TorqueLimits { limits })
    }

    /// The URDF `<limit effort>` of every joint (∞ where the URDF gives none).
    pub fn from_model(model: &ArmModel) -> Self {
        TorqueLimits {
            limits: DVector::from_iterator(
                model.dof(),
                model.joints().iter().map(|j| j.limits.effort),
            ),
        }
    }

    /// The limit of each joint.
    pub fn limits(&self) -> &DVector<f64> {
        &self.limits
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.limits.len()
    }

    /// True when no joint is limited (an empty arm).
    pub fn is_empty(&self) -> bool {
        self.limits.is_empty()
    }

    /// Clamps `tau` into the limits in place.
    pub fn clamp(&self, tau: &mut DVector<f64>) {
        for (t, &l) in tau.iter_mut().zip(self.limits.iter()) {
            *t = t.clamp(-l, l);
        }
    }
}
