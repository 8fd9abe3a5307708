//! `crosscheck`: every dynamics model of an arm against a reference model,
//! term by term, at random states.
//!
//! A quantity's error is the largest entry-wise difference over the states
//! divided by the largest entry of the reference over the same states (the
//! quantity's scale), so that one number per quantity and model says how far
//! two models are apart.

pub mod convergence;
pub mod friction;

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::Serialize;

use crate::dynamics::{Dynamics, DynamicsError, RandomState};
use crate::engine::RapierDynamics;
use crate::model::ArmModel;
use crate::registry::{ModelBuilder, RECURSIVE};
use crate::rng::SplitMix64;
use crate::scenario::{ControllerKind, MoveSetup, PlantKind, ScenarioError, run_move};
use convergence::ConvergenceMove;

/// How the term comparison samples and judges.
#[derive(Debug, Clone, PartialEq)]
pub struct TermOptions {
    /// Random states.
    pub states: usize,
    /// Seed of the states.
    pub seed: u64,
    /// Largest relative error that still counts as agreement.
    pub tolerance: f64,
    /// The model the others are compared with.
    pub reference: ModelBuilder,
    /// How MuJoCo reads the URDF and which integrator its closed-loop plant
    /// uses (the `mujoco` term model comes with the model list).
    #[cfg(feature = "mujoco")]
    pub mujoco: crate::engine::mujoco::MujocoOptions,
}

impl Default for TermOptions {
    fn default() -> Self {
        TermOptions {
            states: 200,
            seed: 7,
            tolerance: 1e-9,
            reference: RECURSIVE,
            #[cfg(feature = "mujoco")]
            mujoco: Default::default(),
        }
    }
}

/// One model against the reference.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelAgreement {
    /// The model.
    pub model: String,
    /// False when the model does not apply to this arm.
    pub available: bool,
    /// Why not, when unavailable.
    pub reason: Option<String>,
    /// Relative errors of M, b, G, τ (inverse dynamics) and q̈ (forward dynamics).
    pub errors: Option<TermErrors>,
    /// The tolerance this model is held to.
    pub tolerance: f64,
    /// Whether every error is within tolerance; `None` for a model that is
    /// not expected to agree (`paper-printed`, which the audit judges).
    pub agrees: Option<bool>,
}

/// Relative error of each quantity over the states.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TermErrors {
    /// Mass matrix.
    #[serde(rename = "M")]
    pub mass: f64,
    /// b = C(q, q̇) q̇.
    pub bias: f64,
    /// G(q).
    pub gravity: f64,
    /// τ = M q̈ + b + G.
    pub inverse_dynamics: f64,
    /// q̈ = M⁻¹(τ − b − G).
    pub forward_dynamics: f64,
}

impl TermErrors {
    fn max(&self) -> f64 {
        self.mass
            .max(self.bias)
            .max(self.gravity)
            .max(self.inverse_dynamics)
            .max(self.forward_dynamics)
    }
}

/// Largest |difference| and largest |reference| seen, per quantity.
#[derive(Default, Clone, Copy)]
struct Gap {
    diff: f64,
    scale: f64,
}

impl Gap {
    fn add(&mut self, value: &[f64], reference: &[f64]) {
        for (v, r) in value.iter().zip(reference) {
            self.diff = self.diff.max((v - r).abs());
            self.scale = self.scale.max(r.abs());
        }
    }

    /// The largest difference relative to the scale, the scale floored at
    /// `floor` (for a reference that is identically zero).
    fn relative(&self, floor: f64) -> f64 {
        if self.diff == 0.0 {
            0.0
        } else {
            self.diff / self.scale.max(floor).max(f64::MIN_POSITIVE)
        }
    }
}

/// Outputs of one model at one state.
struct Outputs {
    m: DMatrix<f64>,
    b: DVector<f64>,
    g: DVector<f64>,
    tau: DVector<f64>,
    qdd: DVector<f64>,
}

impl Outputs {
    fn new(n: usize) -> Self {
        Outputs {
            m: DMatrix::zeros(n, n),
            b: DVector::zeros(n),
            g: DVector::zeros(n),
            tau: DVector::zeros(n),
            qdd: DVector::zeros(n),
        }
    }

    fn evaluate(&mut self, d: &mut dyn Dynamics, s: &RandomState) -> Result<(), DynamicsError> {
        d.mass_matrix(&s.q, &mut self.m)?;
        d.bias(&s.q, &s.qd, &mut self.b)?;
        d.gravity(&s.q, &mut self.g)?;
        d.inverse_dynamics(&s.q, &s.qd, &s.qdd, &mut self.tau)?;
        d.forward_dynamics(&s.q, &s.qd, &s.tau, &mut self.qdd)
    }
}

/// The largest block of states drawn at a time: about 2^20 joint values,
/// so that memory stays bounded whatever `--states` and the arm's size.
fn block_states(dof: usize) -> usize {
    ((1 << 20) / (4 * dof.max(1))).max(1)
}

/// The gaps of `candidate` against `reference` over `states`, each model
/// built afresh (one workspace per thread).
fn gaps_over(
    model: &ArmModel,
    candidate: &ModelBuilder,
    reference: &ModelBuilder,
    states: &[RandomState],
) -> Result<[Gap; 5], DynamicsError> {
    let n = model.dof();
    let (mut c, mut r) = (candidate.build(model)?, reference.build(model)?);
    let (mut a, mut b) = (Outputs::new(n), Outputs::new(n));
    let mut gaps = [Gap::default(); 5];
    for s in states {
        a.evaluate(c.as_mut(), s)?;
        b.evaluate(r.as_mut(), s)?;
        gaps[0].add(a.m.as_slice(), b.m.as_slice());
        gaps[1].add(a.b.as_slice(), b.b.as_slice());
        gaps[2].add(a.g.as_slice(), b.g.as_slice());
        gaps[3].add(a.tau.as_slice(), b.tau.as_slice());
        gaps[4].add(a.qdd.as_slice(), b.qdd.as_slice());
    }
    Ok(gaps)
}

