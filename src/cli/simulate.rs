//! `armcheck simulate`: a closed-loop point-to-point move on the analytic,
//! Rapier and/or MuJoCo plant, with CSV runs and figures under `--out`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use nalgebra::Vector3;

use armcheck::control::{PidGains, PidRule};
use armcheck::output::OutputDir;
use armcheck::output::runs::write_runs;
use armcheck::paper::{self, Branch};
use armcheck::scenario::follow::{FollowError, FollowReport, ReferenceTrajectory, run_follow};
use armcheck::scenario::{
    ControllerKind, Gains, PlantKind, SimulateReport, WeightRule, choose_step, csv_stride,
    run_moves,
};

use super::Failure;
use super::args::{
    Arm, Design, Joints, Output, joints_or_ik, parse_joints, parse_vec3, positive, recording,
    sample_stride,
};
use super::mujoco::MujocoArgs;
use super::print::{emit, fmt_vec};

/// Arguments of `simulate`.
#[derive(Args)]
pub(crate) struct SimulateArgs {
    #[command(flatten)]
    pub(crate) arm: Arm,
    /// Start joint positions, at rest (rad, or m for prismatic joints).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints, required_unless_present_any = ["from_xyz", "follow"], conflicts_with = "from_xyz")]
    from: Option<Joints>,
    /// Goal joint positions (rad, or m for prismatic joints).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_joints, required_unless_present_any = ["to_xyz", "follow"], conflicts_with = "to_xyz")]
    to: Option<Joints>,
    /// Start tool position in the root frame, in metres, solved by IK.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
    from_xyz: Option<Vector3<f64>>,
    /// Goal tool position in the root frame, in metres, solved by IK.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
    to_xyz: Option<Vector3<f64>>,
    /// Instead of a move, follow this reference (a CSV of t, q1…, qd1…, qdd1…,
    /// as `armcheck excite --csv` writes it) by computed torque,
    /// τ = ID(q, q̇, q̈_r + ω² e + ω³/10 ∫e + 2ζω ė) + D q̇, from its first state;
    /// reports the tracking error per joint, and with --out writes
    /// run_PLANT_follow.csv (t, q, qd, tau: what log-check and identify read).
    #[arg(long, value_name = "REF.csv", conflicts_with_all = ["from", "to", "from_xyz", "to_xyz", "kp", "ki", "kd", "pid_rule", "html"])]
    follow: Option<PathBuf>,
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
    mujoco: MujocoArgs,
    /// Time step of both plants (s).
    #[arg(long, default_value = "1e-4", allow_hyphen_values = true, value_parser = positive)]
    dt: f64,
    /// Length of the run (s) [default: 3; with --follow the reference's length].
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    duration: Option<f64>,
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
    /// The PID tuning rule's shape: `computed-torque` (default; the
    /// decoupled gains scheduled with M(q): τ = ID(q, q̇, ω² e + ω³/10 ∫e −
    /// 2ζω q̇) + D q̇, the same poles at every configuration), `decoupled`
    /// (Kp = ω² M(goal), Kd = 2ζω M(goal) − D, every mode the same poles about
    /// the goal) or `per-joint` (each joint alone with M_ii, as `reproduce` does).
    #[arg(long, value_parser = ["computed-torque", "decoupled", "per-joint"])]
    pid_rule: Option<String>,
    /// Write CSV runs and SVG figures here (streamed as the runs go).
    #[arg(long = "out", value_name = "DIR")]
    out_dir: Option<PathBuf>,
    /// Write every N-th sample of each run to its CSV (and the last); 1 writes all (default: the stride that keeps the move's CSVs within about 10 MB).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = sample_stride)]
    every: Option<usize>,
    /// Also write one self-contained HTML page: the motion with a time slider, the other runs as ghosts, the plots.
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    #[command(flatten)]
    design: Design,
    #[command(flatten)]
    pub(crate) out: Output,
}

