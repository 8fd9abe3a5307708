//! The page of each check: the arm alone, lint's findings on it, a
//! simulated motion with the other plants as ghosts and the plots.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::ViewError;
use super::page::{DiffBody, Page, PageFinding, PageKind, Plot, Series};
use super::scene::{ArmScene, InertiaBox, SceneBuilder, UrdfText, ViewLink, motion, reading_scene};
#[cfg(feature = "runs")]
use crate::crosscheck::CrosscheckReport;
use crate::diff::{DiffReport, Reading};
use crate::identify::report::IdentifyReport;
use crate::lint::{LintOptions, LintReport};
use crate::log::JointLog;
use crate::log::check::{LogCheckReport, ModelCheck};
use crate::model::{ArmModel, Inertial, LoadOptions};
#[cfg(feature = "runs")]
use crate::scenario::{ControllerKind, PlantKind};
use crate::sim::Trajectory;

/// Most frames of a motion the page carries (the rest of the samples are strided over).
pub const MOTION_FRAMES: usize = 1_200;

/// Most samples per plot curve.
const PLOT_POINTS: usize = 600;

/// `armcheck view`: the arm of `path` as `model` reads it, posed at `q`.
pub fn view_page(
    path: &Path,
    model: &ArmModel,
    q: &DVector<f64>,
    packages: Vec<PathBuf>,
) -> Result<Page, ViewError> {
    let mut scenes = SceneBuilder::new(packages);
    let arm = scenes.arm(&UrdfText::read(path)?, model, q, false)?;
    Ok(Page::new(
        PageKind::View,
        &path.display().to_string(),
        scenes,
        vec![arm],
    ))
}

/// `lint --html`: `report`'s findings on the links of `path`, at q = 0.
/// The arm is read as lint's options say (tip; links without `<inertial>`
/// allowed, as lint reports them).
pub fn lint_page(
    path: &Path,
    report: &LintReport,
    options: &LintOptions,
) -> Result<Page, ViewError> {
    let load = LoadOptions {
        tip: options.tip.clone(),
        allow_missing_inertial: true,
        ..LoadOptions::default()
    };
    let model = ArmModel::from_urdf_file(path, &load)?;
    let mut scenes = SceneBuilder::new(options.package_paths.clone());
    let arm = scenes.arm(
        &UrdfText::read(path)?,
        &model,
        &DVector::zeros(model.dof()),
        true,
    )?;
    let mut page = Page::new(
        PageKind::Lint,
        &format!("lint: {}", path.display()),
        scenes,
        vec![arm],
    );
    page.findings = report
        .findings
        .iter()
        .map(|f| PageFinding {
            severity: serde_json::to_value(f.severity)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
            code: f.code.to_string(),
            link: f.link.clone(),
            joint: f.joint.clone(),
            message: f.message.clone(),
            suggestion: f.suggestion.clone(),
        })
        .collect();
    Ok(page)
}

/// Each run's motion labelled `PLANT CONTROLLER`, as [`motion_page`] and
/// [`report_page`] take them.
#[cfg(feature = "runs")]
pub fn run_motions(runs: &[crate::scenario::Run]) -> Vec<(String, &Trajectory)> {
    runs.iter()
        .map(|r| {
            (
                format!("{} {}", r.plant.name(), r.controller),
                &r.trajectory,
            )
        })
        .collect()
}

/// `simulate --html`: `runs` (label, trajectory) on the arm of `urdf`; the
/// first drawn solid, the others as ghosts; plots of the first run's joint
/// positions and torques.
pub fn motion_page(
    urdf: &UrdfText,
    model: &ArmModel,
    runs: &[(String, &Trajectory)],
    packages: Vec<PathBuf>,
) -> Result<Page, ViewError> {
    let mut scenes = SceneBuilder::new(packages);
    let mut arms = Vec::new();
    for (k, (label, run)) in runs.iter().enumerate() {
        let start = run
            .q
            .first()
            .cloned()
            .unwrap_or_else(|| DVector::zeros(model.dof()));
        let mut arm = scenes.arm(urdf, model, &start, false)?;
        arm.label = label.clone();
        arm.ghost = k > 0;
        arm.motion = Some(motion(model, &run.t, &run.q, MOTION_FRAMES)?);
        arms.push(arm);
    }
    let mut page = Page::new(
        PageKind::Motion,
        &format!("motion: {}", urdf.source),
        scenes,
        arms,
    );
    if let Some((label, run)) = runs.first() {
        page.plots = vec![
            plot(
                &format!("{label}: joint positions (rad, m)"),
                model,
                run,
                |s| &s.q,
            )?,
            plot(
                &format!("{label}: joint torques (N·m, N)"),
                model,
                run,
                |s| &s.tau,
            )?,
        ];
    }
    Ok(page)
}

