//! [`AnalyticPlant`]: any [`Dynamics`] model integrated in time.

use nalgebra::{DMatrix, DVector};

use super::integrator::{Integrator, SecondOrderSystem, StepError, Workspace};
use super::{Plant, SimError, State, ensure_finite};
use crate::dynamics::{Dynamics, DynamicsError};
use crate::model::ArmModel;

/// A [`Dynamics`] model plus an [`Integrator`]. The URDF joint damping acts as
/// τ_damp = −damping · q̇ on top of the applied torques, as in the engine, so
/// both plants see the same physics.
pub struct AnalyticPlant<D: Dynamics> {
    dynamics: D,
    integrator: Integrator,
    damping: DVector<f64>,
    state: State,
    t: f64,
    workspace: Workspace,
    /// Applied plus damping torque at the current stage.
    tau_total: DVector<f64>,
    /// M⁻¹ from the derivatives of forward dynamics (linearly implicit steps).
    minv: DMatrix<f64>,
}

impl<D: Dynamics> AnalyticPlant<D> {
    /// The plant of `dynamics` (built from `model`) at rest at q = 0.
    pub fn new(model: &ArmModel, dynamics: D, integrator: Integrator) -> Self {
        let n = model.dof();
        AnalyticPlant {
            dynamics,
            integrator,
            damping: DVector::from_iterator(n, model.joints().iter().map(|j| j.damping)),
            state: State::at_rest(DVector::zeros(n)),
            t: 0.0,
            workspace: Workspace::new(n),
            tau_total: DVector::zeros(n),
            minv: DMatrix::zeros(n, n),
        }
    }

    /// The dynamics model.
    pub fn dynamics(&mut self) -> &mut D {
        &mut self.dynamics
    }

    /// The integrator.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }
}

/// q̈ = FD(q, q̇, τ − damping·q̇) for one held torque.
struct Driven<'a, D: Dynamics> {
    dynamics: &'a mut D,
    tau: &'a DVector<f64>,
    damping: &'a DVector<f64>,
    tau_total: &'a mut DVector<f64>,
    minv: &'a mut DMatrix<f64>,
}

impl<D: Dynamics> Driven<'_, D> {
    /// τ − damping·q̇ into `tau_total`.
    fn damped_torque(&mut self, qd: &DVector<f64>) {
        self.tau_total.copy_from(self.tau);
        self.tau_total.cmpy(-1.0, self.damping, qd, 1.0);
    }
}

impl<D: Dynamics> SecondOrderSystem for Driven<'_, D> {
    type Error = DynamicsError;

    fn acceleration(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.damped_torque(qd);
        self.dynamics.forward_dynamics(q, qd, self.tau_total, qdd)
    }

    /// The model's derivatives of forward dynamics at τ − D q̇, plus the
    /// damping's own through τ: ∂f/∂q̇ = ∂q̈/∂q̇ − M⁻¹ D.
    fn jacobian(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        dq: &mut DMatrix<f64>,
        dqd: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.damped_torque(qd);
        self.dynamics
            .aba_derivatives(q, qd, self.tau_total, dq, dqd, self.minv)?;
        for (j, &d) in self.damping.iter().enumerate() {
            if d != 0.0 {
                dqd.column_mut(j).axpy(-d, &self.minv.column(j), 1.0);
            }
        }
        Ok(())
    }
}

impl<D: Dynamics> Plant for AnalyticPlant<D> {
    fn name(&self) -> &str {
        "analytic"
    }

    fn dof(&self) -> usize {
        self.damping.len()
    }

    fn state(&self) -> &State {
        &self.state
    }

    fn set_state(&mut self, state: &State) -> Result<(), SimError> {
        ensure_finite(0.0, state)?;
        self.state.q.copy_from(&state.q);
        self.state.qd.copy_from(&state.qd);
        self.t = 0.0;
        Ok(())
    }

    fn step(&mut self, tau: &DVector<f64>, dt: f64) -> Result<(), SimError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SimError::BadStep { dt });
        }
        let mut system = Driven {
            dynamics: &mut self.dynamics,
            tau,
            damping: &self.damping,
            tau_total: &mut self.tau_total,
            minv: &mut self.minv,
        };
        let t = self.t;
        let state = &mut self.state;
        let result = self.integrator.step(
            &mut system,
            &mut state.q,
            &mut state.qd,
            dt,
            &mut self.workspace,
        );
        self.t += dt;
        match result {
            Ok(()) => ensure_finite(self.t, &self.state),
            Err(StepError::System(e)) => Err(SimError::Dynamics(e)),
            Err(StepError::ToleranceNotMet { h }) => {
                ensure_finite(t, &self.state)?;
                Err(SimError::Diverged {
                    t,
                    joint: 0,
                    what: "the adaptive substep (tolerance not met)",
                    value: h,
                })
            }
            Err(StepError::Singular { h }) => Err(SimError::Diverged {
                t,
                joint: 0,
                what: "the linearly implicit step (I - γhJ singular)",
                value: h,
            }),
        }
    }
}
