//! The closed-loop move of the convergence study, chosen from the arm so
//! that every arm's study takes the same 3,750 steps per plant (250 + 500 +
//! 1000 + 2000), unless a stiff damping pole asks for more of a plant that
//! steps it explicitly.
//!
//! - **Weights**: the arm's own ([`ArmWeights`]): R = M(q*)⁻²,
//!   Q = diag(ω⁴ I, 2ω² I), ω = max(10, 2 ω_g). The diagonal R = diag(1/Mᵢᵢ²)
//!   of before ignored the coupling of M: on a random 24-joint chain it put
//!   the fastest pole at 1.05e4 /s (dt 9.5e-5 s, 37 s of crosscheck), where
//!   this choice puts it at 75 /s (ω = 61 rad/s), and at 208 /s on 48 joints
//!   (ω = 151 rad/s).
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
//! - **Stiff damping** ([`StiffDamping`]): where the poles past
//!   [`STABILITY`]/([`DT_OMEGA`]/ω) are all real open-loop damping poles the
//!   LQR leaves in place, the study may instead step at the bandwidth's
//!   DT_OMEGA/ω with the analytic reference integrated by RODAS4
//!   ([`Integrator::Rodas4`], L-stable, order 4 like RK4), as long as every
//!   plant under test treats the joint damping implicitly (Rapier, MuJoCo's
//!   Euler and implicitfast): TIAGo's wrist pole of 2.5e5 /s took 600,000
//!   RK4 steps a plant at STABILITY/|λ|, and takes 3,750 so.

use nalgebra::{DMatrix, DVector};

use crate::control::{ArmWeights, Lqr, linearize_about, linearize_analytic};
use crate::dynamics::Dynamics;
use crate::model::{ArmModel, JointKind};
use crate::registry::RECURSIVE;
use crate::scenario::{LqrDesign, MoveSetup, ScenarioError};
use crate::sim::Integrator;

pub use crate::control::weights::{GRAVITY_MARGIN, OMEGA_MIN};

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
/// 1.5e4 /s on the xarm7's wrist, 2.5e5 /s on TIAGo's without its hand)
/// comes near it, which Rapier and MuJoCo's Euler treat implicitly; at
/// this bound the xarm7's gap still halved with each halving of dt
/// (6.0e-5 → 7.5e-6 rad, order 1.0001). Over such a pole the study now
/// steps at the bandwidth instead ([`StiffDamping`]) unless a plant under
/// test is explicit (MuJoCo's RK4).
pub const STABILITY: f64 = 2.5;

/// A closed-loop pole counts as one the LQR leaves in place when an
/// open-loop pole lies within this fraction of its modulus. The arm's
/// weights move a damping pole λ by about (ω/λ)² of itself: 1.0e-8 at
/// TIAGo's 2.5e5 /s (ω = 25 rad/s), 2.9e-5 at 4.3e3 /s, 1.8e-4 at the
/// xArm7's 1.6e3 /s (ω = 22). A pole the study steps over has |λ| >
/// STABILITY/DT_OMEGA·ω = 62.5 ω, so (ω/λ)² < 2.6e-4: 1e-3 is four times
/// that, and a pole the feedback made (moved by order 1) is never taken
/// for one.
pub const LEFT_IN_PLACE: f64 = 1e-3;

/// The stiff damping poles of a move and the study that steps over them.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StiffDamping {
    /// The analytic reference's integrator at [`dt`](Self::dt): `rodas4`.
    pub integrator: &'static str,
    /// The closed-loop poles past [`STABILITY`]/([`DT_OMEGA`]/ω) (1/s, all
    /// real and negative, each within [`LEFT_IN_PLACE`] of an open-loop pole).
    pub poles: Vec<f64>,
    /// The largest step an explicit (RK4) reference allows, STABILITY/|λmax| (s).
    pub explicit_dt: f64,
    /// The study's steps over the poles: DT_OMEGA/ω and three halvings (s).
    #[serde(skip)]
    pub dt: Vec<f64>,
}

impl StiffDamping {
    /// The reference's integrator.
    pub fn reference(&self) -> Integrator {
        Integrator::Rodas4
    }
}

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
    /// The time steps of an explicit (RK4) reference, largest first, each
    /// half the one before.
    pub dt: Vec<f64>,
    /// Where a stiff damping pole shortens `dt`: the study that steps over it.
    pub stiff: Option<StiffDamping>,
}