/// `crosscheck --html`: the convergence study's move at its finest dt, the
/// analytic plant solid, Rapier (and MuJoCo, with the feature) as ghosts,
/// as [`motion_page`] draws them (feature `runs`).
#[cfg(feature = "runs")]
pub fn crosscheck_page(
    urdf: &UrdfText,
    model: &ArmModel,
    report: &CrosscheckReport,
) -> Result<Page, ViewError> {
    let lqr = ControllerKind::Lqr.name();
    let mut runs = vec![
        (
            format!("{} {lqr}", PlantKind::Analytic.name()),
            &report.trajectory.finest.0,
        ),
        (
            format!("{} {lqr}", PlantKind::Rapier.name()),
            &report.trajectory.finest.1,
        ),
    ];
    if let Some(m) = &report.trajectory_mujoco {
        runs.push((format!("mujoco {lqr}"), &m.finest.1));
    }
    let mut page = motion_page(urdf, model, &runs, Vec::new())?;
    page.title = format!("crosscheck: {}", urdf.source);
    Ok(page)
}

/// One curve per joint of `pick(run)`, strided to at most [`PLOT_POINTS`] samples.
fn plot(
    title: &str,
    model: &ArmModel,
    run: &Trajectory,
    pick: impl Fn(&Trajectory) -> &Vec<DVector<f64>>,
) -> Result<Plot, ViewError> {
    let values = pick(run);
    let stride = values.len().div_ceil(PLOT_POINTS).max(1);
    let t = run.t.iter().step_by(stride).copied().collect();
    let series = model
        .joints()
        .iter()
        .enumerate()
        .map(|(j, joint)| Series {
            name: joint.name.clone(),
            values: values.iter().step_by(stride).map(|v| v[j]).collect(),
        })
        .collect();
    Plot::new(title, t, series)
}

/// `diff --html`: A (the URDF of `path`, as `model`) solid, B (`b`, however
/// it was read) as a ghost of centres of mass and inertia boxes, both at
/// q = 0; the bodies where they part highlighted, with quantity and cause.
pub fn diff_page(
    path: &Path,
    model: &ArmModel,
    b: &Reading,
    report: &DiffReport,
    packages: Vec<PathBuf>,
) -> Result<Page, ViewError> {
    let mut scenes = SceneBuilder::new(packages);
    let a = scenes.arm(
        &UrdfText::read(path)?,
        model,
        &DVector::zeros(model.dof()),
        false,
    )?;
    let ghost = reading_scene(b)?;
    let title = format!("diff: {} and {}", report.a, report.b);
    let mut page = Page::new(PageKind::Diff, &title, scenes, vec![a, ghost]);
    for d in &report.divergences {
        let text = format!("{}: {} vs {}", d.quantity, d.a, d.b);
        let cause = match serde_json::to_value(d.cause) {
            Ok(serde_json::Value::String(s)) => s,
            Ok(v) => v.to_string(),
            Err(e) => e.to_string(),
        };
        match page.diff.iter_mut().find(|x| x.name == d.body) {
            Some(x) => x.differences.push(text),
            None => page.diff.push(DiffBody {
                name: d.body.clone(),
                differences: vec![text],
                cause: Some(cause),
            }),
        }
    }
    Ok(page)
}

