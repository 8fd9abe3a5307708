//! The `armcheck` command line: parses arguments, calls the library, prints.
//! With `--json` every command prints exactly one JSON document on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use nalgebra::{DVector, Vector3};
use serde::Serialize;
use serde_json::{Value, json};

use armcheck::audit::equations::Equations;
use armcheck::audit::{self, AuditOptions, Verdict};
use armcheck::dynamics::{self, MODEL_NAMES, Terms};
use armcheck::summary::ArmSummary;
use armcheck::{ArmModel, LoadOptions, kinematics};

type Failure = Box<dyn std::error::Error>;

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
struct Arm {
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
    fn load(&self) -> Result<ArmModel, Failure> {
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

#[derive(Args)]
struct Output {
    /// Print one JSON document on stdout instead of tables.
    #[arg(long)]
    json: bool,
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
}

/// The paper's arm and its printed equations, shipped with the crate.
const PAPER_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/spherical_arm.urdf");
const PAPER_EQUATIONS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/equations/paper.toml");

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
    let urdf = urdf.cloned().unwrap_or_else(|| PathBuf::from(PAPER_URDF));
    let model = ArmModel::from_urdf_file(&urdf, &LoadOptions::default())?;
    let file = equations
        .cloned()
        .unwrap_or_else(|| PathBuf::from(PAPER_EQUATIONS));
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

fn run(cli: &Cli) -> Result<ExitCode, Failure> {
    let done = |r: Result<(), Failure>| r.map(|_| ExitCode::SUCCESS);
    match &cli.command {
        Command::Info { arm, out } => done(info(arm, out)),
        Command::Fk { arm, q, out } => done(fk(arm, q, out)),
        Command::Dynamics {
            arm,
            q,
            qd,
            model,
            out,
        } => done(dynamics_command(arm, q, qd.as_ref(), model, out)),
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
    }
}

fn wants_json(cli: &Cli) -> bool {
    match &cli.command {
        Command::Info { out, .. }
        | Command::Fk { out, .. }
        | Command::Dynamics { out, .. }
        | Command::Audit { out, .. } => out.json,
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
