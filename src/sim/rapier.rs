//! [`RapierPlant`]: the Rapier multibody as a [`Plant`].

use nalgebra::DVector;

use crate::dynamics::DynamicsError;
use crate::engine::{EngineError, EngineOptions, RapierArm};
use crate::model::ArmModel;
use crate::sim::{Plant, SimError, State, ensure_finite};

/// The arm stepped by Rapier: each [`Plant::step`] applies the joint torques
/// as body torques and runs one pipeline step of `dt` (first order, with
/// `solver_iterations` substeps).
pub struct RapierPlant {
    arm: RapierArm,
    state: State,
    t: f64,
}

impl RapierPlant {
    /// Builds the multibody of `model`, at rest at q = 0.
    pub fn new(model: &ArmModel, options: EngineOptions) -> Result<Self, EngineError> {
        let arm = RapierArm::new(model, options)?;
        let n = arm.dof();
        let mut state = State::at_rest(DVector::zeros(n));
        arm.read_state(&mut state.q, &mut state.qd);
        Ok(RapierPlant { arm, state, t: 0.0 })
    }

    /// The underlying multibody.
    pub fn arm(&self) -> &RapierArm {
        &self.arm
    }

    /// The underlying multibody, mutable (for direct use of the Rapier world).
    pub fn arm_mut(&mut self) -> &mut RapierArm {
        &mut self.arm
    }
}

fn engine_error(e: EngineError) -> SimError {
    SimError::Dynamics(DynamicsError::Engine {
        model: "rapier",
        reason: e.to_string(),
    })
}

impl Plant for RapierPlant {
    fn name(&self) -> &str {
        "rapier"
    }

    fn dof(&self) -> usize {
        self.arm.dof()
    }

    fn state(&self) -> &State {
        &self.state
    }

    fn set_state(&mut self, state: &State) -> Result<(), SimError> {
        ensure_finite(self.t, state)?;
        self.arm
            .write_state(&state.q, &state.qd)
            .map_err(engine_error)?;
        self.arm.read_state(&mut self.state.q, &mut self.state.qd);
        self.t = 0.0;
        Ok(())
    }

    fn step(&mut self, tau: &DVector<f64>, dt: f64) -> Result<(), SimError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SimError::BadStep { dt });
        }
        if let Some((joint, &value)) = tau.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SimError::Diverged {
                t: self.t,
                joint: joint + 1,
                what: "tau",
                value,
            });
        }
        self.arm.apply_joint_torques(tau).map_err(engine_error)?;
        self.arm.step(dt);
        self.t += dt;
        self.arm.read_state(&mut self.state.q, &mut self.state.qd);
        ensure_finite(self.t, &self.state)?;
        if self.arm.quarantined() {
            return Err(SimError::Diverged {
                t: self.t,
                joint: 0,
                what: "a Rapier body state (quarantined)",
                value: f64::NAN,
            });
        }
        Ok(())
    }
}
