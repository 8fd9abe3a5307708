//! Following a sampled reference trajectory (the CSV `armcheck excite`
//! writes: `t,q1…,qd1…,qdd1…`) on a plant, by [`ComputedTorque`] with the
//! setup's tuning (ω, ζ, integral ratio), and the tracking error it leaves.
//!
//! Between the file's samples the reference is the quintic Hermite
//! interpolant of q, q̇ and q̈ at both ends: q̇ and q̈ are its derivatives,
//! it passes through every sample exactly, and it reproduces a smooth
//! trajectory to O(h⁶) in q (a 5-harmonic, 10 s Fourier series at h = 1 ms:
//! below 1e-17 rad).

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::Serialize;
use thiserror::Error;

use super::{MoveSetup, PlantKind, ScenarioError, plant};
use crate::control::linearize::damping;
use crate::control::{ComputedTorque, Reference};
use crate::model::{ArmModel, ModelError, read_bounded};
use crate::number::Num;
use crate::sim::{Recorder, SimError, State, Trajectory, run_into, runner::samples};

/// Why a reference trajectory was refused; each names the file and, where
/// it can, the line (1 is the header) and the column.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum FollowError {
    /// The file could not be read.
    #[error("{0}")]
    Read(#[from] ModelError),
    /// No header, or fewer than two rows.
    #[error("{file}: {what}")]
    Empty {
        /// The file.
        file: String,
        /// What is missing.
        what: &'static str,
    },
    /// A column the reference needs is missing.
    #[error(
        "{file}: no column `{key}` ({what}); a reference has t, q1…q{dof}, qd1…qd{dof}, qdd1…qdd{dof} for the chain's {dof} moving joints: {joints} (as `armcheck excite` writes it)"
    )]
    MissingColumn {
        /// The file.
        file: String,
        /// The key.
        key: String,
        /// What it holds.
        what: String,
        /// Moving joints of the chain.
        dof: usize,
        /// Their names.
        joints: String,
    },
    /// A column for a joint the chain does not have.
    #[error(
        "{file}: column {column} `{name}` is for joint {index}, but the chain has {dof} moving joints: {joints} (choose the chain with --tip)"
    )]
    JointMismatch {
        /// The file.
        file: String,
        /// The column (1-based).
        column: usize,
        /// Its name.
        name: String,
        /// The joint it names (1-based).
        index: usize,
        /// Moving joints of the chain.
        dof: usize,
        /// Their names.
        joints: String,
    },
    /// Two columns with one name.
    #[error("{file}: columns {first} and {second} are both called `{name}`")]
    DuplicateColumn {
        /// The file.
        file: String,
        /// The name.
        name: String,
        /// First column (1-based).
        first: usize,
        /// Second column (1-based).
        second: usize,
    },
    /// A row with a different number of fields than the header.
    #[error("{file}: line {line} has {found} fields, the header {expected}")]
    RowLength {
        /// The file.
        file: String,
        /// The line.
        line: usize,
        /// Fields found.
        found: usize,
        /// Fields of the header.
        expected: usize,
    },
    /// A cell that is not a finite number.
    #[error("{file}: line {line}, column `{column}`: '{text}' is not a finite number")]
    NotFinite {
        /// The file.
        file: String,
        /// The line.
        line: usize,
        /// The column.
        column: String,
        /// The cell.
        text: String,
    },
    /// Time that does not increase strictly.
    #[error(
        "{file}: line {line}: time {time} s does not come after {previous} s on the line before (a reference's time must increase)"
    )]
    TimeNotIncreasing {
        /// The file.
        file: String,
        /// The line.
        line: usize,
        /// Time on the line before (s).
        previous: f64,
        /// Time on this line (s).
        time: f64,
    },
    /// A run asked to last longer than the reference.
    #[error(
        "{file}: the reference lasts {} s; --duration {} s is longer",
        Num(*span),
        Num(*duration)
    )]
    TooLong {
        /// The file.
        file: String,
        /// Its span (s).
        span: f64,
        /// The run length asked for (s).
        duration: f64,
    },
}

