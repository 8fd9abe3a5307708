//! The closed-loop move of the convergence study, chosen from the arm so
//! that every arm's study takes the same 3,750 steps per plant (250 + 500 +
//! 1000 + 2000), unless a stiff damping pole asks for more.
//!
//! - **Weights**: R = M(q*)⁻², Q = diag(ω⁴ I, 2ω² I). With v = M⁻¹u the cost
//!   is ω⁴|x|² + 2ω²|ẋ|² + |v|², and without gravity or damping the
//!   linearisation is n decoupled unit double integrators ẍ = v, each of
//!   which the LQR closes as s² + 2ωs + ω² (poles at −ω). The diagonal
//!   R = diag(1/Mᵢᵢ²) of before ignored the coupling of M: on a random
//!   24-joint chain it put the fastest pole at 1.05e4 /s (dt 9.5e-5 s, 37 s
//!   of crosscheck), where this choice puts it at 75 /s (ω = 61 rad/s), and
//!   at 208 /s on 48 joints (ω = 151 rad/s).
//! - **Bandwidth**: ω = max([`OMEGA_MIN`], [`GRAVITY_MARGIN`] · ω_g), with
//!   ω_g = √ρ(∂q̈/∂q) the fastest open-loop gravity mode about the goal. A
//!   loop slower than gravity leaves the move to the nonlinear gravity
//!   torques: at ω = 10 rad/s the 48-joint chain (ω_g = 75.6 /s) ran away
//!   within 0.03 s from 0.003 rad per joint, while at 2 ω_g it converges
//!   from 0.0125 rad per joint.
//! - **Start**: [`START_OFFSET`] rad (a tenth of it in metres on a prismatic
//!   joint) below the goal on each joint, scaled by min(1, [`OFFSET_JOINTS`]/n)
//!   so that the offsets add up to at most 0.6 rad: no link of a serial
//!   chain turns by more than their sum, so the move stays as near the goal
//!   (where the LQR is designed) on 48 joints as on 3. From 0.2 rad on each
//!   joint the 12-joint chain ran away at ω = 10 rad/s and converged from
//!   0.05 rad; the 24-joint one ran away at ω = 20 rad/s.
//! - **Time**: [`TIME_CONSTANTS`]/ω long, with the largest step
//!   min([`DT_OMEGA`]/ω, [`STABILITY`]/|λmax|) and three halvings: 250 steps
//!   at the largest dt on every arm whose poles the bandwidth bounds, so the
//!   cost no longer grows with the poles of the weights; only a stiff
//!   damping pole (d/I of a light wrist, which the LQR leaves in place:
//!   cancelling it would cost far more than the velocity weight 2ω²) can
//!   shorten the step further.

use nalgebra::{DMatrix, DVector, Schur};

use crate::control::{CareError, ControlError, Linearization, Lqr, LqrWeights, linearize_analytic};
use crate::dynamics::{Dynamics, RECURSIVE};
use crate::model::{ArmModel, JointKind};
use crate::scenario::{LqrDesign, MoveSetup, ScenarioError};

/// The lowest closed-loop bandwidth (rad/s), the value every arm used
/// before: the study's ω where gravity is slow (the paper's, the planar and
/// the rotated-inertials arms, the published UR5 and UR10); elsewhere 2 ω_g
/// is faster (12.5 rad/s on the Panda, 18.6 on `urdf/ur5.urdf`, 22 on the
/// xarm7, 41 on the Kinova, 151 on the 48-joint chain).
pub const OMEGA_MIN: f64 = 10.0;

/// ω is at least this multiple of the fastest open-loop gravity mode ω_g.
/// At 2 every arm tried converges (orders 1.00–1.03, 19 arms up to 48
/// joints); the closed loop then dominates gravity by 4 in stiffness (ω²/ω_g²).
pub const GRAVITY_MARGIN: f64 = 2.0;

/// The start's offset below the goal on each revolute joint (rad) of an arm
/// of at most [`OFFSET_JOINTS`] joints; a prismatic joint gets a tenth of it
/// in metres (0.02 m).
pub const START_OFFSET: f64 = 0.2;

/// Up to this many joints each gets the full [`START_OFFSET`]; beyond, the
/// offsets shrink as 1/n so that their sum stays 0.6 rad (the paper's
/// 3-joint arm's).
pub const OFFSET_JOINTS: f64 = 3.0;

/// Length of the run in closed-loop time constants 1/ω: at 10 the critically
/// damped error (1 + ωt) e^{−ωt} is down to 5e-4 of the start's (1 s at
/// ω = 10 rad/s, as before).
pub const TIME_CONSTANTS: f64 = 10.0;

