//! LQR weights chosen from the arm, for any arm: the rule of the
//! cross-check's convergence study and of `simulate` when no weights are
//! given.
//!
//! - **Weights**: R = M(q*)⁻², Q = diag(ω⁴ I, 2ω² I)
//!   ([`LqrWeights::inertia_scaled`]): without gravity or damping each joint
//!   is then closed as s² + 2ωs + ω² (poles at −ω), whatever the arm's scale
//!   and coupling.
//! - **Bandwidth**: ω = max([`OMEGA_MIN`], [`GRAVITY_MARGIN`] · ω_g), with
//!   ω_g = √ρ(∂q̈/∂q) the fastest open-loop gravity mode about the goal. A
//!   loop slower than gravity leaves the move to the nonlinear gravity
//!   torques: at ω = 10 rad/s the 48-joint chain (ω_g = 75.6 /s) ran away
//!   within 0.03 s from 0.003 rad per joint, while at 2 ω_g it converges
//!   from 0.0125 rad per joint.
//! - **Damping**: a joint with damping c = (M⁻¹D)ᵢᵢ is, in v = M⁻¹u,
//!   ẍ = −cẋ + v, and under the cost q₁x² + q₂ẋ² + v² its closed-loop poles p
//!   satisfy p(s)p(−s) = s⁴ − (c² + q₂)s² + q₁. The weights above leave the
//!   slow pole near −ω²/c: 0.028 /s (slowest real part) on the xArm7, whose
//!   wrist has c = 1.5e4 /s, so that a move never settles.
//!   [`ArmWeights::against_damping`] takes q₁ = ω²(ω + c)², q₂ = 2ω(ω + c),
//!   which give p(s) = (s + ω)(s + ω + c): the slow pole at −ω whatever the
//!   damping (7.8 /s on the xArm7, the fastest pole unchanged at 1.5e4 /s),
//!   and the weights above when c = 0.

use nalgebra::DMatrix;

use super::riccati::{check_r, eigenvalues};
use super::{ControlError, Linearization, LqrWeights};
use crate::model::ArmModel;

/// The lowest closed-loop bandwidth (rad/s): the rule's ω where gravity is
/// slow (the paper's, the planar and the rotated-inertials arms, the
/// published UR5 and UR10); elsewhere 2 ω_g is faster (12.5 rad/s on the
/// Panda, 18.6 on `urdf/ur5.urdf`, 22 on the xarm7, 41 on the Kinova, 151 on
/// the 48-joint chain).
pub const OMEGA_MIN: f64 = 10.0;

/// ω is at least this multiple of the fastest open-loop gravity mode ω_g.
/// At 2 every arm tried converges (orders 1.00–1.03, 19 arms up to 48
/// joints); the closed loop then dominates gravity by 4 in stiffness (ω²/ω_g²).
pub const GRAVITY_MARGIN: f64 = 2.0;

/// Weights chosen from the arm about its goal, and the numbers behind them.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmWeights {
    /// R = M(q*)⁻², Q = diag(ω⁴ I, 2ω² I).
    pub weights: LqrWeights,
    /// The fastest open-loop gravity mode ω_g = √ρ(∂q̈/∂q) about the goal (1/s).
    pub gravity_rate: f64,
    /// The closed-loop bandwidth ω = max([`OMEGA_MIN`], [`GRAVITY_MARGIN`] · ω_g) (rad/s).
    pub omega: f64,
}

impl ArmWeights {
    /// The weights for `arm` linearised as `linearization`, whose mass
    /// matrix at the equilibrium is `mass`: Q = diag(ω⁴ I, 2ω² I), the
    /// damping poles left in place (the cross-check's study). R that f64
    /// cannot hold as positive definite is refused, naming the arm's
    /// lightest and heaviest moving links
    /// ([`ControlError::IllConditionedMass`]).
    pub fn new(
        arm: &ArmModel,
        mass: &DMatrix<f64>,
        linearization: &Linearization,
    ) -> Result<Self, ControlError> {
        Self::choose(arm, mass, linearization, false)
    }

    /// The same R and ω, with Q raised on damped joints so that the slow
    /// pole of each stays at −ω (the module's **Damping**): the weights of a
    /// move that must settle.
    pub fn against_damping(
        arm: &ArmModel,
        mass: &DMatrix<f64>,
        linearization: &Linearization,
    ) -> Result<Self, ControlError> {
        Self::choose(arm, mass, linearization, true)
    }

    fn choose(
        arm: &ArmModel,
        mass: &DMatrix<f64>,
        linearization: &Linearization,
        damping: bool,
    ) -> Result<Self, ControlError> {
        let n = linearization.dof();
        let gravity_rate = gravity_rate(linearization)?;
        let omega = OMEGA_MIN.max(GRAVITY_MARGIN * gravity_rate);
        let mut weights = LqrWeights::inertia_scaled(mass, omega).ok_or_else(|| {
            ControlError::MassNotPositiveDefinite {
                q: linearization.q_eq.iter().copied().collect(),
            }
        })?;
        if check_r(&weights.r).is_err() {
            return Err(ill_conditioned(arm, mass, linearization));
        }
        if damping {
            for i in 0..n {
                // ∂q̈/∂q̇ = −M⁻¹D: its diagonal is −c.
                let c = (-linearization.a[(n + i, n + i)]).max(0.0);
                weights.q[(i, i)] = (omega * (omega + c)).powi(2);
                weights.q[(n + i, n + i)] = 2.0 * omega * (omega + c);
            }
        }
        Ok(ArmWeights {
            weights,
            gravity_rate,
            omega,
        })
    }
}

/// Why R = M(q*)⁻² fails: M's condition number, and the moving links whose
/// masses span the widest range.
fn ill_conditioned(
    arm: &ArmModel,
    mass: &DMatrix<f64>,
    linearization: &Linearization,
) -> ControlError {
    let moments = mass.clone().symmetric_eigenvalues();
    let condition = moments.max() / moments.min();
    let by_mass = |a: &&crate::model::Body, b: &&crate::model::Body| {
        a.inertial.mass.total_cmp(&b.inertial.mass)
    };
    let moving = || arm.bodies().iter().skip(1);
    let named = |b: Option<&crate::model::Body>| {
        b.map_or((String::new(), f64::NAN), |b| {
            (b.name.clone(), b.inertial.mass)
        })
    };
    ControlError::IllConditionedMass {
        q: linearization.q_eq.iter().copied().collect(),
        condition,
        lightest: named(moving().min_by(by_mass)),
        heaviest: named(moving().max_by(by_mass)),
    }
}

/// √ of the largest |eigenvalue| of the block ∂q̈/∂q of A: the rate of the
/// fastest mode that gravity alone gives the linearised arm (0 without
/// gravity).
fn gravity_rate(linearization: &Linearization) -> Result<f64, ControlError> {
    let n = linearization.dof();
    let stiffness = linearization.a.view((n, 0), (n, n)).clone_owned();
    Ok(eigenvalues(&stiffness, "eigenvalue iteration of ∂q̈/∂q")?
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
        .sqrt())
}
