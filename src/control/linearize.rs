//! Linearisation of an arm about an equilibrium at rest, or about any state.
//!
//! The plant is M(q) q̈ + b(q, q̇) + G(q) = τ − D q̇, with D the diagonal of the
//! URDF joint damping (`<dynamics damping>`, 0 when absent), state x = [q; q̇]
//! and input u = τ. About x* = [q*; 0], u* = G(q*) (an equilibrium), or
//! about x* = [q₀; q̇₀], u* = RNEA(q₀, q̇₀, 0) + D q̇₀, where q̈ = 0
//! ([`linearize_about`]):
//!
//! ```text
//! ẋ ≈ A (x − x*) + B (u − u*) + [q̇₀; 0],   A = [[0, I], [∂q̈/∂q, ∂q̈/∂q̇]],   B = [[0], [M⁻¹]].
//! ```

use nalgebra::{DMatrix, DVector};

use super::{ControlError, check_len};
use crate::dynamics::Dynamics;
use crate::model::ArmModel;

/// A linear model ẋ = A (x − x*) + B (u − u*) + [q̇_eq; 0] about
/// x* = [q_eq; q̇_eq], u* = u_eq (q̇_eq = 0 at an equilibrium).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// Joint positions of the equilibrium (or of the state linearised about).
    pub q_eq: DVector<f64>,
    /// Joint velocities of the state linearised about: zero at an equilibrium.
    pub qd_eq: DVector<f64>,
    /// Torques u* that hold q̈ = 0 there: G(q*) at an equilibrium,
    /// RNEA(q₀, q̇₀, 0) + D q̇₀ about a moving state.
    pub u_eq: DVector<f64>,
    /// State matrix (2n × 2n).
    pub a: DMatrix<f64>,
    /// Input matrix (2n × n).
    pub b: DMatrix<f64>,
}

impl Linearization {
    /// Number of joints n (the state has 2n entries).
    pub fn dof(&self) -> usize {
        self.q_eq.len()
    }

    /// Assembles A and B from the lower blocks ∂q̈/∂q, ∂q̈/∂q̇ and ∂q̈/∂τ.
    fn from_blocks(
        (q_eq, qd_eq): (DVector<f64>, DVector<f64>),
        u_eq: DVector<f64>,
        dqdd_dq: &DMatrix<f64>,
        dqdd_dqd: &DMatrix<f64>,
        dqdd_du: &DMatrix<f64>,
    ) -> Self {
        let n = q_eq.len();
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(dqdd_dq);
        a.view_mut((n, n), (n, n)).copy_from(dqdd_dqd);
        let mut b = DMatrix::zeros(2 * n, n);
        b.view_mut((n, 0), (n, n)).copy_from(dqdd_du);
        Linearization {
            q_eq,
            qd_eq,
            u_eq,
            a,
            b,
        }
    }
}

/// The joint damping D (diagonal) of the model.
pub(crate) fn damping(model: &ArmModel) -> DVector<f64> {
    DVector::from_iterator(model.dof(), model.joints().iter().map(|j| j.damping))
}

/// Checks sizes and returns u* = G(q*).
fn equilibrium_torque(
    model: &ArmModel,
    dynamics: &mut dyn Dynamics,
    q_eq: &DVector<f64>,
) -> Result<DVector<f64>, ControlError> {
    check_len("the equilibrium q", q_eq, model.dof())?;
    if dynamics.dof() != model.dof() {
        return Err(ControlError::WrongSize {
            what: "the dynamics model's joint count",
            expected: model.dof().to_string(),
            got: dynamics.dof().to_string(),
        });
    }
    let mut u_eq = DVector::zeros(model.dof());
    dynamics.gravity(q_eq, &mut u_eq)?;
    Ok(u_eq)
}

