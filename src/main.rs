//! The `armcheck` command line: parses arguments, calls the library, prints.
//! With `--json` every command prints exactly one JSON document on stdout.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use nalgebra::{DMatrix, DVector, Vector3};
use serde::Serialize;
use serde_json::{Value, json};

use armcheck::audit::equations::Equations;
use armcheck::audit::{self, AuditOptions, Verdict};
use armcheck::control::{LqrWeights, PidGains};
use armcheck::crosscheck::{self, TermOptions};
use armcheck::dynamics::{self, MODEL_NAMES, Terms};
use armcheck::experiment::{self, ControllerKind, MoveSetup, PlantKind};
use armcheck::kinematics::{Branch, IkOptions, IkTarget, solve_ik, spherical_ik};
use armcheck::plot::{Series, plot_response};
use armcheck::report;
use armcheck::spherical::SphericalArm;
use armcheck::summary::ArmSummary;
use armcheck::{ArmModel, LoadOptions, kinematics};

mod cli_derive;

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
    /// Lock a moving joint off the chain at a value (repeatable), e.g. --lock finger_joint=0.02.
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
    /// Goal tool position (m), solved by IK.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
    goal: Option<Vector3<f64>>,
    /// Goal joint positions.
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

    fn setup(
        &self,
        model: &ArmModel,
        start: DVector<f64>,
        goal: DVector<f64>,
    ) -> Result<MoveSetup, Failure> {
        let mut setup = MoveSetup::new(start, goal);
        setup.weights = self.weights(model.dof())?;
        setup.model_name = self.model.clone();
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
        /// Joint positions, root first (rad or m).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        q: Joints,
        #[command(flatten)]
        out: Output,
    },
    /// Joint positions that put the tool at a target position.
    Ik {
        #[command(flatten)]
        arm: Arm,
        /// Target tool position in the root frame (m).
        #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
        target: Vector3<f64>,
        /// Elbow branch of the closed form (the paper's arm): elbow-down (Table IV) or elbow-up.
        #[arg(long, default_value = "elbow-down")]
        branch: Branch,
        /// Start of the numerical solver (arms without a closed form; default zeros).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        q0: Option<Joints>,
        #[command(flatten)]
        out: Output,
    },
    /// M(q), bias C(q,q̇)q̇ and gravity G(q) from one model or all.
    Dynamics {
        #[command(flatten)]
        arm: Arm,
        /// Joint positions, root first.
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        q: Joints,
        /// Joint velocities, root first (default zero).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        qd: Option<Joints>,
        /// closed-form, paper-printed, lagrange-euler, recursive, rapier, or all.
        #[arg(long, default_value = "all")]
        model: String,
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
        out: Output,
    },
    /// Closed-loop point-to-point move on the analytic and/or Rapier plant.
    Simulate {
        #[command(flatten)]
        arm: Arm,
        /// Start joint positions (at rest).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        from: Joints,
        /// Goal joint positions.
        #[arg(long, allow_hyphen_values = true, value_parser = parse_joints)]
        to: Joints,
        /// lqr, pid or both.
        #[arg(long, default_value = "both")]
        controller: String,
        /// analytic, rapier or both.
        #[arg(long, default_value = "both")]
        plant: String,
        /// Time step of both plants (s).
        #[arg(long, default_value_t = 1e-4)]
        dt: f64,
        /// Length of the run (s).
        #[arg(long, default_value_t = 3.0)]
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
        /// Write CSV runs and SVG figures here.
        #[arg(long = "out", value_name = "DIR")]
        out_dir: Option<PathBuf>,
        #[command(flatten)]
        design: Design,
        #[command(flatten)]
        out: Output,
    },
    /// Every model against the others, and analytic against Rapier in closed loop.
    Crosscheck {
        #[command(flatten)]
        arm: Arm,
        /// Random states for the terms.
        #[arg(long, default_value_t = 200)]
        states: usize,
        /// Seed of the states.
        #[arg(long, default_value_t = 7)]
        seed: u64,
        /// Relative tolerance of the terms.
        #[arg(long = "tol", default_value_t = 1e-9)]
        tolerance: f64,
        #[command(flatten)]
        out: Output,
    },
    /// The paper's whole experiment: IK, audit, LQR vs printed K, LQR and PID on both plants, report.
    Reproduce {
        /// Where the report, figures and runs go.
        #[arg(long = "out", value_name = "DIR", default_value = "out/reproduce")]
        out_dir: PathBuf,
        /// Time step of both plants (s).
        #[arg(long, default_value_t = 1e-4)]
        dt: f64,
        /// Length of each run (s).
        #[arg(long, default_value_t = 3.0)]
        duration: f64,
        /// Clamp torques at the URDF's effort limits (the paper does not).
        #[arg(long)]
        saturation: bool,
        /// Print one JSON document on stdout instead of the summary.
        #[arg(long)]
        json: bool,
    },
    /// Per-item verdicts (holds, holds-if, wrong) for a file of derived equations.
    Audit {
        /// The URDF (default: the paper's arm).
        urdf: Option<PathBuf>,
        /// The equations file (default: the paper's printed equations).
        #[arg(long, value_name = "FILE")]
        equations: Option<PathBuf>,
        /// Relative tolerance of "holds", of each term's scale.
        #[arg(long = "tol", default_value_t = 1e-6)]
        tolerance: f64,
        /// Random states per item.
        #[arg(long, default_value_t = 1000)]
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
    /// Exact closed forms (M, C, G, b, fk) of a serial arm; `--format toml` is an equations file the audit reads.
    Derive(cli_derive::DeriveArgs),
}

