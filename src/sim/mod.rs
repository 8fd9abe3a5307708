//! Things that can be stepped ([`Plant`]), things that choose torques
//! ([`Controller`]), and the closed loop between them.

use nalgebra::DVector;
use thiserror::Error;

use crate::dynamics::DynamicsError;

pub mod analytic;
pub mod csv;
pub mod integrator;
pub mod output;
pub mod plot;
mod rapier;
pub mod runner;
pub mod scatter;
mod trajectory;

pub use analytic::AnalyticPlant;
pub use csv::CsvError;
pub use integrator::Integrator;
pub use rapier::RapierPlant;
pub use runner::{ensure_finite, run};
pub use trajectory::Trajectory;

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

/// Why a simulation stopped.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// A dynamics query failed.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The state stopped being finite.
    #[error("the simulation diverged at t = {t} s: joint {joint} has {what} = {value}")]
    Diverged {
        /// The time (s).
        t: f64,
        /// The joint.
        joint: usize,
        /// What was checked.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A step length that is not a positive finite number.
    #[error("time step {dt} s is not a positive finite number")]
    BadStep {
        /// The time step (s).
        dt: f64,
    },
}

/// Anything that can be stepped forward under joint torques.
pub trait Plant {
    /// Short name for reports (`analytic`, `rapier`).
    fn name(&self) -> &str;
    /// Number of moving joints.
    fn dof(&self) -> usize;
    /// The current state.
    fn state(&self) -> &State;
    /// Puts the plant in `state`.
    fn set_state(&mut self, state: &State) -> Result<(), SimError>;
    /// Advances by `dt` seconds holding the joint torques `tau` constant.
    fn step(&mut self, tau: &DVector<f64>, dt: f64) -> Result<(), SimError>;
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
