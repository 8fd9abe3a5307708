//! Point-to-point moves in closed loop: a setup (start, goal, model, weights,
//! time step), the plants and controllers it builds, and runs with their
//! metrics. `simulate`, the cross-check's closed loop and the paper's
//! experiment are all made of these.

use std::path::PathBuf;

use nalgebra::DVector;
use rayon::prelude::*;
use serde::Serialize;
use thiserror::Error;

use crate::control::{
    ArmWeights, ComputedTorque, ControlError, Hold, Linearization, Lqr, LqrWeights, Pid, PidGains,
    PidRule, PidTuning, TorqueLimits, linearize::damping, linearize_about, linearize_analytic,
};
use crate::dynamics::DynamicsError;
use crate::engine::{EngineError, EngineOptions};
use crate::metrics::{MetricsError, MetricsRecorder, RunMetrics};
use crate::model::ArmModel;
use crate::registry::{ModelBuilder, RECURSIVE};
use crate::sim::{
    AnalyticPlant, Controller, Integrator, Plant, RapierPlant, SimError, State, Trajectory,
    run_into,
};

pub mod follow;
mod limits;
mod recording;
mod step;

pub use limits::{LimitMonitor, LimitViolation};
use recording::MoveRecorder;
pub use recording::{
    CSV_BUDGET, ProgressFn, ProgressHook, Recording, RunStream, StreamHook, StreamRuns, csv_stride,
};
pub use step::{STABLE_STEP, StepChoice, choose_step, fastest_pole};

/// Why a closed-loop move could not run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A dynamics model failed or does not fit.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// An edited arm (the same arm without gravity) that is not valid.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// The controller design failed.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The engine could not be built.
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// The run failed (e.g. diverged).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The metrics could not be computed.
    #[error(transparent)]
    Metrics(#[from] MetricsError),
    /// MuJoCo could not read or run the arm.
    #[cfg(feature = "mujoco")]
    #[error(transparent)]
    Mujoco(#[from] crate::engine::mujoco::MujocoError),
    /// The loop is so stiff that a stable time step would take more steps
    /// than a run may ([`crate::sim::MAX_STEPS`]).
    #[error(
        "the {controller}'s fastest closed-loop pole is {fastest_pole:.3e} /s: a stable dt is at most {dt:.2e} s (dt·|λ| ≤ {STABLE_STEP}), and {} s at that dt takes {steps:.3e} steps, more than the {} allowed. {suggestion}",
        crate::number::Num(*.duration),
        crate::number::Num(crate::sim::MAX_STEPS as f64)
    )]
    TooStiff {
        /// The controller whose pole it is.
        controller: &'static str,
        /// |λ| of its fastest closed-loop pole (1/s).
        fastest_pole: f64,
        /// The largest stable time step (s).
        dt: f64,
        /// The run length (s).
        duration: f64,
        /// The steps it would take.
        steps: f64,
        /// Concrete softer gains or weights, with the pole they give.
        suggestion: String,
    },
    /// A closed-loop run diverged or ran away, on any plant.
    #[error(
        "the {plant} plant under {controller}: {source}. The {controller}'s fastest closed-loop pole is {fastest_pole:.3e} /s; dt = {dt} s gives dt·|λ| = {:.2}: a dt below {suggested_dt:.1e} s resolves it, or soften the weights (--q-diag)",
        dt * fastest_pole
    )]
    Diverged {
        /// The plant.
        plant: &'static str,
        /// The controller.
        controller: String,
        /// Where and how.
        #[source]
        source: SimError,
        /// |λ| of the fastest closed-loop pole of the controller about the goal (1/s).
        fastest_pole: f64,
        /// The time step used (s).
        dt: f64,
        /// A time step with dt·|λ| = 0.25.
        suggested_dt: f64,
    },
}

/// Which plant a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// A dynamics model integrated by RK4.
    Analytic,
    /// The Rapier multibody.
    Rapier,
    /// MuJoCo reading the URDF, stepped by this integrator.
    #[cfg(feature = "mujoco")]
    Mujoco(crate::engine::mujoco::MujocoIntegrator),
}

