//! `armcheck simulate` in one call: the move's setup from the options
//! (LQR weights, model, PID gains or tuning rule), the time step chosen,
//! every plant × controller run (streamed into `--out` when given), the
//! files written, and the report with its text; and `simulate --follow`
//! in one call ([`follow`]).

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

use super::csv::CsvFolder;
use super::runs::{WriteError, write_runs};
use super::{OutputDir, OutputError};
use crate::control::{ControlError, LqrWeights, PidGains, PidRule};
use crate::model::{ArmModel, WrongLength};
use crate::number::columns;
use crate::paper;
use crate::registry::{self, ModelBuilder, RegistryError};
use crate::scenario::follow::{
    FollowError, FollowReport, FollowRun, ReferenceTrajectory, run_follow,
};
use crate::scenario::{
    ControllerKind, Gains, MoveSetup, PlantKind, ProgressHook, Recording, Run, ScenarioError,
    SimulateReport, StepChoice, WeightRule, choose_step, csv_stride, run_moves,
};
use crate::sim::SimError;

/// Why a move could not be set up, run or written. Each variant's text is
/// its cause's; [`SimulateError::into_source`] gives the cause itself.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimulateError {
    /// Options that do not go together or are out of range (named by
    /// their command-line flags).
    #[error("{0}")]
    Usage(String),
    /// A vector of the wrong length.
    #[error(transparent)]
    Length(#[from] WrongLength),
    /// The dynamics model's name.
    #[error(transparent)]
    Registry(#[from] RegistryError),
    /// The PID gains.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The design or a run.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The run's length at the time step.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The output folder.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The files of the runs.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// The reference of `--follow`.
    #[error(transparent)]
    Follow(#[from] FollowError),
}

impl SimulateError {
    /// The cause itself (a usage error as its message), for a caller that
    /// tells errors apart by their type.
    pub fn into_source(self) -> Box<dyn std::error::Error + Send + Sync> {
        match self {
            SimulateError::Usage(m) => m.into(),
            SimulateError::Length(e) => e.into(),
            SimulateError::Registry(e) => e.into(),
            SimulateError::Control(e) => e.into(),
            SimulateError::Scenario(e) => e.into(),
            SimulateError::Sim(e) => e.into(),
            SimulateError::Output(e) => e.into(),
            SimulateError::Write(e) => e.into(),
            SimulateError::Follow(e) => e.into(),
        }
    }
}

/// How the LQR is designed (`--q-diag`, `--r-diag`, `--model`,
/// `--saturation`); shared by `simulate` and `lqr`.
#[derive(Debug, Clone)]
pub struct DesignOptions {
    /// diag Q, 2n values: positions then velocities (default: the paper's
    /// for 3 joints).
    pub q_diag: Option<Vec<f64>>,
    /// diag R, n values (default: ones).
    pub r_diag: Option<Vec<f64>>,
    /// Dynamics model for the linearisation and the analytic plant.
    pub model: String,
    /// Clamp torques at the URDF's effort limits.
    pub saturation: bool,
}

impl Default for DesignOptions {
    fn default() -> Self {
        DesignOptions {
            q_diag: None,
            r_diag: None,
            model: "recursive".into(),
            saturation: false,
        }
    }
}

impl DesignOptions {
    fn weights(&self, n: usize) -> Result<LqrWeights, SimulateError> {
        let mut w = match &self.q_diag {
            None => LqrWeights::default_for(n),
            Some(v) if v.len() == 2 * n => LqrWeights::diagonal(v, &vec![1.0; n]),
            Some(v) => {
                return Err(SimulateError::Usage(format!(
                    "--q-diag has {} values; 2 × {n} are needed",
                    v.len()
                )));
            }
        };
        if let Some(r) = &self.r_diag {
            if r.len() != n {
                return Err(SimulateError::Usage(format!(
                    "--r-diag has {} values; {n} are needed",
                    r.len()
                )));
            }
            w.r = DMatrix::from_diagonal(&DVector::from_vec(r.clone()));
        }
        Ok(w)
    }

    /// The move's setup, its model found among `registry` (the registry
    /// with MuJoCo read as `--mujoco-compiler` says).
    pub fn setup(
        &self,
        model: &ArmModel,
        start: DVector<f64>,
        goal: DVector<f64>,
        registry: &[ModelBuilder],
    ) -> Result<MoveSetup, SimulateError> {
        let mut setup = MoveSetup::new(start, goal);
        setup.weights = self.weights(model.dof())?;
        if self.q_diag.is_some() || self.r_diag.is_some() {
            setup.weight_rule = WeightRule::Given;
        }
        setup.model = registry::by_name_in(registry, &self.model)?;
        setup.saturation = self.saturation;
        Ok(setup)
    }
}

/// The PID's gains (`--kp`, `--ki`, `--kd`: all three or none) or its
/// tuning rule (`--pid-omega`, `--pid-zeta`, `--pid-rule`).
#[derive(Debug, Clone, Default)]
pub struct PidOptions {
    /// Proportional gains per joint.
    pub kp: Option<Vec<f64>>,
    /// Integral gains per joint.
    pub ki: Option<Vec<f64>>,
    /// Derivative gains per joint.
    pub kd: Option<Vec<f64>>,
    /// Natural frequency ω of the tuning rule (rad/s).
    pub omega: Option<f64>,
    /// Damping ratio ζ of the tuning rule.
    pub zeta: Option<f64>,
    /// The tuning rule's shape.
    pub rule: Option<PidRule>,
}

/// What `armcheck simulate` runs besides the setup.
#[derive(Debug, Clone)]
pub struct SimulateOptions {
    /// The plants, in order.
    pub plants: Vec<PlantKind>,
    /// The controllers, in order.
    pub controllers: Vec<ControllerKind>,
    /// Time step of the plants (s; the chosen step may be smaller).
    pub dt: f64,
    /// Length of the run (s).
    pub duration: f64,
    /// The PID's gains or tuning.
    pub pid: PidOptions,
    /// How MuJoCo's plant reads the URDF.
    #[cfg(feature = "mujoco")]
    pub mujoco: crate::engine::mujoco::MujocoOptions,
    /// Write CSV runs and SVG figures into this folder.
    pub out_dir: Option<PathBuf>,
    /// Write every N-th sample of each run to its CSV (default: the stride
    /// that keeps the move's CSVs within about 10 MB).
    pub every: Option<usize>,
    /// Keep a figure decimation of each run instead of every sample (the
    /// command's choice: runs of any length in bounded memory).
    pub decimate: bool,
    /// Told as the runs advance.
    pub progress: Option<ProgressHook>,
}

/// `word` as a list of kinds: one of `all`'s names, or `both`; `what`
/// names the option in the error.
fn kinds<T: Copy>(word: &str, what: &str, all: [(&str, T); 2]) -> Result<Vec<T>, SimulateError> {
    match word {
        "both" => Ok(all.iter().map(|(_, k)| *k).collect()),
        w => all
            .iter()
            .find(|(n, _)| *n == w)
            .map(|(_, k)| vec![*k])
            .ok_or_else(|| {
                SimulateError::Usage(format!(
                    "--{what} is {}, {} or both, not '{w}'",
                    all[0].0, all[1].0
                ))
            }),
    }
}

/// `--plant`: `analytic`, `rapier` or `both` (MuJoCo's plant is the
/// caller's: it needs its reading options).
pub fn plant_kinds(word: &str) -> Result<Vec<PlantKind>, SimulateError> {
    kinds(
        word,
        "plant",
        [
            ("analytic", PlantKind::Analytic),
            ("rapier", PlantKind::Rapier),
        ],
    )
}

/// `--controller`: `lqr`, `pid` or `both`.
pub fn controller_kinds(word: &str) -> Result<Vec<ControllerKind>, SimulateError> {
    kinds(
        word,
        "controller",
        [("lqr", ControllerKind::Lqr), ("pid", ControllerKind::Pid)],
    )
}

/// A finished move: its setup as run, its runs, and what was written.
#[derive(Debug)]
pub struct Simulated {
    /// The setup, its time step the chosen one.
    pub setup: MoveSetup,
    /// Every plant × controller run, in order.
    pub runs: Vec<Run>,
    /// The gains used.
    pub gains: Gains,
    /// How the time step was chosen.
    pub step: StepChoice,
    /// The CSV stride (`None` without files).
    pub every: Option<usize>,
    /// The files written.
    pub files: Vec<PathBuf>,
}

impl Simulated {
    /// `armcheck simulate --json`'s document.
    pub fn report(&self) -> SimulateReport<'_> {
        SimulateReport::new(
            &self.setup,
            &self.runs,
            self.gains.clone(),
            self.step.clone(),
            self.every,
            &self.files,
        )
    }

    /// `armcheck simulate`'s text for `model`'s arm.
    pub fn text(&self, model: &ArmModel) -> String {
        let setup = &self.setup;
        let report = self.report();
        let mut t = format!(
            "move [{}] → [{}], dt {} s, {} s\n",
            columns(setup.start.as_slice()),
            columns(setup.goal.as_slice()),
            setup.dt,
            setup.duration
        );
        if report.weights.is_some() {
            t += &format!("LQR weights: {}\n", setup.weight_rule.text());
        }
        t += &format!("{}\n", self.step.text());
        if let Some(n) = self.every {
            t += &format!("CSV: every {n}-th sample of each run (and the last)\n");
        }
        t += &format!(
            "{:<9} {:<5} {:>6} {:>12} {:>12} {:>14}\n",
            "plant", "ctrl", "joint", "settling s", "overshoot %", "peak τ or f"
        );
        for r in &self.runs {
            for (j, m) in r.metrics.joints.iter().enumerate() {
                let unit = if model.joints()[j].kind.is_rotational() {
                    "N·m"
                } else {
                    "N"
                };
                t += &format!(
                    "{:<9} {:<5} {:>6} {:>12} {:>12} {:>10.3} {unit}\n",
                    r.plant.name(),
                    r.controller,
                    j + 1,
                    match m.settling_time_s {
                        Some(v) => format!("{v:.3}"),
                        None if m.step == 0.0 => "no move".into(),
                        None => "never".into(),
                    },
                    m.overshoot_pct.map_or("—".into(), |v| format!("{v:.2}")),
                    m.peak_torque_nm
                );
            }
        }
        for v in &report.limit_violations {
            t += &format!("{}\n", v.text());
        }
        t += &self.gains.text();
        for f in &self.files {
            t += &format!("wrote {}\n", f.display());
        }
        t
    }
}

/// What each run records: the decimation as asked, the CSVs streamed into
/// `staged` every `every`-th sample.
fn recording(options: &SimulateOptions, staged: Option<&OutputDir>, every: usize) -> Recording {
    Recording {
        decimate: options.decimate,
        csv: staged.map(|dir| {
            CsvFolder {
                dir: dir.staging().to_path_buf(),
                every,
            }
            .into()
        }),
        progress: options.progress.clone(),
    }
}

/// Applies the PID options to `setup`.
pub fn apply_pid(
    model: &ArmModel,
    pid: &PidOptions,
    setup: &mut MoveSetup,
) -> Result<(), SimulateError> {
    let gain = |v: &Vec<f64>, what: &str| -> Result<DVector<f64>, SimulateError> {
        model.check_len(what, v.len())?;
        Ok(DVector::from_vec(v.clone()))
    };
    setup.pid_gains = match (&pid.kp, &pid.ki, &pid.kd) {
        (Some(p), Some(i), Some(d)) => Some(PidGains::per_joint(
            &gain(p, "--kp")?,
            &gain(i, "--ki")?,
            &gain(d, "--kd")?,
        )?),
        (None, None, None) => None,
        _ => {
            return Err(SimulateError::Usage(
                "give all of --kp, --ki and --kd, or none".into(),
            ));
        }
    };
    for (flag, value) in [("--pid-omega", pid.omega), ("--pid-zeta", pid.zeta)] {
        if let Some(v) = value {
            if !(v.is_finite() && v > 0.0) {
                return Err(SimulateError::Usage(format!(
                    "{flag} {v}: must be a positive finite number"
                )));
            }
            if setup.pid_gains.is_some() {
                return Err(SimulateError::Usage(format!(
                    "{flag} tunes the PID rule; it cannot go with --kp, --ki, --kd"
                )));
            }
        }
    }
    if let Some(rule) = pid.rule {
        if setup.pid_gains.is_some() {
            return Err(SimulateError::Usage(
                "--pid-rule shapes the PID rule; it cannot go with --kp, --ki, --kd".into(),
            ));
        }
        setup.pid_tuning.rule = rule;
    }
    if let Some(w) = pid.omega {
        setup.pid_tuning.omega = w;
    }
    if let Some(z) = pid.zeta {
        setup.pid_tuning.zeta = z;
    }
    Ok(())
}

/// `armcheck simulate`: the move from `setup` (built by
/// [`DesignOptions::setup`]) under `options`: the PID's gains or tuning,
/// the paper's or the arm's weights unless given, the time step chosen,
/// the runs (streamed into `options.out_dir` when given) and their files.
pub fn simulate(
    model: &ArmModel,
    mut setup: MoveSetup,
    options: &SimulateOptions,
) -> Result<Simulated, SimulateError> {
    setup.dt = options.dt;
    setup.duration = options.duration;
    apply_pid(model, &options.pid, &mut setup)?;
    #[cfg(feature = "mujoco")]
    {
        setup.mujoco = options.mujoco.clone();
    }
    let controllers = &options.controllers;
    if setup.weight_rule == WeightRule::Paper {
        paper::default_weights(model, &mut setup)?;
    }
    let step = choose_step(model, &setup, controllers)?;
    setup.dt = step.dt;
    let staged = options.out_dir.as_deref().map(OutputDir::new).transpose()?;
    setup.recording = recording(options, staged.as_ref(), 1);
    let samples = setup.recording.samples(setup.dt, setup.duration)?;
    let runs_in_all = options.plants.len() * controllers.len();
    let every = staged.as_ref().map(|_| {
        options
            .every
            .unwrap_or_else(|| csv_stride(runs_in_all, samples, model.dof()))
    });
    setup.recording = recording(options, staged.as_ref(), every.unwrap_or(1));
    let runs = run_moves(model, &setup, &options.plants, controllers)?;
    let files = match staged {
        Some(dir) => write_runs(dir, model, &setup, &runs)?,
        None => Vec::new(),
    };
    let gains = Gains::of_controllers(model, &setup, controllers)?;
    Ok(Simulated {
        setup,
        runs,
        gains,
        step,
        every,
        files,
    })
}

/// What `armcheck simulate --follow` runs besides the reference and the
/// setup.
#[derive(Debug, Clone)]
pub struct FollowOptions {
    /// The plants, in order.
    pub plants: Vec<PlantKind>,
    /// Time step of the plants (s).
    pub dt: f64,
    /// Length of the run (s; default, and at most, the reference's span).
    pub duration: Option<f64>,
    /// The computed-torque law's natural frequency ω (rad/s; default the
    /// PID tuning's).
    pub omega: Option<f64>,
    /// Its damping ratio ζ (default the PID tuning's).
    pub zeta: Option<f64>,
    /// How MuJoCo's plant reads the URDF.
    #[cfg(feature = "mujoco")]
    pub mujoco: crate::engine::mujoco::MujocoOptions,
    /// Write each plant's run as `run_PLANT_follow.csv` into this folder.
    pub out_dir: Option<PathBuf>,
    /// Keep every N-th sample of each run (default: the stride that keeps
    /// the runs' CSVs within about 10 MB).
    pub every: Option<usize>,
}

/// A finished `simulate --follow`: the setup and reference as run, each
/// plant's run, and what was written.
#[derive(Debug)]
pub struct Followed {
    /// The setup, from the reference's first to its last sample.
    pub setup: MoveSetup,
    /// The reference followed.
    pub reference: ReferenceTrajectory,
    /// Each plant's run, in order.
    pub runs: Vec<FollowRun>,
    /// The sample stride of the runs.
    pub every: usize,
    /// The files written.
    pub files: Vec<PathBuf>,
}

impl Followed {
    /// `armcheck simulate --follow --json`'s document.
    pub fn report(&self) -> FollowReport {
        FollowReport::new(
            &self.setup,
            &self.reference,
            &self.runs,
            self.every,
            &self.files,
        )
    }
}

/// `armcheck simulate --follow`: `reference` tracked by the computed-torque
/// law on each plant, from `setup` (built by [`DesignOptions::setup`] from
/// the reference's first to its last sample), the runs written into
/// `options.out_dir` when given.
pub fn follow(
    model: &ArmModel,
    reference: ReferenceTrajectory,
    mut setup: MoveSetup,
    options: &FollowOptions,
) -> Result<Followed, SimulateError> {
    let tuning = PidOptions {
        omega: options.omega,
        zeta: options.zeta,
        ..PidOptions::default()
    };
    apply_pid(model, &tuning, &mut setup)?;
    setup.dt = options.dt;
    setup.duration = match options.duration {
        Some(d) if d > reference.span() * (1.0 + 1e-12) => {
            return Err(FollowError::TooLong {
                file: reference.file.clone(),
                span: reference.span(),
                duration: d,
            }
            .into());
        }
        Some(d) => d,
        None => reference.span(),
    };
    #[cfg(feature = "mujoco")]
    {
        setup.mujoco = options.mujoco.clone();
    }
    let staged = options.out_dir.as_deref().map(OutputDir::new).transpose()?;
    let samples = crate::sim::runner::samples(
        setup.dt,
        setup.duration,
        crate::sim::MAX_STEPS,
        "the run's time",
    )?;
    let every = options
        .every
        .unwrap_or_else(|| csv_stride(options.plants.len(), samples, model.dof()));
    let runs = run_follow(model, &setup, &reference, &options.plants, every)?;
    let mut files = Vec::new();
    if let Some(dir) = staged {
        for r in &runs {
            r.trajectory
                .write_csv(dir.file(&format!("run_{}_follow.csv", r.plant.name())))
                .map_err(WriteError::from)?;
        }
        files = dir.finish()?;
    }
    Ok(Followed {
        setup,
        reference,
        runs,
        every,
        files,
    })
}