/// `reproduce --html`: the report (its Markdown) beside the move's runs, as
/// [`motion_page`] draws them.
pub fn report_page(
    urdf: &UrdfText,
    model: &ArmModel,
    runs: &[(String, &Trajectory)],
    report: &str,
) -> Result<Page, ViewError> {
    let mut page = motion_page(urdf, model, runs, Vec::new())?.with_report(report);
    page.kind = PageKind::Report;
    page.title = format!("reproduce: {}", urdf.source);
    Ok(page)
}

/// `log-check --html`: the arm posed along the log (its measured q, with
/// the time slider), per joint the measured torque and each model's, and
/// the verdicts as a table.
pub fn log_check_page(
    urdf: &UrdfText,
    model: &ArmModel,
    log: &JointLog,
    report: &LogCheckReport,
    packages: Vec<PathBuf>,
) -> Result<Page, ViewError> {
    let predicted: Vec<(String, &DMatrix<f64>)> = report
        .models
        .iter()
        .filter_map(|(name, check)| match check {
            ModelCheck::Ran { predicted, .. } => Some((name.clone(), predicted)),
            ModelCheck::Unavailable { .. } => None,
        })
        .collect();
    let mut page = log_page(urdf, model, log, 0, &predicted, packages)?;
    page.kind = PageKind::Log;
    page.title = format!("log-check: {} against {}", urdf.source, report.log.file);
    let mut table = String::from(
        "| model | joint | τ RMS | residual RMS | after friction | verdict |\n|---|---|---|---|---|---|\n",
    );
    for (name, check) in &report.models {
        match check {
            ModelCheck::Ran { joints, .. } => {
                for j in joints {
                    table += &format!(
                        "| {name} | {} | {:.3} | {:.3} ({:.0} %) | {:.3} ({:.0} %) | {} |\n",
                        j.name,
                        j.torque_rms,
                        j.residual_rms,
                        100.0 * j.residual_rms_relative,
                        j.residual_rms_after_friction,
                        100.0 * j.residual_rms_after_friction_relative,
                        j.verdict.word()
                    );
                }
            }
            ModelCheck::Unavailable { reason, .. } => {
                table += &format!("| {name} | — | — | — | — | not available: {reason} |\n");
            }
        }
    }
    Ok(page.with_report(&format!(
        "## Verdicts\n\nholds if the residual RMS is at most {} of the torque RMS; holds-if with the fitted friction.\n\n{table}",
        report.thresholds.holds_relative
    )))
}

/// `identify --html`: the arm posed along the log, the consistent fit's
/// bodies (centres of mass, inertia boxes) as a ghost beside the URDF's,
/// per joint the measured torque and the three fits' on the validation
/// samples, and the residual table.
pub fn identify_page(
    urdf: &UrdfText,
    model: &ArmModel,
    report: &IdentifyReport,
    packages: Vec<PathBuf>,
) -> Result<Page, ViewError> {
    let (log, v) = (&report.joint_log, &report.found.validation);
    let predicted = [
        ("nominal (URDF)".to_string(), &v.predicted.nominal),
        ("least squares".to_string(), &v.predicted.least_squares),
        ("consistent".to_string(), &v.predicted.consistent),
    ];
    let mut page = log_page(urdf, model, log, v.first_sample, &predicted, packages)?;
    page.kind = PageKind::Identify;
    page.title = format!("identify: {} from {}", urdf.source, report.log.file);
    if let Some(nominal) = page.arms.first() {
        let fit = fit_scene(nominal, "the consistent fit", &report.found.links)?;
        page.arms[0].label = format!("{} (URDF)", urdf.source);
        page.arms.push(fit);
    }
    let r = &v.residual_rms;
    let mut table = String::from(
        "| joint | τ RMS | nominal | least squares | consistent |\n|---|---|---|---|---|\n",
    );
    for (j, joint) in model.joints().iter().enumerate() {
        let cell = |x: &[f64]| x.get(j).map_or("—".to_string(), |x| format!("{x:.3}"));
        table += &format!(
            "| {} | {} | {} | {} | {} |\n",
            joint.name,
            cell(&v.torque_rms),
            cell(&r.nominal),
            cell(&r.least_squares),
            cell(&r.consistent)
        );
    }
    let mut bodies =
        String::from("| body | mass (URDF) | mass (fit) | consistent |\n|---|---|---|---|\n");
    for (k, l) in report.found.links.iter().enumerate() {
        let urdf_mass = model
            .bodies()
            .get(k + 1)
            .map_or(f64::NAN, |b| b.inertial.mass);
        bodies += &format!(
            "| {} | {urdf_mass:.3} | {:.3} | {} |\n",
            l.name,
            l.mass,
            if l.consistent { "yes" } else { "no" }
        );
    }
    Ok(page.with_report(&format!(
        "## Validation\n\nresidual RMS per joint on the {} samples from {:.0} % of the log on (N·m or N).\n\n{table}\n## The consistent fit\n\nsolid: the URDF's centres of mass and inertia boxes; translucent: the fit's.\n\n{bodies}",
        v.samples,
        100.0 * v.from
    )))
}

