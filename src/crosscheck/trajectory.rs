//! The closed-loop half of the cross-check (feature `runs`): the analytic
//! plant against an engine's over a convergence study in the time step, and
//! [`crosscheck`], both halves together.

use rayon::prelude::*;
use serde::Serialize;

use super::convergence::ConvergenceMove;
use super::friction;
use super::{ModelAgreement, TermOptions, compare_terms};
use crate::model::ArmModel;
use crate::registry::ModelBuilder;
use crate::scenario::{ControllerKind, MoveSetup, PlantKind, ScenarioError, run_move};

/// Closed-loop agreement of the analytic and Rapier plants.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrajectoryAgreement {
    /// Start and goal of the LQR move.
    pub start: Vec<f64>,
    /// See `start`.
    pub goal: Vec<f64>,
    /// With `--about Q,QD`: the velocities of the state (goal, q̇₀) the LQR
    /// is linearised about (absent: the equilibrium at the goal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub about_qd: Option<Vec<f64>>,
    /// The LQR's target natural frequency ω (rad/s): max(10, 2 ω_g).
    pub omega: f64,
    /// The fastest open-loop gravity mode ω_g about the goal (1/s).
    pub gravity_rate: f64,
    /// |λ| of the fastest closed-loop pole (1/s).
    pub fastest_pole: f64,
    /// Run length (s).
    pub duration: f64,
    /// The time steps, largest first.
    pub dt: Vec<f64>,
    /// Largest |q_rapier − q_analytic| over the run, per dt.
    pub max_joint_error: Vec<f64>,
    /// Least-squares slope of log(error) against log(dt).
    pub observed_order: f64,
    /// The error constant C = error/dt at the smallest dt.
    pub error_constant: f64,
    /// Whether the order lies within 0.2 of the plant's expected one (Rapier: 1),
    /// or the gap stays at rounding level where none is expected.
    pub converges: bool,
    /// MuJoCo's plant on an arm with `<dynamics friction>`: the study above
    /// runs without it (as the analytic plant), and this is what it does.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<friction::FrictionEffect>,
    /// At the smallest dt: (t, max over joints of |q_plant − q_analytic|) at
    /// every sample, for the gap figure (not in the JSON).
    #[serde(skip)]
    pub gap: Vec<(f64, f64)>,
}

/// Largest closed-loop gap (rad or m) between two plants that integrate the
/// same equations with the same scheme (ten closed-loop time constants:
/// rounding accumulates to ~1e-13; a modelling difference shows at 1e-6 or
/// more).
pub const ROUNDING_GAP: f64 = 1e-9;

/// The LQR move of the cross-check ([`ConvergenceMove`]): from a start a
/// little below a goal in the middle of the joint ranges (0 where
/// unlimited) to the goal, with weights R = M(goal)⁻², Q = diag(ω⁴I, 2ω²I)
/// at ω = max(10 rad/s, 2 ω_g) (ω_g the fastest gravity mode), run on both
/// plants for 10/ω at four halving steps from min(0.04/ω, 2.5/|λmax|); the
/// analytic plant (RK4, error O(dt⁴)) stands for the exact solution.
pub fn compare_trajectories(model: &ArmModel) -> Result<TrajectoryAgreement, ScenarioError> {
    compare_plant_trajectories(model, PlantKind::Rapier, &TermOptions::default())
}

/// [`compare_trajectories`] for any plant against the analytic one; the
/// verdict expects [`PlantKind::expected_order`] ± 0.2, or, where none is
/// expected, a gap below [`ROUNDING_GAP`] at every dt. MuJoCo's plant reads
/// the URDF with `options.mujoco` (feature `mujoco`).
pub fn compare_plant_trajectories(
    model: &ArmModel,
    plant: PlantKind,
    options: &TermOptions,
) -> Result<TrajectoryAgreement, ScenarioError> {
    compare_plant_of(model, model, plant, options)
}

