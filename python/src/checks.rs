//! The checks, returning what the CLI's `--json` prints: each gives the
//! library's report serialised as JSON text, which `armcheck.Result` (in
//! `armcheck/_result.py`) wraps with the same keys and values.

use std::path::PathBuf;

use armcheck::audit::equations::Equations;
use armcheck::audit::{AuditOptions, audit as run_audit};
use armcheck::control::PidRule;
use armcheck::crosscheck::{TermOptions, crosscheck as run_crosscheck};
use armcheck::diff::{Against, DiffError, DiffOptions, NameMap, diff_file};
use armcheck::identify::Options;
use armcheck::identify::report::identify_log;
use armcheck::lint::{LintOptions, lint_file};
use armcheck::log::check::{ModelCheck, check_log};
use armcheck::log::{LogOptions, read_log};
use armcheck::model::UrdfDocument;
use armcheck::output::OutputDir;
use armcheck::output::reproduce::{ReproduceOptions, reproduce as run_reproduce};
use armcheck::output::simulate::{
    DesignOptions, FollowOptions, PidOptions, SimulateError, SimulateOptions, controller_kinds,
    follow as run_follow, plant_kinds, simulate as run_simulate,
};
use armcheck::paper::{Branch, UnknownBranch};
use armcheck::registry;
use armcheck::scenario::ScenarioError;
use armcheck::scenario::follow::ReferenceTrajectory;
use armcheck::symbolic::params::SymbolChoice;
use armcheck::symbolic::report::{DeriveOptions, derive_arm, parse_terms};
use armcheck::{ArmModel, LoadOptions};
use armcheck::{models, paper};
use nalgebra::{DMatrix, DVector, Vector3};
use pyo3::prelude::*;
use serde::Serialize;

use crate::errors::{Failure, guard};
use crate::model::Model;
use crate::pages;

