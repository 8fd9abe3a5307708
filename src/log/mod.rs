//! Measured joint logs: a CSV of time, positions, optionally velocities, and
//! torques, read onto a uniform grid with filtered velocities and
//! accelerations ([`read_log`]), and the torques of dynamics models held
//! against it ([`check`]).
//!
//! What the reader does, in order, each step counted in the [`LogReport`]:
//!
//! 1. Finds the columns: `t`, `q1…`, `qd1…`, `tau1…` (joint i of the chain,
//!    1-based, root first), or the URDF's joint name with a suffix
//!    (`_pos`/`_position`, `_vel`/`_velocity`, `_tau`/`_eff`/`_effort`),
//!    time also as `time`, or as [`LogOptions::columns`] maps them.
//! 2. Parses every used cell; a cell that is not a finite number (NaN, inf,
//!    empty) refuses the log with its line and column. Positions and
//!    velocities of rotational joints are converted from degrees with
//!    [`LogOptions::degrees`]; without it a revolute position beyond ±2π
//!    refuses the log (it looks like degrees).
//! 3. Drops stale rows: a row whose positions all equal the previous row's
//!    exactly is a repeated read of the controller, not a new sample (on a
//!    moving arm no two encoder reads of every joint agree to the last
//!    digit; on an arm at rest, dropping them loses nothing, since the
//!    interpolation restores the same values).
//! 4. Requires time to increase from row to row (stale rows may repeat it).
//! 5. Splits the log at gaps: a step between consecutive rows, stale ones
//!    included, longer than [`LogOptions::max_gap_s`] ends a segment.
//! 6. Resamples each segment by linear interpolation onto a uniform grid at
//!    the median step between kept rows, starting at the segment's first row.
//! 7. Filters positions, measured velocities and torques with a zero-phase
//!    Butterworth low-pass ([`filter`]) of [`LogOptions::filter_order`] at
//!    [`LogOptions::cutoff_hz`]; velocities, when not logged, are the central
//!    differences of the filtered positions; accelerations are always the
//!    central differences of the (filtered) velocities.
//!    Each segment is extended at both ends by the odd extension (value and
//!    slope mirrored) over as many samples as are trimmed, so that each
//!    pass starts its transient that far before the data.
//! 8. Trims [`TRIM_PERIODS`] periods of the cutoff from each end of each
//!    segment, where what is left of that transient lives; a segment too
//!    short for that is dropped (reported), and a log with no long enough
//!    segment is refused.

pub mod check;
mod columns;
mod error;
pub mod filter;

use std::path::Path;

use nalgebra::DMatrix;
use serde::Serialize;

pub use error::LogError;
use filter::Butterworth;

use crate::model::{ArmModel, JointKind, ModelError, read_bounded};

/// Default cutoff of the low-pass filter (Hz).
///
/// An exciting trajectory for identification moves in a few harmonics of a
/// slow fundamental: on the Panda log 99 % of every joint velocity's
/// energy is below 1.3 Hz. 10 Hz is several times that: an order-4
/// Butterworth run forward and backward keeps 1 − 2.6e-6 of a 2 Hz
/// component, and above the cutoff, where the torque sensors' noise and
/// the differences' amplified quantisation live, it falls by 48 dB per
/// octave (docs/guide/log-check.md).
pub const DEFAULT_CUTOFF_HZ: f64 = 10.0;

/// Default order of the Butterworth filter (per pass).
pub const DEFAULT_FILTER_ORDER: usize = 4;

/// Default longest step (s) bridged by interpolation; a longer one splits
/// the log. A fifth of the period of the default cutoff: over 20 ms a
/// straight line still follows motion below 10 Hz to a few per cent.
pub const DEFAULT_MAX_GAP_S: f64 = 0.02;

/// Periods of the cutoff trimmed from each end of each segment. An order-n
/// Butterworth's slowest pole decays as exp(−2π·f_c·sin(π/2n)·t): for
/// order 4 after 3 periods it is down to exp(−7.2) ≈ 7e-4 of its start.
pub const TRIM_PERIODS: f64 = 3.0;

/// Most samples the uniform grid may hold (one 7-joint log at 1 kHz for
/// 33 minutes), so that no log makes an unbounded allocation.
pub const MAX_SAMPLES: usize = 2_000_000;