/// dt·ω on the largest step: 25 steps per time constant. The observed order
/// stays within 0.04 of 1 on every arm tried (at 0.02, 1.00–1.02; at 0.05,
/// 1.04 on the 48-joint chain, where the 0.04 fit gives 1.03).
pub const DT_OMEGA: f64 = 0.04;

/// dt·|λ| at most this on the largest step, for every closed-loop pole λ.
/// The explicit reference (RK4) is stable inside a region of the left half
/// plane that contains the half-disc of radius 2.62 (its narrowest, at 120°
/// from the positive real axis; 2.79 on the real axis), so 2.5 keeps every
/// pole inside with a 5 % margin. Only a stiff real damping pole (d/I:
/// 1.5e4 /s on the xarm7's wrist) comes near it, which Rapier and MuJoCo's
/// Euler treat implicitly; on the xarm7 the gap still halves with each
/// halving of dt (6.0e-5 → 7.5e-6 rad, order 1.0001), so the reference's
/// own error stays far below the plant's. At 1.0, as before, the same arm
/// needs 2.5 times the steps.
pub const STABILITY: f64 = 2.5;

/// The move, its LQR and its time steps.
pub struct ConvergenceMove {
    /// Start, goal, weights and run length (dt is set per run).
    pub setup: MoveSetup,
    /// The LQR about the goal and its linearisation.
    pub design: LqrDesign,
    /// The fastest open-loop gravity mode ω_g = √ρ(∂q̈/∂q) about the goal (1/s).
    pub gravity_rate: f64,
    /// The closed-loop bandwidth ω (rad/s).
    pub omega: f64,
    /// |λ| of the fastest closed-loop pole (1/s).
    pub fastest_pole: f64,
    /// The time steps, largest first, each half the one before.
    pub dt: Vec<f64>,
}

impl ConvergenceMove {
    /// The move of `model`'s convergence study: goal in the middle of the
    /// joint ranges (0 where unlimited), the rest as the module says.
    pub fn new(model: &ArmModel) -> Result<Self, ScenarioError> {
        let n = model.dof();
        let goal = DVector::from_iterator(
            n,
            model.joints.iter().map(|j| {
                let mid = 0.5 * (j.limits.lower + j.limits.upper);
                if mid.is_finite() { mid } else { 0.0 }
            }),
        );
        let scale = (OFFSET_JOINTS / n.max(1) as f64).min(1.0);
        let offset = DVector::from_iterator(
            n,
            model.joints.iter().map(|j| {
                let per_joint = if j.kind == JointKind::Prismatic {
                    0.1 * START_OFFSET
                } else {
                    START_OFFSET
                };
                scale * per_joint
            }),
        );
        let mut dynamics = RECURSIVE.build(model)?;
        let mut m = DMatrix::zeros(n, n);
        dynamics.mass_matrix(&goal, &mut m)?;
        let linearization = linearize_analytic(model, dynamics.as_mut(), &goal)?;
        let gravity_rate = gravity_rate(&linearization)?;
        let omega = OMEGA_MIN.max(GRAVITY_MARGIN * gravity_rate);
        let weights = LqrWeights::inertia_scaled(&m, omega).ok_or_else(|| {
            ControlError::MassNotPositiveDefinite {
                q: goal.iter().copied().collect(),
            }
        })?;
        let lqr = Lqr::design(&linearization, &weights)?;
        let fastest_pole = lqr
            .care()
            .poles
            .iter()
            .map(|p| p.norm())
            .fold(0.0, f64::max);
        let largest = (DT_OMEGA / omega).min(STABILITY / fastest_pole);
        let mut setup = MoveSetup::new(&goal - offset, goal);
        setup.weights = weights;
        setup.duration = TIME_CONSTANTS / omega;
        Ok(ConvergenceMove {
            setup,
            design: LqrDesign { linearization, lqr },
            gravity_rate,
            omega,
            fastest_pole,
            dt: (0..4).map(|k| largest / f64::from(1 << k)).collect(),
        })
    }
}

/// Most QR sweeps of the eigenvalue iteration of ∂q̈/∂q.
const MAX_EIGEN_ITERATIONS: usize = 10_000;

/// √ of the largest |eigenvalue| of the block ∂q̈/∂q of A: the rate of the
/// fastest mode that gravity alone gives the linearised arm (0 without
/// gravity).
fn gravity_rate(linearization: &Linearization) -> Result<f64, ControlError> {
    let n = linearization.dof();
    let stiffness = linearization.a.view((n, 0), (n, n)).clone_owned();
    let schur = Schur::try_new(stiffness, f64::EPSILON, MAX_EIGEN_ITERATIONS).ok_or(
        CareError::DecompositionFailed {
            what: "eigenvalue iteration of ∂q̈/∂q",
            iterations: MAX_EIGEN_ITERATIONS,
        },
    )?;
    Ok(schur
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
        .sqrt())
}
