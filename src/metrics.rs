//! Step-response and effort metrics of a recorded run.
//!
//! Time integrals follow the zero-order hold of [`Trajectory`]: `tau[k]` acts
//! on [t_k, t_{k+1}), so torque integrals are rectangle sums over the
//! intervals (exact for the held torque; the last sample's torque acts on no
//! interval). The state moves continuously, so its part of the cost uses the
//! trapezoid rule (error O(dt²)).

use nalgebra::DVector;
use serde::Serialize;
use thiserror::Error;

use crate::control::LqrWeights;
use crate::sim::{Recorder, SimError, State, Trajectory};

/// Half-width of the settling band as a fraction of the step size.
pub const SETTLING_BAND: f64 = 0.02;

/// Why metrics could not be computed.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum MetricsError {
    /// The run has no samples.
    #[error("the trajectory is empty")]
    Empty,
    /// A vector or matrix side does not match the arm or the run.
    #[error(transparent)]
    WrongLength(#[from] crate::model::WrongLength),
}

/// Step-response numbers of one joint (time measured from the first sample).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointMetrics {
    /// The step q_goal − q_start (rad or m).
    pub step: f64,
    /// Time of the first sample after the last one outside the 2 % band
    /// |q − q_goal| ≤ 0.02 |step| (s); `None` if the last sample is outside
    /// ("never settles") or the step is zero.
    pub settling_time_s: Option<f64>,
    /// Largest excursion beyond the goal in the step's direction, in % of
    /// |step| (0 when it never passes the goal); `None` for a zero step.
    pub overshoot_pct: Option<f64>,
    /// From the first 10 % crossing to the first 90 % crossing of the step,
    /// each located by linear interpolation between samples (s); `None` if
    /// 90 % is never reached or the step is zero.
    pub rise_time_s: Option<f64>,
    /// q_final − q_goal (rad or m).
    pub steady_state_error: f64,
    /// max |τ| over the samples (N·m or N).
    pub peak_torque_nm: f64,
    /// max |q̇| over the samples (rad/s or m/s).
    pub peak_velocity: f64,
}

/// Metrics of a whole run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunMetrics {
    /// One entry per joint, chain order.
    pub joints: Vec<JointMetrics>,
    /// ∫ τᵀτ dt (N²·m²·s), rectangle sum under the zero-order hold.
    pub effort: f64,
    /// J = ∫ (x − x*)ᵀ Q (x − x*) + (u − u*)ᵀ R (u − u*) dt: state part by
    /// trapezoid, input part by rectangles.
    pub cost_j: f64,
}

/// Metrics of `trajectory` for the move `start` → `goal`, with the cost J
/// taken about x* = [goal; 0], u* = `u_eq` under `weights`: the samples fed
/// to a [`MetricsRecorder`].
pub fn evaluate(
    trajectory: &Trajectory,
    start: &DVector<f64>,
    goal: &DVector<f64>,
    weights: &LqrWeights,
    u_eq: &DVector<f64>,
) -> Result<RunMetrics, MetricsError> {
    let samples = trajectory.len();
    check("the trajectory's q samples", trajectory.q.len(), samples)?;
    check("the trajectory's q̇ samples", trajectory.qd.len(), samples)?;
    check("the trajectory's τ samples", trajectory.tau.len(), samples)?;
    let mut recorder = MetricsRecorder::new(start, goal, weights, u_eq)?;
    for k in 0..samples {
        recorder.take(
            trajectory.t[k],
            &trajectory.q[k],
            &trajectory.qd[k],
            &trajectory.tau[k],
        );
    }
    recorder.finish()
}

fn check(what: &str, got: usize, expected: usize) -> Result<(), MetricsError> {
    Ok(crate::model::check_len(what, got, expected)?)
}

/// The metrics of a run computed as its samples come, in memory independent
/// of its length; [`finish`](Self::finish) gives what [`evaluate`] gives on
/// the whole run. Samples must come in time order.
#[derive(Debug, Clone)]
pub struct MetricsRecorder {
    goal: DVector<f64>,
    weights: LqrWeights,
    u_eq: DVector<f64>,
    joints: Vec<JointRecord>,
    samples: usize,
    t0: f64,
    last_t: f64,
    last_tau: DVector<f64>,
    last_state_cost: f64,
    effort: f64,
    state_cost: f64,
    input_cost: f64,
    /// Scratch: x − x*, u − u* and a product, so that a sample allocates nothing.
    dx: DVector<f64>,
    du: DVector<f64>,
    product: DVector<f64>,
    error: Option<MetricsError>,
}

/// One joint's running step-response numbers.
#[derive(Debug, Clone)]
struct JointRecord {
    start: f64,
    goal: f64,
    /// Whether some sample so far was outside the settling band, and the
    /// time of the first sample after the latest such one.
    left_band: bool,
    back_in_band: Option<f64>,
    overshoot: f64,
    /// The first 10 % and 90 % crossings.
    rise_from: Option<f64>,
    rise_to: Option<f64>,
    last_progress: f64,
    last_q: f64,
    peak_torque: f64,
    peak_velocity: f64,
}

