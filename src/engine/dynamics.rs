//! [`RapierDynamics`]: Rapier's own M(q) and forward dynamics as a fifth
//! [`Dynamics`] model (name `rapier`).
//!
//! * M(q): [`RapierArm::mass_matrix`], i.e. `Multibody::dof_inverse_inertia`
//!   (forward kinematics + augmented mass matrix with dt = 0) and the LU
//!   factors of `Multibody::inv_augmented_mass`.
//! * q̈(q, q̇, τ): one `PhysicsPipeline::step` of [`PROBE_STEP`] seconds with
//!   one solver iteration and the torques applied as body torques, then
//!   `Multibody::generalized_acceleration`. Inside the step Rapier's
//!   `Multibody::update_acceleration` solves
//!   (M + h·(∂gyroscopic + Coriolis linearisation)) q̈ = Jᵀ(f_ext − bias forces);
//!   the h terms shift q̈ by a relative amount of order h·|q̇| ≈ 1e-11.
//! * From those: G(q) = −M q̈(q, 0, 0); b = −M q̈(q, q̇, 0) with gravity off;
//!   τ = M (q̈ − q̈(q, q̇, 0)) for inverse dynamics.
//!
//! The arm is built without joint damping: the trait terms are rigid-body only.

use nalgebra::{DMatrix, DVector, Vector3};

use super::{EngineError, EngineOptions, RapierArm};
use crate::dynamics::{Dynamics, DynamicsError};
use crate::model::ArmModel;

/// Length of the probe step whose accelerations are read (s).
pub const PROBE_STEP: f64 = 1e-12;

/// Rapier's dynamics terms of the arm.
pub struct RapierDynamics {
    arm: RapierArm,
    gravity: Vector3<f64>,
    zeros: DVector<f64>,
    qdd0: DVector<f64>,
    m: DMatrix<f64>,
}

impl RapierDynamics {
    /// The name `--model` uses.
    pub const NAME: &'static str = "rapier";

    /// Builds an undamped, limit-free multibody of `model` for the queries.
    pub fn new(model: &ArmModel) -> Result<Self, EngineError> {
        let options = EngineOptions {
            joint_limits: false,
            solver_iterations: 1,
            joint_damping: false,
        };
        let n = model.dof();
        Ok(RapierDynamics {
            arm: RapierArm::new(model, options)?,
            gravity: model.gravity(),
            zeros: DVector::zeros(n),
            qdd0: DVector::zeros(n),
            m: DMatrix::zeros(n, n),
        })
    }

    /// M(q) into the scratch matrix (before a probe step moves the state by h·q̇).
    fn mass_matrix_at(&mut self, q: &DVector<f64>) -> Result<(), DynamicsError> {
        self.arm.write_state(q, &self.zeros).map_err(engine)?;
        self.arm.mass_matrix(&mut self.m);
        Ok(())
    }
}

/// q̈ from one probe step of `arm` at (q, q̇) under `tau` and `gravity`.
fn probe(
    arm: &mut RapierArm,
    gravity: &Vector3<f64>,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    tau: &DVector<f64>,
    qdd: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    arm.write_state(q, qd).map_err(engine)?;
    arm.apply_joint_torques(tau).map_err(engine)?;
    arm.set_gravity(gravity);
    arm.step(PROBE_STEP);
    arm.read_accelerations(qdd);
    Ok(())
}

fn engine(e: EngineError) -> DynamicsError {
    DynamicsError::Engine {
        model: RapierDynamics::NAME,
        reason: e.to_string(),
    }
}

impl Dynamics for RapierDynamics {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn dof(&self) -> usize {
        self.arm.dof()
    }

    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.arm.write_state(q, &self.zeros).map_err(engine)?;
        self.arm.mass_matrix(m);
        Ok(())
    }

    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.mass_matrix_at(q)?;
        let no_gravity = Vector3::zeros();
        let z = &self.zeros;
        probe(&mut self.arm, &no_gravity, q, qd, z, &mut self.qdd0)?;
        self.m.mul_to(&self.qdd0, b);
        b.neg_mut();
        Ok(())
    }

    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.mass_matrix_at(q)?;
        let z = &self.zeros;
        probe(&mut self.arm, &self.gravity, q, z, z, &mut self.qdd0)?;
        self.m.mul_to(&self.qdd0, g);
        g.neg_mut();
        Ok(())
    }

    fn inverse_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.mass_matrix_at(q)?;
        let z = &self.zeros;
        probe(&mut self.arm, &self.gravity, q, qd, z, &mut self.qdd0)?;
        // q̈ − q̈(τ = 0) = M⁻¹ τ.
        self.qdd0.axpy(1.0, qdd, -1.0);
        self.m.mul_to(&self.qdd0, tau);
        Ok(())
    }

    fn forward_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        probe(&mut self.arm, &self.gravity, q, qd, tau, qdd)
    }
}