/// `word` as a list of kinds: one of `all`'s names, or `both`.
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

/// The plants `--plant` names.
fn plant_kinds(args: &SimulateArgs) -> Result<(Vec<PlantKind>, Option<MujocoSetup>), Failure> {
    if args.plant == "mujoco" {
        #[cfg(feature = "mujoco")]
        {
            let (kind, options) = args.mujoco.plant()?;
            Ok((vec![kind], Some(options)))
        }
        #[cfg(not(feature = "mujoco"))]
        {
            let Err(e) = args.mujoco.plant();
            Err(e.into())
        }
    } else {
        Ok((
            kinds(
                &args.plant,
                "plant",
                [
                    ("analytic", PlantKind::Analytic),
                    ("rapier", PlantKind::Rapier),
                ],
            )?,
            None,
        ))
    }
}

#[cfg(feature = "mujoco")]
type MujocoSetup = armcheck::engine::mujoco::MujocoOptions;
#[cfg(not(feature = "mujoco"))]
type MujocoSetup = ();

/// `--pid-omega`, `--pid-zeta` into the setup's tuning, each checked.
fn tuning(args: &SimulateArgs, setup: &mut armcheck::scenario::MoveSetup) -> Result<(), Failure> {
    for (flag, value) in [
        ("--pid-omega", args.pid_omega),
        ("--pid-zeta", args.pid_zeta),
    ] {
        if let Some(v) = value {
            if !(v.is_finite() && v > 0.0) {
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
    if let Some(w) = args.pid_omega {
        setup.pid_tuning.omega = w;
    }
    if let Some(z) = args.pid_zeta {
        setup.pid_tuning.zeta = z;
    }
    Ok(())
}

/// Runs `simulate --follow`.
fn follow(args: &SimulateArgs, path: &std::path::Path) -> Result<ExitCode, Failure> {
    let model = args.arm.load()?;
    let reference = ReferenceTrajectory::read(path, &model)?;
    if args.controller != "both" && args.controller != "pid" {
        return Err(format!(
            "--follow tracks the reference by computed torque (a PID on the acceleration); --controller {} does not apply",
            args.controller
        )
        .into());
    }
    let last = reference.t.len() - 1;
    let mut setup = args.design.setup(
        &model,
        reference.start().q,
        reference.q.row(last).transpose(),
        &args.mujoco.compiler.models()?,
    )?;
    tuning(args, &mut setup)?;
    setup.dt = args.dt;
    setup.duration = match args.duration {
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
    let (plants, mujoco) = plant_kinds(args)?;
    #[cfg(feature = "mujoco")]
    if let Some(options) = mujoco {
        setup.mujoco = options;
    }
    #[cfg(not(feature = "mujoco"))]
    let _ = mujoco;
    let staged = args.out_dir.as_deref().map(OutputDir::new).transpose()?;
    let samples = armcheck::sim::runner::samples(
        setup.dt,
        setup.duration,
        armcheck::sim::MAX_STEPS,
        "the run's time",
    )?;
    let every = args
        .every
        .unwrap_or_else(|| csv_stride(plants.len(), samples, model.dof()));
    let runs = run_follow(&model, &setup, &reference, &plants, every)?;
    let mut files = Vec::new();
    if let Some(dir) = staged {
        for r in &runs {
            r.trajectory
                .write_csv(dir.file(&format!("run_{}_follow.csv", r.plant.name())))?;
        }
        files = dir.finish()?;
    }
    let report = FollowReport::new(&setup, &reference, &runs, every, &files);
    emit(&args.out, &report, |_| report.text())?;
    Ok(ExitCode::SUCCESS)
}

/// Runs `simulate`.
pub(crate) fn run(args: &SimulateArgs) -> Result<ExitCode, Failure> {
    if let Some(path) = &args.follow {
        return follow(args, path);
    }
    let model = args.arm.load()?;
    let mut setup = args.design.setup(
        &model,
        joints_or_ik(
            &model,
            args.from.as_ref(),
            args.from_xyz.as_ref(),
            args.branch,
            "--from",
        )?,
        joints_or_ik(
            &model,
            args.to.as_ref(),
            args.to_xyz.as_ref(),
            args.branch,
            "--to",
        )?,
        &args.mujoco.compiler.models()?,
    )?;
    setup.dt = args.dt;
    setup.duration = args.duration.unwrap_or(3.0);
    setup.pid_gains = match (&args.kp, &args.ki, &args.kd) {
        (Some(p), Some(i), Some(d)) => Some(PidGains::per_joint(
            &p.vector(&model, "--kp")?,
            &i.vector(&model, "--ki")?,
            &d.vector(&model, "--kd")?,
        )?),
        (None, None, None) => None,
        _ => return Err("give all of --kp, --ki and --kd, or none".into()),
    };
    tuning(args, &mut setup)?;
    if let Some(rule) = &args.pid_rule {
        if setup.pid_gains.is_some() {
            return Err(
                "--pid-rule shapes the PID rule; it cannot go with --kp, --ki, --kd".into(),
            );
        }
        setup.pid_tuning.rule = match rule.as_str() {
            "per-joint" => PidRule::PerJoint,
            "decoupled" => PidRule::Decoupled,
            _ => PidRule::ComputedTorque,
        };
    }
    let (plants, mujoco) = plant_kinds(args)?;
    #[cfg(feature = "mujoco")]
    if let Some(options) = mujoco {
        setup.mujoco = options;
    }
    #[cfg(not(feature = "mujoco"))]
    let _ = mujoco;
    let controllers = kinds(
        &args.controller,
        "controller",
        [("lqr", ControllerKind::Lqr), ("pid", ControllerKind::Pid)],
    )?;
    if setup.weight_rule == WeightRule::Paper {
        paper::default_weights(&model, &mut setup)?;
    }
    let step = choose_step(&model, &setup, &controllers)?;
    setup.dt = step.dt;
    let staged = args.out_dir.as_deref().map(OutputDir::new).transpose()?;
    setup.recording = recording(staged.as_ref(), 1);
    let samples = setup.recording.samples(setup.dt, setup.duration)?;
    let runs_in_all = plants.len() * controllers.len();
    let every = staged.as_ref().map(|_| {
        args.every
            .unwrap_or_else(|| csv_stride(runs_in_all, samples, model.dof()))
    });
    setup.recording = recording(staged.as_ref(), every.unwrap_or(1));
    let runs = run_moves(&model, &setup, &plants, &controllers)?;
    // The page is built (every number checked finite) before any file is written.
    let page = match &args.html {
        Some(_) => {
            let motions: Vec<(String, &armcheck::sim::Trajectory)> = runs
                .iter()
                .map(|r| {
                    (
                        format!("{} {}", r.plant.name(), r.controller),
                        &r.trajectory,
                    )
                })
                .collect();
            let urdf = armcheck::view::UrdfText::read(args.arm.path())?;
            Some(armcheck::view::motion_page(
                &urdf,
                &model,
                &motions,
                Vec::new(),
            )?)
        }
        None => None,
    };
    let files = match staged {
        Some(dir) => write_runs(dir, &model, &setup, &runs)?,
        None => Vec::new(),
    };
    if let (Some(page), Some(html)) = (&page, &args.html) {
        super::view::write_page(page, html)?;
    }
    let gains = Gains::of_controllers(&model, &setup, &controllers)?;
    let report = SimulateReport::new(&setup, &runs, gains.clone(), step.clone(), every, &files);
    emit(&args.out, &report, |_| {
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
        t += &gains.text();
        for f in &files {
            t += &format!("wrote {}\n", f.display());
        }
        t
    })?;
    Ok(ExitCode::SUCCESS)
}
