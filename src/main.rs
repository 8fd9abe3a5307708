//! The `armcheck` command line: parses arguments, calls the library, prints.
//! With `--json` every command prints exactly one JSON document on stdout.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod cli;

use clap::{Args, CommandFactory, Parser, Subcommand};
use nalgebra::{DMatrix, DVector, Vector3};
use serde::Serialize;
use serde_json::json;

use armcheck::audit::equations::Equations;
use armcheck::audit::{self, AuditOptions, Verdict};
use armcheck::control::{LqrWeights, PidGains};
use armcheck::crosscheck::{self, TermOptions};
use armcheck::dynamics::ModelBuilder;
use armcheck::kinematics::ToolFrame;
use armcheck::model::ArmSummary;
use armcheck::models::{self, ModelTerms};
use armcheck::number::{self, Num, sig};
use armcheck::paper::{self, Branch, experiment, position_ik, report};
use armcheck::scenario::{
    ControllerKind, CsvFolder, Gains, LqrReport, MoveSetup, PlantKind, Recording, SimulateReport,
    WeightRule, choose_step, csv_stride, design_lqr, limit_violations, run_moves, write_runs,
};
use armcheck::sim::output::{OutputDir, OutputError};
use armcheck::{ArmModel, LoadOptions};

pub(crate) type Failure = Box<dyn std::error::Error>;

#[derive(Parser)]
#[command(
    name = "armcheck",
    version,
    about = "Cross-check the dynamics of a robot arm described in URDF"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The arm: a URDF and how to read it.
#[derive(Args)]
pub(crate) struct Arm {
    /// The URDF file.
    urdf: PathBuf,
    /// Tip link: the chain is root → LINK (default: the leaf ending the longest chain of moving joints).
    #[arg(long, value_name = "LINK")]
    tip: Option<String>,
    /// Gravity in the root frame, m/s² (default 0,0,-9.81).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
    gravity: Option<Vector3<f64>>,
    /// Lock a moving joint off the chain at a position, rad or m for a prismatic joint (repeatable), e.g. --lock finger_joint=0.02.
    #[arg(long = "lock", value_name = "JOINT=VALUE", value_parser = parse_lock)]
    locks: Vec<(String, f64)>,
    /// Give moving links without <inertial> a small default (1e-3 kg, 1e-6 kg·m²) instead of failing.
    #[arg(long)]
    allow_missing_inertial: bool,
}

impl Arm {
    pub(crate) fn load(&self) -> Result<ArmModel, Failure> {
        let mut options = LoadOptions {
            tip: self.tip.clone(),
            allow_missing_inertial: self.allow_missing_inertial,
            locks: self.locks.clone(),
            ..LoadOptions::default()
        };
        if let Some(g) = self.gravity {
            options.gravity = g;
        }
        Ok(ArmModel::from_urdf_file(&self.urdf, &options)?)
    }
}

/// The goal of a design: a tool position or joint positions.
#[derive(Args)]
#[group(required = true, multiple = false)]
struct Goal {
    /// Goal tool position in the root frame, in metres, solved by IK.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
    goal: Option<Vector3<f64>>,
    /// Goal joint positions (rad, or m for prismatic joints).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    goal_q: Option<Joints>,
}

/// How the LQR is designed.
#[derive(Args)]
struct Design {
    /// diag Q, 2n values: positions then velocities (default: the paper's for 3 joints).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    q_diag: Option<Joints>,
    /// diag R, n values (default: ones).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
    r_diag: Option<Joints>,
    /// Dynamics model for the linearisation and the analytic plant.
    #[arg(long, default_value = "recursive")]
    model: String,
    /// Clamp torques at the URDF's effort limits.
    #[arg(long)]
    saturation: bool,
}

impl Design {
    fn weights(&self, n: usize) -> Result<LqrWeights, Failure> {
        let mut w = match &self.q_diag {
            None => LqrWeights::default_for(n),
            Some(v) if v.0.len() == 2 * n => LqrWeights::diagonal(&v.0, &vec![1.0; n]),
            Some(v) => {
                return Err(
                    format!("--q-diag has {} values; 2 × {n} are needed", v.0.len()).into(),
                );
            }
        };
        if let Some(r) = &self.r_diag {
            if r.0.len() != n {
                return Err(format!("--r-diag has {} values; {n} are needed", r.0.len()).into());
            }
            w.r = DMatrix::from_diagonal(&DVector::from_vec(r.0.clone()));
        }
        Ok(w)
    }

    /// The move's setup, its model found among `registry` (the registry
    /// with MuJoCo read as `--mujoco-compiler` says).
    fn setup(
        &self,
        model: &ArmModel,
        start: DVector<f64>,
        goal: DVector<f64>,
        registry: &[ModelBuilder],
    ) -> Result<MoveSetup, Failure> {
        let mut setup = MoveSetup::new(start, goal);
        setup.weights = self.weights(model.dof())?;
        if self.q_diag.is_some() || self.r_diag.is_some() {
            setup.weight_rule = WeightRule::Given;
        }
        setup.model = models::by_name_in(registry, &self.model)?;
        setup.saturation = self.saturation;
        Ok(setup)
    }
}

#[derive(Args)]
pub(crate) struct Output {
    /// Print one JSON document on stdout instead of tables.
    #[arg(long)]
    pub(crate) json: bool,
}

/// A comma-separated joint vector, e.g. `-0.3,0.5,1.2`.
#[derive(Clone, Debug)]
struct Joints(Vec<f64>);

