//! The effect of Coulomb friction on MuJoCo's closed loop, reported apart
//! from the convergence study.
//!
//! MuJoCo turns a URDF's `<dynamics friction>` into `frictionloss`, a
//! constraint force; armcheck's analytic and Rapier plants have no Coulomb
//! friction. A study run with it would compare two different arms: the gap
//! stays at the friction's size at every dt and the observed order is 0
//! (xArm7, TIAGo, TALOS). So the study compiles MuJoCo's arm without the
//! friction, the physics the other plants have, and one more run at the
//! study's smallest step, friction on, measures what the friction does.

use std::fmt;

use serde::Serialize;

use crate::number::sig;

/// What MuJoCo's `frictionloss` does to the study's move.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrictionEffect {
    /// The joints with `<dynamics friction>`, in chain order.
    pub joints: Vec<String>,
    /// Their Coulomb friction (N·m, or N on a prismatic joint).
    pub coulomb: Vec<f64>,
    /// The step of the friction run, the study's smallest (s).
    pub dt: f64,
    /// Largest |q_mujoco − q_analytic| over the run, friction on (rad or m).
    pub max_joint_error: f64,
    /// The same at the end of the run: where the friction holds the arm
    /// short of the goal (rad or m).
    pub final_joint_error: f64,
    /// The study's gap at the same step, friction off (rad or m).
    pub without_friction: f64,
}

#[cfg(feature = "mujoco")]
use {
    crate::control::Lqr,
    crate::model::ArmModel,
    crate::scenario::{ControllerKind, MoveSetup, PlantKind, ScenarioError, run_move},
    crate::sim::Trajectory,
    nalgebra::DVector,
};

/// The joints of `model` that declare friction, and their values.
#[cfg(feature = "mujoco")]
pub fn frictional_joints(model: &ArmModel) -> Vec<(String, f64)> {
    model
        .joints()
        .iter()
        .filter(|j| j.friction > 0.0)
        .map(|j| (j.name.clone(), j.friction))
        .collect()
}

/// Runs the study's LQR move on MuJoCo's plant with the URDF's friction
/// (`setup`'s other options as they are), at `setup.dt`, and compares it
/// with `analytic`, the study's analytic run at that step.
/// `without_friction` is the study's gap at that step.
#[cfg(feature = "mujoco")]
pub fn friction_effect(
    analytic: &Trajectory,
    plant_model: &ArmModel,
    plant: PlantKind,
    setup: &MoveSetup,
    lqr: &Lqr,
    u_eq: &DVector<f64>,
    without_friction: f64,
) -> Result<FrictionEffect, ScenarioError> {
    let (joints, coulomb) = frictional_joints(plant_model).into_iter().unzip();
    let mut with = setup.clone();
    with.mujoco.friction = true;
    let label = ControllerKind::Lqr.name();
    let m = run_move(plant_model, &with, plant, label, &mut lqr.clone(), u_eq)?;
    let final_joint_error = match (analytic.q.last(), m.trajectory.q.last()) {
        (Some(qa), Some(qm)) => (qa - qm).amax(),
        _ => 0.0,
    };
    Ok(FrictionEffect {
        joints,
        coulomb,
        dt: setup.dt,
        max_joint_error: analytic.max_position_gap(&m.trajectory),
        final_joint_error,
        without_friction,
    })
}

impl fmt::Display for FrictionEffect {
    /// One line: which joints, and the gap the friction makes.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let largest = self.coulomb.iter().copied().fold(0.0, f64::max);
        write!(
            f,
            "MuJoCo applies the URDF's Coulomb friction (frictionloss, up to {} N·m, or N on a prismatic joint, on {} joint(s): {}), which armcheck's plants do not model: the study above runs MuJoCo without it; with it, at dt {:.1e} s, the gap to the analytic plant is {:.3e} (at the end {:.3e}) against {:.3e} without",
            sig(largest, 3),
            self.joints.len(),
            self.joints.join(", "),
            self.dt,
            self.max_joint_error,
            self.final_joint_error,
            self.without_friction
        )
    }
}