impl JointRecord {
    /// Takes sample `k` at `t` (the one before at `t_prev`, the first at `t0`).
    fn take(&mut self, k: usize, [t0, t_prev, t]: [f64; 3], q: f64, qd: f64, tau: f64) {
        let step = self.goal - self.start;
        let progress = (q - self.start) / step;
        if (progress - 1.0).abs() > SETTLING_BAND {
            self.left_band = true;
            self.back_in_band = None;
        } else if self.left_band && self.back_in_band.is_none() {
            self.back_in_band = Some(t - t0);
        }
        self.overshoot = self.overshoot.max(progress - 1.0);
        // The time at which the progress first reaches `level`, interpolated
        // between this sample and the one before.
        let crossing = |level: f64, last: f64| {
            if k == 0 {
                (progress >= level).then_some(0.0)
            } else if progress >= level {
                let fraction = (level - last) / (progress - last);
                Some(t_prev + fraction * (t - t_prev) - t0)
            } else {
                None
            }
        };
        if self.rise_from.is_none() {
            self.rise_from = crossing(0.1, self.last_progress);
        }
        if self.rise_to.is_none() {
            self.rise_to = crossing(0.9, self.last_progress);
        }
        self.last_progress = progress;
        self.last_q = q;
        self.peak_torque = self.peak_torque.max(tau.abs());
        self.peak_velocity = self.peak_velocity.max(qd.abs());
    }

    fn metrics(&self) -> JointMetrics {
        let moving = self.goal != self.start;
        JointMetrics {
            step: self.goal - self.start,
            settling_time_s: if !moving {
                None
            } else if self.left_band {
                self.back_in_band
            } else {
                Some(0.0)
            },
            overshoot_pct: moving.then_some(100.0 * self.overshoot),
            rise_time_s: moving
                .then(|| Some(self.rise_to? - self.rise_from?))
                .flatten(),
            steady_state_error: self.last_q - self.goal,
            peak_torque_nm: self.peak_torque,
            peak_velocity: self.peak_velocity,
        }
    }
}

impl MetricsRecorder {
    /// A recorder for the move `start` → `goal`, with J taken about
    /// x* = [goal; 0], u* = `u_eq` under `weights`.
    pub fn new(
        start: &DVector<f64>,
        goal: &DVector<f64>,
        weights: &LqrWeights,
        u_eq: &DVector<f64>,
    ) -> Result<Self, MetricsError> {
        let n = goal.len();
        check("the start", start.len(), n)?;
        check("u*", u_eq.len(), n)?;
        check("Q (rows)", weights.q.nrows(), 2 * n)?;
        check("Q (columns)", weights.q.ncols(), 2 * n)?;
        check("R (rows)", weights.r.nrows(), n)?;
        check("R (columns)", weights.r.ncols(), n)?;
        Ok(MetricsRecorder {
            goal: goal.clone(),
            weights: weights.clone(),
            u_eq: u_eq.clone(),
            joints: start
                .iter()
                .zip(goal.iter())
                .map(|(&start, &goal)| JointRecord {
                    start,
                    goal,
                    left_band: false,
                    back_in_band: None,
                    overshoot: 0.0,
                    rise_from: None,
                    rise_to: None,
                    last_progress: 0.0,
                    last_q: start,
                    peak_torque: 0.0,
                    peak_velocity: 0.0,
                })
                .collect(),
            samples: 0,
            t0: 0.0,
            last_t: 0.0,
            last_tau: DVector::zeros(n),
            last_state_cost: 0.0,
            effort: 0.0,
            state_cost: 0.0,
            input_cost: 0.0,
            dx: DVector::zeros(2 * n),
            du: DVector::zeros(n),
            product: DVector::zeros(2 * n),
            error: None,
        })
    }

    /// Takes the next sample: time, q, q̇ and the torque held until the next.
    pub fn take(&mut self, t: f64, q: &DVector<f64>, qd: &DVector<f64>, tau: &DVector<f64>) {
        let n = self.goal.len();
        let k = self.samples;
        for (what, len) in [("q", q.len()), ("q̇", qd.len()), ("τ", tau.len())] {
            if len != n {
                if let Err(e) = check(&format!("{what} at sample {k}"), len, n) {
                    self.error.get_or_insert(e);
                }
                return;
            }
        }
        if k == 0 {
            self.t0 = t;
        }
        let dt = t - self.last_t;
        for (i, joint) in self.joints.iter_mut().enumerate() {
            joint.take(k, [self.t0, self.last_t, t], q[i], qd[i], tau[i]);
        }
        self.dx.rows_mut(0, n).copy_from(q);
        self.dx.rows_mut(0, n).axpy(-1.0, &self.goal, 1.0);
        self.dx.rows_mut(n, n).copy_from(qd);
        self.weights.q.mul_to(&self.dx, &mut self.product);
        let state_cost = self.dx.dot(&self.product);
        if k > 0 {
            // τ_{k−1} is held over [t_{k−1}, t_k): rectangles for the input,
            // the trapezoid for the state.
            self.effort += self.last_tau.norm_squared() * dt;
            self.du.copy_from(&self.last_tau);
            self.du.axpy(-1.0, &self.u_eq, 1.0);
            let mut r_du = self.product.rows_mut(0, n);
            self.weights.r.mul_to(&self.du, &mut r_du);
            self.input_cost += self.du.dot(&self.product.rows(0, n)) * dt;
            self.state_cost += 0.5 * (self.last_state_cost + state_cost) * dt;
        }
        self.last_state_cost = state_cost;
        self.last_t = t;
        self.last_tau.copy_from(tau);
        self.samples += 1;
    }

    /// The metrics of the samples taken.
    pub fn finish(self) -> Result<RunMetrics, MetricsError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        if self.samples == 0 {
            return Err(MetricsError::Empty);
        }
        Ok(RunMetrics {
            joints: self.joints.iter().map(JointRecord::metrics).collect(),
            effort: self.effort,
            cost_j: self.state_cost + self.input_cost,
        })
    }
}

impl Recorder for MetricsRecorder {
    fn record(&mut self, _k: usize, t: f64, x: &State, tau: &DVector<f64>) -> Result<(), SimError> {
        self.take(t, &x.q, &x.qd, tau);
        Ok(())
    }
}