/// Compares one model with the reference at the same states. The states
/// are drawn in order from one seeded stream, in blocks; each block is cut
/// into one part per thread (rayon). A gap is a maximum, so the result is
/// the sequential one bit for bit, and an error is the first state's.
fn compare(
    model: &ArmModel,
    candidate: &ModelBuilder,
    reference: &ModelBuilder,
    options: &TermOptions,
) -> Result<TermErrors, DynamicsError> {
    let mut gaps = [Gap::default(); 5];
    let mut rng = SplitMix64::new(options.seed);
    let threads = rayon::current_num_threads().max(1);
    let mut left = options.states;
    while left > 0 {
        let block: Vec<RandomState> = (0..left.min(block_states(model.dof())))
            .map(|_| RandomState::draw(model, &mut rng))
            .collect();
        left -= block.len();
        let parts: Vec<Result<[Gap; 5], DynamicsError>> = block
            .par_chunks(block.len().div_ceil(threads))
            .map(|states| gaps_over(model, candidate, reference, states))
            .collect();
        for part in parts {
            for (total, gap) in gaps.iter_mut().zip(part?) {
                total.diff = total.diff.max(gap.diff);
                total.scale = total.scale.max(gap.scale);
            }
        }
    }
    // b, G and τ are all joint torques: a term whose reference is zero (b of
    // a one-joint arm, G without gravity) is judged against its neighbours'
    // scale, floored as the audit floors a zero entry.
    let torques = gaps[1].scale.max(gaps[2].scale).max(gaps[3].scale);
    let neighbours = NEIGHBOUR_FLOOR * torques;
    Ok(TermErrors {
        mass: gaps[0].relative(0.0),
        bias: gaps[1].relative(neighbours),
        gravity: gaps[2].relative(neighbours),
        inverse_dynamics: gaps[3].relative(neighbours),
        forward_dynamics: gaps[4].relative(0.0),
    })
}

/// The fraction of the largest torque scale (of b, G and τ) below which a
/// torque term's own scale is floored, as the audit floors a zero entry.
pub const NEIGHBOUR_FLOOR: f64 = 1e-6;

/// The largest tolerance the Rapier floor may set: past it, an error is
/// never called agreement, however badly a link is conditioned.
pub const MAX_RAPIER_FLOOR: f64 = 1e-3;

/// The accuracy floor of Rapier's terms: κ²·ε, at most [`MAX_RAPIER_FLOOR`], with κ the largest ratio of
/// principal moments of a moving link. Rapier stores inverse principal
/// inertias, turns them into world axes and inverts that tensor by cofactors
/// every step, which can lose up to κ²·ε: 4.9e-3 on the paper's arm, whose
/// rods have κ ≈ 4.7e6, so that the cap is the tolerance in use there
/// (Rapier's measured errors on that arm are 3.4e-6 on M and 2.9e-5 on q̈,
/// `tests/crosscheck_floors.rs`). On well-conditioned links the floor is far
/// below 1e-9.
pub fn rapier_floor(model: &ArmModel) -> f64 {
    let kappa = model.bodies()[1..]
        .iter()
        .map(|b| {
            let e = b.inertial.inertia.symmetric_eigen().eigenvalues;
            e.max() / e.min().max(f64::MIN_POSITIVE)
        })
        .fold(1.0, f64::max);
    (kappa * kappa * f64::EPSILON).min(MAX_RAPIER_FLOOR)
}

/// Every model of `models` other than the reference, against it. A model
/// that does not apply to the arm gets a row saying why; one marked
/// [`ModelBuilder::unjudged`] is compared but not judged.
pub fn compare_terms(
    model: &ArmModel,
    models: &[ModelBuilder],
    options: &TermOptions,
) -> Result<Vec<ModelAgreement>, DynamicsError> {
    // Built once here so that a reference that does not apply fails first.
    options.reference.build(model)?;
    let mut rows = Vec::new();
    for builder in models
        .iter()
        .filter(|b| b.name() != options.reference.name())
    {
        let name = builder.name();
        let row = match builder.build(model) {
            Err(e) => ModelAgreement {
                model: name.to_string(),
                available: false,
                reason: Some(e.reason()),
                errors: None,
                tolerance: options.tolerance,
                agrees: None,
            },
            Ok(_) => {
                let errors = compare(model, builder, &options.reference, options)?;
                let judged = builder.judged();
                let tolerance = if name == RapierDynamics::NAME {
                    options.tolerance.max(rapier_floor(model))
                } else {
                    options.tolerance
                };
                ModelAgreement {
                    model: name.to_string(),
                    available: true,
                    reason: (!judged).then(|| {
                        "the equations as printed: judged item by item by `audit`".to_string()
                    }),
                    agrees: judged.then(|| errors.max() <= tolerance),
                    tolerance,
                    errors: Some(errors),
                }
            }
        };
        rows.push(row);
    }
    Ok(rows)
}

/// Closed-loop agreement of the analytic and Rapier plants.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrajectoryAgreement {
    /// Start and goal of the LQR move.
    pub start: Vec<f64>,
    /// See `start`.
    pub goal: Vec<f64>,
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
    #[cfg(not(feature = "mujoco"))]
    let _ = options;
    crate::model::check_len("the plant arm's joints", plant_model.dof(), model.dof())
        .map_err(crate::control::ControlError::from)?;
    let study = ConvergenceMove::new(model)?;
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
        || compare_trajectories(model),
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