impl Joints {
    fn vector(&self, model: &ArmModel, what: &str) -> Result<DVector<f64>, Failure> {
        model.check_len(what, self.0.len())?;
        Ok(DVector::from_vec(self.0.clone()))
    }
}

// Parsed once per run: the size of the largest variant (simulate's options)
// costs nothing, and boxing it would only obscure the clap derive.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// The chain: joints, links, masses, inertias, warnings.
    Info {
        #[command(flatten)]
        arm: Arm,
        #[command(flatten)]
        out: Output,
    },
    /// Tool frame position (and orientation) at joint positions q.
    Fk {
        #[command(flatten)]
        arm: Arm,
        /// Joint positions, root first (rad, or m for prismatic joints).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        q: Joints,
        #[command(flatten)]
        out: Output,
    },
    /// Joint positions that put the tool at a target position.
    Ik {
        #[command(flatten)]
        arm: Arm,
        /// Target tool position in the root frame, in metres.
        #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
        target: Vector3<f64>,
        /// Elbow branch of the closed form (the paper's arm): elbow-down (Table IV) or elbow-up.
        #[arg(long, default_value = "elbow-down")]
        branch: Branch,
        /// Start of the numerical solver, in rad or m (arms without a closed form; default zeros).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        q0: Option<Joints>,
        #[command(flatten)]
        out: Output,
    },
    /// M(q), bias C(q,q̇)q̇ and gravity G(q) from one model or all.
    Dynamics {
        #[command(flatten)]
        arm: Arm,
        /// Joint positions, root first (rad, or m for prismatic joints).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        q: Joints,
        /// Joint velocities, root first (rad/s or m/s; default zero).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        qd: Option<Joints>,
        /// closed-form, paper-printed, lagrange-euler, recursive, rapier, mujoco (feature), or all.
        #[arg(long, default_value = "all")]
        model: String,
        #[command(flatten)]
        mujoco: cli::mujoco::MujocoCompiler,
        #[command(flatten)]
        out: Output,
    },
    /// Linearise about a goal and design the LQR: A, B, K, poles.
    Lqr {
        #[command(flatten)]
        arm: Arm,
        #[command(flatten)]
        goal: Goal,
        #[command(flatten)]
        design: Design,
        #[command(flatten)]
        mujoco: cli::mujoco::MujocoCompiler,
        #[command(flatten)]
        out: Output,
    },
    /// Closed-loop point-to-point move on the analytic and/or Rapier plant.
    Simulate {
        #[command(flatten)]
        arm: Arm,
        /// Start joint positions, at rest (rad, or m for prismatic joints).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints, required_unless_present = "from_xyz", conflicts_with = "from_xyz")]
        from: Option<Joints>,
        /// Goal joint positions (rad, or m for prismatic joints).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints, required_unless_present = "to_xyz", conflicts_with = "to_xyz")]
        to: Option<Joints>,
        /// Start tool position in the root frame, in metres, solved by IK.
        #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
        from_xyz: Option<Vector3<f64>>,
        /// Goal tool position in the root frame, in metres, solved by IK.
        #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
        to_xyz: Option<Vector3<f64>>,
        /// Elbow branch of the IK of --from-xyz and --to-xyz (the paper's arm).
        #[arg(long, default_value = "elbow-down")]
        branch: Branch,
        /// lqr, pid or both.
        #[arg(long, default_value = "both")]
        controller: String,
        /// analytic, rapier, both, or mujoco (feature `mujoco`).
        #[arg(long, default_value = "both")]
        plant: String,
        #[command(flatten)]
        mujoco: cli::mujoco::MujocoArgs,
        /// Time step of both plants (s).
        #[arg(long, default_value = "1e-4", allow_hyphen_values = true, value_parser = positive)]
        dt: f64,
        /// Length of the run (s).
        #[arg(long, default_value = "3", allow_hyphen_values = true, value_parser = positive)]
        duration: f64,
        /// PID gains per joint (default: the tuning rule on M(goal)); all three or none.
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        kp: Option<Joints>,
        /// See --kp.
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        ki: Option<Joints>,
        /// See --kp.
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        kd: Option<Joints>,
        /// Natural frequency ω of the PID tuning rule (rad/s; default 10).
        #[arg(long)]
        pid_omega: Option<f64>,
        /// Damping ratio ζ of the PID tuning rule (default 0.8).
        #[arg(long)]
        pid_zeta: Option<f64>,
        /// Write CSV runs and SVG figures here (streamed as the runs go).
        #[arg(long = "out", value_name = "DIR")]
        out_dir: Option<PathBuf>,
        /// Write every N-th sample of each run to its CSV (and the last); 1 writes all (default: the stride that keeps the move's CSVs within about 10 MB).
        #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = sample_stride)]
        every: Option<usize>,
        #[command(flatten)]
        design: Design,
        #[command(flatten)]
        out: Output,
    },
    /// Two readings of one robot (two files, or a file and an engine), body by body.
    Diff(cli::diff::DiffArgs),
    /// Every model against the others, and analytic against Rapier in closed loop.
    Crosscheck {
        #[command(flatten)]
        arm: Arm,
        /// Random states for the terms (1 to 1,000,000).
        #[arg(long, default_value = "200", allow_hyphen_values = true, value_parser = state_count)]
        states: usize,
        /// Seed of the states.
        #[arg(long, default_value_t = 7)]
        seed: u64,
        /// Relative tolerance of the terms.
        #[arg(long = "tol", default_value = "1e-9", allow_hyphen_values = true, value_parser = positive)]
        tolerance: f64,
        #[command(flatten)]
        mujoco: cli::mujoco::MujocoArgs,
        /// Write the figure of the closed-loop gap to the analytic plant here (SVG).
        #[arg(long = "figures", value_name = "DIR")]
        figures: Option<PathBuf>,
        #[command(flatten)]
        out: Output,
    },
    /// The paper's whole experiment: IK, audit, LQR vs printed K, LQR and PID on both plants, report.
    Reproduce {
        /// A URDF of the paper's arm form: three revolute joints with Table II's structure (default: the shipped arm).
        urdf: Option<PathBuf>,
        /// Where the report, figures and runs go.
        #[arg(long = "out", value_name = "DIR", default_value = "out/reproduce")]
        out_dir: PathBuf,
        /// Write every N-th sample of each run to its CSV (and the last); 1 writes all.
        #[arg(long, value_name = "N", default_value = "1", allow_hyphen_values = true, value_parser = sample_stride)]
        every: usize,
        /// Time step of both plants (s).
        #[arg(long, default_value = "1e-4", allow_hyphen_values = true, value_parser = positive)]
        dt: f64,
        /// Length of each run (s).
        #[arg(long, default_value = "3", allow_hyphen_values = true, value_parser = positive)]
        duration: f64,
        /// Clamp torques at the URDF's effort limits (the paper does not).
        #[arg(long)]
        saturation: bool,
        /// Print one JSON document on stdout instead of the summary.
        #[arg(long)]
        json: bool,
    },
    /// Shell completions for bash, zsh, fish, elvish or powershell, on stdout.
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Per-item verdicts (holds, holds-if, wrong) for a file of derived equations.
    Audit {
        /// The URDF (default: the paper's arm).
        urdf: Option<PathBuf>,
        /// The equations file (default: the paper's printed equations).
        #[arg(long, value_name = "FILE")]
        equations: Option<PathBuf>,
        /// Relative tolerance of "holds", of each term's scale.
        #[arg(long = "tol", default_value = "1e-6", allow_hyphen_values = true, value_parser = positive)]
        tolerance: f64,
        /// Random states per item (1 to 1,000,000).
        #[arg(long, default_value = "1000", allow_hyphen_values = true, value_parser = state_count)]
        states: usize,
        /// Seed of the random states.
        #[arg(long, default_value_t = 2024)]
        seed: u64,
        /// Reference dynamics model.
        #[arg(long, default_value = "recursive")]
        reference: String,
        /// Exit with status 3 when an item is wrong.
        #[arg(long)]
        strict: bool,
        #[command(flatten)]
        out: Output,
    },
    /// Is this URDF physically right? Inertials against geometry, units, joint conventions.
    Lint(cli::lint::LintArgs),
    /// Exact closed forms (M, C, G, b, fk) of a serial arm; `--format toml` is an equations file the audit reads.
    Derive(cli::derive::DeriveArgs),
    /// How far the URDF's models are from a measured torque log: residuals, friction, verdicts, figures.
    LogCheck(cli::log_check::LogCheckArgs),
    /// The inertial parameters and friction a measured torque log supports: base parameters, a physically consistent fit, validation.
    Identify(cli::identify::IdentifyArgs),
    /// A periodic exciting trajectory for identification within the URDF's limits: a CSV of t, q, q̇, q̈.
    Excite(cli::excite::ExciteArgs),
}