/// Which controller a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// The LQR about the goal.
    Lqr,
    /// The per-joint PID.
    Pid,
}

/// Where a move's LQR weights come from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "rule", rename_all = "kebab-case")]
pub enum WeightRule {
    /// [`LqrWeights::default_for`]: the paper's Q (eq. 42) and R = I on three
    /// joints, its pattern on n.
    Paper,
    /// Given by the caller.
    Given,
    /// The arm's own ([`ArmWeights::against_damping`]): R = M(goal)⁻²,
    /// Q = diag(ω⁴ I, 2ω² I) raised on damped joints.
    ArmScaled {
        /// The bandwidth ω = max(10, 2 ω_g) (rad/s).
        omega: f64,
        /// The fastest open-loop gravity mode ω_g about the goal (1/s).
        gravity_rate: f64,
    },
}

impl WeightRule {
    /// One line: which weights, and why.
    pub fn text(&self) -> String {
        match self {
            WeightRule::Paper => "the paper's (eqs 42-43: Q = diag(1e4, 1e4, 1e4, 800, 500, 500), R = I; on n joints 1e4 and 500)".to_string(),
            WeightRule::Given => "given".to_string(),
            WeightRule::ArmScaled { omega, gravity_rate } => format!(
                "chosen from the arm: R = M(goal)⁻², Q = diag(ω⁴ I, 2ω² I) (raised on damped joints to ω²(ω + c)², 2ω(ω + c), c = (M⁻¹D)ᵢᵢ), ω = {omega:.1} rad/s = max(10, 2 × gravity rate {gravity_rate:.1} /s)"
            ),
        }
    }
}

impl PlantKind {
    /// The name used in reports and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            PlantKind::Analytic => "analytic",
            PlantKind::Rapier => "rapier",
            #[cfg(feature = "mujoco")]
            PlantKind::Mujoco(_) => "mujoco",
        }
    }

    /// The order at which the plant's closed loop approaches the analytic
    /// plant's as dt halves; `None` where it matches to rounding at every dt
    /// (the analytic plant itself, MuJoCo's RK4).
    pub fn expected_order(self) -> Option<f64> {
        match self {
            PlantKind::Analytic => None,
            PlantKind::Rapier => Some(1.0),
            #[cfg(feature = "mujoco")]
            PlantKind::Mujoco(integrator) => integrator.expected_order(),
        }
    }
}

impl PlantKind {
    /// Whether the plant's step treats the joint damping implicitly, so that
    /// a damping pole d/I of any rate leaves it stable at any dt: Rapier
    /// (its damping enters the step's mass matrix as M + dt·D), MuJoCo's
    /// Euler and implicitfast; not RK4, the analytic plant's or MuJoCo's.
    pub fn damping_implicit(self) -> bool {
        match self {
            PlantKind::Analytic => false,
            PlantKind::Rapier => true,
            #[cfg(feature = "mujoco")]
            PlantKind::Mujoco(integrator) => {
                integrator != crate::engine::mujoco::MujocoIntegrator::Rk4
            }
        }
    }
}

impl ControllerKind {
    /// The name used in reports and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Lqr => "lqr",
            ControllerKind::Pid => "pid",
        }
    }
}

