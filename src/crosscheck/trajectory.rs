//! The closed-loop half of the cross-check (feature `runs`): the analytic
//! plant against an engine's over a convergence study in the time step, and
//! [`crosscheck`], both halves together.

use rayon::prelude::*;
use serde::Serialize;

use super::convergence::{ConvergenceMove, StiffDamping};
use super::friction;
use super::{ModelAgreement, TermOptions, compare_terms};
use crate::model::ArmModel;
use crate::registry::ModelBuilder;
use crate::scenario::{ControllerKind, MoveSetup, PlantKind, ScenarioError, run_move};
use crate::sim::Trajectory;

/// Most samples kept of each finest-dt run ([`TrajectoryAgreement::finest`]):
/// a page's motion and plots need no more.
pub const KEPT_SAMPLES: usize = 1_200;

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
    /// Where a stiff damping pole would shorten the steps (see
    /// [`StiffDamping`]) and every plant treats damping implicitly: the
    /// steps are the bandwidth's and the analytic reference is RODAS4's
    /// (absent: RK4 at min(0.04/ω, 2.5/|λmax|)).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiff_damping: Option<StiffDamping>,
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
    /// At the smallest dt: the analytic plant's run and the plant's under
    /// test, each decimated to at most [`KEPT_SAMPLES`] samples, for the
    /// page (not in the JSON).
    #[serde(skip)]
    pub finest: (Trajectory, Trajectory),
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
/// analytic plant (RK4, error O(dt⁴)) stands for the exact solution. Over
/// a stiff damping pole ([`StiffDamping`]) the steps start at 0.04/ω and
/// the analytic plant is RODAS4's (also O(dt⁴), stable over the pole).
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
    let mut studies = compare_plants_of(model, plant_model, &[plant], options)?;
    Ok(studies.remove(0))
}

/// One plant's runs at one dt against the analytic run at that dt: the
/// largest gap, the gap series and both runs decimated (smallest dt only)
/// and, where MuJoCo's friction is measured apart, its effect (smallest dt
/// only).
type PlantRun = (
    f64,
    Vec<(f64, f64)>,
    Option<(Trajectory, Trajectory)>,
    Option<Result<friction::FrictionEffect, ScenarioError>>,
);