/// A finite number greater than zero (an option such as `--dt`).
fn positive(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("{v} must be positive and finite")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// The most random states a check may draw.
const MAX_STATES: usize = 1_000_000;

/// A number of random states, 1 to [`MAX_STATES`].
fn state_count(s: &str) -> Result<usize, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.fract() == 0.0 && (1.0..=MAX_STATES as f64).contains(&v) => Ok(v as usize),
        Ok(v) => Err(format!(
            "{v} states: give a whole number from 1 to {MAX_STATES}"
        )),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// `--every`: a whole number of samples, at least 1.
fn sample_stride(s: &str) -> Result<usize, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.fract() == 0.0 && v >= 1.0 && v <= usize::MAX as f64 => Ok(v as usize),
        Ok(v) => Err(format!("{v}: give a whole number of samples, 1 or more")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

fn parse_list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|v| {
            let v = v.trim();
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("'{v}' is not a finite number"))
        })
        .collect()
}

fn parse_joints(s: &str) -> Result<Joints, String> {
    parse_list(s).map(Joints)
}

fn parse_vec3(s: &str) -> Result<Vector3<f64>, String> {
    match parse_list(s)?.as_slice() {
        [x, y, z] => Ok(Vector3::new(*x, *y, *z)),
        other => Err(format!(
            "expected 3 comma-separated values, got {}",
            other.len()
        )),
    }
}

fn parse_lock(s: &str) -> Result<(String, f64), String> {
    let (joint, value) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not JOINT=VALUE"))?;
    let value: f64 = value
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| format!("'{value}' is not a finite number (in --lock {s})"))?;
    Ok((joint.trim().to_string(), value))
}

/// Prints `value` as JSON, or `table` for people.
fn emit<T: Serialize>(
    out: &Output,
    value: &T,
    table: impl FnOnce(&T) -> String,
) -> Result<(), Failure> {
    if out.json {
        say(&(serde_json::to_string_pretty(value)? + "\n"))
    } else {
        say(&table(value))
    }
}

/// Writes `text` to standard output; a failed write is an error (a closed
/// pipe is [`ClosedPipe`], which ends the program quietly).
fn say(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(Box::new(ClosedPipe)),
        Err(e) => Err(format!("{OUTPUT_FAILED}: {e}").into()),
    }
}