/// The study of [`compare_plant_trajectories`] with the plant under test
/// built from `plant_model` and the move, the LQR and the analytic plant
/// from `model`: where the two arms differ (a mass, a damping, gravity),
/// the gap no longer shrinks with dt and the verdict says so. The two must
/// have the same number of joints.
pub fn compare_plant_of(
    model: &ArmModel,
    plant_model: &ArmModel,
    plant: PlantKind,
    options: &TermOptions,
) -> Result<TrajectoryAgreement, ScenarioError> {
    crate::model::check_len("the plant arm's joints", plant_model.dof(), model.dof())
        .map_err(crate::control::ControlError::from)?;
    let study = ConvergenceMove::about(model, options.about.as_ref().map(|(q0, qd0)| (q0, qd0)))?;
    #[allow(unused_mut)]
    let mut setup = study.setup.clone();
    // MuJoCo's Coulomb friction, which the analytic plant lacks, is left
    // out of the study and measured on its own (module `friction`).
    #[cfg(feature = "mujoco")]
    let friction_apart = matches!(plant, PlantKind::Mujoco(_))
        && options.mujoco.friction
        && !friction::frictional_joints(plant_model).is_empty();
    #[cfg(feature = "mujoco")]
    {
        setup.mujoco = options.mujoco.clone();
        setup.mujoco.friction &= !friction_apart;
    }
    let design = &study.design;
    let u_eq = design.linearization.u_eq.clone();
    let steps = study.dt.clone();
    // Each dt's pair of runs is independent: in parallel, in order. The
    // smallest dt's gap is kept as a series for the figure.
    let runs: Vec<(f64, Vec<(f64, f64)>)> = steps
        .par_iter()
        .enumerate()
        .map(|(k, &dt)| {
            let setup = MoveSetup {
                dt,
                ..setup.clone()
            };
            let label = ControllerKind::Lqr.name();
            let mut lqr = design.lqr.clone();
            let a = run_move(model, &setup, PlantKind::Analytic, label, &mut lqr, &u_eq)?;
            let r = run_move(plant_model, &setup, plant, label, &mut lqr, &u_eq)?;
            let gap = if k + 1 == steps.len() {
                a.trajectory
                    .t
                    .iter()
                    .zip(a.trajectory.q.iter().zip(&r.trajectory.q))
                    .map(|(t, (qa, qr))| (*t, (qa - qr).amax()))
                    .collect()
            } else {
                Vec::new()
            };
            Ok((a.trajectory.max_position_gap(&r.trajectory), gap))
        })
        .collect::<Vec<Result<_, ScenarioError>>>()
        .into_iter()
        .collect::<Result<_, _>>()?;
    let errors: Vec<f64> = runs.iter().map(|r| r.0).collect();
    let gap = runs.into_iter().last().map(|r| r.1).unwrap_or_default();
    let observed_order = log_log_slope(&steps, &errors);
    let last = errors.len() - 1;
    let converges = match plant.expected_order() {
        Some(p) => (p - 0.2..=p + 0.2).contains(&observed_order),
        None => errors.iter().all(|e| *e < ROUNDING_GAP),
    };
    #[cfg(feature = "mujoco")]
    let friction = friction_apart
        .then(|| {
            let setup = MoveSetup {
                dt: steps[last],
                ..setup.clone()
            };
            friction::friction_effect(
                model,
                plant_model,
                plant,
                &setup,
                &design.lqr,
                &u_eq,
                errors[last],
            )
        })
        .transpose()?;
    #[cfg(not(feature = "mujoco"))]
    let friction = None;
    Ok(TrajectoryAgreement {
        start: setup.start.iter().copied().collect(),
        goal: setup.goal.iter().copied().collect(),
        about_qd: setup
            .about_qd
            .as_ref()
            .map(|qd| qd.iter().copied().collect()),
        omega: study.omega,
        gravity_rate: study.gravity_rate,
        fastest_pole: study.fastest_pole,
        duration: setup.duration,
        error_constant: errors[last] / steps[last],
        dt: steps,
        max_joint_error: errors,
        converges,
        observed_order,
        friction,
        gap,
    })
}

/// Least-squares slope of log y against log x.
pub fn log_log_slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = x.iter().zip(y).map(|(a, b)| (a.ln(), b.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// Every model against the reference and the analytic plant against Rapier,
/// as `armcheck crosscheck` reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrosscheckReport {
    /// The URDF.
    pub urdf: String,
    /// The reference model.
    pub reference: &'static str,
    /// Random states of the term comparison.
    pub states: usize,
    /// Relative tolerance of the terms.
    pub tolerance: f64,
    /// One row per model other than the reference.
    pub terms: Vec<ModelAgreement>,
    /// The closed-loop convergence study.
    pub trajectory: TrajectoryAgreement,
    /// The same study of MuJoCo's plant (`TermOptions::mujoco`'s integrator,
    /// Euler by default), with the feature `mujoco`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trajectory_mujoco: Option<TrajectoryAgreement>,
    /// The integrator of MuJoCo's plant in `trajectory_mujoco`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mujoco_integrator: Option<&'static str>,
    /// Every judged model agrees and the trajectories converge at order 1.
    pub agree: bool,
}

/// Runs both halves of the cross-check on `model` with the candidate `models`.
///
/// # Example
///
/// ```
/// use armcheck::{ArmModel, LoadOptions, crosscheck, registry};
///
/// let arm = ArmModel::from_urdf_file("urdf/spherical_arm.urdf", &LoadOptions::default())?;
/// let options = crosscheck::TermOptions { states: 20, ..Default::default() };
/// let report = crosscheck::crosscheck(&arm, registry::ALL, &options)?;
/// assert!(report.agree);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn crosscheck(
    model: &ArmModel,
    models: &[ModelBuilder],
    options: &TermOptions,
) -> Result<CrosscheckReport, ScenarioError> {
    // The term comparison and the convergence study are independent: side
    // by side, so that one fills the core the other leaves idle.
    let (terms, trajectory) = rayon::join(
        || compare_terms(model, models, options),
        || compare_plant_trajectories(model, PlantKind::Rapier, options),
    );
    let (terms, trajectory) = (terms?, trajectory?);
    #[cfg(feature = "mujoco")]
    let trajectory_mujoco = Some(compare_plant_trajectories(
        model,
        PlantKind::Mujoco(options.mujoco.integrator),
        options,
    )?);
    #[cfg(feature = "mujoco")]
    let mujoco_integrator = Some(options.mujoco.integrator.name());
    #[cfg(not(feature = "mujoco"))]
    let (trajectory_mujoco, mujoco_integrator) = (None, None);
    let agree = terms.iter().all(|t| t.agrees != Some(false))
        && trajectory.converges
        && trajectory_mujoco
            .as_ref()
            .is_none_or(|t: &TrajectoryAgreement| t.converges);
    Ok(CrosscheckReport {
        urdf: model.source().to_string(),
        reference: options.reference.name(),
        states: options.states,
        tolerance: options.tolerance,
        terms,
        trajectory,
        trajectory_mujoco,
        mujoco_integrator,
        agree,
    })
}
