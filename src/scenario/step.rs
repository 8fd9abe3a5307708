//! The time step of a move: the one asked for, or the largest stable one
//! when the closed loop is stiffer than that step can follow.

use serde::Serialize;

use super::{ControllerKind, MoveSetup, ScenarioError, WeightRule, design_lqr, pid_gains};
use crate::control::{Lqr, LqrWeights, PidGains, PidRule, PidTuning, linearize_analytic};
use crate::model::ArmModel;
use crate::sim::{MAX_STEPS, SimError, runner::samples};

/// dt·|λ| at most this for the fastest closed-loop pole λ, on every plant.
/// Every plant holds the controller's torque over a step (zero-order hold),
/// so even an exact plant has a stability edge. The edges of dt·|λ| for the
/// loop s² + 2ζωs + ω² (computed from the one-step maps of the linear
/// loop): critically damped, 1.01 under RK4 (the analytic plant) and 0.83
/// under semi-implicit Euler (Rapier's and MuJoCo's Euler scheme); ζ = 0.8,
/// 1.26 and 0.97; a real pole, 1.99 and 1.97. 0.5 stays a factor 1.6 inside
/// the narrowest of them. The paper's arm under its weights (fastest pole
/// 4.86e3 /s) is at 0.49 with the default dt of 1e-4 s.
pub const STABLE_STEP: f64 = 0.5;

/// The time step a move runs at, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepChoice {
    /// The step asked for (s).
    pub requested_dt: f64,
    /// The step used (s): the one asked for, or [`STABLE_STEP`]/|λ| when
    /// that is shorter.
    pub dt: f64,
    /// |λ| of the fastest closed-loop pole of the move's controllers about
    /// the goal (1/s).
    pub fastest_pole: f64,
    /// The controller whose pole it is.
    pub controller: &'static str,
    /// dt·|λ| at the step used.
    pub dt_pole: f64,
    /// True when the step asked for was shortened to the stable one.
    pub shortened: bool,
}

impl StepChoice {
    /// One line: the step, and the pole that set it.
    pub fn text(&self) -> String {
        if self.shortened {
            format!(
                "dt {} s → {:.3e} s: the {}'s fastest closed-loop pole is {:.3e} /s, and dt·|λ| ≤ {STABLE_STEP} keeps every plant stable",
                self.requested_dt, self.dt, self.controller, self.fastest_pole
            )
        } else {
            format!(
                "dt {} s: dt·|λ| = {:.3} for the fastest closed-loop pole ({}, {:.3e} /s)",
                self.dt, self.dt_pole, self.controller, self.fastest_pole
            )
        }
    }
}

/// The largest |λ| of `poles`.
fn largest(poles: impl IntoIterator<Item = nalgebra::Complex<f64>>) -> f64 {
    poles.into_iter().map(|p| p.norm()).fold(0.0, f64::max)
}

/// |λ| of the fastest pole of `controller`'s closed loop about the goal of
/// `setup`: the LQR's, or the PID's linearised loop
/// ([`PidGains::closed_loop_poles`]).
pub fn fastest_pole(
    model: &ArmModel,
    setup: &MoveSetup,
    controller: ControllerKind,
) -> Result<f64, ScenarioError> {
    Ok(match controller {
        ControllerKind::Lqr => largest(design_lqr(model, setup)?.lqr.care().poles.clone()),
        ControllerKind::Pid => pid_pole(model, setup, &pid_gains(model, setup)?)?,
    })
}

fn pid_pole(model: &ArmModel, setup: &MoveSetup, gains: &PidGains) -> Result<f64, ScenarioError> {
    let mut dynamics = setup.model.build(model)?;
    let linearization = linearize_analytic(model, dynamics.as_mut(), &setup.goal)?;
    Ok(largest(gains.closed_loop_poles(
        &linearization,
        setup.gravity_compensation,
    )?))
}

