//! `armcheck diff A [B] [--engine mujoco|rapier3d-urdf]`: two readings of
//! one robot, body by body (the library's [`armcheck::diff`]).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use armcheck::diff::{self, Against, DiffOptions, DiffReport, NameMap};

use super::Failure;
use super::mujoco::MujocoArgs;
use super::print::say;

/// The `diff` command's arguments.
#[derive(Args)]
pub struct DiffArgs {
    /// A: the URDF file.
    pub a: PathBuf,
    /// B: a second URDF file, or an MJCF file read through MuJoCo (feature `mujoco`); omit it and give --engine to compare A with an engine's reading.
    pub b: Option<PathBuf>,
    /// Compare A with how this engine reads it: mujoco or rapier3d-urdf (features of those names).
    #[arg(long)]
    pub engine: Option<String>,
    /// Tip link of A's chain (B's is its mapped name).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// A name in A and its name in B (repeatable), e.g. --map shoulder=joint1,
    /// or a rule for renamed joints and links with one `*` a side, e.g. --map 'panda_*=fr3_*'.
    #[arg(long = "map", value_name = "NAME_A=NAME_B", value_parser = parse_pair)]
    pub map: Vec<(String, String)>,
    /// Sampled states for poses and terms.
    #[arg(long, default_value_t = diff::DEFAULT_STATES)]
    pub states: usize,
    /// Tolerance: m and rad for poses, axes and centres of mass; relative for
    /// mass, inertia, limits and the terms; absolute for damping, friction, armature.
    #[arg(long, default_value_t = diff::DEFAULT_TOL)]
    pub tol: f64,
    /// Seed of the sampled states.
    #[arg(long, default_value_t = diff::DEFAULT_SEED)]
    pub seed: u64,
    #[command(flatten)]
    pub mujoco: MujocoArgs,
    /// Also write one self-contained HTML page: both readings' centres of mass and inertia boxes, the bodies that part highlighted.
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    /// Print one JSON document on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn parse_pair(s: &str) -> Result<(String, String), String> {
    let (a, b) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not NAME_A=NAME_B"))?;
    let (a, b) = (a.trim(), b.trim());
    if a.is_empty() || b.is_empty() {
        return Err(format!(
            "'{s}' names no joint: give NAME_A=NAME_B (or a rule PREFIX_A*=PREFIX_B*)"
        ));
    }
    Ok((a.to_string(), b.to_string()))
}

fn table(r: &DiffReport) -> String {
    let mut t = format!("A: {}\nB: {}\n", r.a, r.b);
    for c in r.joints.iter().chain(&r.bodies) {
        for q in c.quantities.iter().filter(|q| q.differs) {
            t += &format!(
                "  {:<24} {:<10} differs by {:.3e}\n",
                c.name, q.quantity, q.difference
            );
        }
    }
    t += &format!(
        "terms: M {:.2e}, G {:.2e}, b {:.2e} (max relative, {} states)\n",
        r.terms.m.max_rel, r.terms.g.max_rel, r.terms.b.max_rel, r.states
    );
    if r.agree {
        t += &format!("agree within {}\n", r.tol);
    } else if r.divergences.is_empty() {
        t += "bodies and joints agree; the terms differ\n";
    }
    for (k, d) in r.divergences.iter().enumerate() {
        // The base's divergence comes first; the bodies below are then
        // compared in B's base frame.
        let what = if k == 0 && r.base.differs {
            "base (the bodies below are compared in its frame)"
        } else {
            "body"
        };
        t += &format!(
            "{} {what} '{}': {} differs, likely cause {}\n  A: {}\n  B: {}\n",
            if k == 0 { "first divergence:" } else { "then:" },
            d.body,
            d.quantity,
            serde_json::to_value(d.cause).unwrap_or_default(),
            d.a,
            d.b
        );
    }
    t
}

/// Runs `diff`; exit status 3 when the readings disagree.
pub fn run(args: &DiffArgs) -> Result<ExitCode, Failure> {
    if !(args.tol > 0.0 && args.tol.is_finite()) {
        return Err(format!("--tol {} is not a positive number", args.tol).into());
    }
    if args.states == 0 || args.states > 100_000 {
        return Err(format!("--states {} is not in 1..=100000", args.states).into());
    }
    let options = DiffOptions {
        tip: args.tip.clone(),
        map: NameMap(args.map.clone()),
        states: args.states,
        seed: args.seed,
        tol: args.tol,
    };
    let against = match (&args.b, args.engine.as_deref()) {
        (Some(path), None) => Against::File(path),
        (None, Some(engine)) => engine_reading(engine, args)?,
        _ => {
            return Err("give either a second file B or --engine, not both and not neither".into());
        }
    };
    let diff::FileDiff { model, b, report } = diff::diff_file(&args.a, &against, &options)?;
    if let Some(html) = &args.html {
        let page = armcheck::view::diff_page(&args.a, &model, &b, &report, Vec::new())?;
        super::view::write_page(&page, html)?;
    }
    if args.json {
        say(&(serde_json::to_string_pretty(&report)? + "\n"))?;
    } else {
        say(&table(&report))?;
    }
    Ok(if report.agree {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

#[cfg(not(all(feature = "mujoco", feature = "rapier3d-urdf")))]
fn missing(engine: &str) -> Failure {
    format!(
        "this armcheck was built without the '{engine}' feature: build with `--features {engine}`"
    )
    .into()
}

/// B read by an engine's own importer from A.
fn engine_reading<'a>(engine: &str, args: &DiffArgs) -> Result<Against<'a>, Failure> {
    let _ = args;
    match engine {
        #[cfg(feature = "mujoco")]
        "mujoco" => {
            let (_, options) = args.mujoco.plant()?;
            Ok(Against::Mujoco(options))
        }
        #[cfg(feature = "rapier3d-urdf")]
        "rapier3d-urdf" => Ok(Against::Rapier3dUrdf),
        #[cfg(not(feature = "mujoco"))]
        "mujoco" => Err(missing(engine)),
        #[cfg(not(feature = "rapier3d-urdf"))]
        "rapier3d-urdf" => Err(missing(engine)),
        other => Err(format!("--engine is mujoco or rapier3d-urdf, not '{other}'").into()),
    }
}