/// Everything a point-to-point move needs.
#[derive(Debug, Clone)]
pub struct MoveSetup {
    /// Start, at rest.
    pub start: DVector<f64>,
    /// Goal, at rest.
    pub goal: DVector<f64>,
    /// The LQR linearised about (goal, these velocities) by the model's
    /// derivatives ([`linearize_about`]) instead of about the equilibrium at
    /// the goal; `None`, the default, is the equilibrium.
    pub about_qd: Option<DVector<f64>>,
    /// The dynamics model for the design and the analytic plant.
    pub model: ModelBuilder,
    /// LQR weights.
    pub weights: LqrWeights,
    /// Where the weights come from.
    pub weight_rule: WeightRule,
    /// Clamp torques at the URDF's effort limits.
    pub saturation: bool,
    /// PID gains; `None` takes the default tuning rule.
    pub pid_gains: Option<PidGains>,
    /// The tuning rule when no gains are given.
    pub pid_tuning: PidTuning,
    /// The PID cancels gravity with the model's G(q).
    pub gravity_compensation: bool,
    /// The analytic plant's integrator (RK4 by default).
    pub integrator: Integrator,
    /// Time step of both plants (s).
    pub dt: f64,
    /// Length of each run (s).
    pub duration: f64,
    /// How MuJoCo reads the URDF (compiler settings, locks) for its plant.
    #[cfg(feature = "mujoco")]
    pub mujoco: crate::engine::mujoco::MujocoOptions,
    /// What each run keeps and writes as it goes (by default: every sample,
    /// no files).
    pub recording: Recording,
}

impl MoveSetup {
    /// The defaults for a move: `recursive`, the default weights, no saturation
    /// (as in the paper), the default PID with gravity compensation, dt = 1e-4 s
    /// (the paper's LQR has poles near −5e3 /s: dt·|λ| ≈ 0.5 keeps both RK4 and
    /// Rapier's first-order step stable), 3 s.
    pub fn new(start: DVector<f64>, goal: DVector<f64>) -> Self {
        let n = goal.len();
        MoveSetup {
            start,
            goal,
            about_qd: None,
            model: RECURSIVE,
            weights: LqrWeights::default_for(n),
            weight_rule: WeightRule::Paper,
            saturation: false,
            pid_gains: None,
            pid_tuning: PidTuning::default(),
            gravity_compensation: true,
            integrator: Integrator::Rk4,
            dt: 1e-4,
            duration: 3.0,
            #[cfg(feature = "mujoco")]
            mujoco: Default::default(),
            recording: Recording::default(),
        }
    }
}

impl MoveSetup {
    /// Replaces the weights by the arm's own about the goal
    /// ([`ArmWeights::against_damping`], from the setup's model).
    pub fn use_arm_weights(&mut self, model: &ArmModel) -> Result<(), ScenarioError> {
        let mut dynamics = self.model.build(model)?;
        let n = model.dof();
        let mut m = nalgebra::DMatrix::zeros(n, n);
        dynamics.mass_matrix(&self.goal, &mut m)?;
        let linearization = linearize_analytic(model, dynamics.as_mut(), &self.goal)?;
        let arm = ArmWeights::against_damping(model, &m, &linearization)?;
        self.weights = arm.weights;
        self.weight_rule = WeightRule::ArmScaled {
            omega: arm.omega,
            gravity_rate: arm.gravity_rate,
        };
        Ok(())
    }
}

/// The LQR about the goal and the linearisation it came from.
pub struct LqrDesign {
    /// The linearisation about (goal, 0, G(goal)), or about (goal, q̇₀).
    pub linearization: Linearization,
    /// The regulator.
    pub lqr: Lqr,
}

/// Linearises `setup.model_name` about the goal (at rest, or moving at
/// `setup.about_qd`) and solves the CARE.
pub fn design_lqr(model: &ArmModel, setup: &MoveSetup) -> Result<LqrDesign, ScenarioError> {
    let mut dynamics = setup.model.build(model)?;
    let linearization = match &setup.about_qd {
        None => linearize_analytic(model, dynamics.as_mut(), &setup.goal)?,
        Some(qd) => linearize_about(model, dynamics.as_mut(), &setup.goal, qd)?,
    };
    let mut lqr = Lqr::design(&linearization, &setup.weights)?;
    if setup.saturation {
        lqr = lqr.with_saturation(TorqueLimits::from_model(model))?;
    }
    Ok(LqrDesign { linearization, lqr })
}