/// A sampled reference: q, q̇, q̈ per row (rows × joints), its time from
/// the file's first row.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceTrajectory {
    /// The file it came from.
    pub file: String,
    /// Sample times (s), from 0 (the file's first time subtracted).
    pub t: Vec<f64>,
    /// The file's first time (s).
    pub t0: f64,
    /// Positions.
    pub q: DMatrix<f64>,
    /// Velocities.
    pub qd: DMatrix<f64>,
    /// Accelerations.
    pub qdd: DMatrix<f64>,
    /// The interval of the last call (a cursor: runs ask in time order).
    cursor: usize,
}

impl ReferenceTrajectory {
    /// Reads the reference at `path` for the chain of `model`.
    pub fn read(path: &Path, model: &ArmModel) -> Result<Self, FollowError> {
        let file = path.display().to_string();
        let text = read_bounded(path, &file)?;
        Self::from_text(&text, &file, model)
    }

    /// Reads CSV text; `file` names it in errors.
    pub fn from_text(text: &str, file: &str, model: &ArmModel) -> Result<Self, FollowError> {
        let n = model.dof();
        let joints = model
            .joints()
            .iter()
            .map(|j| j.name.as_str())
            .collect::<Vec<_>>()
            .join(", ");
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l))
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, head) = lines.next().ok_or_else(|| FollowError::Empty {
            file: file.to_string(),
            what: "no header line",
        })?;
        let header: Vec<&str> = head.split(',').map(str::trim).collect();
        for (j, name) in header.iter().enumerate() {
            if let Some(i) = header[..j].iter().position(|h| h == name) {
                return Err(FollowError::DuplicateColumn {
                    file: file.to_string(),
                    name: name.to_string(),
                    first: i + 1,
                    second: j + 1,
                });
            }
            for prefix in ["qdd", "qd", "q"] {
                if let Some(index) = name.strip_prefix(prefix)
                    && !index.is_empty()
                    && index.bytes().all(|b| b.is_ascii_digit())
                {
                    let index = index.parse::<usize>().unwrap_or(usize::MAX);
                    if index == 0 || index > n {
                        return Err(FollowError::JointMismatch {
                            file: file.to_string(),
                            column: j + 1,
                            name: name.to_string(),
                            index,
                            dof: n,
                            joints,
                        });
                    }
                    break;
                }
            }
        }
        let column = |key: String, what: String| -> Result<usize, FollowError> {
            header
                .iter()
                .position(|h| *h == key)
                .ok_or(FollowError::MissingColumn {
                    file: file.to_string(),
                    key,
                    what,
                    dof: n,
                    joints: joints.clone(),
                })
        };
        let t_col = match header.iter().position(|h| *h == "time") {
            Some(c) if !header.contains(&"t") => c,
            _ => column("t".into(), "time".into())?,
        };
        let mut order = vec![t_col];
        for (prefix, what) in [
            ("q", "position"),
            ("qd", "velocity"),
            ("qdd", "acceleration"),
        ] {
            for (i, joint) in model.joints().iter().enumerate() {
                order.push(column(
                    format!("{prefix}{}", i + 1),
                    format!("the {what} of joint {} ({})", i + 1, joint.name),
                )?);
            }
        }
        let mut data: Vec<f64> = Vec::new();
        let mut previous: Option<f64> = None;
        for (line, text) in lines {
            let cells: Vec<&str> = text.split(',').map(str::trim).collect();
            if cells.len() != header.len() {
                return Err(FollowError::RowLength {
                    file: file.to_string(),
                    line,
                    found: cells.len(),
                    expected: header.len(),
                });
            }
            for &c in &order {
                let v = cells[c]
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| FollowError::NotFinite {
                        file: file.to_string(),
                        line,
                        column: header[c].to_string(),
                        text: cells[c].to_string(),
                    })?;
                data.push(v);
            }
            let t = data[data.len() - order.len()];
            if let Some(p) = previous
                && t <= p
            {
                return Err(FollowError::TimeNotIncreasing {
                    file: file.to_string(),
                    line,
                    previous: p,
                    time: t,
                });
            }
            previous = Some(t);
        }
        let rows = data.len() / order.len();
        if rows < 2 {
            return Err(FollowError::Empty {
                file: file.to_string(),
                what: "a reference needs at least two rows",
            });
        }
        let w = order.len();
        let at = |r: usize, c: usize| data[r * w + c];
        let t0 = at(0, 0);
        Ok(ReferenceTrajectory {
            file: file.to_string(),
            t: (0..rows).map(|r| at(r, 0) - t0).collect(),
            t0,
            q: DMatrix::from_fn(rows, n, |r, j| at(r, 1 + j)),
            qd: DMatrix::from_fn(rows, n, |r, j| at(r, 1 + n + j)),
            qdd: DMatrix::from_fn(rows, n, |r, j| at(r, 1 + 2 * n + j)),
            cursor: 0,
        })
    }

    /// Its length (s): the last sample's time after the first's.
    pub fn span(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// Joints.
    pub fn dof(&self) -> usize {
        self.q.ncols()
    }

    /// The state at the reference's start.
    pub fn start(&self) -> State {
        State {
            q: self.q.row(0).transpose(),
            qd: self.qd.row(0).transpose(),
        }
    }
}