/// The paper's arm and its printed equations, shipped with the crate.
const PAPER_URDF: &str = "urdf/spherical_arm.urdf";
const PAPER_EQUATIONS: &str = "equations/paper.toml";

/// A shipped file: relative to the working directory when run from the
/// repository (so reports name it briefly), else inside the crate.
fn shipped(relative: &str) -> PathBuf {
    let here = PathBuf::from(relative);
    if here.exists() {
        here
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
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
        .map_err(|_| format!("'{value}' is not a number (in --lock {s})"))?;
    Ok((joint.trim().to_string(), value))
}

/// Prints `value` as JSON, or `table` for people.
fn emit<T: Serialize>(
    out: &Output,
    value: &T,
    table: impl FnOnce(&T) -> String,
) -> Result<(), Failure> {
    if out.json {
        println!("{}", serde_json::to_string_pretty(value)?);
    } else {
        print!("{}", table(value));
    }
    Ok(())
}

fn fmt_vec(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:>12.6}")).collect();
    parts.join(" ")
}

fn info(arm: &Arm, out: &Output) -> Result<(), Failure> {
    let model = arm.load()?;
    emit(out, &ArmSummary::new(&model), |s| {
        let mut t = format!(
            "{} ({}): {} moving joints, {} → {}, moving mass {:.4} kg\n\njoints:\n",
            s.name, s.source, s.dof, s.root, s.tip, s.moving_mass
        );
        for j in &s.joints {
            let lim = |v: Option<f64>| v.map_or("none".to_string(), |x| format!("{x}"));
            t += &format!(
                "  {:<16} {:<10?} axis {:?}  limits [{}, {}]  vel {}  effort {}  damping {}\n",
                j.name,
                j.kind,
                j.axis,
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
                "  {:<16} {:>8.4}  com {:?}  inertia {:?}",
                l.name, l.mass, l.com, l.inertia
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

#[derive(Serialize)]
struct FkReport {
    tip: String,
    q: Vec<f64>,
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
}

fn fk(arm: &Arm, q: &Joints, out: &Output) -> Result<(), Failure> {
    let model = arm.load()?;
    let q = q.vector(&model, "--q")?;
    let pose = kinematics::tool_pose(&model, &q);
    let p = pose.translation.vector;
    let report = FkReport {
        tip: model.tip.clone(),
        q: q.iter().copied().collect(),
        position: [p.x, p.y, p.z],
        rotation: armcheck::summary::rows3(pose.rotation.to_rotation_matrix().matrix()),
    };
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

#[derive(Serialize)]
struct IkReport {
    target: [f64; 3],
    method: &'static str,
    branch: Option<Branch>,
    q: Vec<f64>,
    position_error: f64,
}

fn ik(
    arm: &Arm,
    target: &Vector3<f64>,
    branch: Branch,
    q0: Option<&Joints>,
    out: &Output,
) -> Result<(), Failure> {
    let model = arm.load()?;
    let (q, method, branch) = match SphericalArm::from_model(&model) {
        Ok(spherical) => {
            let q = spherical_ik(&spherical, target, branch, 0.0)?;
            (
                DVector::from_row_slice(&q),
                "closed form, eqs (3)-(12)",
                Some(branch),
            )
        }
        Err(_) => {
            let start = match q0 {
                Some(v) => v.vector(&model, "--q0")?,
                None => DVector::zeros(model.dof()),
            };
            let solution = solve_ik(
                &model,
                &IkTarget::Position(*target),
                &start,
                &IkOptions::default(),
            )?;
            (solution.q, "damped least squares", None)
        }
    };
    let reached = kinematics::tool_pose(&model, &q).translation.vector;
    let report = IkReport {
        target: [target.x, target.y, target.z],
        method,
        branch,
        q: q.iter().copied().collect(),
        position_error: (reached - target).norm(),
    };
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
    out: &Output,
) -> Result<(), Failure> {
    let model = arm.load()?;
    let q = q.vector(&model, "--q")?;
    let qd = match qd {
        Some(v) => v.vector(&model, "--qd")?,
        None => DVector::zeros(model.dof()),
    };
    let names: Vec<&str> = match name {
        "all" => MODEL_NAMES.to_vec(),
        one if MODEL_NAMES.contains(&one) => vec![one],
        other => {
            return Err(
                format!("unknown model '{other}'; expected one of {MODEL_NAMES:?} or all").into(),
            );
        }
    };
    let mut models = serde_json::Map::new();
    for n in names {
        let entry = match dynamics::build(n, &model)
            .and_then(|mut d| Terms::evaluate(d.as_mut(), &q, &qd))
        {
            Ok(terms) => serde_json::to_value(terms)?,
            Err(e) if name == "all" => json!({"available": false, "reason": e.to_string()}),
            Err(e) => return Err(e.into()),
        };
        models.insert(n.to_string(), entry);
    }
    let report = json!({
        "q": q.as_slice(),
        "qd": qd.as_slice(),
        "models": models,
    });
    emit(out, &report, |r| {
        let mut t = format!(
            "q = [{}]  q̇ = [{}]\n",
            fmt_vec(q.as_slice()),
            fmt_vec(qd.as_slice())
        );
        for (n, v) in r["models"].as_object().into_iter().flatten() {
            t += &format!("\n{n}:\n");
            if v.get("available") == Some(&Value::Bool(false)) {
                t += &format!("  not available: {}\n", v["reason"].as_str().unwrap_or(""));
                continue;
            }
            let row = |x: &Value| -> String {
                let nums: Vec<f64> = x
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(Value::as_f64)
                    .collect();
                fmt_vec(&nums)
            };
            for (k, line) in v["M"].as_array().into_iter().flatten().enumerate() {
                t += &format!(
                    "  {} {}\n",
                    if k == 0 { "M      " } else { "       " },
                    row(line)
                );
            }
            t += &format!(
                "  bias    {}\n  gravity {}\n",
                row(&v["bias"]),
                row(&v["gravity"])
            );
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
    let urdf = urdf.cloned().unwrap_or_else(|| shipped(PAPER_URDF));
    let model = ArmModel::from_urdf_file(&urdf, &LoadOptions::default())?;
    let file = equations
        .cloned()
        .unwrap_or_else(|| shipped(PAPER_EQUATIONS));
    let eq = Equations::from_file(&file, model.dof())?;
    let report = audit::audit(&model, &eq, &options)?;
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

fn goal_q(model: &ArmModel, goal: &Goal) -> Result<DVector<f64>, Failure> {
    match (&goal.goal, &goal.goal_q) {
        (_, Some(q)) => q.vector(model, "--goal-q"),
        (Some(p), None) => Ok(match SphericalArm::from_model(model) {
            Ok(arm) => DVector::from_row_slice(&spherical_ik(&arm, p, Branch::ElbowDown, 0.0)?),
            Err(_) => {
                let start = DVector::zeros(model.dof());
                solve_ik(
                    model,
                    &IkTarget::Position(*p),
                    &start,
                    &IkOptions::default(),
                )?
                .q
            }
        }),
        (None, None) => Err("give --goal X,Y,Z or --goal-q".into()),
    }
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn lqr_command(arm: &Arm, goal: &Goal, design: &Design, out: &Output) -> Result<(), Failure> {
    let model = arm.load()?;
    let q = goal_q(&model, goal)?;
    let setup = design.setup(&model, q.clone(), q)?;
    let d = experiment::design_lqr(&model, &setup)?;
    let care = d.lqr.care();
    let report = json!({
        "goal_q": setup.goal.as_slice(),
        "u_eq": d.linearization.u_eq.as_slice(),
        "model": setup.model_name,
        "Q_diag": setup.weights.q.diagonal().as_slice(),
        "R_diag": setup.weights.r.diagonal().as_slice(),
        "A": rows(&d.linearization.a),
        "B": rows(&d.linearization.b),
        "K": rows(d.lqr.gain()),
        "poles": care.poles.iter().map(|p| [p.re, p.im]).collect::<Vec<_>>(),
        "care_residual": care.residual,
        "care_relative_residual": care.relative_residual,
        "saturation": setup.saturation,
    });
    emit(out, &report, |_| {
        let mut t = format!(
            "LQR about q* = [{}] ({} model)\nK =\n",
            fmt_vec(setup.goal.as_slice()),
            setup.model_name
        );
        for r in d.lqr.gain().row_iter() {
            t += &format!("  {}\n", fmt_vec(&r.iter().copied().collect::<Vec<_>>()));
        }
        let poles: Vec<String> = care
            .poles
            .iter()
            .map(|p| format!("{:.3}{:+.3}i", p.re, p.im))
            .collect();
        t + &format!(
            "poles: {}\nCARE residual {:.2e} (relative {:.2e})\n",
            poles.join(", "),
            care.residual,
            care.relative_residual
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
        controller,
        plant,
        dt,
        duration,
        kp,
        ki,
        kd,
        out_dir,
        design,
        out,
    } = cli
    else {
        unreachable!("called for simulate only")
    };
    let model = arm.load()?;
    let mut setup = design.setup(
        &model,
        from.vector(&model, "--from")?,
        to.vector(&model, "--to")?,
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
    let plants = kinds(
        plant,
        "plant",
        [
            ("analytic", PlantKind::Analytic),
            ("rapier", PlantKind::Rapier),
        ],
    )?;
    let controllers = kinds(
        controller,
        "controller",
        [("lqr", ControllerKind::Lqr), ("pid", ControllerKind::Pid)],
    )?;
    let runs = experiment::run_moves(&model, &setup, &plants, &controllers)?;
    let mut files = Vec::new();
    if let Some(dir) = out_dir {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for r in &runs {
            let csv = dir.join(format!("run_{}_{}.csv", r.plant.name(), r.controller));
            r.trajectory.write_csv(&csv)?;
            files.push(csv);
        }
        for &c in &controllers {
            let series: Vec<Series> = runs
                .iter()
                .filter(|r| r.controller == c.name())
                .map(|r| Series {
                    label: r.plant.name(),
                    trajectory: &r.trajectory,
                })
                .collect();
            let svg = dir.join(format!("{}_response.svg", c.name()));
            plot_response(
                &svg,
                &format!("{} move", c.name().to_uppercase()),
                &series,
                Some(setup.goal.as_slice()),
            )?;
            files.push(svg);
        }
    }
    let report = json!({
        "from": setup.start.as_slice(),
        "to": setup.goal.as_slice(),
        "dt": setup.dt,
        "duration": setup.duration,
        "saturation": setup.saturation,
        "metrics": report::metrics_table(&runs),
        "files": files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
    });
    emit(out, &report, |_| {
        let mut t = format!(
            "move [{}] → [{}], dt {} s, {} s\n",
            fmt_vec(setup.start.as_slice()),
            fmt_vec(setup.goal.as_slice()),
            setup.dt,
            setup.duration
        );
        t += &format!(
            "{:<9} {:<5} {:>6} {:>12} {:>12} {:>14}\n",
            "plant", "ctrl", "joint", "settling s", "overshoot %", "peak τ N·m"
        );
        for r in &runs {
            for (j, m) in r.metrics.joints.iter().enumerate() {
                t += &format!(
                    "{:<9} {:<5} {:>6} {:>12} {:>12} {:>14.3}\n",
                    r.plant.name(),
                    r.controller,
                    j + 1,
                    m.settling_time_s
                        .map_or("never".into(), |v| format!("{v:.3}")),
                    m.overshoot_pct.map_or("—".into(), |v| format!("{v:.2}")),
                    m.peak_torque_nm
                );
            }
        }
        for f in &files {
            t += &format!("wrote {}\n", f.display());
        }
        t
    })
}

fn crosscheck_command(arm: &Arm, options: TermOptions, out: &Output) -> Result<ExitCode, Failure> {
    let model = arm.load()?;
    let terms = crosscheck::compare_terms(&model, &options)?;
    let trajectory = crosscheck::compare_trajectories(&model)?;
    let agree = terms.iter().all(|t| t.agrees != Some(false)) && trajectory.converges;
    let report = json!({
        "urdf": model.source,
        "reference": options.reference,
        "states": options.states,
        "tolerance": options.tolerance,
        "terms": terms,
        "trajectory": trajectory,
        "agree": agree,
    });
    emit(out, &report, |_| {
        let mut t = format!(
            "{} against '{}' at {} random states\n",
            model.source, options.reference, options.states
        );
        t += &format!(
            "{:<15} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}  verdict\n",
            "model", "M", "bias", "G", "τ (ID)", "q̈ (FD)", "tolerance"
        );
        for row in &terms {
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
            "\nclosed loop (LQR, ω = {} rad/s), analytic vs Rapier over {} s:\n",
            trajectory.omega, trajectory.duration
        );
        for (dt, e) in trajectory.dt.iter().zip(&trajectory.max_joint_error) {
            t += &format!("  dt {dt:>8.1e} s   max joint error {e:.3e}\n");
        }
        t + &format!(
            "  observed order {:.3} (expected 1: Rapier steps at first order), C = {:.3} rad/s → {}\n",
            trajectory.observed_order,
            trajectory.error_constant,
            if trajectory.converges {
                "converges"
            } else {
                "DOES NOT CONVERGE AT ORDER 1"
            }
        )
    })?;
    Ok(if agree {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

fn reproduce_command(
    out_dir: &Path,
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
    let model = ArmModel::from_urdf_file(shipped(PAPER_URDF), &LoadOptions::default())?;
    let eq = Equations::from_file(&shipped(PAPER_EQUATIONS), model.dof())?;
    let audit_report = audit::audit(&model, &eq, &AuditOptions::default())?;
    progress("LQR and PID on the analytic and Rapier plants");
    let mut base = MoveSetup::new(DVector::zeros(3), DVector::zeros(3));
    base.dt = dt;
    base.duration = duration;
    base.saturation = saturation;
    let e = experiment::paper_experiment(&model, &base)?;
    progress("writing the report");
    let document = report::write_reproduction(out_dir, &e, &audit_report)?;
    if json_out {
        println!("{}", serde_json::to_string_pretty(&document)?);
    } else {
        println!("{}", report::metrics_markdown(&e));
        println!(
            "K: ours vs (44) differ by {:.3} (relative); (44) implies an inertia {:.0}× this arm's. Audit: {} hold, {} hold-if, {} wrong.",
            e.gain.relative_difference,
            e.gain.implied_inertia[1][1] / e.gain.inertia_at_goal[1][1],
            audit_report.count(Verdict::Holds),
            audit_report.count(Verdict::HoldsIf),
            audit_report.count(Verdict::Wrong)
        );
        println!("report: {}", out_dir.join("report.md").display());
    }
    progress("done");
    Ok(())
}

fn run(cli: &Cli) -> Result<ExitCode, Failure> {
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
            out,
        } => done(dynamics_command(arm, q, qd.as_ref(), model, out)),
        Command::Lqr {
            arm,
            goal,
            design,
            out,
        } => done(lqr_command(arm, goal, design, out)),
        command @ Command::Simulate { .. } => done(simulate_command(command)),
        Command::Crosscheck {
            arm,
            states,
            seed,
            tolerance,
            out,
        } => {
            let options = TermOptions {
                states: *states,
                seed: *seed,
                tolerance: *tolerance,
                ..TermOptions::default()
            };
            crosscheck_command(arm, options, out)
        }
        Command::Reproduce {
            out_dir,
            dt,
            duration,
            saturation,
            json,
        } => done(reproduce_command(
            out_dir,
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
                reference: reference.clone(),
                ..AuditOptions::default()
            };
            audit_command(urdf.as_ref(), equations.as_ref(), options, *strict, out)
        }
        Command::Derive(args) => done(cli_derive::run(args)),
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
        Command::Reproduce { json, .. } => *json,
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(code) => code,
        Err(e) => {
            if wants_json(&cli) {
                println!("{}", json!({"error": e.to_string()}));
            }
            eprintln!("armcheck: error: {e}");
            ExitCode::FAILURE
        }
    }
}