/// The PID gains of the setup: its own, or the tuning rule on M(goal) and
/// the URDF damping.
pub fn pid_gains(model: &ArmModel, setup: &MoveSetup) -> Result<PidGains, ScenarioError> {
    Ok(match &setup.pid_gains {
        Some(g) => g.clone(),
        None => PidGains::tuned_with_damping(
            setup.model.build(model)?.as_mut(),
            &setup.goal,
            &damping(model),
            &setup.pid_tuning,
        )?,
    })
}

/// The PID of the setup: its gains, or the tuning rule on M(goal); under
/// the rule [`PidRule::ComputedTorque`] (the default when no gains are
/// given) the [`ComputedTorque`] law toward the goal, which cancels gravity
/// (and the rest of the dynamics) whatever `gravity_compensation` says.
pub fn pid(model: &ArmModel, setup: &MoveSetup) -> Result<Box<dyn Controller>, ScenarioError> {
    if setup.pid_gains.is_none() && setup.pid_tuning.rule == PidRule::ComputedTorque {
        let mut law = ComputedTorque::new(
            Hold(setup.goal.clone()),
            setup.model.build(model)?,
            damping(model),
            &setup.pid_tuning,
        )?;
        if setup.saturation {
            law = law.with_saturation(TorqueLimits::from_model(model))?;
        }
        return Ok(Box::new(law));
    }
    let mut pid = Pid::new(setup.goal.clone(), pid_gains(model, setup)?)?;
    if setup.gravity_compensation {
        pid = pid.with_gravity_compensation(setup.model.build(model)?)?;
    }
    if setup.saturation {
        pid = pid.with_saturation(TorqueLimits::from_model(model))?;
    }
    Ok(Box::new(pid))
}

/// A plant of the given kind for the arm.
pub fn plant(
    model: &ArmModel,
    setup: &MoveSetup,
    kind: PlantKind,
) -> Result<Box<dyn Plant>, ScenarioError> {
    Ok(match kind {
        PlantKind::Analytic => Box::new(AnalyticPlant::new(
            model,
            setup.model.build(model)?,
            setup.integrator,
        )),
        PlantKind::Rapier => Box::new(RapierPlant::new(model, EngineOptions::default())?),
        #[cfg(feature = "mujoco")]
        PlantKind::Mujoco(integrator) => {
            let options = crate::engine::mujoco::MujocoOptions {
                integrator,
                ..setup.mujoco.clone()
            };
            Box::new(crate::sim::MujocoPlant::new(model, &options)?)
        }
    })
}

/// One closed-loop run and its metrics.
#[derive(Debug, Clone)]
pub struct Run {
    /// The plant.
    pub plant: PlantKind,
    /// The controller (or a label such as "printed-k").
    pub controller: String,
    /// The samples kept: every one, or the figure decimation when the
    /// setup's [`Recording`] asks for it.
    pub trajectory: Trajectory,
    /// Its metrics over every sample, with J about the goal under the
    /// setup's weights.
    pub metrics: RunMetrics,
    /// The joint limits it passes.
    pub violations: Vec<LimitViolation>,
    /// The CSV it streamed, if the setup's [`Recording`] asks for one.
    pub csv: Option<PathBuf>,
    /// The number of samples of the run (the trajectory keeps them all, or
    /// fewer when decimated).
    pub samples: usize,
}

/// Runs `controller` on a fresh plant of `kind` from rest at the start.
pub fn run_move(
    model: &ArmModel,
    setup: &MoveSetup,
    kind: PlantKind,
    label: &str,
    controller: &mut dyn Controller,
    u_eq: &DVector<f64>,
) -> Result<Run, ScenarioError> {
    let samples = setup.recording.samples(setup.dt, setup.duration)?;
    let mut plant = plant(model, setup, kind)?;
    let start = State::at_rest(setup.start.clone());
    let mut recorder = MoveRecorder::new(
        &setup.recording,
        samples,
        (kind.name(), label),
        &setup.start,
        &setup.goal,
        MetricsRecorder::new(&setup.start, &setup.goal, &setup.weights, u_eq)?,
        LimitMonitor::new(model, kind.name(), label),
    )?;
    run_into(
        plant.as_mut(),
        controller,
        &start,
        setup.dt,
        setup.duration,
        &mut recorder,
    )?;
    let (recorded, metrics, limits) = recorder.finish()?;
    Ok(Run {
        plant: kind,
        controller: label.to_string(),
        trajectory: recorded.trajectory,
        metrics: metrics.finish()?,
        violations: limits.violations(),
        csv: recorded.csv,
        samples,
    })
}

