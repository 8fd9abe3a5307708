//! `armcheck simulate`: a closed-loop point-to-point move on the analytic,
//! Rapier and/or MuJoCo plant, with CSV runs and figures under `--out`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use nalgebra::Vector3;

use armcheck::control::PidRule;
use armcheck::output::simulate::{
    FollowOptions, PidOptions, SimulateError, SimulateOptions, controller_kinds, plant_kinds,
    simulate,
};
use armcheck::paper::Branch;
use armcheck::scenario::PlantKind;
use armcheck::scenario::follow::ReferenceTrajectory;

use super::Failure;
use super::args::{
    Arm, Design, Joints, Output, joints_or_ik, parse_joints, parse_vec3, positive, sample_stride,
};
use super::mujoco::MujocoArgs;
use super::print::emit;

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

#[cfg(feature = "mujoco")]
type MujocoSetup = armcheck::engine::mujoco::MujocoOptions;
#[cfg(not(feature = "mujoco"))]
type MujocoSetup = ();

/// The plants `--plant` names, and MuJoCo's reading options when it is one.
fn plants(args: &SimulateArgs) -> Result<(Vec<PlantKind>, Option<MujocoSetup>), Failure> {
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
        Ok((plant_kinds(&args.plant).map_err(source)?, None))
    }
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
    let setup = args.design.setup(
        &model,
        reference.start().q,
        reference.q.row(last).transpose(),
        &args.mujoco.compiler.models()?,
    )?;
    let (plants, mujoco) = plants(args)?;
    let options = FollowOptions {
        plants,
        dt: args.dt,
        duration: args.duration,
        omega: args.pid_omega,
        zeta: args.pid_zeta,
        #[cfg(feature = "mujoco")]
        mujoco: mujoco.unwrap_or_default(),
        out_dir: args.out_dir.clone(),
        every: args.every,
    };
    #[cfg(not(feature = "mujoco"))]
    let _ = mujoco;
    let done =
        armcheck::output::simulate::follow(&model, reference, setup, &options).map_err(source)?;
    let report = done.report();
    emit(&args.out, &report, |_| report.text())?;
    Ok(ExitCode::SUCCESS)
}

/// Runs `simulate`.
pub(crate) fn run(args: &SimulateArgs) -> Result<ExitCode, Failure> {
    if let Some(path) = &args.follow {
        return follow(args, path);
    }
    let model = args.arm.load()?;
    let setup = args.design.setup(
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
    let mut options = SimulateOptions {
        plants: Vec::new(),
        controllers: Vec::new(),
        dt: args.dt,
        duration: args.duration.unwrap_or(3.0),
        pid: PidOptions {
            kp: args.kp.as_ref().map(|v| v.values().to_vec()),
            ki: args.ki.as_ref().map(|v| v.values().to_vec()),
            kd: args.kd.as_ref().map(|v| v.values().to_vec()),
            omega: args.pid_omega,
            zeta: args.pid_zeta,
            rule: args.pid_rule.as_deref().map(|rule| match rule {
                "per-joint" => PidRule::PerJoint,
                "decoupled" => PidRule::Decoupled,
                _ => PidRule::ComputedTorque,
            }),
        },
        #[cfg(feature = "mujoco")]
        mujoco: Default::default(),
        out_dir: args.out_dir.clone(),
        every: args.every,
        decimate: true,
        progress: super::progress::bars(false),
    };
    let (plants, mujoco) = plants(args)?;
    options.plants = plants;
    #[cfg(feature = "mujoco")]
    if let Some(mujoco) = mujoco {
        options.mujoco = mujoco;
    }
    #[cfg(not(feature = "mujoco"))]
    let _ = mujoco;
    options.controllers = controller_kinds(&args.controller).map_err(source)?;
    let done = simulate(&model, setup, &options).map_err(source)?;
    if let Some(html) = &args.html {
        let motions = armcheck::view::run_motions(&done.runs);
        let urdf = armcheck::view::UrdfText::read(args.arm.path())?;
        let page = armcheck::view::motion_page(&urdf, &model, &motions, Vec::new())?;
        super::view::write_page(&page, html)?;
    }
    emit(&args.out, &done.report(), |_| done.text(&model))?;
    Ok(ExitCode::SUCCESS)
}

/// A library error as its cause, so the printing tells output errors apart.
fn source(e: SimulateError) -> Failure {
    e.into_source()
}
