//! CSV of a run: header `t,q1..qn,qd1..qdn,tau1..taun`, one row per sample,
//! full `f64` precision. A whole [`Trajectory`] is written atomically
//! ([`Trajectory::write_csv`]); a run in progress is streamed ([`CsvStream`]),
//! one file per run of a move in a [`CsvFolder`], which the move's
//! [`Recording`](crate::scenario::Recording) is handed.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use nalgebra::DVector;
use thiserror::Error;

use crate::output::{OutputError, write_with};
use crate::scenario::{RunStream, StreamHook, StreamRuns};
use crate::sim::{Recorder, SimError, State, Trajectory};

/// Why a trajectory could not be written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CsvError {
    /// The file could not be written or moved into place.
    #[error("cannot write the trajectory: {0}")]
    Output(#[from] OutputError),
}

fn write_header(out: &mut dyn Write, n: usize) -> std::io::Result<()> {
    let mut header = vec!["t".to_string()];
    for prefix in ["q", "qd", "tau"] {
        header.extend((1..=n).map(|i| format!("{prefix}{i}")));
    }
    writeln!(out, "{}", header.join(","))
}

fn write_row(
    out: &mut dyn Write,
    t: f64,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    tau: &DVector<f64>,
) -> std::io::Result<()> {
    write!(out, "{t}")?;
    for x in q.iter().chain(qd).chain(tau) {
        write!(out, ",{x}")?;
    }
    writeln!(out)
}

impl Trajectory {
    /// Writes the samples as CSV, atomically ([`write_with`]): a failure
    /// never leaves a partial file.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), CsvError> {
        Ok(write_with(path.as_ref(), |out| {
            write_header(out, self.q.first().map_or(0, |q| q.len()))?;
            for k in 0..self.len() {
                write_row(out, self.t[k], &self.q[k], &self.qd[k], &self.tau[k])?;
            }
            Ok(())
        })?)
    }
}

/// A CSV written as the run goes: every `every`-th sample (0, every,
/// 2·every, …) and the last one. Meant for a file in a staged
/// [`OutputDir`](crate::output::OutputDir), which is moved into place only
/// when the whole set is written.
#[derive(Debug)]
pub struct CsvStream {
    out: BufWriter<File>,
    path: PathBuf,
    every: usize,
    samples: usize,
}

impl CsvStream {
    /// Creates `path` for a run of `samples` samples of `dof` joints, and
    /// writes the header.
    pub fn create(path: &Path, dof: usize, every: usize, samples: usize) -> Result<Self, SimError> {
        let failed = |e: std::io::Error| SimError::Output {
            path: path.to_path_buf(),
            reason: e.to_string(),
        };
        let mut out = BufWriter::new(File::create(path).map_err(failed)?);
        write_header(&mut out, dof).map_err(failed)?;
        Ok(CsvStream {
            out,
            path: path.to_path_buf(),
            every: every.max(1),
            samples,
        })
    }

    fn failed(&self, e: std::io::Error) -> SimError {
        SimError::Output {
            path: self.path.clone(),
            reason: e.to_string(),
        }
    }
}

impl Recorder for CsvStream {
    fn record(&mut self, k: usize, t: f64, x: &State, tau: &DVector<f64>) -> Result<(), SimError> {
        if k.is_multiple_of(self.every) || k + 1 == self.samples {
            write_row(&mut self.out, t, &x.q, &x.qd, tau).map_err(|e| self.failed(e))?;
        }
        Ok(())
    }
}

impl RunStream for CsvStream {
    /// Flushes the file; returns its path.
    fn finish(mut self: Box<Self>) -> Result<PathBuf, SimError> {
        self.out.flush().map_err(|e| self.failed(e))?;
        Ok(self.path)
    }
}

/// A folder that the runs of a move stream their CSVs into, as
/// `run_PLANT_CONTROLLER.csv` ([`CsvStream`]); `.into()` makes it the
/// [`StreamHook`] of a [`Recording`](crate::scenario::Recording).
#[derive(Debug, Clone)]
pub struct CsvFolder {
    /// The folder (typically a staged [`OutputDir`](crate::output::OutputDir)).
    pub dir: PathBuf,
    /// Write every `every`-th sample (and the last); 1 writes them all.
    pub every: usize,
}

impl StreamRuns for CsvFolder {
    fn open(
        &self,
        plant: &str,
        controller: &str,
        dof: usize,
        samples: usize,
    ) -> Result<Box<dyn RunStream>, SimError> {
        let path = self.dir.join(format!("run_{plant}_{controller}.csv"));
        Ok(Box::new(CsvStream::create(
            &path, dof, self.every, samples,
        )?))
    }
}

impl From<CsvFolder> for StreamHook {
    fn from(folder: CsvFolder) -> Self {
        StreamHook(std::sync::Arc::new(folder))
    }
}