/// Every plant × controller combination of a move, the LQR designed once
/// (and only when it runs). A run that diverges is reported with its
/// controller's fastest closed-loop pole and a time step that would
/// resolve it.
pub fn run_moves(
    model: &ArmModel,
    setup: &MoveSetup,
    plants: &[PlantKind],
    controllers: &[ControllerKind],
) -> Result<Vec<Run>, ScenarioError> {
    let design = controllers
        .contains(&ControllerKind::Lqr)
        .then(|| design_lqr(model, setup))
        .transpose()?;
    let u_eq = match &design {
        Some(d) => d.linearization.u_eq.clone(),
        None => {
            let mut u_eq = DVector::zeros(model.dof());
            setup.model.build(model)?.gravity(&setup.goal, &mut u_eq)?;
            u_eq
        }
    };
    let combinations: Vec<(PlantKind, ControllerKind)> = plants
        .iter()
        .flat_map(|&p| controllers.iter().map(move |&c| (p, c)))
        .collect();
    // Each run has its own plant and controller: in parallel, in order.
    let results: Vec<Result<Run, ScenarioError>> = combinations
        .par_iter()
        .map(|&(p, c)| {
            let mut lqr = match (c, &design) {
                (ControllerKind::Pid, _) => None,
                (ControllerKind::Lqr, Some(d)) => Some(d.lqr.clone()),
                (ControllerKind::Lqr, None) => Some(design_lqr(model, setup)?.lqr),
            };
            let result = match lqr.as_mut() {
                Some(lqr) => run_move(model, setup, p, c.name(), lqr, &u_eq),
                None => run_move(
                    model,
                    setup,
                    p,
                    c.name(),
                    pid(model, setup)?.as_mut(),
                    &u_eq,
                ),
            };
            result.map_err(|e| match e {
                ScenarioError::Sim(
                    source @ (SimError::Diverged { .. } | SimError::RanAway { .. }),
                ) => match fastest_pole(model, setup, c) {
                    Ok(fastest_pole) => ScenarioError::Diverged {
                        plant: p.name(),
                        controller: c.name().to_string(),
                        source,
                        fastest_pole,
                        dt: setup.dt,
                        suggested_dt: 0.25 / fastest_pole,
                    },
                    Err(other) => other,
                },
                other => other,
            })
        })
        .collect();
    results.into_iter().collect()
}

/// The metrics of runs as `metrics.PLANT.CONTROLLER` (a JSON object of objects).
#[derive(Debug, Clone)]
pub struct MetricsTable<'a>(pub &'a [Run]);

impl Serialize for MetricsTable<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut table: serde_json::Map<String, serde_json::Value> = serde_json::Map::new();
        for run in self.0 {
            let plant = table
                .entry(run.plant.name())
                .or_insert_with(|| serde_json::Value::Object(Default::default()));
            if let serde_json::Value::Object(p) = plant {
                let metrics =
                    serde_json::to_value(&run.metrics).map_err(serde::ser::Error::custom)?;
                p.insert(run.controller.clone(), metrics);
            }
        }
        table.serialize(s)
    }
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// An LQR design as `armcheck lqr` reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LqrReport {
    /// The goal (equilibrium) joint positions.
    pub goal_q: Vec<f64>,
    /// The joint velocities linearised about: zeros at an equilibrium
    /// (`--about Q,QD` sets them).
    pub about_qd: Vec<f64>,
    /// u* = G(q*), or RNEA(q₀, q̇₀, 0) + D q̇₀ about a moving state.
    pub u_eq: Vec<f64>,
    /// The dynamics model linearised.
    pub model: &'static str,
    /// diag Q.
    #[serde(rename = "Q_diag")]
    pub q_diag: Vec<f64>,
    /// diag R.
    #[serde(rename = "R_diag")]
    pub r_diag: Vec<f64>,
    /// State matrix, rows.
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    /// Input matrix, rows.
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    /// The gain, rows.
    #[serde(rename = "K")]
    pub k: Vec<Vec<f64>>,
    /// Closed-loop poles (re, im).
    pub poles: Vec<[f64; 2]>,
    /// CARE residual.
    pub care_residual: f64,
    /// CARE residual relative to the terms' scale.
    pub care_relative_residual: f64,
    /// Whether torques are clamped at the effort limits.
    pub saturation: bool,
}