/// How a log is read.
#[derive(Debug, Clone, PartialEq)]
pub struct LogOptions {
    /// `--columns`: (key, header name) pairs, keys `t`, `q{i}`, `qd{i}`, `tau{i}`.
    pub columns: Vec<(String, String)>,
    /// Positions and velocities of rotational joints are in degrees.
    pub degrees: bool,
    /// Cutoff of the low-pass filter (Hz); `None` for [`DEFAULT_CUTOFF_HZ`].
    pub cutoff_hz: Option<f64>,
    /// Order of the Butterworth filter per pass (1 to [`filter::MAX_ORDER`]).
    pub filter_order: usize,
    /// Longest step between rows (s) bridged by interpolation.
    pub max_gap_s: f64,
}

impl Default for LogOptions {
    fn default() -> Self {
        LogOptions {
            columns: Vec::new(),
            degrees: false,
            cutoff_hz: None,
            filter_order: DEFAULT_FILTER_ORDER,
            max_gap_s: DEFAULT_MAX_GAP_S,
        }
    }
}

/// A stretch of the log between gaps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Segment {
    /// Its first row's time (s).
    pub start_s: f64,
    /// Its last row's time (s).
    pub end_s: f64,
    /// Its samples on the grid after trimming (0 for a dropped segment).
    pub samples: usize,
}

/// A step between rows longer than the gap bound.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gap {
    /// Time of the row before it (s).
    pub after_s: f64,
    /// Its length (s).
    pub length_s: f64,
}

/// Steps between consecutive rows of the file (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Steps {
    /// Shortest.
    pub min: f64,
    /// Median.
    pub median: f64,
    /// Longest.
    pub max: f64,
}

/// One quantity's column in the log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColumnUse {
    /// The key (`t`, `q3`, `qd3`, `tau3`).
    pub key: String,
    /// The header name it was read from.
    pub column: String,
}

/// What reading the log did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogReport {
    /// The log's name (its path).
    pub file: String,
    /// Samples kept on the grid, after trimming, all segments.
    pub samples: usize,
    /// Data rows in the file.
    pub raw_rows: usize,
    /// Stale rows dropped (positions equal to the previous row's).
    pub dropped_stale: usize,
    /// Steps between consecutive data rows of the file.
    pub raw_steps: Steps,
    /// The grid's step (s): the median step between kept rows.
    pub resampled_dt: f64,
    /// The filter's cutoff (Hz).
    pub cutoff_hz: f64,
    /// The filter's order per pass.
    pub filter_order: usize,
    /// Samples trimmed from each end of each segment.
    pub trimmed: usize,
    /// The same in seconds.
    pub trimmed_s: f64,
    /// `measured` (logged, filtered) or `differentiated` (from positions).
    pub velocities: &'static str,
    /// Whether positions and velocities were read as degrees.
    pub degrees: bool,
    /// The gap bound (s).
    pub max_gap_s: f64,
    /// The stretches kept, in order.
    pub segments: Vec<Segment>,
    /// Stretches too short for the filter, dropped.
    pub dropped_segments: Vec<Segment>,
    /// The gaps that split the log.
    pub gaps: Vec<Gap>,
    /// Which column each quantity came from.
    pub columns: Vec<ColumnUse>,
}

/// A log on a uniform grid: every matrix is samples × joints, in chain order,
/// with the filter's edges trimmed. Within a segment `t` advances by `dt`;
/// between segments it jumps over the gap.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLog {
    /// The chain's joint names, root first.
    pub joint_names: Vec<String>,
    /// The grid step (s).
    pub dt: f64,
    /// Sample times (s), as in the file.
    pub t: Vec<f64>,
    /// Filtered positions (rad or m).
    pub q: DMatrix<f64>,
    /// Filtered velocities, measured or differentiated (rad/s or m/s).
    pub qd: DMatrix<f64>,
    /// Accelerations from the filtered velocities (rad/s² or m/s²).
    pub qdd: DMatrix<f64>,
    /// Filtered measured torques (N·m or N).
    pub tau: DMatrix<f64>,
    /// What reading did.
    pub report: LogReport,
}

/// Reads the CSV log at `path` for the chain of `model`.
pub fn read_log(path: &Path, model: &ArmModel, options: &LogOptions) -> Result<JointLog, LogError> {
    let file = path.display().to_string();
    let text = read_bounded(path, &file).map_err(|e| match e {
        ModelError::NotAFile { file, kind } => LogError::NotAFile { file, kind },
        other => LogError::Read(other),
    })?;
    read_log_text(&text, &file, model, options)
}