impl ConvergenceMove {
    /// The move of `model`'s convergence study: goal in the middle of the
    /// joint ranges (0 where unlimited), the rest as the module says.
    pub fn new(model: &ArmModel) -> Result<Self, ScenarioError> {
        Self::about(model, None)
    }

    /// The move of [`new`](Self::new), or with `about` = (q₀, q̇₀) the move
    /// to q₀ whose LQR is linearised about the state (q₀, q̇₀), at rest or
    /// moving, from the derivatives of forward dynamics ([`linearize_about`]).
    pub fn about(
        model: &ArmModel,
        about: Option<(&DVector<f64>, &DVector<f64>)>,
    ) -> Result<Self, ScenarioError> {
        let n = model.dof();
        let goal = match about {
            Some((q0, _)) => {
                crate::model::check_len("the state's positions", q0.len(), n)
                    .map_err(crate::control::ControlError::from)?;
                q0.clone()
            }
            None => DVector::from_iterator(
                n,
                model.joints().iter().map(|j| {
                    let mid = 0.5 * (j.limits.lower + j.limits.upper);
                    if mid.is_finite() { mid } else { 0.0 }
                }),
            ),
        };
        let scale = (OFFSET_JOINTS / n.max(1) as f64).min(1.0);
        let offset = DVector::from_iterator(
            n,
            model.joints().iter().map(|j| {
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
        let linearization = match about {
            None => linearize_analytic(model, dynamics.as_mut(), &goal)?,
            Some((_, qd0)) => linearize_about(model, dynamics.as_mut(), &goal, qd0)?,
        };
        let ArmWeights {
            weights,
            gravity_rate,
            omega,
        } = ArmWeights::new(model, &m, &linearization)?;
        let lqr = Lqr::design(&linearization, &weights)?;
        let fastest_pole = lqr
            .care()
            .poles
            .iter()
            .map(|p| p.norm())
            .fold(0.0, f64::max);
        let bandwidth = DT_OMEGA / omega;
        let largest = bandwidth.min(STABILITY / fastest_pole);
        let halvings = |dt: f64| (0..4).map(|k| dt / f64::from(1 << k)).collect::<Vec<_>>();
        let stiff = if largest < bandwidth {
            stiff_damping_poles(&linearization, lqr.care().poles.as_slice(), bandwidth)?.map(
                |poles| StiffDamping {
                    integrator: "rodas4",
                    poles,
                    explicit_dt: largest,
                    dt: halvings(bandwidth),
                },
            )
        } else {
            None
        };
        let mut setup = MoveSetup::new(&goal - offset, goal);
        setup.about_qd = about.map(|(_, qd0)| qd0.clone());
        setup.weights = weights;
        setup.duration = TIME_CONSTANTS / omega;
        Ok(ConvergenceMove {
            setup,
            design: LqrDesign { linearization, lqr },
            gravity_rate,
            omega,
            fastest_pole,
            dt: halvings(largest),
            stiff,
        })
    }
}

/// The closed-loop poles λ with |λ|·`dt` > [`STABILITY`], where each is real
/// and negative and within [`LEFT_IN_PLACE`]·|λ| of a real open-loop pole
/// (a joint damping's d/I that the LQR does not move); `None` otherwise.
fn stiff_damping_poles(
    linearization: &crate::control::Linearization,
    closed: &[nalgebra::Complex<f64>],
    dt: f64,
) -> Result<Option<Vec<f64>>, ScenarioError> {
    let open = crate::control::riccati::eigenvalues(&linearization.a, "the open loop's poles")
        .map_err(crate::control::ControlError::from)?;
    let mut poles = Vec::new();
    for p in closed.iter().filter(|p| p.norm() * dt > STABILITY) {
        let left = p.im == 0.0
            && p.re < 0.0
            && open
                .iter()
                .any(|o| o.im == 0.0 && (o.re - p.re).abs() <= LEFT_IN_PLACE * p.re.abs());
        if !left {
            return Ok(None);
        }
        poles.push(p.re);
    }
    Ok(Some(poles))
}