impl LqrReport {
    /// The report of `design`, made for `setup`.
    pub fn new(setup: &MoveSetup, design: &LqrDesign) -> Self {
        let care = design.lqr.care();
        LqrReport {
            goal_q: setup.goal.iter().copied().collect(),
            about_qd: design.linearization.qd_eq.iter().copied().collect(),
            u_eq: design.linearization.u_eq.iter().copied().collect(),
            model: setup.model.name(),
            q_diag: setup.weights.q.diagonal().iter().copied().collect(),
            r_diag: setup.weights.r.diagonal().iter().copied().collect(),
            a: rows(&design.linearization.a),
            b: rows(&design.linearization.b),
            k: rows(design.lqr.gain()),
            poles: care.poles.iter().map(|p| [p.re, p.im]).collect(),
            care_residual: care.residual,
            care_relative_residual: care.relative_residual,
            saturation: setup.saturation,
        }
    }
}

/// The gains a move's controllers use: the LQR's K and the PID's Kp, Ki, Kd,
/// with the tuning rule's ω and ζ when the rule made them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gains {
    /// The LQR gain K (n × 2n), rows.
    pub k: Vec<Vec<f64>>,
    /// The diagonal of the PID's Kp: each joint's own proportional gain.
    pub kp: Vec<f64>,
    /// The diagonal of the PID's Ki.
    pub ki: Vec<f64>,
    /// The diagonal of the PID's Kd.
    pub kd: Vec<f64>,
    /// The PID's Kp (n × n), rows: diagonal for given gains and the
    /// per-joint rule, full under the decoupled rule.
    pub kp_matrix: Vec<Vec<f64>>,
    /// The PID's Ki (n × n), rows.
    pub ki_matrix: Vec<Vec<f64>>,
    /// The PID's Kd (n × n), rows.
    pub kd_matrix: Vec<Vec<f64>>,
    /// Where the PID's gains come from: `decoupled` or `per-joint` (the
    /// tuning rule's shape, [`PidRule`]) or `given`; None without a PID.
    pub pid_rule: Option<&'static str>,
    /// The tuning rule's ω (rad/s); None when the gains were given.
    pub pid_omega: Option<f64>,
    /// The tuning rule's ζ; None when the gains were given.
    pub pid_zeta: Option<f64>,
    /// Each joint's PID loop taken alone with M_ii(goal) and its URDF
    /// damping: natural frequency (rad/s).
    pub pid_joint_omega: Vec<f64>,
    /// The same loops' damping ratios.
    pub pid_joint_zeta: Vec<f64>,
    /// The joints (numbered from 1) whose URDF damping exceeds the rule's
    /// 2ζ M_ii ω: the per-joint rule gave them Kd = 0, Kp = d ω / (2ζ); the
    /// decoupled rule cancels the excess (Kd_ii < 0 there).
    pub pid_damped_joints: Vec<usize>,
}

impl Gains {
    /// The gains `setup`'s LQR and PID use on `model`.
    pub fn of(model: &ArmModel, setup: &MoveSetup) -> Result<Self, ScenarioError> {
        Self::of_controllers(model, setup, &[ControllerKind::Lqr, ControllerKind::Pid])
    }

