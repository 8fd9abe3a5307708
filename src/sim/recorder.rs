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

/// At most how many stretches a run is cut into for its figures.
pub const FIGURE_STRETCHES: usize = 2000;

/// The most numbers the kept samples of a decimation may hold (32 MiB): a
/// large arm gets fewer stretches so that its figure samples stay bounded.
pub const FIGURE_BUDGET: usize = 1 << 22;

/// A min/max decimation of a run for figures: the run is cut into stretches
/// of equal sample count, and of each stretch the samples are kept where
/// some joint's q or τ takes its smallest or largest value there, with the
/// run's first and last samples. Every peak and trough of q and τ is
/// therefore a kept sample, and the figure's envelope is the run's.
///
/// There are [`FIGURE_STRETCHES`] stretches, fewer when their kept samples
/// (at most 4n + 2 each) would pass [`FIGURE_BUDGET`] numbers; a run of no
/// more samples than stretches is kept whole. Memory is bounded by the
/// arm's size, whatever the run's length: the extremes of the current
/// stretch are tracked as they come, one row per q and τ column and bound.
#[derive(Debug, Clone)]
pub struct FigureSamples {
    kept: Trajectory,
    stretch: usize,
    samples: usize,
    width: usize,
    /// The current sample as a row: t, q, q̇, τ.
    row: Vec<f64>,
    /// Per tracked column, its smallest and largest row of the stretch so
    /// far (rows of `width` numbers), and the sample each row is.
    extremes: Vec<f64>,
    extreme_at: Vec<usize>,
    /// Samples of the current stretch so far.
    rows: usize,
}

impl FigureSamples {
    /// A decimation for a run of `samples` samples of an arm of `dof` joints.
    pub fn new(samples: usize, dof: usize) -> Self {
        let width = 1 + 3 * dof;
        let per_stretch = (4 * dof + 2) * width;
        let stretches = (FIGURE_BUDGET / per_stretch).clamp(1, FIGURE_STRETCHES);
        let slots = 2 * Self::tracked(dof).count();
        FigureSamples {
            kept: Trajectory::default(),
            stretch: samples.div_ceil(stretches).max(1),
            samples,
            width,
            row: Vec::with_capacity(width),
            extremes: vec![0.0; slots * width],
            extreme_at: vec![0; slots],
            rows: 0,
        }
    }

    /// The row columns whose extremes are kept: q (1..=n) and τ (2n+1..=3n).
    fn tracked(dof: usize) -> impl Iterator<Item = usize> {
        (1..=dof).chain(1 + 2 * dof..1 + 3 * dof)
    }

    /// The samples kept, in time order.
    pub fn finish(mut self) -> Trajectory {
        self.flush();
        self.kept
    }

    /// Takes the current row into the stretch's extremes.
    fn track(&mut self, k: usize) {
        let (w, n) = (self.width, (self.width - 1) / 3);
        for (c, column) in Self::tracked(n).enumerate() {
            let v = self.row[column];
            for (slot, better) in [
                (2 * c, v < self.extremes[2 * c * w + column]),
                (2 * c + 1, v > self.extremes[(2 * c + 1) * w + column]),
            ] {
                if self.rows == 0 || better {
                    self.extremes[slot * w..(slot + 1) * w].copy_from_slice(&self.row);
                    self.extreme_at[slot] = k;
                }
            }
        }
        self.rows += 1;
    }

    /// Keeps the stretch's extreme rows, in time order and each once, and
    /// starts a new stretch.
    fn flush(&mut self) {
        if self.rows == 0 {
            return;
        }
        let (w, n) = (self.width, (self.width - 1) / 3);
        let mut slots: Vec<usize> = (0..self.extreme_at.len()).collect();
        slots.sort_by_key(|&s| self.extreme_at[s]);
        slots.dedup_by_key(|s| self.extreme_at[*s]);
        for slot in slots {
            let r = &self.extremes[slot * w..(slot + 1) * w];
            self.kept.t.push(r[0]);
            self.kept.q.push(DVector::from_column_slice(&r[1..1 + n]));
            self.kept
                .qd
                .push(DVector::from_column_slice(&r[1 + n..1 + 2 * n]));
            self.kept
                .tau
                .push(DVector::from_column_slice(&r[1 + 2 * n..]));
        }
        self.rows = 0;
    }
}

impl Recorder for FigureSamples {
    fn record(&mut self, k: usize, t: f64, x: &State, tau: &DVector<f64>) -> Result<(), SimError> {
        let edge = k == 0 || k + 1 == self.samples;
        if edge {
            self.flush();
        }
        self.row.clear();
        self.row.push(t);
        self.row.extend(x.q.iter().chain(&x.qd).chain(tau));
        self.track(k);
        if edge || self.rows == self.stretch {
            self.flush();
        }
        Ok(())
    }
}