/// How a failed write to standard output begins.
const OUTPUT_FAILED: &str = "cannot write the output";

/// Standard output was closed by its reader (`armcheck … | head`).
#[derive(Debug)]
struct ClosedPipe;

impl std::fmt::Display for ClosedPipe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("standard output was closed")
    }
}

impl std::error::Error for ClosedPipe {}

fn fmt_vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{:>12}", Num(*x))).collect();
    parts.join(" ")
}

fn info(arm: &Arm, out: &Output) -> Result<(), Failure> {
    let model = arm.load()?;
    emit(out, &ArmSummary::new(&model), |s| {
        let mut t = format!(
            "{} ({}): {} moving joints, {} → {}, moving mass {} kg\n\njoints:\n",
            s.name,
            s.source,
            s.dof,
            s.root,
            s.tip,
            Num(s.moving_mass)
        );
        for j in &s.joints {
            let lim = |v: Option<f64>| v.map_or("none".to_string(), |x| Num(x).to_string());
            t += &format!(
                "  {:<16} {:<10?} axis [{}]  limits [{}, {}]  vel {}  effort {}  damping {}\n",
                j.name,
                j.kind,
                number::list(&j.axis),
                lim(j.lower),
                lim(j.upper),
                lim(j.velocity_limit),
                lim(j.effort_limit),
                j.damping
            );
        }
        t += "\nlinks (mass kg, centre of mass m, inertia about it kg·m²):\n";
        for l in &s.links {
            t += &format!(
                "  {:<16} {:>8}  com [{}]  inertia [{}]",
                l.name,
                Num(l.mass),
                number::list(&l.com),
                l.inertia
                    .iter()
                    .map(|row| format!("[{}]", number::list(row)))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            if !l.merged.is_empty() {
                t += &format!("  (+ {})", l.merged.join(", "));
            }
            t += "\n";
        }
        if !s.warnings.is_empty() {
            t += "\nwarnings:\n";
            for w in &s.warnings {
                t += &format!("  {w}\n");
            }
        }
        t
    })
}

fn fk(arm: &Arm, q: &Joints, out: &Output) -> Result<(), Failure> {
    let model = arm.load()?;
    let report = ToolFrame::at(&model, &q.vector(&model, "--q")?)?;
    emit(out, &report, |r| {
        format!(
            "tip '{}' at q = [{}]\nposition (m): {}\nrotation:\n  {}\n  {}\n  {}\n",
            r.tip,
            fmt_vec(&r.q),
            fmt_vec(&r.position),
            fmt_vec(&r.rotation[0]),
            fmt_vec(&r.rotation[1]),
            fmt_vec(&r.rotation[2])
        )
    })
}

fn ik(
    arm: &Arm,
    target: &Vector3<f64>,
    branch: Branch,
    q0: Option<&Joints>,
    out: &Output,
) -> Result<(), Failure> {
    let model = arm.load()?;
    let q0 = q0.map(|v| v.vector(&model, "--q0")).transpose()?;
    let report = position_ik(&model, target, branch, q0.as_ref())
        .map_err(|e| units_hint(&model, target, "--target", e))?;
    emit(out, &report, |r| {
        format!(
            "target (m): {}\nq ({}{}): {}\nposition error (m): {:.3e}\n",
            fmt_vec(&r.target),
            r.method,
            r.branch.map_or(String::new(), |b| format!(", {b}")),
            fmt_vec(&r.q),
            r.position_error
        )
    })
}

fn dynamics_command(
    arm: &Arm,
    q: &Joints,
    qd: Option<&Joints>,
    name: &str,
    registry: &[ModelBuilder],
    out: &Output,
) -> Result<(), Failure> {
    let model = arm.load()?;
    let q = q.vector(&model, "--q")?;
    let qd = match qd {
        Some(v) => v.vector(&model, "--qd")?,
        None => DVector::zeros(model.dof()),
    };
    let (builders, skip) = match name {
        "all" => (registry.to_vec(), true),
        one => (vec![models::by_name_in(registry, one)?], false),
    };
    let report = models::evaluate_terms(&model, &builders, &q, &qd, skip)?;
    emit(out, &report, |r| {
        let mut t = format!("q = [{}]  q̇ = [{}]\n", fmt_vec(&r.q), fmt_vec(&r.qd));
        for (n, entry) in &r.models {
            t += &format!("\n{n}:\n");
            match entry {
                ModelTerms::Unavailable { reason, .. } => {
                    t += &format!("  not available: {reason}\n");
                }
                ModelTerms::Terms(terms) => {
                    for (k, line) in terms.m.iter().enumerate() {
                        let head = if k == 0 { "M      " } else { "       " };
                        t += &format!("  {head} {}\n", fmt_vec(line));
                    }
                    t += &format!(
                        "  bias    {}\n  gravity {}\n",
                        fmt_vec(&terms.bias),
                        fmt_vec(&terms.gravity)
                    );
                }
            }
        }
        t
    })
}

fn audit_command(
    urdf: Option<&PathBuf>,
    equations: Option<&PathBuf>,
    options: AuditOptions,
    strict: bool,
    out: &Output,
) -> Result<ExitCode, Failure> {
    let model = match urdf {
        Some(path) => ArmModel::from_urdf_file(path, &LoadOptions::default())?,
        None => paper_arm()?,
    };
    let eq = match (equations, urdf) {
        (Some(path), _) => Equations::from_file(path, model.dof())?,
        (None, None) => Equations::from_str(paper::EQUATIONS, paper::EQUATIONS_NAME, model.dof())?,
        (None, Some(path)) => {
            return Err(format!(
                "{}: give --equations FILE (the equations to audit); without a URDF, audit judges the paper's printed equations on the paper's arm",
                path.display()
            )
            .into());
        }
    };
    let report = audit::audit_with_progress(
        &model,
        &eq,
        &options,
        &cli::progress::counter("audit items"),
    )?;
    emit(out, &report, |r| {
        let mut t = format!(
            "{} on {}\nreference model '{}', {} states per item, {} random arms of the same shape, tolerance {:e} of each term's scale\n\n",
            r.equations, r.urdf, r.reference, r.states, r.families, r.tolerance
        );
        t += &format!(
            "{:<16} {:<10} {:>11} {:>11}  condition / note\n",
            "item", "verdict", "max abs", "max rel"
        );
        for i in &r.items {
            let extra = i.condition.as_deref().or(i.note.as_deref()).unwrap_or("");
            t += &format!(
                "{:<16} {:<10} {:>11.3e} {:>11.3e}  {}\n",
                i.id,
                i.verdict.word(),
                i.max_abs_error,
                i.max_rel_error,
                extra
            );
            if let (Some(d), Some(c)) = (&i.difference, &i.correct) {
                t += &format!(
                    "{:<16} yours − correct = {d}\n{:<16} correct = {c}\n",
                    "", ""
                );
            }
        }
        t += &format!(
            "\n{} hold, {} hold only under a condition, {} wrong\n",
            r.count(Verdict::Holds),
            r.count(Verdict::HoldsIf),
            r.count(Verdict::Wrong)
        );
        t
    })?;
    Ok(if strict && report.count(Verdict::Wrong) > 0 {
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
    })
}

/// The paper's arm, compiled into the binary.
fn paper_arm() -> Result<ArmModel, Failure> {
    Ok(ArmModel::from_urdf_str(
        paper::ARM_URDF,
        paper::ARM_URDF_NAME,
        &LoadOptions::default(),
    )?)
}

fn goal_q(model: &ArmModel, goal: &Goal) -> Result<DVector<f64>, Failure> {
    joints_or_ik(
        model,
        goal.goal_q.as_ref(),
        goal.goal.as_ref(),
        Branch::ElbowDown,
        "--goal",
    )
}

/// Joint positions given as such, or solved by IK from a tool position (m);
/// a target far outside the arm's reach gets a hint about units.
fn joints_or_ik(
    model: &ArmModel,
    q: Option<&Joints>,
    xyz: Option<&Vector3<f64>>,
    branch: Branch,
    what: &str,
) -> Result<DVector<f64>, Failure> {
    match (q, xyz) {
        (Some(q), _) => q.vector(model, what),
        (None, Some(p)) => match position_ik(model, p, branch, None) {
            Ok(ik) => Ok(DVector::from_vec(ik.q)),
            Err(e) => Err(units_hint(model, p, what, e)),
        },
        (None, None) => Err(format!("give {what} or {what}-xyz").into()),
    }
}

/// A failed IK of `p` as an error naming `what`; a target 100× or more
/// beyond the arm's reach asks whether the numbers were millimetres.
fn units_hint(
    model: &ArmModel,
    p: &Vector3<f64>,
    what: &str,
    e: impl std::fmt::Display,
) -> Failure {
    let reach: f64 = model
        .joints
        .iter()
        .map(|j| j.origin.translation.vector.norm())
        .sum::<f64>()
        + model.tool.translation.vector.norm();
    if p.norm() > 100.0 * reach {
        format!(
            "{what}: {e} (the target is {}× the arm's reach of {} m: positions are in metres; were these millimetres?)",
            sig(p.norm() / reach, 3),
            Num(reach)
        )
        .into()
    } else {
        format!("{what}: {e}").into()
    }
}

fn lqr_command(
    arm: &Arm,
    goal: &Goal,
    design: &Design,
    registry: &[ModelBuilder],
    out: &Output,
) -> Result<(), Failure> {
    let model = arm.load()?;
    let q = goal_q(&model, goal)?;
    let setup = design.setup(&model, q.clone(), q, registry)?;
    let d = design_lqr(&model, &setup)?;
    let report = LqrReport::new(&setup, &d);
    emit(out, &report, |r| {
        let mut t = format!(
            "LQR about q* = [{}] ({} model)\nK =\n",
            fmt_vec(&r.goal_q),
            r.model
        );
        for row in &r.k {
            t += &format!("  {}\n", fmt_vec(row));
        }
        let poles: Vec<String> = r
            .poles
            .iter()
            .map(|p| format!("{:.3}{:+.3}i", p[0], p[1]))
            .collect();
        t + &format!(
            "poles: {}\nCARE residual {:.2e} (relative {:.2e})\n",
            poles.join(", "),
            r.care_residual,
            r.care_relative_residual
        )
    })
}

fn kinds<T: Copy>(word: &str, what: &str, all: [(&str, T); 2]) -> Result<Vec<T>, Failure> {
    match word {
        "both" => Ok(all.iter().map(|(_, k)| *k).collect()),
        w => all
            .iter()
            .find(|(n, _)| *n == w)
            .map(|(_, k)| vec![*k])
            .ok_or_else(|| {
                format!("--{what} is {}, {} or both, not '{w}'", all[0].0, all[1].0).into()
            }),
    }
}

fn simulate_command(cli: &Command) -> Result<(), Failure> {
    let Command::Simulate {
        arm,
        from,
        to,
        from_xyz,
        to_xyz,
        branch,
        controller,
        plant,
        dt,
        duration,
        kp,
        ki,
        kd,
        pid_omega,
        pid_zeta,
        out_dir,
        every,
        design,
        out,
        mujoco,
    } = cli
    else {
        unreachable!("called for simulate only")
    };
    let model = arm.load()?;
    let mut setup = design.setup(
        &model,
        joints_or_ik(&model, from.as_ref(), from_xyz.as_ref(), *branch, "--from")?,
        joints_or_ik(&model, to.as_ref(), to_xyz.as_ref(), *branch, "--to")?,
        &mujoco.compiler.models()?,
    )?;
    setup.dt = *dt;
    setup.duration = *duration;
    setup.pid_gains = match (kp, ki, kd) {
        (Some(p), Some(i), Some(d)) => Some(PidGains {
            kp: p.vector(&model, "--kp")?,
            ki: i.vector(&model, "--ki")?,
            kd: d.vector(&model, "--kd")?,
        }),
        (None, None, None) => None,
        _ => return Err("give all of --kp, --ki and --kd, or none".into()),
    };
    for (flag, value) in [("--pid-omega", pid_omega), ("--pid-zeta", pid_zeta)] {
        if let Some(v) = value {
            if !(v.is_finite() && *v > 0.0) {
                return Err(format!("{flag} {v}: must be a positive finite number").into());
            }
            if setup.pid_gains.is_some() {
                return Err(format!(
                    "{flag} tunes the PID rule; it cannot go with --kp, --ki, --kd"
                )
                .into());
            }
        }
    }
    if let Some(w) = pid_omega {
        setup.pid_tuning.omega = *w;
    }
    if let Some(z) = pid_zeta {
        setup.pid_tuning.zeta = *z;
    }
    let plants = if plant == "mujoco" {
        #[cfg(feature = "mujoco")]
        {
            let (kind, options) = mujoco.plant()?;
            setup.mujoco = options;
            vec![kind]
        }
        #[cfg(not(feature = "mujoco"))]
        {
            let Err(e) = mujoco.plant();
            return Err(e.into());
        }
    } else {
        kinds(
            plant,
            "plant",
            [
                ("analytic", PlantKind::Analytic),
                ("rapier", PlantKind::Rapier),
            ],
        )?
    };
    let controllers = kinds(
        controller,
        "controller",
        [("lqr", ControllerKind::Lqr), ("pid", ControllerKind::Pid)],
    )?;
    if setup.weight_rule == WeightRule::Paper {
        paper::default_weights(&model, &mut setup)?;
    }
    let step = choose_step(&model, &setup, &controllers)?;
    setup.dt = step.dt;
    let staged = out_dir.as_deref().map(OutputDir::new).transpose()?;
    setup.recording = recording(staged.as_ref(), 1);
    let samples = setup.recording.samples(setup.dt, setup.duration)?;
    let runs_in_all = plants.len() * controllers.len();
    let every = staged
        .as_ref()
        .map(|_| every.unwrap_or_else(|| csv_stride(runs_in_all, samples, model.dof())));
    if let (Some(csv), Some(n)) = (setup.recording.csv.as_mut(), every) {
        csv.every = n;
    }
    let runs = run_moves(&model, &setup, &plants, &controllers)?;
    let files = match staged {
        Some(dir) => write_runs(dir, &setup, &runs)?,
        None => Vec::new(),
    };
    let gains = Gains::of_controllers(&model, &setup, &controllers)?;
    let report = SimulateReport::new(&setup, &runs, gains.clone(), step.clone(), every, &files);
    emit(out, &report, |_| {
        let mut t = format!(
            "move [{}] → [{}], dt {} s, {} s\n",
            fmt_vec(setup.start.as_slice()),
            fmt_vec(setup.goal.as_slice()),
            setup.dt,
            setup.duration
        );
        if report.weights.is_some() {
            t += &format!("LQR weights: {}\n", setup.weight_rule.text());
        }
        t += &format!("{}\n", step.text());
        if let Some(n) = every {
            t += &format!("CSV: every {n}-th sample of each run (and the last)\n");
        }
        t += &format!(
            "{:<9} {:<5} {:>6} {:>12} {:>12} {:>14}\n",
            "plant", "ctrl", "joint", "settling s", "overshoot %", "peak τ or f"
        );
        for r in &runs {
            for (j, m) in r.metrics.joints.iter().enumerate() {
                let unit = if model.joints[j].kind.is_rotational() {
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
        t += &gains.text();
        for f in &files {
            t += &format!("wrote {}\n", f.display());
        }
        t
    })
}

fn crosscheck_command(
    arm: &Arm,
    options: TermOptions,
    registry: &[ModelBuilder],
    figures: Option<&Path>,
    out: &Output,
) -> Result<ExitCode, Failure> {
    let model = arm.load()?;
    let report = crosscheck::crosscheck(&model, registry, &options)?;
    if let Some(dir) = figures {
        crosscheck::gap_figure::write_gap_figure(dir, &report)?;
    }
    emit(out, &report, |r| {
        let (terms, trajectory) = (&r.terms, &r.trajectory);
        let mut t = format!(
            "{} against '{}' at {} random states\n",
            r.urdf, r.reference, r.states
        );
        t += &format!(
            "{:<15} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}  verdict\n",
            "model", "M", "bias", "G", "τ (ID)", "q̈ (FD)", "tolerance"
        );
        for row in terms {
            match &row.errors {
                None => {
                    t += &format!(
                        "{:<15} not available: {}\n",
                        row.model,
                        row.reason.as_deref().unwrap_or("")
                    )
                }
                Some(e) => {
                    let verdict = match row.agrees {
                        Some(true) => "agrees",
                        Some(false) => "DISAGREES",
                        None => "not judged (see audit)",
                    };
                    t += &format!(
                        "{:<15} {:>10.1e} {:>10.1e} {:>10.1e} {:>10.1e} {:>10.1e} {:>10.1e}  {verdict}\n",
                        row.model,
                        e.mass,
                        e.bias,
                        e.gravity,
                        e.inverse_dynamics,
                        e.forward_dynamics,
                        row.tolerance
                    );
                }
            }
        }
        t += &format!(
            "\nclosed loop (LQR, ω = {:.1} rad/s: max(10, 2 × gravity rate {:.1} /s); fastest pole {:.3e} /s), analytic vs Rapier over {:.3} s:\n",
            trajectory.omega, trajectory.gravity_rate, trajectory.fastest_pole, trajectory.duration
        );
        for (dt, e) in trajectory.dt.iter().zip(&trajectory.max_joint_error) {
            t += &format!("  dt {dt:>8.1e} s   max joint error {e:.3e}\n");
        }
        #[allow(unused_mut)]
        let mut t = t
            + &format!(
                "  observed order {:.3} (expected 1: Rapier steps at first order), C = {:.3} rad/s → {}\n",
                trajectory.observed_order,
                trajectory.error_constant,
                if trajectory.converges {
                    "converges"
                } else {
                    "DOES NOT CONVERGE AT ORDER 1"
                }
            );
        if let Some(m) = &r.trajectory_mujoco {
            t += &format!(
                "  MuJoCo ({}): max joint errors {:.3e}, observed order {:.3} → {}\n",
                r.mujoco_integrator.unwrap_or("euler"),
                m.max_joint_error.iter().fold(0.0, |a: f64, b| a.max(*b)),
                m.observed_order,
                if m.converges {
                    "converges"
                } else {
                    "DOES NOT CONVERGE AT ORDER 1"
                }
            );
        }
        t
    })?;
    Ok(if report.agree {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

/// How `simulate` and `reproduce` record their runs: streamed into `staged`
/// (every `every`-th sample), figures decimated, progress bars on a terminal.
fn recording(staged: Option<&OutputDir>, every: usize) -> Recording {
    Recording {
        decimate: true,
        csv: staged.map(|dir| CsvFolder {
            dir: dir.staging().to_path_buf(),
            every,
        }),
        progress: cli::progress::bars(false),
    }
}

fn reproduce_command(
    urdf: Option<&Path>,
    out_dir: &Path,
    every: usize,
    dt: f64,
    duration: f64,
    saturation: bool,
    json_out: bool,
) -> Result<(), Failure> {
    let started = std::time::Instant::now();
    let progress = |stage: &str| {
        if !json_out && std::io::stderr().is_terminal() {
            eprintln!("[{:>5.2} s] {stage}", started.elapsed().as_secs_f64());
        }
    };
    progress("loading the paper's arm and auditing its printed equations");
    let staged = OutputDir::new(out_dir)?;
    let model = match urdf {
        Some(path) => ArmModel::from_urdf_file(path, &LoadOptions::default())?,
        None => paper_arm()?,
    };
    // Refuse any other form before anything is computed.
    paper::SphericalArm::from_model(&model)?;
    let eq = Equations::from_str(paper::EQUATIONS, paper::EQUATIONS_NAME, model.dof())?;
    let audit_report = audit::audit(&model, &eq, &AuditOptions::default())?;
    progress("LQR and PID on the analytic and Rapier plants");
    let mut base = MoveSetup::new(DVector::zeros(3), DVector::zeros(3));
    base.dt = dt;
    base.duration = duration;
    base.saturation = saturation;
    base.recording = recording(Some(&staged), every);
    let e = experiment::paper_experiment(&model, &base)?;
    progress("writing the report");
    let document = report::write_reproduction(staged, &e, &audit_report)?;
    if json_out {
        say(&(serde_json::to_string_pretty(&document)? + "\n"))?;
    } else {
        say(&format!("{}\n", report::metrics_markdown(&e)))?;
        say(&e.gains.text())?;
        say(&format!(
            "K: ours vs (44) differ by {:.3} (relative); (44) implies an inertia {:.0}× this arm's. Audit: {} hold, {} hold-if, {} wrong.\n",
            e.gain.relative_difference,
            e.gain.implied_inertia[1][1] / e.gain.inertia_at_goal[1][1],
            audit_report.count(Verdict::Holds),
            audit_report.count(Verdict::HoldsIf),
            audit_report.count(Verdict::Wrong)
        ))?;
        for v in limit_violations(&e.runs) {
            say(&format!("{}\n", v.text()))?;
        }
        say(&format!(
            "report: {}\n",
            out_dir.join("report.md").display()
        ))?;
    }
    progress("done");
    Ok(())
}

/// The URDF a command reads, if any, so that its errors can name it.
fn urdf_of(command: &Command) -> Option<&Path> {
    match command {
        Command::Info { arm, .. }
        | Command::Fk { arm, .. }
        | Command::Ik { arm, .. }
        | Command::Dynamics { arm, .. }
        | Command::Lqr { arm, .. }
        | Command::Simulate { arm, .. }
        | Command::Crosscheck { arm, .. } => Some(&arm.urdf),
        Command::Audit { urdf, .. } => urdf.as_deref(),
        Command::Reproduce { .. }
        | Command::Completions { .. }
        | Command::Lint(_)
        | Command::Diff(_) => None,
        Command::Derive(args) => Some(&args.arm.urdf),
        // Its errors name the file they are about: the URDF or the log.
        Command::LogCheck(_) | Command::Identify(_) => None,
        Command::Excite(args) => Some(&args.arm.urdf),
    }
}

/// Whether `e` is about the output (`--out`, standard output) rather than
/// the arm: such an error names its own file, not the URDF.
fn about_output(e: &Failure) -> bool {
    e.is::<ClosedPipe>() || e.is::<OutputError>() || e.to_string().starts_with(OUTPUT_FAILED)
}

/// Runs the command; an error that does not name the URDF is prefixed with it.
fn run(cli: &Cli) -> Result<ExitCode, Failure> {
    run_command(cli).map_err(|e| match urdf_of(&cli.command) {
        Some(path) if !about_output(&e) && !e.to_string().contains(&*path.to_string_lossy()) => {
            format!("{}: {e}", path.display()).into()
        }
        _ => e,
    })
}

fn run_command(cli: &Cli) -> Result<ExitCode, Failure> {
    let done = |r: Result<(), Failure>| r.map(|_| ExitCode::SUCCESS);
    match &cli.command {
        Command::Info { arm, out } => done(info(arm, out)),
        Command::Fk { arm, q, out } => done(fk(arm, q, out)),
        Command::Ik {
            arm,
            target,
            branch,
            q0,
            out,
        } => done(ik(arm, target, *branch, q0.as_ref(), out)),
        Command::Dynamics {
            arm,
            q,
            qd,
            model,
            mujoco,
            out,
        } => done(dynamics_command(
            arm,
            q,
            qd.as_ref(),
            model,
            &mujoco.models()?,
            out,
        )),
        Command::Lqr {
            arm,
            goal,
            design,
            mujoco,
            out,
        } => done(lqr_command(arm, goal, design, &mujoco.models()?, out)),
        command @ Command::Simulate { .. } => done(simulate_command(command)),
        Command::Diff(args) => cli::diff::run(args),
        Command::Crosscheck {
            arm,
            states,
            seed,
            tolerance,
            mujoco,
            figures,
            out,
        } => {
            let options = TermOptions {
                states: *states,
                seed: *seed,
                tolerance: *tolerance,
                #[cfg(feature = "mujoco")]
                mujoco: mujoco.plant()?.1,
                ..TermOptions::default()
            };
            let registry = mujoco.compiler.models()?;
            crosscheck_command(arm, options, &registry, figures.as_deref(), out)
        }
        Command::Reproduce {
            urdf,
            out_dir,
            every,
            dt,
            duration,
            saturation,
            json,
        } => done(reproduce_command(
            urdf.as_deref(),
            out_dir,
            *every,
            *dt,
            *duration,
            *saturation,
            *json,
        )),
        Command::Audit {
            urdf,
            equations,
            tolerance,
            states,
            seed,
            reference,
            strict,
            out,
        } => {
            let options = AuditOptions {
                tolerance: *tolerance,
                states: *states,
                seed: *seed,
                reference: models::by_name(reference)?,
                ..AuditOptions::default()
            };
            audit_command(urdf.as_ref(), equations.as_ref(), options, *strict, out)
        }
        Command::Completions { shell } => {
            let mut text = Vec::new();
            clap_complete::generate(*shell, &mut Cli::command(), "armcheck", &mut text);
            say(&String::from_utf8_lossy(&text)).map(|()| ExitCode::SUCCESS)
        }
        Command::Lint(args) => cli::lint::run(args),
        Command::Derive(args) => done(cli::derive::run(args)),
        Command::LogCheck(args) => done(cli::log_check::run(args)),
        Command::Identify(args) => done(cli::identify::run(args)),
        Command::Excite(args) => done(cli::excite::run(args)),
    }
}

fn wants_json(cli: &Cli) -> bool {
    match &cli.command {
        Command::Info { out, .. }
        | Command::Fk { out, .. }
        | Command::Ik { out, .. }
        | Command::Dynamics { out, .. }
        | Command::Lqr { out, .. }
        | Command::Simulate { out, .. }
        | Command::Crosscheck { out, .. }
        | Command::Audit { out, .. } => out.json,
        Command::Derive(args) => args.out.json,
        Command::LogCheck(args) => args.out.json,
        Command::Identify(args) => args.out.json,
        Command::Excite(args) => args.out.json,
        Command::Reproduce { json, .. } => *json,
        Command::Completions { .. } => false,
        Command::Lint(args) => args.json,
        Command::Diff(args) => args.json,
    }
}

/// Reports an error on stderr, and as one JSON document on stdout under
/// `--json`. Writes that fail are ignored: there is nowhere left to report.
fn report_error(json: bool, message: &str) {
    use std::io::Write;
    if json {
        let _ = writeln!(std::io::stdout(), "{}", json!({ "error": message }));
    }
    let _ = writeln!(std::io::stderr(), "armcheck: error: {message}");
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let json = std::env::args().any(|a| a == "--json");
            let text = e.to_string();
            if json {
                let first = text.split("\n\n").next().unwrap_or(&text);
                report_error(true, first.trim_start_matches("error: ").trim_end());
            } else {
                let _ = e.print();
            }
            return ExitCode::from(2);
        }
    };
    match run(&cli) {
        Ok(code) => code,
        Err(e) if e.is::<ClosedPipe>() => ExitCode::SUCCESS,
        Err(e) => {
            report_error(wants_json(&cli), &e.to_string());
            ExitCode::FAILURE
        }
    }
}