    /// The gains of those of `controllers` that run; a controller that does
    /// not run has none (empty lists), and its design is not made.
    pub fn of_controllers(
        model: &ArmModel,
        setup: &MoveSetup,
        controllers: &[ControllerKind],
    ) -> Result<Self, ScenarioError> {
        let k = if controllers.contains(&ControllerKind::Lqr) {
            rows(design_lqr(model, setup)?.lqr.gain())
        } else {
            Vec::new()
        };
        let runs_pid = controllers.contains(&ControllerKind::Pid);
        let none = nalgebra::DMatrix::zeros(0, 0);
        let g = if runs_pid {
            pid_gains(model, setup)?
        } else {
            PidGains {
                kp: none.clone(),
                ki: none.clone(),
                kd: none,
            }
        };
        let rule = runs_pid && setup.pid_gains.is_none();
        let (mut omega, mut zeta, mut damped) = (Vec::new(), Vec::new(), Vec::new());
        if runs_pid {
            let n = model.dof();
            let mut m = nalgebra::DMatrix::zeros(n, n);
            setup.model.build(model)?.mass_matrix(&setup.goal, &mut m)?;
            let d = damping(model);
            let (w, z) = g.joint_loops(&m, &d);
            omega = w.iter().copied().collect();
            zeta = z.iter().copied().collect();
            let PidTuning {
                omega: w, zeta: z, ..
            } = setup.pid_tuning;
            if rule {
                damped = (0..n)
                    .filter(|&i| d[i] > 2.0 * z * m[(i, i)] * w)
                    .map(|i| i + 1)
                    .collect();
            }
        }
        let diagonal = |m: &nalgebra::DMatrix<f64>| m.diagonal().iter().copied().collect();
        Ok(Gains {
            k,
            kp: diagonal(&g.kp),
            ki: diagonal(&g.ki),
            kd: diagonal(&g.kd),
            kp_matrix: rows(&g.kp),
            ki_matrix: rows(&g.ki),
            kd_matrix: rows(&g.kd),
            pid_rule: runs_pid.then_some(if rule {
                setup.pid_tuning.rule.name()
            } else {
                "given"
            }),
            pid_omega: rule.then_some(setup.pid_tuning.omega),
            pid_zeta: rule.then_some(setup.pid_tuning.zeta),
            pid_joint_omega: omega,
            pid_joint_zeta: zeta,
            pid_damped_joints: damped,
        })
    }

    /// The gains as text: K's rows, then Kp, Ki, Kd (of the controllers
    /// that have gains).
    pub fn text(&self) -> String {
        let row = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut t = String::new();
        if !self.k.is_empty() {
            t += "LQR K:\n";
            for r in &self.k {
                t += &format!("  [{}]\n", row(r));
            }
        }
        if !self.kp.is_empty() {
            let scheduled = self.pid_rule == Some(PidRule::ComputedTorque.name());
            let decoupled = scheduled || self.pid_rule == Some(PidRule::Decoupled.name());
            t += &format!(
                "PID{}: {}Kp [{}], Ki [{}], Kd [{}]\n",
                match (self.pid_omega, self.pid_zeta) {
                    (Some(w), Some(z)) if scheduled => format!(
                        " (computed torque τ = ID(q, q̇, ω² e + ω³/ratio ∫e − 2ζω q̇) + D q̇: the decoupled gains scheduled with M(q); at the goal Kp = ω² M(goal), Kd = 2ζω M(goal) − D, Ki = Kp ω / ratio; ω = {w} rad/s, ζ = {z})"
                    ),
                    (Some(w), Some(z)) if decoupled => format!(
                        " (decoupled rule Kp = ω² M(goal), Kd = 2ζω M(goal) − D, Ki = Kp ω / ratio; ω = {w} rad/s, ζ = {z})"
                    ),
                    (Some(w), Some(z)) => format!(" (rule ω = {w} rad/s, ζ = {z})"),
                    _ => " (given)".to_string(),
                },
                if decoupled {
                    "diagonals (the full matrices are gains.kp_matrix, ki_matrix, kd_matrix in --json) "
                } else {
                    ""
                },
                row(&self.kp),
                row(&self.ki),
                row(&self.kd)
            );
        }
        if !self.pid_damped_joints.is_empty() {
            t += &format!(
                "PID joints {:?}: their URDF damping exceeds 2ζ M ω, so {}; each joint alone: ω [{}] rad/s, ζ [{}]\n",
                self.pid_damped_joints,
                if self.pid_rule != Some(PidRule::PerJoint.name()) {
                    "Kd cancels the excess (Kd_ii < 0)"
                } else {
                    "Kd = 0 and Kp = d ω / (2ζ)"
                },
                row(&self.pid_joint_omega),
                row(&self.pid_joint_zeta)
            );
        }
        t
    }
}