/// Reads CSV text; `name` names it in errors and in the report.
pub fn read_log_text(
    text: &str,
    name: &str,
    model: &ArmModel,
    options: &LogOptions,
) -> Result<JointLog, LogError> {
    let cutoff = options.cutoff_hz.unwrap_or(DEFAULT_CUTOFF_HZ);
    let bad = |option, value: f64, reason: &str| LogError::BadOption {
        file: name.to_string(),
        option,
        value,
        reason: reason.to_string(),
    };
    if !(cutoff.is_finite() && cutoff > 0.0) {
        return Err(bad("--cutoff", cutoff, "give a positive frequency in Hz"));
    }
    if !(options.max_gap_s.is_finite() && options.max_gap_s > 0.0) {
        return Err(bad(
            "--max-gap",
            options.max_gap_s,
            "give a positive time in s",
        ));
    }
    if !(1..=filter::MAX_ORDER).contains(&options.filter_order) {
        return Err(bad(
            "filter order",
            options.filter_order as f64,
            "give 1 to 8",
        ));
    }
    let rows = Rows::parse(text, name, model, options)?;
    rows.resample(cutoff, options, model)
}

/// Splits a CSV line into trimmed fields, without surrounding quotes.
fn fields(line: &str) -> impl Iterator<Item = &str> {
    line.split(',').map(|f| {
        let f = f.trim();
        f.strip_prefix('"')
            .and_then(|g| g.strip_suffix('"'))
            .unwrap_or(f)
    })
}

/// The kept rows of a log, before resampling.
struct Rows {
    file: String,
    header: Vec<String>,
    columns: columns::Columns,
    /// Per kept row: t, q…, then qd… when measured, then tau….
    data: Vec<f64>,
    width: usize,
    /// Index of the kept row that starts each segment.
    starts: Vec<usize>,
    raw_rows: usize,
    dropped_stale: usize,
    raw_steps: Steps,
    gaps: Vec<Gap>,
}