impl Reference for ReferenceTrajectory {
    /// The quintic Hermite interpolant (module docs); held at the ends
    /// outside the span.
    fn at(&mut self, t: f64, q: &mut DVector<f64>, qd: &mut DVector<f64>, qdd: &mut DVector<f64>) {
        let last = self.t.len() - 1;
        let t = t.clamp(0.0, self.t[last]);
        let k = &mut self.cursor;
        if *k >= last || self.t[*k] > t {
            *k = 0;
        }
        if self.t[*k + 1] < t {
            *k = (self.t.partition_point(|&x| x < t)).clamp(1, last) - 1;
        }
        let k = *k;
        let h = self.t[k + 1] - self.t[k];
        let s = (t - self.t[k]) / h;
        let (s2, s3) = (s * s, s * s * s);
        let (s4, s5) = (s3 * s, s3 * s2);
        // Values, first and second derivatives (in s) of the six basis
        // polynomials: p0, h v0, h² a0, p1, h v1, h² a1.
        let b = [
            1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
            s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
            0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5),
            10.0 * s3 - 15.0 * s4 + 6.0 * s5,
            -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
            0.5 * (s3 - 2.0 * s4 + s5),
        ];
        let d = [
            -30.0 * s2 + 60.0 * s3 - 30.0 * s4,
            1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
            0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4),
            30.0 * s2 - 60.0 * s3 + 30.0 * s4,
            -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
            0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4),
        ];
        let dd = [
            -60.0 * s + 180.0 * s2 - 120.0 * s3,
            -36.0 * s + 96.0 * s2 - 60.0 * s3,
            0.5 * (2.0 - 18.0 * s + 36.0 * s2 - 20.0 * s3),
            60.0 * s - 180.0 * s2 + 120.0 * s3,
            -24.0 * s + 84.0 * s2 - 60.0 * s3,
            0.5 * (6.0 * s - 24.0 * s2 + 20.0 * s3),
        ];
        for j in 0..self.q.ncols() {
            let c = [
                self.q[(k, j)],
                h * self.qd[(k, j)],
                h * h * self.qdd[(k, j)],
                self.q[(k + 1, j)],
                h * self.qd[(k + 1, j)],
                h * h * self.qdd[(k + 1, j)],
            ];
            let dot = |w: &[f64; 6]| w.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>();
            q[j] = dot(&b);
            qd[j] = dot(&d) / h;
            qdd[j] = dot(&dd) / (h * h);
        }
    }
}

/// One joint's tracking error e = q_r − q over a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackingError {
    /// The joint.
    pub name: String,
    /// RMS of e over every sample (rad or m).
    pub rms: f64,
    /// max |e| (rad or m).
    pub max: f64,
    /// When max |e| is reached (s from the start).
    pub max_at_s: f64,
}