/// The step for `setup`'s move under `controllers`: its dt, shortened to
/// [`STABLE_STEP`]/|λ| when the fastest closed-loop pole λ asks for less.
/// Refused ([`ScenarioError::TooStiff`], with softer weights or gains to
/// try) only when that step would take more than [`MAX_STEPS`] steps.
pub fn choose_step(
    model: &ArmModel,
    setup: &MoveSetup,
    controllers: &[ControllerKind],
) -> Result<StepChoice, ScenarioError> {
    let mut pole = 0.0;
    let mut controller = ControllerKind::Lqr;
    for &c in controllers {
        let p = fastest_pole(model, setup, c)?;
        if p >= pole {
            (pole, controller) = (p, c);
        }
    }
    let stable = STABLE_STEP / pole;
    let dt = setup.dt.min(stable);
    let shortened = dt < setup.dt;
    if shortened {
        match samples(dt, setup.duration, MAX_STEPS, "the run's time") {
            Ok(_) => {}
            Err(SimError::TooManySteps { steps, .. }) => {
                return Err(ScenarioError::TooStiff {
                    controller: controller.name(),
                    fastest_pole: pole,
                    dt,
                    duration: setup.duration,
                    steps,
                    suggestion: suggestion(model, setup, controller)?,
                });
            }
            Err(e) => return Err(e.into()),
        }
    }
    Ok(StepChoice {
        requested_dt: setup.dt,
        dt,
        fastest_pole: pole,
        controller: controller.name(),
        dt_pole: dt * pole,
        shortened,
    })
}

fn list(v: impl IntoIterator<Item = f64>) -> String {
    v.into_iter()
        .map(|x| format!("{x:.4e}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Softer weights or gains for a loop too stiff to run, each with the
/// fastest pole and the stable step it gives.
fn suggestion(
    model: &ArmModel,
    setup: &MoveSetup,
    controller: ControllerKind,
) -> Result<String, ScenarioError> {
    let longest = |pole: f64| MAX_STEPS as f64 * STABLE_STEP / pole;
    let own = match (controller, setup.weight_rule, &setup.pid_gains) {
        (ControllerKind::Lqr, WeightRule::ArmScaled { .. }, _) | (ControllerKind::Pid, _, None) => {
            None
        }
        (ControllerKind::Lqr, _, _) => {
            let mut arm = setup.clone();
            arm.use_arm_weights(model)?;
            let design = design_lqr(model, &arm)?;
            let full = largest(design.lqr.care().poles.clone());
            let q: Vec<f64> = arm.weights.q.diagonal().iter().copied().collect();
            let r: Vec<f64> = arm.weights.r.diagonal().iter().copied().collect();
            let diagonal = LqrWeights::diagonal(&q, &r);
            let diagonal_pole = Lqr::design(&design.linearization, &diagonal)
                .map(|lqr| format!("{:.3e} /s", largest(lqr.care().poles.clone())))
                .unwrap_or_else(|e| format!("no design ({e})"));
            Some(format!(
                "Weights chosen from the arm (drop --q-diag and --r-diag: {}) put it at {full:.3e} /s; their diagonals, --q-diag {} --r-diag {}, at {diagonal_pole}",
                arm.weight_rule.text(),
                list(q),
                list(r)
            ))
        }
        (ControllerKind::Pid, _, Some(_)) => {
            let rule = pid_gains(
                model,
                &MoveSetup {
                    pid_gains: None,
                    ..setup.clone()
                },
            )?;
            let pole = pid_pole(model, setup, &rule)?;
            let PidTuning {
                omega,
                zeta,
                rule: shape,
                ..
            } = setup.pid_tuning;
            let diagonal = |m: &nalgebra::DMatrix<f64>| list(m.diagonal().iter().copied());
            Some(match shape {
                PidRule::PerJoint => format!(
                    "The tuning rule's gains (drop --kp, --ki and --kd; ω = {omega} rad/s, ζ = {zeta}), --kp {} --ki {} --kd {}, put it at {pole:.3e} /s",
                    diagonal(&rule.kp),
                    diagonal(&rule.ki),
                    diagonal(&rule.kd)
                ),
                PidRule::Decoupled | PidRule::ComputedTorque => format!(
                    "The tuning rule's gains (drop --kp, --ki and --kd: decoupled through M(goal), ω = {omega} rad/s, ζ = {zeta}) put it at {pole:.3e} /s"
                ),
            })
        }
    };
    let fastest = fastest_pole(model, setup, controller)?;
    let shorter = format!(
        "At this pole a run may last at most {:.3e} s (--duration).",
        longest(fastest)
    );
    Ok(match own {
        Some(s) => format!("{s}. {shorter}"),
        None => shorter,
    })
}