/// The arm of `urdf` posed along `log`'s q, with one plot per joint: the
/// measured torque and each of `predicted` (their rows are the samples
/// from `first` on).
fn log_page(
    urdf: &UrdfText,
    model: &ArmModel,
    log: &JointLog,
    first: usize,
    predicted: &[(String, &DMatrix<f64>)],
    packages: Vec<PathBuf>,
) -> Result<Page, ViewError> {
    let n = model.dof();
    let q: Vec<DVector<f64>> = (0..log.q.nrows())
        .map(|s| DVector::from_iterator(n, log.q.row(s).iter().copied()))
        .collect();
    let mut scenes = SceneBuilder::new(packages);
    let start = q.first().cloned().unwrap_or_else(|| DVector::zeros(n));
    let mut arm = scenes.arm(urdf, model, &start, false)?;
    arm.motion = Some(motion(model, &log.t, &q, MOTION_FRAMES)?);
    let mut page = Page::new(PageKind::Log, &urdf.source, scenes, vec![arm]);
    let times = log.t.get(first..).unwrap_or_default();
    let stride = times.len().div_ceil(PLOT_POINTS).max(1);
    let t: Vec<f64> = times.iter().step_by(stride).copied().collect();
    let column = |m: &DMatrix<f64>, from: usize, j: usize| -> Vec<f64> {
        (from..m.nrows())
            .step_by(stride)
            .map(|s| m[(s, j)])
            .collect()
    };
    for (j, joint) in model.joints().iter().enumerate() {
        let unit = if joint.kind.is_rotational() {
            "N·m"
        } else {
            "N"
        };
        let mut series = vec![Series {
            name: "measured".into(),
            values: column(&log.tau, first, j),
        }];
        for (name, m) in predicted {
            let from = if m.nrows() == log.tau.nrows() {
                first
            } else {
                0
            };
            series.push(Series {
                name: name.clone(),
                values: column(m, from, j),
            });
        }
        page.plots.push(Plot::new(
            &format!("{}: torque ({unit})", joint.name),
            t.clone(),
            series,
        )?);
    }
    Ok(page)
}

/// The bodies of an identified fit as a ghost of `base` (same bodies, poses
/// and motion): per body its centre of mass and inertia box, no solids.
fn fit_scene(
    base: &ArmScene,
    label: &str,
    links: &[crate::identify::LinkEstimate],
) -> Result<ArmScene, ViewError> {
    let mut view = Vec::new();
    for (k, l) in links.iter().enumerate() {
        let numbers = l
            .com
            .iter()
            .chain(l.inertia.iter().flatten())
            .chain(std::iter::once(&l.mass));
        for v in numbers {
            super::finite(|| format!("{label}: body {}", l.name), *v)?;
        }
        let inertial = Inertial {
            mass: l.mass,
            com: Vector3::from(l.com),
            inertia: Matrix3::from_fn(|r, c| l.inertia[r][c]),
        };
        view.push(ViewLink {
            name: l.name.clone(),
            body: k + 1,
            frame: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            solids: Vec::new(),
            mass: l.mass,
            com: l.com,
            inertia: InertiaBox::of(&inertial),
            geometry_inertia: None,
            bounding: false,
        });
    }
    Ok(ArmScene {
        label: label.to_string(),
        links: view,
        joints: Vec::new(),
        ghost: true,
        ..base.clone()
    })
}