/// One plant's run along the reference.
#[derive(Debug, Clone)]
pub struct FollowRun {
    /// The plant.
    pub plant: PlantKind,
    /// Every `every`-th sample (and the last).
    pub trajectory: Trajectory,
    /// The tracking error per joint.
    pub joints: Vec<TrackingError>,
    /// Samples of the run.
    pub samples: usize,
}

/// Keeps every `every`-th sample and the tracking error's sums.
struct TrackingRecorder {
    reference: ReferenceTrajectory,
    every: usize,
    samples: usize,
    kept: Trajectory,
    sum_sq: DVector<f64>,
    max: DVector<f64>,
    max_at: DVector<f64>,
    q_r: DVector<f64>,
    qd_r: DVector<f64>,
    qdd_r: DVector<f64>,
}

impl Recorder for TrackingRecorder {
    fn record(&mut self, k: usize, t: f64, x: &State, tau: &DVector<f64>) -> Result<(), SimError> {
        self.reference
            .at(t, &mut self.q_r, &mut self.qd_r, &mut self.qdd_r);
        for j in 0..x.q.len() {
            let e = self.q_r[j] - x.q[j];
            self.sum_sq[j] += e * e;
            if e.abs() > self.max[j] {
                self.max[j] = e.abs();
                self.max_at[j] = t;
            }
        }
        if k.is_multiple_of(self.every) || k + 1 == self.samples {
            self.kept.record(k, t, x, tau)?;
        }
        Ok(())
    }
}

/// Runs the reference on each plant of `plants` (in parallel, in order),
/// from the reference's first state, for `setup.duration` seconds at
/// `setup.dt`, under [`ComputedTorque`] with `setup.pid_tuning` on
/// `setup.model`, torques clamped when `setup.saturation`; keeps every
/// `every`-th sample.
pub fn run_follow(
    model: &ArmModel,
    setup: &MoveSetup,
    reference: &ReferenceTrajectory,
    plants: &[PlantKind],
    every: usize,
) -> Result<Vec<FollowRun>, ScenarioError> {
    let n = model.dof();
    let count = samples(
        setup.dt,
        setup.duration,
        crate::sim::MAX_STEPS,
        "the run's time",
    )?;
    let every = every.max(1);
    if count / every > crate::sim::MAX_RECORDED {
        return Err(SimError::TooManySteps {
            duration: setup.duration,
            dt: setup.dt * every as f64,
            steps: (count / every) as f64,
            max: crate::sim::MAX_RECORDED,
            why: "the samples kept (raise --every)",
        }
        .into());
    }
    let results: Vec<Result<FollowRun, ScenarioError>> = plants
        .par_iter()
        .map(|&kind| {
            let mut p = plant(model, setup, kind)?;
            let mut law = ComputedTorque::new(
                reference.clone(),
                setup.model.build(model)?,
                damping(model),
                &setup.pid_tuning,
            )?;
            if setup.saturation {
                law = law.with_saturation(crate::control::TorqueLimits::from_model(model))?;
            }
            let zero = DVector::zeros(n);
            let mut recorder = TrackingRecorder {
                reference: reference.clone(),
                every,
                samples: count,
                kept: Trajectory::with_capacity(count / every + 2),
                sum_sq: zero.clone(),
                max: zero.clone(),
                max_at: zero.clone(),
                q_r: zero.clone(),
                qd_r: zero.clone(),
                qdd_r: zero,
            };
            run_into(
                p.as_mut(),
                &mut law,
                &reference.start(),
                setup.dt,
                setup.duration,
                &mut recorder,
            )?;
            let joints = model
                .joints()
                .iter()
                .enumerate()
                .map(|(j, joint)| TrackingError {
                    name: joint.name.clone(),
                    rms: (recorder.sum_sq[j] / count as f64).sqrt(),
                    max: recorder.max[j],
                    max_at_s: recorder.max_at[j],
                })
                .collect();
            Ok(FollowRun {
                plant: kind,
                trajectory: recorder.kept,
                joints,
                samples: count,
            })
        })
        .collect();
    results.into_iter().collect()
}

