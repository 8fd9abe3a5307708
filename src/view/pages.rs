//! The page of each check: the arm alone, lint's findings on it, a
//! simulated motion with the other plants as ghosts and the plots.

use std::path::{Path, PathBuf};

use nalgebra::DVector;

use super::ViewError;
use super::page::{DiffBody, Page, PageFinding, PageKind, Plot, Series};
use super::scene::{SceneBuilder, UrdfText, motion, reading_scene};
use crate::diff::{DiffReport, Reading};
use crate::lint::{LintOptions, LintReport};
use crate::model::{ArmModel, LoadOptions};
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