/// The audit of `equations` (a TOML file; `None`: the paper's printed
/// equations, which fit the paper's arm) on `model`'s arm, as JSON text.
#[pyfunction]
#[pyo3(name = "_audit", signature = (model, equations, tol, states, families, family_states, seed, reference))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn audit(
    py: Python<'_>,
    model: &Model,
    equations: Option<PathBuf>,
    tol: f64,
    states: usize,
    families: usize,
    family_states: usize,
    seed: u64,
    reference: &str,
) -> PyResult<String> {
    let arm = model.arm();
    py.detach(|| {
        guard(|| {
            let dof = arm.dof();
            let eq = match &equations {
                Some(path) => Equations::from_file(path, dof),
                None => Equations::from_str(paper::EQUATIONS, paper::EQUATIONS_NAME, dof),
            }
            .map_err(|e| Failure::Check(e.to_string()))?;
            let options = AuditOptions {
                tolerance: tol,
                states,
                families,
                family_states,
                seed,
                reference: models::by_name(reference)?,
            };
            let report =
                run_audit(arm, &eq, &options).map_err(|e| Failure::Check(e.to_string()))?;
            json(&report)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// Every model of the registry against `reference` at `states` random
/// states, and the closed-loop trajectories, as JSON text (`armcheck
/// crosscheck --json`).
#[pyfunction]
#[pyo3(name = "_crosscheck", signature = (model, states, seed, tol, reference, html))]
pub(crate) fn crosscheck(
    py: Python<'_>,
    model: &Model,
    states: usize,
    seed: u64,
    tol: f64,
    reference: &str,
    html: Option<PathBuf>,
) -> PyResult<String> {
    let arm = model.arm();
    py.detach(|| {
        guard(|| {
            let options = TermOptions {
                states,
                seed,
                tolerance: tol,
                reference: models::by_name(reference)?,
                about: None,
                #[cfg(feature = "mujoco")]
                mujoco: Default::default(),
            };
            let report = run_crosscheck(arm, models::ALL, &options)
                .map_err(|e| Failure::Check(e.to_string()))?;
            let page = pages::build_if(&html, || {
                armcheck::view::crosscheck_page(&pages::urdf_of(model), arm, &report)
            })?;
            pages::write_if(page, &html)?;
            json(&report)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// The linter's findings on the URDF file `path`, as JSON text (`armcheck
/// lint --json`); `package_paths` then `ROS_PACKAGE_PATH`'s folders are
/// searched for `package://` meshes, as the CLI does.
#[pyfunction]
#[pyo3(name = "_lint", signature = (path, package_paths, tip, density, html))]
pub(crate) fn lint(
    py: Python<'_>,
    path: PathBuf,
    package_paths: Vec<PathBuf>,
    tip: Option<String>,
    density: (f64, f64),
    html: Option<PathBuf>,
) -> PyResult<String> {
    let options = LintOptions {
        tip,
        package_paths: armcheck::lint::package_search_path(&package_paths),
        density,
    };
    py.detach(|| {
        guard(|| {
            let (report, _) =
                lint_file(&path, &options).map_err(|e| Failure::Check(e.to_string()))?;
            let page = pages::build_if(&html, || {
                armcheck::view::lint_page(&path, &report, &options)
            })?;
            pages::write_if(page, &html)?;
            json(&report)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// The exact closed forms of `terms` with `symbols` as symbols, as JSON
/// text (`armcheck derive --json`) and as the text `armcheck derive
/// [--format FORMAT]` prints.
#[pyfunction]
#[pyo3(name = "_derive", signature = (model, terms, symbols, states, seed, format))]
pub(crate) fn derive(
    py: Python<'_>,
    model: &Model,
    terms: &str,
    symbols: &str,
    states: usize,
    seed: u64,
    format: Option<&str>,
) -> PyResult<(String, String)> {
    let arm = model.arm();
    py.detach(|| {
        guard(|| {
            let check = |e: armcheck::symbolic::SymbolicError| Failure::Check(e.to_string());
            let (terms, regressor) = parse_terms(terms).map_err(check)?;
            let options = DeriveOptions {
                symbols: SymbolChoice::parse(symbols).map_err(check)?,
                terms,
                regressor,
                base_states: states,
                base_seed: seed,
            };
            let d = derive_arm(arm, &options).map_err(check)?;
            let text = match format {
                None => d.text(),
                Some("toml") => d.toml(),
                Some("latex") => d.latex(),
                Some("markdown") => d.markdown(),
                Some(other) => {
                    return Err(Failure::Check(format!(
                        "format is toml, latex or markdown, not '{other}'"
                    )));
                }
            };
            Ok((json(&d)?, text))
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// `a` against the URDF or MJCF file `b`, body by body, as JSON text
/// (`armcheck diff A B --json`), or against an engine's own reading of
/// `a` (`--engine`: MuJoCo's, in a package built with `mujoco`).
#[pyfunction]
#[pyo3(name = "_diff", signature = (a, b, engine, tip, map, states, tol, seed, html))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn diff(
    py: Python<'_>,
    a: PathBuf,
    b: Option<PathBuf>,
    engine: Option<String>,
    tip: Option<String>,
    map: Vec<(String, String)>,
    states: usize,
    tol: f64,
    seed: u64,
    html: Option<PathBuf>,
) -> PyResult<String> {
    py.detach(|| {
        guard(|| {
            let against = match (&b, engine) {
                (Some(path), None) => Against::File(path),
                (None, Some(engine)) => engine_reading(&engine)?,
                _ => {
                    return Err(Failure::Check(
                        "give either a second file b or engine, not both and not neither".into(),
                    ));
                }
            };
            let options = DiffOptions {
                tip,
                map: NameMap(map),
                states,
                seed,
                tol,
            };
            let done = diff_file(&a, &against, &options).map_err(|e| match e {
                DiffError::Model(e) => Failure::Model(e),
                other => Failure::Check(other.to_string()),
            })?;
            let page = pages::build_if(&html, || {
                armcheck::view::diff_page(&a, &done.model, &done.b, &done.report, Vec::new())
            })?;
            pages::write_if(page, &html)?;
            json(&done.report)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// B read by an engine's own importer from A: MuJoCo's (the `mujoco`
/// feature, default compiler options as the CLI's); rapier3d-urdf's is a
/// feature of the CLI only.
fn engine_reading<'a>(engine: &str) -> Result<Against<'a>, Failure> {
    match engine {
        #[cfg(feature = "mujoco")]
        "mujoco" => Ok(Against::Mujoco(
            armcheck::engine::mujoco::MujocoOptions::default(),
        )),
        #[cfg(not(feature = "mujoco"))]
        "mujoco" => Err(Failure::Check(format!(
            "engine 'mujoco': {}",
            crate::errors::HOW_TO_GET_MUJOCO
        ))),
        "rapier3d-urdf" => Err(Failure::Check(
            "engine 'rapier3d-urdf': the package does not read rapier3d-urdf's importer (a cargo feature of the CLI); give a second file b".into(),
        )),
        other => Err(Failure::Check(format!(
            "engine is 'mujoco' or 'rapier3d-urdf', not '{other}'"
        ))),
    }
}

/// How a log is read (the CLI's `LogArgs`).
fn log_options(
    columns: Vec<(String, String)>,
    degrees: bool,
    cutoff: f64,
    max_gap: f64,
) -> LogOptions {
    LogOptions {
        columns,
        degrees,
        cutoff_hz: Some(cutoff),
        max_gap_s: max_gap,
        ..LogOptions::default()
    }
}

/// `reference` (a model name, or `all`) along the CSV log `log` of
/// `model`'s arm, as JSON text (`armcheck log-check --json`), and per model
/// that ran its predicted torques (samples × nq, row-major) with the log's
/// times and measured torques.
#[pyfunction]
#[pyo3(name = "_log_check", signature = (model, log, columns, degrees, cutoff, max_gap, models, html))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(crate) fn log_check(
    py: Python<'_>,
    model: &Model,
    log: PathBuf,
    columns: Vec<(String, String)>,
    degrees: bool,
    cutoff: f64,
    max_gap: f64,
    models: &str,
    html: Option<PathBuf>,
) -> PyResult<(String, Vec<f64>, Vec<f64>, Vec<(String, Vec<f64>)>)> {
    let arm = model.arm();
    let options = log_options(columns, degrees, cutoff, max_gap);
    py.detach(|| {
        guard(|| {
            let registry = registry::by_name_or_all(models)?;
            let log = read_log(&log, arm, &options).map_err(|e| Failure::Check(e.to_string()))?;
            let report = check_log(arm, &log, &registry);
            let page = pages::build_if(&html, || {
                armcheck::view::log_check_page(
                    &pages::urdf_of(model),
                    arm,
                    &log,
                    &report,
                    Vec::new(),
                )
            })?;
            pages::write_if(page, &html)?;
            let predicted = report
                .models
                .iter()
                .filter_map(|(name, check)| match check {
                    ModelCheck::Ran { predicted, .. } => Some((name.clone(), row_major(predicted))),
                    ModelCheck::Unavailable { .. } => None,
                })
                .collect();
            Ok((
                json(&report)?,
                log.t.clone(),
                row_major(&log.tau),
                predicted,
            ))
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// `m`'s entries row by row.
fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

/// The inertial parameters and friction the CSV log `log` supports for
/// `model`'s arm, as JSON text (`armcheck identify --json`), and with
/// `fitted` the URDF with the consistent fit.
#[pyfunction]
#[pyo3(name = "_identify", signature = (model, log, columns, degrees, cutoff, max_gap, friction, friction_width, prior, validate_from, fitted, html))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn identify(
    py: Python<'_>,
    model: &Model,
    log: PathBuf,
    columns: Vec<(String, String)>,
    degrees: bool,
    cutoff: f64,
    max_gap: f64,
    friction: bool,
    friction_width: f64,
    prior: f64,
    validate_from: f64,
    fitted: bool,
    html: Option<PathBuf>,
) -> PyResult<(String, Option<String>)> {
    let arm = model.arm();
    let log_options = log_options(columns, degrees, cutoff, max_gap);
    let options = Options {
        friction,
        friction_width,
        prior,
        validate_from,
    };
    py.detach(|| {
        guard(|| {
            let doc = UrdfDocument::parse(model.text(), arm.source())?;
            let (report, text) = identify_log(&doc, arm, &log, &log_options, &options, fitted)
                .map_err(|e| Failure::Check(e.to_string()))?;
            let page = pages::build_if(&html, || {
                armcheck::view::identify_page(&pages::urdf_of(model), arm, &report, Vec::new())
            })?;
            pages::write_if(page, &html)?;
            Ok((json(&report)?, text))
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// The paper's whole experiment on `model`'s arm (`None`: the paper's
/// shipped arm) with its report, runs and figures written into `out`, as
/// JSON text (`armcheck reproduce --json`).
#[pyfunction]
#[pyo3(name = "_reproduce", signature = (model, out, dt, duration, saturation, every, html))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn reproduce(
    py: Python<'_>,
    model: Option<&Model>,
    out: PathBuf,
    dt: f64,
    duration: f64,
    saturation: bool,
    every: usize,
    html: Option<PathBuf>,
) -> PyResult<String> {
    let arm = model.map(Model::arm);
    py.detach(|| {
        guard(|| {
            run_length(dt, duration, Some(every))?;
            let shipped;
            let arm = match arm {
                Some(arm) => arm,
                None => {
                    shipped = ArmModel::from_urdf_str(
                        paper::ARM_URDF,
                        paper::ARM_URDF_NAME,
                        &LoadOptions::default(),
                    )?;
                    &shipped
                }
            };
            let staged = OutputDir::new(&out).map_err(|e| Failure::Check(e.to_string()))?;
            let options = ReproduceOptions {
                dt,
                duration,
                saturation,
                every,
                progress: None,
            };
            let done = run_reproduce(arm, staged, &options, &|_| {})
                .map_err(|e| Failure::Check(e.to_string()))?;
            if let Some(page_out) = &html {
                let urdf = match model {
                    Some(model) => pages::urdf_of(model),
                    None => armcheck::view::UrdfText::paper_arm(),
                };
                let runs = armcheck::view::run_motions(&done.experiment.runs);
                let markdown = std::fs::read_to_string(out.join("report.md")).map_err(|e| {
                    Failure::Check(format!("{}: {e}", out.join("report.md").display()))
                })?;
                let page = armcheck::view::report_page(&urdf, arm, &runs, &markdown)
                    .map_err(pages::failure)?;
                pages::write(&page, page_out)?;
            }
            json(&done.document)
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// `dt` and `duration` positive and finite, `every` (a CSV stride) at least 1.
fn run_length(dt: f64, duration: f64, every: Option<usize>) -> Result<(), Failure> {
    for (name, value) in [("dt", dt), ("duration", duration)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(Failure::Check(format!(
                "{name} = {value} must be positive and finite"
            )));
        }
    }
    if every == Some(0) {
        return Err(Failure::Check(
            "every = 0: write every N-th sample, N >= 1".into(),
        ));
    }
    Ok(())
}

/// One run's kept samples: its plant, controller, and t, q, q̇, τ (samples
/// × nq, row-major).
pub(crate) type RunSamples = (String, String, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// A closed-loop move of `model`'s arm under its dynamics model, as JSON
/// text (`armcheck simulate --json`), its text, and each run's kept samples.
#[pyfunction]
#[pyo3(name = "_simulate", signature = (model, start, goal, from_xyz, to_xyz, branch, controller, plant, dt, duration, kp, ki, kd, pid_omega, pid_zeta, pid_rule, q_diag, r_diag, saturation, out, every, every_sample, html))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate(
    py: Python<'_>,
    model: &Model,
    start: Option<Vec<f64>>,
    goal: Option<Vec<f64>>,
    from_xyz: Option<Vec<f64>>,
    to_xyz: Option<Vec<f64>>,
    branch: &str,
    controller: &str,
    plant: &str,
    dt: f64,
    duration: f64,
    kp: Option<Vec<f64>>,
    ki: Option<Vec<f64>>,
    kd: Option<Vec<f64>>,
    pid_omega: Option<f64>,
    pid_zeta: Option<f64>,
    pid_rule: Option<&str>,
    q_diag: Option<Vec<f64>>,
    r_diag: Option<Vec<f64>>,
    saturation: bool,
    out: Option<PathBuf>,
    every: Option<usize>,
    every_sample: bool,
    html: Option<PathBuf>,
) -> PyResult<(String, String, Vec<RunSamples>)> {
    let arm = model.arm();
    let builder = model.builder();
    py.detach(|| {
        guard(|| {
            run_length(dt, duration, every)?;
            let branch: Branch = branch
                .parse()
                .map_err(|e: UnknownBranch| Failure::Check(e.to_string()))?;
            let start = joints_or_ik(arm, start, from_xyz, branch, ("start", "from_xyz"))?;
            let goal = joints_or_ik(arm, goal, to_xyz, branch, ("goal", "to_xyz"))?;
            let rule = match pid_rule {
                None => None,
                Some("computed-torque") => Some(PidRule::ComputedTorque),
                Some("decoupled") => Some(PidRule::Decoupled),
                Some("per-joint") => Some(PidRule::PerJoint),
                Some(other) => {
                    return Err(Failure::Check(format!(
                        "pid_rule is 'computed-torque', 'decoupled' or 'per-joint', not '{other}'"
                    )));
                }
            };
            let design = DesignOptions {
                q_diag,
                r_diag,
                model: builder.name().to_string(),
                saturation,
            };
            let setup = design
                .setup(arm, start, goal, std::slice::from_ref(builder))
                .map_err(simulate_failure)?;
            let options = SimulateOptions {
                plants: plants(plant)?,
                controllers: controller_kinds(controller).map_err(simulate_failure)?,
                dt,
                duration,
                pid: PidOptions {
                    kp,
                    ki,
                    kd,
                    omega: pid_omega,
                    zeta: pid_zeta,
                    rule,
                },
                out_dir: out,
                every,
                decimate: !every_sample,
                progress: None,
                // MuJoCo's reading and integrator as the CLI's defaults
                // (no `--mujoco-compiler`, `--mujoco-integrator euler`).
                #[cfg(feature = "mujoco")]
                mujoco: Default::default(),
            };
            let done = run_simulate(arm, setup, &options).map_err(simulate_failure)?;
            if let Some(out) = &html {
                let motions = armcheck::view::run_motions(&done.runs);
                let page =
                    armcheck::view::motion_page(&pages::urdf_of(model), arm, &motions, Vec::new())
                        .map_err(pages::failure)?;
                pages::write(&page, out)?;
            }
            let runs = done
                .runs
                .iter()
                .map(|r| samples(r.plant.name(), &r.controller, &r.trajectory))
                .collect();
            Ok((json(&done.report())?, done.text(arm), runs))
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// A run's kept samples, flattened row-major.
fn samples(plant: &str, controller: &str, trajectory: &armcheck::sim::Trajectory) -> RunSamples {
    let flat = |rows: &[DVector<f64>]| -> Vec<f64> {
        rows.iter().flat_map(|v| v.iter().copied()).collect()
    };
    (
        plant.to_string(),
        controller.to_string(),
        trajectory.t.clone(),
        flat(&trajectory.q),
        flat(&trajectory.qd),
        flat(&trajectory.tau),
    )
}

/// `model`'s arm following the reference CSV `reference` (t, q…, q̇…, q̈…)
/// by computed torque, as JSON text (`armcheck simulate --follow --json`),
/// its text, and each plant's kept samples (the controller named
/// `computed-torque`).
#[pyfunction]
#[pyo3(name = "_follow", signature = (model, reference, plant, dt, duration, pid_omega, pid_zeta, saturation, out, every))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn follow(
    py: Python<'_>,
    model: &Model,
    reference: PathBuf,
    plant: &str,
    dt: f64,
    duration: Option<f64>,
    pid_omega: Option<f64>,
    pid_zeta: Option<f64>,
    saturation: bool,
    out: Option<PathBuf>,
    every: Option<usize>,
) -> PyResult<(String, String, Vec<RunSamples>)> {
    let arm = model.arm();
    let builder = model.builder();
    py.detach(|| {
        guard(|| {
            // No duration: the reference's span, checked by the library.
            run_length(dt, duration.unwrap_or(dt), every)?;
            let reference = ReferenceTrajectory::read(&reference, arm)
                .map_err(|e| Failure::Check(e.to_string()))?;
            let design = DesignOptions {
                model: builder.name().to_string(),
                saturation,
                ..DesignOptions::default()
            };
            let last = reference.t.len() - 1;
            let setup = design
                .setup(
                    arm,
                    reference.start().q,
                    reference.q.row(last).transpose(),
                    std::slice::from_ref(builder),
                )
                .map_err(simulate_failure)?;
            let options = FollowOptions {
                plants: plants(plant)?,
                dt,
                duration,
                omega: pid_omega,
                zeta: pid_zeta,
                // MuJoCo's reading as the CLI's default (no `--mujoco-compiler`).
                #[cfg(feature = "mujoco")]
                mujoco: Default::default(),
                out_dir: out,
                every,
            };
            let done = run_follow(arm, reference, setup, &options).map_err(simulate_failure)?;
            let report = done.report();
            let runs = done
                .runs
                .iter()
                .map(|r| samples(r.plant.name(), "computed-torque", &r.trajectory))
                .collect();
            Ok((json(&report)?, report.text(), runs))
        })
    })
    .map_err(|f| f.into_pyerr(py))
}

/// The plants `plant` names: `analytic`, `rapier` or `both`, or `mujoco`
/// (MuJoCo's plant with the CLI's default integrator, `euler`) in a package
/// built with it.
fn plants(plant: &str) -> Result<Vec<armcheck::scenario::PlantKind>, Failure> {
    if plant == "mujoco" {
        #[cfg(feature = "mujoco")]
        return Ok(vec![armcheck::scenario::PlantKind::Mujoco(
            armcheck::engine::mujoco::MujocoOptions::default().integrator,
        )]);
        #[cfg(not(feature = "mujoco"))]
        return Err(Failure::Check(format!(
            "plant 'mujoco': {}",
            crate::errors::HOW_TO_GET_MUJOCO
        )));
    }
    plant_kinds(plant).map_err(simulate_failure)
}

/// Joint positions given as such (`names.0`), or solved by IK from a tool
/// position in metres (`names.1`), as `--from` or `--from-xyz`.
fn joints_or_ik(
    arm: &ArmModel,
    q: Option<Vec<f64>>,
    xyz: Option<Vec<f64>>,
    branch: Branch,
    names: (&str, &str),
) -> Result<DVector<f64>, Failure> {
    let (joints, position) = names;
    match (q, xyz) {
        (Some(_), Some(_)) => Err(Failure::Check(format!(
            "give {joints} or {position}, not both"
        ))),
        (Some(q), None) => {
            arm.check_len(joints, q.len())?;
            Ok(DVector::from_vec(q))
        }
        (None, Some(p)) => match p.as_slice() {
            &[x, y, z] => paper::joints_at(arm, &Vector3::new(x, y, z), branch, position)
                .map_err(Failure::Check),
            other => Err(Failure::Size(format!(
                "{position} has {} values; 3 are needed (x, y, z in metres)",
                other.len()
            ))),
        },
        (None, None) => Err(Failure::Check(format!("give {joints} or {position}"))),
    }
}

/// A failed move as the exception that fits: a wrong length is a
/// `SizeError`, an unknown model an `UnknownModelError`, a design or run
/// that fails a `ControlError`, anything else a `CheckError`.
fn simulate_failure(e: SimulateError) -> Failure {
    match e {
        SimulateError::Length(e) => e.into(),
        SimulateError::Registry(e) => e.into(),
        SimulateError::Scenario(ScenarioError::Dynamics(e)) => e.into(),
        SimulateError::Control(_)
        | SimulateError::Scenario(
            ScenarioError::Control(_)
            | ScenarioError::Diverged { .. }
            | ScenarioError::TooStiff { .. },
        ) => Failure::Control(e.to_string()),
        other => Failure::Check(other.to_string()),
    }
}

/// A report as JSON text.
pub(crate) fn json(report: &impl Serialize) -> Result<String, Failure> {
    serde_json::to_string(report).map_err(|e| Failure::Internal(e.to_string()))
}