/// A plant's tracking errors, as `simulate --follow` reports them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlantTracking {
    /// Per joint.
    pub joints: Vec<TrackingError>,
    /// The largest joint RMS (rad or m).
    pub worst_rms: f64,
    /// The largest |e| of any joint (rad or m).
    pub worst_max: f64,
}

/// The reference followed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReferenceReport {
    /// Its file.
    pub file: String,
    /// Its rows.
    pub samples: usize,
    /// Its first time (s), subtracted.
    pub t0: f64,
    /// Its length (s).
    pub span_s: f64,
}

/// The law that followed it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LawReport {
    /// `computed-torque`.
    pub law: &'static str,
    /// The formula.
    pub formula: &'static str,
    /// ω (rad/s).
    pub omega: f64,
    /// ζ.
    pub zeta: f64,
    /// The integral's ratio.
    pub integral_ratio: f64,
    /// The dynamics model inside the law.
    pub model: &'static str,
    /// Whether torques were clamped at the effort limits.
    pub saturation: bool,
}

/// What `armcheck simulate --follow` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FollowReport {
    /// The reference.
    pub follow: ReferenceReport,
    /// The plants' time step (s).
    pub dt: f64,
    /// The run's length (s).
    pub duration: f64,
    /// The controller.
    pub controller: LawReport,
    /// `tracking.PLANT`: e = q_r − q per joint.
    pub tracking: std::collections::BTreeMap<&'static str, PlantTracking>,
    /// The CSV stride (every `every`-th sample and the last).
    pub every: usize,
    /// Files written.
    pub files: Vec<String>,
}

impl FollowReport {
    /// The report of `runs` of `reference` under `setup`.
    pub fn new(
        setup: &MoveSetup,
        reference: &ReferenceTrajectory,
        runs: &[FollowRun],
        every: usize,
        files: &[std::path::PathBuf],
    ) -> Self {
        FollowReport {
            follow: ReferenceReport {
                file: reference.file.clone(),
                samples: reference.t.len(),
                t0: reference.t0,
                span_s: reference.span(),
            },
            dt: setup.dt,
            duration: setup.duration,
            controller: LawReport {
                law: "computed-torque",
                formula: "τ = ID(q, q̇, q̈_r + ω² e + ω³/ratio ∫e + 2ζω ė) + D q̇, e = q_r − q",
                omega: setup.pid_tuning.omega,
                zeta: setup.pid_tuning.zeta,
                integral_ratio: setup.pid_tuning.integral_ratio,
                model: setup.model.name(),
                saturation: setup.saturation,
            },
            tracking: runs
                .iter()
                .map(|r| {
                    (
                        r.plant.name(),
                        PlantTracking {
                            worst_rms: r.joints.iter().map(|j| j.rms).fold(0.0, f64::max),
                            worst_max: r.joints.iter().map(|j| j.max).fold(0.0, f64::max),
                            joints: r.joints.clone(),
                        },
                    )
                })
                .collect(),
            every,
            files: files.iter().map(|f| f.display().to_string()).collect(),
        }
    }

    /// As text: the reference, the law, a table of errors.
    pub fn text(&self) -> String {
        let c = &self.controller;
        let mut t = format!(
            "follow {} ({} rows, {} s), dt {} s, {} s\ncomputed torque on {}: {} (ω = {} rad/s, ζ = {}, ratio {})\n",
            self.follow.file,
            self.follow.samples,
            Num(self.follow.span_s),
            self.dt,
            Num(self.duration),
            c.model,
            c.formula,
            c.omega,
            c.zeta,
            c.integral_ratio
        );
        t += &format!(
            "{:<9} {:<20} {:>12} {:>12} {:>9}\n",
            "plant", "joint", "rms e", "max |e|", "at s"
        );
        for (plant, p) in &self.tracking {
            for j in &p.joints {
                t += &format!(
                    "{plant:<9} {:<20} {:>12.3e} {:>12.3e} {:>9.3}\n",
                    j.name, j.rms, j.max, j.max_at_s
                );
            }
        }
        for f in &self.files {
            t += &format!("wrote {f}\n");
        }
        t
    }
}