impl Rows {
    fn parse(
        text: &str,
        file: &str,
        arm: &ArmModel,
        options: &LogOptions,
    ) -> Result<Self, LogError> {
        let empty = |what| LogError::Empty {
            file: file.to_string(),
            what,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l))
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, head) = lines.next().ok_or_else(|| empty("no header line"))?;
        let header: Vec<String> = fields(head).map(str::to_string).collect();
        let columns = columns::resolve(&header, arm, &options.columns, file)?;
        let mut order = vec![columns.t];
        order.extend(&columns.q);
        order.extend(columns.qd.iter().flatten());
        order.extend(&columns.tau);
        let width = order.len();
        let n = arm.dof();
        let mut data: Vec<f64> = Vec::new();
        let mut row = vec![0.0; width];
        let mut cells: Vec<&str> = Vec::with_capacity(header.len());
        // The row before (stale or not); unset before the first data row.
        let (mut previous, mut first) = (vec![0.0; width], true);
        let (mut starts, mut gaps, mut steps) = (Vec::new(), Vec::new(), Vec::new());
        let (mut raw_rows, mut dropped_stale, mut gap_pending) = (0, 0, false);
        let to_radians = |k: usize| options.degrees && arm.joints()[k].kind.is_rotational();
        for (line, text) in lines {
            cells.clear();
            cells.extend(fields(text));
            if cells.len() != header.len() {
                return Err(LogError::RowLength {
                    file: file.to_string(),
                    line,
                    found: cells.len(),
                    expected: header.len(),
                });
            }
            for (slot, &c) in row.iter_mut().zip(&order) {
                *slot = cells[c]
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| LogError::NotFinite {
                        file: file.to_string(),
                        line,
                        column: header[c].clone(),
                        text: cells[c].to_string(),
                    })?;
            }
            for k in 0..n {
                if to_radians(k) {
                    row[1 + k] = row[1 + k].to_radians();
                    if columns.qd.is_some() {
                        row[1 + n + k] = row[1 + n + k].to_radians();
                    }
                } else if !options.degrees
                    && arm.joints()[k].kind == JointKind::Revolute
                    && row[1 + k].abs() > std::f64::consts::TAU
                {
                    return Err(LogError::LooksLikeDegrees {
                        file: file.to_string(),
                        line,
                        column: header[columns.q[k]].clone(),
                        value: row[1 + k],
                    });
                }
            }
            raw_rows += 1;
            if !first {
                let prev = &previous;
                let step = row[0] - prev[0];
                let stale = row[1..=n] == prev[1..=n];
                if step < 0.0 || (step == 0.0 && !stale) {
                    return Err(LogError::TimeNotIncreasing {
                        file: file.to_string(),
                        line,
                        previous: prev[0],
                        time: row[0],
                    });
                }
                steps.push(step);
                if step > options.max_gap_s {
                    gaps.push(Gap {
                        after_s: prev[0],
                        length_s: step,
                    });
                    gap_pending = true;
                }
                if stale {
                    dropped_stale += 1;
                    previous.copy_from_slice(&row);
                    continue;
                }
            }
            if first || gap_pending {
                starts.push(data.len() / width);
                gap_pending = false;
            }
            first = false;
            data.extend_from_slice(&row);
            previous.copy_from_slice(&row);
        }
        if raw_rows == 0 {
            return Err(empty("no data rows under the header"));
        }
        let raw_steps = if steps.is_empty() {
            Steps {
                min: 0.0,
                median: 0.0,
                max: 0.0,
            }
        } else {
            let median = median(&mut steps);
            Steps {
                min: steps[0],
                median,
                max: steps[steps.len() - 1],
            }
        };
        Ok(Rows {
            file: file.to_string(),
            header,
            columns,
            data,
            width,
            starts,
            raw_rows,
            dropped_stale,
            raw_steps,
            gaps,
        })
    }

    /// Kept rows of segment `s` as a range of row indices.
    fn segment(&self, s: usize) -> std::ops::Range<usize> {
        let end = self
            .starts
            .get(s + 1)
            .copied()
            .unwrap_or(self.data.len() / self.width);
        self.starts[s]..end
    }

    fn value(&self, row: usize, col: usize) -> f64 {
        self.data[row * self.width + col]
    }

    /// The grid step: the median step between consecutive kept rows of a segment.
    fn grid_step(&self) -> Option<f64> {
        let mut steps: Vec<f64> = (0..self.starts.len())
            .flat_map(|s| {
                let r = self.segment(s);
                (r.start + 1..r.end).map(|k| self.value(k, 0) - self.value(k - 1, 0))
            })
            .collect();
        (!steps.is_empty()).then(|| median(&mut steps))
    }

    fn resample(
        self,
        cutoff: f64,
        options: &LogOptions,
        arm: &ArmModel,
    ) -> Result<JointLog, LogError> {
        let n = arm.dof();
        let measured = self.columns.qd.is_some();
        let file = self.file.clone();
        let too_short = |samples, dt, trim, needed| LogError::TooShort {
            file: file.clone(),
            samples,
            dt,
            cutoff_hz: cutoff,
            trim,
            needed,
        };
        let Some(dt) = self.grid_step() else {
            return Err(too_short(1, 0.0, 0, 2));
        };
        let filter = Butterworth::low_pass(options.filter_order, cutoff, 1.0 / dt).ok_or_else(
            || LogError::BadOption {
                file: file.clone(),
                option: "--cutoff",
                value: cutoff,
                reason: format!(
                    "must be below half the sampling rate, {:.3} Hz at the median step {:.6} ms",
                    0.5 / dt,
                    dt * 1e3
                ),
            },
        )?;
        // Bounded so that no arithmetic below overflows; a trim that large
        // refuses the log as too short anyway.
        let trim = ((TRIM_PERIODS / (cutoff * dt)).ceil() as usize).clamp(2, MAX_SAMPLES);
        let needed = (2 * trim).max(filter.pad_len()) + 1;
        // Grid sizes first, bounded before anything is allocated.
        let grid: Vec<usize> = (0..self.starts.len())
            .map(|s| {
                let r = self.segment(s);
                let span = self.value(r.end - 1, 0) - self.value(r.start, 0);
                ((span / dt + 1e-9).floor() as usize).saturating_add(1)
            })
            .collect();
        let total = grid
            .iter()
            .filter(|&&g| g >= needed)
            .fold(0_usize, |sum, &g| sum.saturating_add(g));
        if total > MAX_SAMPLES {
            return Err(LogError::TooManySamples {
                file,
                dt,
                samples: total,
                limit: MAX_SAMPLES,
            });
        }
        let longest = grid.iter().copied().max().unwrap_or(0);
        if longest < needed {
            return Err(too_short(longest, dt, trim, needed));
        }
        let kept_samples = total - 2 * trim * grid.iter().filter(|&&g| g >= needed).count();
        let mut out = Out::new(kept_samples, n);
        let (mut segments, mut dropped) = (Vec::new(), Vec::new());
        for (s, &size) in grid.iter().enumerate() {
            let rows = self.segment(s);
            let mut segment = Segment {
                start_s: self.value(rows.start, 0),
                end_s: self.value(rows.end - 1, 0),
                samples: 0,
            };
            if size < needed {
                dropped.push(segment);
                continue;
            }
            let times: Vec<f64> = (0..size).map(|k| segment.start_s + k as f64 * dt).collect();
            let column = |col: usize| -> Vec<f64> {
                let raw = self.interpolate(rows.clone(), col, &times);
                filter
                    .filtfilt_padded(&raw, trim.max(filter.pad_len()))
                    .expect("a segment is longer than its padding")
            };
            let kept = trim..size - trim;
            out.t.extend_from_slice(&times[kept.clone()]);
            for j in 0..n {
                let q = column(1 + j);
                let qd = if measured {
                    column(1 + n + j)
                } else {
                    central_difference(&q, dt)
                };
                let qdd = central_difference(&qd, dt);
                let tau = column(1 + n * (1 + usize::from(measured)) + j);
                out.set(j, kept.clone(), [&q, &qd, &qdd, &tau]);
            }
            out.row += kept.len();
            segment.samples = kept.len();
            segments.push(segment);
        }
        let report = LogReport {
            file: self.file.clone(),
            samples: kept_samples,
            raw_rows: self.raw_rows,
            dropped_stale: self.dropped_stale,
            raw_steps: self.raw_steps,
            resampled_dt: dt,
            cutoff_hz: cutoff,
            filter_order: options.filter_order,
            trimmed: trim,
            trimmed_s: trim as f64 * dt,
            velocities: if measured {
                "measured"
            } else {
                "differentiated"
            },
            degrees: options.degrees,
            max_gap_s: options.max_gap_s,
            segments,
            dropped_segments: dropped,
            gaps: self.gaps.clone(),
            columns: self
                .columns
                .used(&self.header)
                .into_iter()
                .map(|(key, column)| ColumnUse { key, column })
                .collect(),
        };
        Ok(JointLog {
            joint_names: arm.joints().iter().map(|j| j.name.clone()).collect(),
            dt,
            t: out.t,
            q: out.q,
            qd: out.qd,
            qdd: out.qdd,
            tau: out.tau,
            report,
        })
    }

    /// Column `col` of `rows` linearly interpolated at `times` (increasing,
    /// within the rows' time span).
    fn interpolate(&self, rows: std::ops::Range<usize>, col: usize, times: &[f64]) -> Vec<f64> {
        let mut k = rows.start;
        times
            .iter()
            .map(|&t| {
                while k + 1 < rows.end && self.value(k + 1, 0) < t {
                    k += 1;
                }
                if k + 1 >= rows.end {
                    return self.value(k, col);
                }
                let (t0, t1) = (self.value(k, 0), self.value(k + 1, 0));
                let w = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
                self.value(k, col) + w * (self.value(k + 1, col) - self.value(k, col))
            })
            .collect()
    }
}

