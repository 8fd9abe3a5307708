//! [`MujocoPlant`]: the MuJoCo model of the arm as a [`Plant`] (feature `mujoco`).

use nalgebra::DVector;

use crate::engine::mujoco::{
    MujocoArm, MujocoError, MujocoIntegrator, MujocoOptions, NAME, engine,
};
use crate::model::ArmModel;
use crate::sim::{Plant, SimError, State, ensure_finite};

/// The arm stepped by MuJoCo: torques through `qfrc_applied`, `mj_step`
/// with timestep dt and the chosen integrator; contacts and joint limits off,
/// damping and friction loss as MuJoCo applies them.
pub struct MujocoPlant {
    arm: MujocoArm,
    integrator: MujocoIntegrator,
    state: State,
    t: f64,
    dt: f64,
}

impl MujocoPlant {
    /// Compiles the arm's URDF with MuJoCo; at rest at q = 0.
    pub fn new(model: &ArmModel, options: &MujocoOptions) -> Result<Self, MujocoError> {
        let mut arm = MujocoArm::new(model, options)?;
        arm.prepare_plant(1e-3, options.integrator)?;
        let state = State::at_rest(DVector::zeros(arm.dof()));
        Ok(MujocoPlant {
            arm,
            integrator: options.integrator,
            state,
            t: 0.0,
            dt: 1e-3,
        })
    }

    /// The integrator.
    pub fn integrator(&self) -> MujocoIntegrator {
        self.integrator
    }
}

fn sim_error(e: MujocoError) -> SimError {
    SimError::Dynamics(engine(e))
}

impl Plant for MujocoPlant {
    fn name(&self) -> &str {
        NAME
    }

    fn dof(&self) -> usize {
        self.arm.dof()
    }

    fn state(&self) -> &State {
        &self.state
    }

    fn set_state(&mut self, state: &State) -> Result<(), SimError> {
        ensure_finite(self.t, state)?;
        let zeros = vec![0.0; self.arm.dof()];
        self.arm
            .set_state(state.q.as_slice(), state.qd.as_slice(), &zeros)
            .map_err(sim_error)?;
        self.state = state.clone();
        self.t = 0.0;
        Ok(())
    }

    fn step(&mut self, tau: &DVector<f64>, dt: f64) -> Result<(), SimError> {
        // `self.dt` is a checked step, so a new one is checked as it comes.
        if dt != self.dt {
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(SimError::BadStep { dt });
            }
            self.arm.set_timestep(dt);
            self.dt = dt;
        }
        // MuJoCo holds the plant's (q, q̇): `set_state` wrote them and each
        // step reads them back, so only τ is written. The shim checks what it
        // reads back; only when something is wrong is it looked for here.
        let clean = self
            .arm
            .step_with_torque(tau.as_slice(), &mut self.state.q, &mut self.state.qd)
            .map_err(|e| match e {
                MujocoError::BadValue { value, .. } => SimError::Diverged {
                    t: self.t,
                    joint: 0,
                    what: "tau",
                    value,
                },
                other => sim_error(other),
            })?;
        self.t += dt;
        if !clean {
            ensure_finite(self.t, &self.state)?;
            if self.arm.warnings() > 0 {
                return Err(SimError::Diverged {
                    t: self.t,
                    joint: 0,
                    what: "a MuJoCo warning (bad or unstable values)",
                    value: f64::NAN,
                });
            }
        }
        Ok(())
    }
}
