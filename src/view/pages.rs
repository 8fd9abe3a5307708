//! The page of each check: the arm alone, lint's findings on it, a
//! simulated motion with the other plants as ghosts and the plots.

use std::path::{Path, PathBuf};

use nalgebra::DVector;

use super::ViewError;
use super::page::{Page, PageFinding, PageKind, Plot, Series};
use super::scene::{SceneBuilder, motion};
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
    let arm = scenes.arm_file(path, model, q, false)?;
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
    let arm = scenes.arm_file(path, &model, &DVector::zeros(model.dof()), true)?;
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

/// `simulate`/`crosscheck --html`: `runs` (label, trajectory) on the arm of
/// `path`; the first drawn solid, the others as ghosts; plots of the first
/// run's joint positions and torques.
pub fn motion_page(
    path: &Path,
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
        let mut arm = scenes.arm_file(path, model, &start, false)?;
        arm.label = label.clone();
        arm.ghost = k > 0;
        arm.motion = Some(motion(model, &run.t, &run.q, MOTION_FRAMES)?);
        arms.push(arm);
    }
    let mut page = Page::new(
        PageKind::Motion,
        &format!("motion: {}", path.display()),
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
