//! Things that can be stepped ([`Plant`]) and the closed loop between them
//! and the things that choose torques ([`Controller`], defined in
//! [`crate::control`] with the [`State`] both see, and re-exported here).

use nalgebra::DVector;
use thiserror::Error;

use crate::dynamics::DynamicsError;
use crate::number::{Num, sig};

pub mod analytic;
pub mod integrator;
#[cfg(feature = "mujoco")]
mod mujoco;
#[cfg(feature = "rapier")]
mod rapier;
mod recorder;
pub mod runner;
mod trajectory;

pub use crate::control::{Controller, State};
pub use analytic::AnalyticPlant;
pub use integrator::Integrator;
#[cfg(feature = "mujoco")]
pub use mujoco::MujocoPlant;
#[cfg(feature = "rapier")]
pub use rapier::RapierPlant;
pub use recorder::{FIGURE_BUDGET, FIGURE_STRETCHES, FigureSamples, Recorder};
pub(crate) use runner::ensure_finite;
pub use runner::{run, run_into};
pub use trajectory::Trajectory;

/// Why a simulation stopped.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SimError {
    /// A dynamics query failed.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The state stopped being finite.
    #[error("the simulation diverged at t = {} s: joint {joint} has {what} = {}", Num(*t), Num(*value))]
    Diverged {
        /// The time (s).
        t: f64,
        /// The joint, numbered from 1.
        joint: usize,
        /// What was checked.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The state left the region the move can reach: |q − goal| grew past a
    /// bound derived from the move (see [`runaway_bound`]).
    #[error(
        "the simulation ran away at t = {} s: joint {joint} is {} from the goal, past the bound {}",
        Num(*t),
        Num(*value),
        Num(*bound)
    )]
    RanAway {
        /// The time (s).
        t: f64,
        /// The joint, numbered from 1.
        joint: usize,
        /// |q − goal| there (rad or m).
        value: f64,
        /// The bound (rad or m).
        bound: f64,
    },
    /// A step length that is not a positive finite number.
    #[error("time step {} s is not a positive finite number", Num(*dt))]
    BadStep {
        /// The time step (s).
        dt: f64,
    },
    /// A run length that is not a finite non-negative number.
    #[error("run length {} s is not a finite non-negative number", Num(*duration))]
    BadDuration {
        /// The run length (s).
        duration: f64,
    },
    /// A run with more steps than allowed.
    #[error(
        "a run of {} s at dt = {} s takes {} steps; at most {max} are allowed ({why}): lengthen dt or shorten the run",
        Num(*duration),
        Num(*dt),
        sig(*steps, 4)
    )]
    TooManySteps {
        /// The run length (s).
        duration: f64,
        /// The time step (s).
        dt: f64,
        /// The steps it would take.
        steps: f64,
        /// The cap: [`MAX_STEPS`], or [`MAX_RECORDED`] when every sample is kept.
        max: usize,
        /// What the cap bounds.
        why: &'static str,
    },
    /// A run's output could not be written.
    #[error("cannot write {}: {reason}", path.display())]
    Output {
        /// The file.
        path: std::path::PathBuf,
        /// What the system said.
        reason: String,
    },
}

/// The most steps one run may take. A run streams its samples (see
/// [`Recorder`]), so this bounds its time, not its memory: 1e8 steps are
/// minutes to hours, depending on the plant.
pub const MAX_STEPS: usize = 100_000_000;

/// The most steps of a run that keeps every sample ([`run`], a
/// [`Trajectory`] of about 300 bytes a sample for six joints): about 300 MB.
pub const MAX_RECORDED: usize = 1_000_000;

/// How far from the goal a state may go before a run counts as diverged:
/// ten times the largest joint distance of the move, plus 1 (rad or m).
/// A stable closed loop stays within its initial distance plus overshoot.
pub fn runaway_bound(start: &DVector<f64>, goal: &DVector<f64>) -> f64 {
    10.0 * ((start - goal).amax() + 1.0)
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