/// Linearises by central differences of `forward_dynamics` (damping applied as
/// the torque −D q̇).
///
/// Step: coordinate j (a position, velocity or torque with value v) moves by
/// h = ∛ε · max(1, |v|) ≈ 6.1e-6 · max(1, |v|). A central difference has
/// truncation error h² f‴/6 and rounding error about ε |f| / h; with f‴ and f
/// of the same scale the sum is smallest at h ∝ ∛ε, where both are about
/// ε^(2/3) ≈ 4e-11 relative to the scale of q̈. The max(1, ·) keeps the step
/// absolute near zero and relative for large values. In τ and q̇ (at q̇ = 0)
/// the map is linear resp. quadratic, so those columns carry only rounding
/// error (the quadratic bias cancels exactly in a central difference).
pub fn linearize_numeric(
    model: &ArmModel,
    dynamics: &mut dyn Dynamics,
    q_eq: &DVector<f64>,
) -> Result<Linearization, ControlError> {
    let n = model.dof();
    let u_eq = equilibrium_torque(model, dynamics, q_eq)?;
    let d = damping(model);
    // q̈ at (q, q̇, u) with the damping torque included.
    let mut accel = |q: &DVector<f64>, qd: &DVector<f64>, u: &DVector<f64>| {
        let mut qdd = DVector::zeros(n);
        dynamics
            .forward_dynamics(q, qd, &(u - d.component_mul(qd)), &mut qdd)
            .map(|_| qdd)
    };
    let step = |v: f64| f64::EPSILON.cbrt() * v.abs().max(1.0);
    let zero = DVector::zeros(n);
    let mut blocks = [
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
    ];
    for j in 0..n {
        // Perturbations of q_j, q̇_j and τ_j in turn.
        for (which, centre) in [q_eq, &zero, &u_eq].into_iter().enumerate() {
            let h = step(centre[j]);
            let mut plus = [q_eq.clone(), zero.clone(), u_eq.clone()];
            let mut minus = plus.clone();
            plus[which][j] += h;
            minus[which][j] -= h;
            let f_plus = accel(&plus[0], &plus[1], &plus[2])?;
            let f_minus = accel(&minus[0], &minus[1], &minus[2])?;
            blocks[which].set_column(j, &((f_plus - f_minus) / (2.0 * h)));
        }
    }
    let [dq, dqd, du] = blocks;
    Ok(Linearization::from_blocks(
        (q_eq.clone(), zero),
        u_eq,
        &dq,
        &dqd,
        &du,
    ))
}

/// Linearises analytically at the equilibrium: with q̇ = 0 and τ = G(q*),
/// ∂q̈/∂q = −M⁻¹ ∂G/∂q (the ∂M⁻¹/∂q term multiplies τ − G = 0),
/// ∂q̈/∂q̇ = −M⁻¹ D (the bias is quadratic in q̇, so its derivative vanishes
/// at rest) and ∂q̈/∂τ = M⁻¹, with G, ∂G/∂q ([`Dynamics::gravity_jacobian`])
/// and M all from `dynamics`: a model's own terms, whatever it is.
pub fn linearize_analytic(
    model: &ArmModel,
    dynamics: &mut dyn Dynamics,
    q_eq: &DVector<f64>,
) -> Result<Linearization, ControlError> {
    let n = model.dof();
    let u_eq = equilibrium_torque(model, dynamics, q_eq)?;
    let mut m = DMatrix::zeros(n, n);
    dynamics.mass_matrix(q_eq, &mut m)?;
    let m_inv = m
        .cholesky()
        .ok_or_else(|| ControlError::MassNotPositiveDefinite {
            q: q_eq.iter().copied().collect(),
        })?
        .inverse();
    let mut dg = DMatrix::zeros(n, n);
    dynamics.gravity_jacobian(q_eq, &mut dg)?;
    let dq = -&m_inv * dg;
    let dqd = -&m_inv * DMatrix::from_diagonal(&damping(model));
    Ok(Linearization::from_blocks(
        (q_eq.clone(), DVector::zeros(n)),
        u_eq,
        &dq,
        &dqd,
        &m_inv,
    ))
}

/// Linearises about any state (q₀, q̇₀), at rest or moving, from the model's
/// derivatives of forward dynamics ([`Dynamics::aba_derivatives`]: analytic
/// in `recursive`, central differences in the models without an analytic
/// form). The torque is u* = τ₀ + D q̇₀ with τ₀ = RNEA(q₀, q̇₀, 0), so that
/// q̈ = 0 at x* (the damping −D q̇ is part of the plant, not of the model);
/// then ∂q̈/∂q and ∂q̈/∂q̇ are forward dynamics' at (q₀, q̇₀, τ₀), the latter
/// less M⁻¹ D (the damping torque's own −D), and ∂q̈/∂τ = M⁻¹. At q̇₀ = 0 this
/// is [`linearize_analytic`]'s model by another route (∂q̈/∂q = −M⁻¹ ∂τ/∂q with
/// ∂τ/∂q = ∂G/∂q at rest), equal to it up to rounding.
pub fn linearize_about(
    model: &ArmModel,
    dynamics: &mut dyn Dynamics,
    q0: &DVector<f64>,
    qd0: &DVector<f64>,
) -> Result<Linearization, ControlError> {
    let n = model.dof();
    check_len("the velocities linearised about", qd0, n)?;
    // Checks q₀ and the model's size as at an equilibrium.
    equilibrium_torque(model, dynamics, q0)?;
    let mut tau0 = DVector::zeros(n);
    dynamics.inverse_dynamics(q0, qd0, &DVector::zeros(n), &mut tau0)?;
    let (mut dq, mut dqd, mut m_inv) = (
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
    );
    dynamics.aba_derivatives(q0, qd0, &tau0, &mut dq, &mut dqd, &mut m_inv)?;
    let d = damping(model);
    for (j, dj) in d.iter().enumerate() {
        dqd.column_mut(j).axpy(-dj, &m_inv.column(j), 1.0);
    }
    let u0 = tau0 + d.component_mul(qd0);
    Ok(Linearization::from_blocks(
        (q0.clone(), qd0.clone()),
        u0,
        &dq,
        &dqd,
        &m_inv,
    ))
}