/// [`compare_plant_of`] for several plants at once: one study per plant, in
/// the order of `plants` (at least one). The analytic plant's run at each
/// dt, which every study compares with (and MuJoCo's friction run at the
/// smallest), is made once and shared: it does not depend on the plant
/// under test. (On TIAGo without its hand, whose damping pole of 2.5e5 /s
/// asked for 600,000 RK4 steps a study, Rapier's study, MuJoCo's and the
/// friction run took 1.5 million for these 600,000; over such a pole the
/// study now steps at the bandwidth, see [`StiffDamping`].) The results
/// are those of one study at a time, bit for bit.
pub fn compare_plants_of(
    model: &ArmModel,
    plant_model: &ArmModel,
    plants: &[PlantKind],
    options: &TermOptions,
) -> Result<Vec<TrajectoryAgreement>, ScenarioError> {
    crate::model::check_len("the plant arm's joints", plant_model.dof(), model.dof())
        .map_err(crate::control::ControlError::from)?;
    let study = ConvergenceMove::about(model, options.about.as_ref().map(|(q0, qd0)| (q0, qd0)))?;
    // Each plant's setup. MuJoCo's Coulomb friction, which the analytic
    // plant lacks, is left out of its study and measured on its own
    // (module `friction`); the analytic plant reads none of this.
    let setups: Vec<(MoveSetup, bool)> = plants
        .iter()
        .map(|&plant| {
            #[allow(unused_mut)]
            let mut setup = study.setup.clone();
            #[cfg(feature = "mujoco")]
            {
                let friction_apart = matches!(plant, PlantKind::Mujoco(_))
                    && options.mujoco.friction
                    && !friction::frictional_joints(plant_model).is_empty();
                setup.mujoco = options.mujoco.clone();
                setup.mujoco.friction &= !friction_apart;
                (setup, friction_apart)
            }
            #[cfg(not(feature = "mujoco"))]
            {
                let _ = plant;
                (setup, false)
            }
        })
        .collect();
    let design = &study.design;
    let u_eq = design.linearization.u_eq.clone();
    // Over a stiff damping pole, when every plant under test steps it
    // implicitly, the reference does too (RODAS4) at the bandwidth's steps.
    let stiff = study
        .stiff
        .clone()
        .filter(|_| plants.iter().all(|p| p.damping_implicit()));
    let (steps, reference) = match &stiff {
        Some(s) => (s.dt.clone(), s.reference()),
        None => (study.dt.clone(), crate::sim::Integrator::Rk4),
    };
    let reference_setup = MoveSetup {
        integrator: reference,
        ..study.setup.clone()
    };
    let last = steps.len() - 1;
    let label = ControllerKind::Lqr.name();
    // Each dt's runs are independent: in parallel, in order. The smallest
    // dt's gaps and runs are kept for the figures and the page.
    let runs: Vec<Result<Vec<Result<PlantRun, ScenarioError>>, ScenarioError>> = steps
        .par_iter()
        .enumerate()
        .map(|(k, &dt)| {
            let with_dt = |setup: &MoveSetup| MoveSetup {
                dt,
                ..setup.clone()
            };
            let a = run_move(
                model,
                &with_dt(&reference_setup),
                PlantKind::Analytic,
                label,
                &mut design.lqr.clone(),
                &u_eq,
            )?;
            Ok(plants
                .iter()
                .zip(&setups)
                .map(|(&plant, (setup, friction_apart))| {
                    let setup = with_dt(setup);
                    let r = run_move(
                        plant_model,
                        &setup,
                        plant,
                        label,
                        &mut design.lqr.clone(),
                        &u_eq,
                    )?;
                    let error = a.trajectory.max_position_gap(&r.trajectory);
                    if k != last {
                        return Ok((error, Vec::new(), None, None));
                    }
                    let gap = a
                        .trajectory
                        .t
                        .iter()
                        .zip(a.trajectory.q.iter().zip(&r.trajectory.q))
                        .map(|(t, (qa, qr))| (*t, (qa - qr).amax()))
                        .collect();
                    let kept = (
                        a.trajectory.decimated(KEPT_SAMPLES),
                        r.trajectory.decimated(KEPT_SAMPLES),
                    );
                    drop(r);
                    #[cfg(feature = "mujoco")]
                    let friction = friction_apart.then(|| {
                        friction::friction_effect(
                            &a.trajectory,
                            plant_model,
                            plant,
                            &setup,
                            &design.lqr,
                            &u_eq,
                            error,
                        )
                    });
                    #[cfg(not(feature = "mujoco"))]
                    let friction = {
                        let _ = friction_apart;
                        None
                    };
                    Ok((error, gap, Some(kept), friction))
                })
                .collect())
        })
        .collect();
    // Each plant's runs by dt; the first error of a plant's study, in dt
    // order (the analytic run's first), as one study at a time reports it,
    // and the friction run's after the study's.
    let mut by_plant: Vec<Vec<Result<PlantRun, ScenarioError>>> =
        plants.iter().map(|_| Vec::new()).collect();
    let mut analytic_error = None;
    for run in runs {
        match run {
            Ok(per_plant) => {
                for (runs, r) in by_plant.iter_mut().zip(per_plant) {
                    runs.push(r);
                }
            }
            Err(e) => {
                analytic_error.get_or_insert(e);
                break;
            }
        }
    }
    let mut studies = Vec::with_capacity(plants.len());
    for (p, (&plant, runs)) in plants.iter().zip(by_plant).enumerate() {
        // dts up to the analytic failure (if any) are this plant's to fail first.
        let mut errors = Vec::with_capacity(steps.len());
        let (mut gap, mut finest, mut friction) = (Vec::new(), None, None);
        for (k, run) in runs.into_iter().enumerate() {
            let (error, series, kept, effect) = run?;
            errors.push(error);
            if k == last {
                (gap, finest, friction) = (series, kept, effect);
            }
        }
        if let Some(e) = analytic_error.take() {
            return Err(e);
        }
        let friction = friction.transpose()?;
        let observed_order = log_log_slope(&steps, &errors);
        let converges = match plant.expected_order() {
            Some(order) => (order - 0.2..=order + 0.2).contains(&observed_order),
            None => errors.iter().all(|e| *e < ROUNDING_GAP),
        };
        let setup = &setups[p].0;
        studies.push(TrajectoryAgreement {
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
            dt: steps.clone(),
            stiff_damping: stiff.clone(),
            max_joint_error: errors,
            converges,
            observed_order,
            friction,
            gap,
            finest: finest.unwrap_or_default(),
        });
    }
    Ok(studies)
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
    // Rapier's study and MuJoCo's share the analytic runs.
    let plants = [
        PlantKind::Rapier,
        #[cfg(feature = "mujoco")]
        PlantKind::Mujoco(options.mujoco.integrator),
    ];
    let (terms, studies) = rayon::join(
        || compare_terms(model, models, options),
        || compare_plants_of(model, model, &plants, options),
    );
    // One study per plant, in the plants' order.
    let (terms, mut studies) = (terms?, studies?);
    #[cfg(feature = "mujoco")]
    let trajectory_mujoco = studies.pop();
    let trajectory = studies.remove(0);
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
