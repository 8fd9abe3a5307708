//! What a run does with its samples as they come: keep them all
//! ([`Trajectory`]), keep each stretch's extremes for figures
//! ([`FigureSamples`]), or pass them on. A run's memory is then what its
//! recorders keep, not its length.

use nalgebra::DVector;

use super::{SimError, State, Trajectory};

/// Receives each sample of a run: the time, the state, and the torque
/// applied from this sample to the next (the last sample repeats it).
pub trait Recorder {
    /// Takes sample `k` (numbered from 0) of a run of `samples` samples;
    /// an error stops the run.
    fn record(&mut self, k: usize, t: f64, x: &State, tau: &DVector<f64>) -> Result<(), SimError>;
}

impl Recorder for Trajectory {
    fn record(&mut self, _k: usize, t: f64, x: &State, tau: &DVector<f64>) -> Result<(), SimError> {
        self.t.push(t);
        self.q.push(x.q.clone());
        self.qd.push(x.qd.clone());
        self.tau.push(tau.clone());
        Ok(())
    }
}

/// How many stretches a run is cut into for its figures.
pub const FIGURE_STRETCHES: usize = 2000;

/// A min/max decimation of a run for figures: the run is cut into
/// [`FIGURE_STRETCHES`] stretches of equal sample count, and of each stretch
/// the samples are kept where some joint's q or τ takes its smallest or
/// largest value there, with the run's first and last samples. Every peak
/// and trough of q and τ is therefore a kept sample, and the figure's
/// envelope is the run's. At most `FIGURE_STRETCHES · (4n + 2)` samples are
/// kept, whatever the run's length; a run of at most `FIGURE_STRETCHES`
/// samples is kept whole.
#[derive(Debug, Clone)]
pub struct FigureSamples {
    kept: Trajectory,
    stretch: usize,
    samples: usize,
    /// The current stretch, row by row: t, q, q̇, τ.
    buffer: Vec<f64>,
    rows: usize,
    width: usize,
}

impl FigureSamples {
    /// A decimation for a run of `samples` samples of an arm of `dof` joints.
    pub fn new(samples: usize, dof: usize) -> Self {
        let stretch = samples.div_ceil(FIGURE_STRETCHES).max(1);
        let width = 1 + 3 * dof;
        FigureSamples {
            kept: Trajectory::default(),
            stretch,
            samples,
            buffer: Vec::with_capacity(stretch * width),
            rows: 0,
            width,
        }
    }

    /// The samples kept, in time order.
    pub fn finish(mut self) -> Trajectory {
        self.flush();
        self.kept
    }

    /// Keeps the extremes of the stretch in the buffer, and empties it.
    fn flush(&mut self) {
        let (w, n) = (self.width, (self.width - 1) / 3);
        let value = |row: usize, column: usize| self.buffer[row * w + column];
        let mut keep = vec![false; self.rows];
        // Columns of q (1..=n) and τ (1 + 2n ..= 3n).
        for column in (1..=n).chain(1 + 2 * n..w) {
            let (mut lo, mut hi) = (0, 0);
            for row in 1..self.rows {
                if value(row, column) < value(lo, column) {
                    lo = row;
                }
                if value(row, column) > value(hi, column) {
                    hi = row;
                }
            }
            if self.rows > 0 {
                keep[lo] = true;
                keep[hi] = true;
            }
        }
        for (row, _) in keep.iter().enumerate().filter(|(_, k)| **k) {
            let r = &self.buffer[row * w..(row + 1) * w];
            self.kept.t.push(r[0]);
            self.kept.q.push(DVector::from_column_slice(&r[1..1 + n]));
            self.kept
                .qd
                .push(DVector::from_column_slice(&r[1 + n..1 + 2 * n]));
            self.kept
                .tau
                .push(DVector::from_column_slice(&r[1 + 2 * n..]));
        }
        self.buffer.clear();
        self.rows = 0;
    }
}

impl Recorder for FigureSamples {
    fn record(&mut self, k: usize, t: f64, x: &State, tau: &DVector<f64>) -> Result<(), SimError> {
        let edge = k == 0 || k + 1 == self.samples;
        if edge && self.rows > 0 {
            self.flush();
        }
        self.buffer.push(t);
        self.buffer.extend(x.q.iter().chain(&x.qd).chain(tau));
        self.rows += 1;
        if edge || self.rows == self.stretch {
            self.flush();
        }
        Ok(())
    }
}