/// The output matrices being filled, segment after segment.
struct Out {
    t: Vec<f64>,
    q: DMatrix<f64>,
    qd: DMatrix<f64>,
    qdd: DMatrix<f64>,
    tau: DMatrix<f64>,
    row: usize,
}

impl Out {
    fn new(samples: usize, n: usize) -> Self {
        let z = || DMatrix::zeros(samples, n);
        Out {
            t: Vec::with_capacity(samples),
            q: z(),
            qd: z(),
            qdd: z(),
            tau: z(),
            row: 0,
        }
    }

    /// Joint `j`'s values over `kept` of the segment into the next rows.
    fn set(&mut self, j: usize, kept: std::ops::Range<usize>, values: [&[f64]; 4]) {
        let targets = [&mut self.q, &mut self.qd, &mut self.qdd, &mut self.tau];
        for (m, v) in targets.into_iter().zip(values) {
            for (i, k) in kept.clone().enumerate() {
                m[(self.row + i, j)] = v[k];
            }
        }
    }
}

/// The median of `values` (sorted in place); `values` is not empty.
fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let m = values.len() / 2;
    if values.len() % 2 == 1 {
        values[m]
    } else {
        0.5 * (values[m - 1] + values[m])
    }
}

/// Central differences of `x` at step `dt`, one-sided at the ends.
fn central_difference(x: &[f64], dt: f64) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|k| match k {
            0 => (x[1] - x[0]) / dt,
            k if k == n - 1 => (x[n - 1] - x[n - 2]) / dt,
            k => (x[k + 1] - x[k - 1]) / (2.0 * dt),
        })
        .collect()
}