/// A move's LQR weights as `armcheck simulate` reports them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WeightsReport {
    /// Where they come from (`rule`: `paper`, `given` or `arm-scaled`, the
    /// last with `omega` and `gravity_rate`).
    #[serde(flatten)]
    pub rule: WeightRule,
    /// diag Q.
    #[serde(rename = "Q_diag")]
    pub q_diag: Vec<f64>,
    /// R, rows (not diagonal under the arm's rule: M(goal)⁻²).
    #[serde(rename = "R")]
    pub r: Vec<Vec<f64>>,
}

impl WeightsReport {
    /// The weights of `setup`.
    pub fn new(setup: &MoveSetup) -> Self {
        WeightsReport {
            rule: setup.weight_rule,
            q_diag: setup.weights.q.diagonal().iter().copied().collect(),
            r: rows(&setup.weights.r),
        }
    }
}

/// A move's runs and the files written of them, as `armcheck simulate` reports it.
#[derive(Debug, Clone, Serialize)]
pub struct SimulateReport<'a> {
    /// Start joint positions.
    pub from: Vec<f64>,
    /// Goal joint positions.
    pub to: Vec<f64>,
    /// Time step (s).
    pub dt: f64,
    /// Run length (s).
    pub duration: f64,
    /// Whether torques were clamped.
    pub saturation: bool,
    /// `metrics.PLANT.CONTROLLER`.
    pub metrics: MetricsTable<'a>,
    /// The gains used.
    pub gains: Gains,
    /// The LQR weights and where they come from (`None` when no LQR runs).
    pub weights: Option<WeightsReport>,
    /// How the time step was chosen.
    pub step: StepChoice,
    /// The CSV stride: every `every`-th sample is written (`None` without files).
    pub every: Option<usize>,
    /// The files written.
    pub files: Vec<String>,
    /// Every joint limit a run exceeds.
    pub limit_violations: Vec<LimitViolation>,
}

impl<'a> SimulateReport<'a> {
    /// The report of `runs` of `setup`, designed with `gains`, its step
    /// chosen as `step`, its CSVs written every `every`-th sample.
    pub fn new(
        setup: &MoveSetup,
        runs: &'a [Run],
        gains: Gains,
        step: StepChoice,
        every: Option<usize>,
        files: &[std::path::PathBuf],
    ) -> Self {
        SimulateReport {
            limit_violations: limit_violations(runs),
            from: setup.start.iter().copied().collect(),
            to: setup.goal.iter().copied().collect(),
            dt: setup.dt,
            duration: setup.duration,
            saturation: setup.saturation,
            metrics: MetricsTable(runs),
            weights: (!gains.k.is_empty()).then(|| WeightsReport::new(setup)),
            gains,
            step,
            every,
            files: files.iter().map(|f| f.display().to_string()).collect(),
        }
    }
}

/// Every joint limit (position, velocity, effort) that the runs exceed.
pub fn limit_violations(runs: &[Run]) -> Vec<LimitViolation> {
    runs.iter()
        .flat_map(|r| r.violations.iter().cloned())
        .collect()
}
