//! The files of a move's runs: each run's CSV and, per controller, its
//! response and torque figures.

use std::path::PathBuf;

use thiserror::Error;

use super::csv::CsvError;
use crate::model::{ArmModel, JointKind};
use crate::output::plot::{PlotError, Series, plot_joint_response, plot_joint_torques};
use crate::output::{OutputDir, OutputError};
use crate::scenario::{MoveSetup, Run};

/// Why the files of a move could not be written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum WriteError {
    /// A file or the folder.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A CSV run.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// A figure.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// The CSV of each run, as a file name in `out`: the one the run streamed
/// there (see [`Recording::csv`](crate::scenario::Recording::csv)), or `run_PLANT_CONTROLLER.csv` written now
/// from a run that kept every sample. A decimated run that streamed nothing
/// has no CSV.
pub fn run_csvs(out: &OutputDir, runs: &[Run]) -> Result<Vec<String>, WriteError> {
    let mut names = Vec::new();
    for r in runs {
        let name = format!("run_{}_{}.csv", r.plant.name(), r.controller);
        if r.csv.is_some() {
            names.push(name);
        } else if r.trajectory.len() == r.samples {
            r.trajectory.write_csv(out.file(&name))?;
            names.push(name);
        }
    }
    Ok(names)
}

/// Writes the runs' CSVs ([`run_csvs`]), and per controller a response
/// figure (`CONTROLLER_response.svg`) and a torque figure
/// (`CONTROLLER_torques.svg`), every plant on each and `model`'s prismatic
/// joints on axes of their own (m, m/s, N), into `out`, a staged folder;
/// returns the files' final paths after moving them into place.
pub fn write_runs(
    out: OutputDir,
    model: &ArmModel,
    setup: &MoveSetup,
    runs: &[Run],
) -> Result<Vec<PathBuf>, WriteError> {
    run_csvs(&out, runs)?;
    let prismatic: Vec<bool> = model
        .joints()
        .iter()
        .map(|j| j.kind == JointKind::Prismatic)
        .collect();
    let mut controllers: Vec<&str> = Vec::new();
    for r in runs {
        if !controllers.contains(&r.controller.as_str()) {
            controllers.push(&r.controller);
        }
    }
    for c in controllers {
        let series: Vec<Series> = runs
            .iter()
            .filter(|r| r.controller == c)
            .map(|r| Series {
                label: r.plant.name(),
                trajectory: &r.trajectory,
            })
            .collect();
        let name = c.to_uppercase();
        plot_joint_response(
            &out.file(&format!("{c}_response.svg")),
            &format!("{name} move"),
            &series,
            Some(setup.goal.as_slice()),
            &prismatic,
        )?;
        plot_joint_torques(
            &out.file(&format!("{c}_torques.svg")),
            &format!("{name} torques"),
            &series,
            &prismatic,
        )?;
    }
    Ok(out.finish()?)
}
