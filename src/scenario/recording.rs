//! What a move's run keeps and writes as it goes: its metrics and limit
//! watch always, every sample or a figure decimation, a streamed CSV (through a
//! [`StreamRuns`] handed down from the output layer), and
//! progress for whoever shows it. Nothing here grows with the run's length
//! except a kept-whole trajectory, which is capped at [`MAX_RECORDED`].

use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::DVector;

use super::limits::LimitMonitor;
use crate::metrics::MetricsRecorder;
use crate::sim::{
    FigureSamples, MAX_RECORDED, MAX_STEPS, Recorder, SimError, State, Trajectory, runaway_bound,
    runner::samples,
};

/// A function told a run's label, the samples done and the samples in all.
pub type ProgressFn = dyn Fn(&str, usize, usize) + Send + Sync;

/// Told how a run advances: its label (`PLANT CONTROLLER`), the samples
/// done and the samples in all. Called about a hundred times a run.
#[derive(Clone)]
pub struct ProgressHook(pub Arc<ProgressFn>);

impl std::fmt::Debug for ProgressHook {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ProgressHook")
    }
}

/// A run's samples written as they come (a CSV file, the output layer's
/// `output::csv::CsvStream`).
pub trait RunStream: Recorder {
    /// Flushes what was written; returns the file.
    fn finish(self: Box<Self>) -> Result<PathBuf, SimError>;
}

/// Opens the [`RunStream`] of each run of a move. Defined here and
/// implemented above, by the output layer (`output::csv::CsvFolder`, one
/// CSV per run in a folder), which hands it down in [`Recording::csv`]: the
/// runs never import what writes them.
pub trait StreamRuns: Send + Sync {
    /// The stream of the run of `plant` under `controller`, `samples`
    /// samples of `dof` joints.
    fn open(
        &self,
        plant: &str,
        controller: &str,
        dof: usize,
        samples: usize,
    ) -> Result<Box<dyn RunStream>, SimError>;
}

/// The [`StreamRuns`] that every run of a move shares.
#[derive(Clone)]
pub struct StreamHook(pub Arc<dyn StreamRuns>);

impl std::fmt::Debug for StreamHook {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("StreamHook")
    }
}

/// The CSV bytes a move writes with the default stride: about 10 MB in all
/// its runs.
pub const CSV_BUDGET: usize = 10_000_000;

/// The most bytes a CSV row of `dof` joints takes: t and 3·dof values, each
/// at most 24 characters (a sign, 17 digits, the point and a three-digit
/// exponent) and a separator.
fn row_bytes(dof: usize) -> usize {
    25 * (3 * dof + 1)
}

/// The stride (`every`) that keeps `runs` CSVs of `samples` rows of `dof`
/// joints within [`CSV_BUDGET`] bytes: 1 when they all fit.
pub fn csv_stride(runs: usize, samples: usize, dof: usize) -> usize {
    let bytes = runs.saturating_mul(samples).saturating_mul(row_bytes(dof));
    bytes.div_ceil(CSV_BUDGET).max(1)
}

/// What each run of a move keeps beyond its metrics and limit watch.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// Keep a min/max decimation ([`FigureSamples`]) of the run instead of
    /// every sample: runs of up to [`MAX_STEPS`] steps in bounded memory.
    /// Without it every sample is kept, for runs of up to [`MAX_RECORDED`].
    pub decimate: bool,
    /// Stream each run's samples as it runs: a CSV per run, from the output
    /// layer (`output::csv::CsvFolder`, turned into a hook by `.into()`).
    pub csv: Option<StreamHook>,
    /// Told as runs advance.
    pub progress: Option<ProgressHook>,
}

impl Recording {
    /// The number of samples of a run of `duration` s at `dt`, refused
    /// beyond what this recording allows.
    pub fn samples(&self, dt: f64, duration: f64) -> Result<usize, SimError> {
        if self.decimate {
            samples(dt, duration, MAX_STEPS, "the run's time")
        } else {
            samples(dt, duration, MAX_RECORDED, "every sample is kept")
        }
    }
}

/// The samples a run keeps for its figures and comparisons.
#[derive(Debug)]
enum Kept {
    Every(Trajectory),
    Decimated(FigureSamples),
}

/// Everything a move's run does with its samples.
pub(super) struct MoveRecorder {
    pub(super) metrics: MetricsRecorder,
    pub(super) limits: LimitMonitor,
    kept: Kept,
    csv: Option<Box<dyn RunStream>>,
    progress: Option<(ProgressHook, String)>,
    goal: DVector<f64>,
    bound: f64,
    samples: usize,
}

/// What a finished run kept: its samples and the CSV it wrote.
pub(super) struct Recorded {
    pub(super) trajectory: Trajectory,
    pub(super) csv: Option<PathBuf>,
}

impl MoveRecorder {
    /// A recorder for a run of `samples` samples from `start` to `goal`,
    /// labelled `plant` and `controller`.
    pub(super) fn new(
        recording: &Recording,
        samples: usize,
        (plant, controller): (&str, &str),
        start: &DVector<f64>,
        goal: &DVector<f64>,
        metrics: MetricsRecorder,
        limits: LimitMonitor,
    ) -> Result<Self, SimError> {
        let dof = goal.len();
        let csv = match &recording.csv {
            Some(streams) => Some(streams.0.open(plant, controller, dof, samples)?),
            None => None,
        };
        Ok(MoveRecorder {
            metrics,
            limits,
            kept: if recording.decimate {
                Kept::Decimated(FigureSamples::new(samples, dof))
            } else {
                Kept::Every(Trajectory::with_capacity(samples))
            },
            csv,
            progress: recording
                .progress
                .clone()
                .map(|hook| (hook, format!("{plant} {controller}"))),
            goal: goal.clone(),
            bound: runaway_bound(start, goal),
            samples,
        })
    }

    /// The samples kept and the CSV written (flushed).
    pub(super) fn finish(self) -> Result<(Recorded, MetricsRecorder, LimitMonitor), SimError> {
        let trajectory = match self.kept {
            Kept::Every(t) => t,
            Kept::Decimated(d) => d.finish(),
        };
        let csv = self.csv.map(|stream| stream.finish()).transpose()?;
        Ok((Recorded { trajectory, csv }, self.metrics, self.limits))
    }
}

impl Recorder for MoveRecorder {
    fn record(&mut self, k: usize, t: f64, x: &State, tau: &DVector<f64>) -> Result<(), SimError> {
        // A finite state farther from the goal than the move can take it is
        // no longer a move: stop at the first such sample.
        if let Some((j, value)) =
            x.q.iter()
                .zip(self.goal.iter())
                .map(|(q, g)| (q - g).abs())
                .enumerate()
                .find(|(_, d)| *d > self.bound)
        {
            return Err(SimError::RanAway {
                t,
                joint: j + 1,
                value,
                bound: self.bound,
            });
        }
        self.metrics.record(k, t, x, tau)?;
        self.limits.record(k, t, x, tau)?;
        match &mut self.kept {
            Kept::Every(r) => r.record(k, t, x, tau)?,
            Kept::Decimated(r) => r.record(k, t, x, tau)?,
        }
        if let Some(csv) = &mut self.csv {
            csv.record(k, t, x, tau)?;
        }
        if let Some((hook, label)) = &self.progress {
            let every = self.samples.div_ceil(100).max(1);
            if (k + 1).is_multiple_of(every) || k + 1 == self.samples {
                (hook.0)(label, k + 1, self.samples);
            }
        }
        Ok(())
    }
}
