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
use crate::sim::Trajectory;

/// Half-width of the settling band as a fraction of the step size.
pub const SETTLING_BAND: f64 = 0.02;

/// Why metrics could not be computed.
#[derive(Debug, Error, Clone, PartialEq)]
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
/// taken about x* = [goal; 0], u* = `u_eq` under `weights`.
pub fn evaluate(
    trajectory: &Trajectory,
    start: &DVector<f64>,
    goal: &DVector<f64>,
    weights: &LqrWeights,
    u_eq: &DVector<f64>,
) -> Result<RunMetrics, MetricsError> {
    let n = goal.len();
    check_run(trajectory, n)?;
    check("the start", start.len(), n)?;
    check("u*", u_eq.len(), n)?;
    check("Q (rows)", weights.q.nrows(), 2 * n)?;
    check("Q (columns)", weights.q.ncols(), 2 * n)?;
    check("R (rows)", weights.r.nrows(), n)?;
    check("R (columns)", weights.r.ncols(), n)?;
    let joints = (0..n)
        .map(|i| joint_metrics(trajectory, i, start[i], goal[i]))
        .collect();
    Ok(RunMetrics {
        joints,
        effort: held_integral(trajectory, |tau| tau.norm_squared()),
        cost_j: state_cost(trajectory, goal, weights)
            + held_integral(trajectory, |tau| {
                let du = tau - u_eq;
                du.dot(&(&weights.r * &du))
            }),
    })
}

fn check(what: &str, got: usize, expected: usize) -> Result<(), MetricsError> {
    Ok(crate::model::check_len(what, got, expected)?)
}

fn check_run(trajectory: &Trajectory, n: usize) -> Result<(), MetricsError> {
    if trajectory.is_empty() {
        return Err(MetricsError::Empty);
    }
    let samples = trajectory.len();
    check("the trajectory's q samples", trajectory.q.len(), samples)?;
    check("the trajectory's q̇ samples", trajectory.qd.len(), samples)?;
    check("the trajectory's τ samples", trajectory.tau.len(), samples)?;
    for (k, ((q, qd), tau)) in trajectory
        .q
        .iter()
        .zip(&trajectory.qd)
        .zip(&trajectory.tau)
        .enumerate()
    {
        for (what, len) in [("q", q.len()), ("q̇", qd.len()), ("τ", tau.len())] {
            check(&format!("{what} at sample {k}"), len, n)?;
        }
    }
    Ok(())
}

/// The step-response numbers of joint `i`.
fn joint_metrics(trajectory: &Trajectory, i: usize, start: f64, goal: f64) -> JointMetrics {
    let t = &trajectory.t;
    let q: Vec<f64> = trajectory.q.iter().map(|q| q[i]).collect();
    let step = goal - start;
    let peak = |v: &[DVector<f64>]| v.iter().map(|x| x[i].abs()).fold(0.0, f64::max);
    let moving = step != 0.0;
    // Progress along the step: 0 at the start, 1 at the goal.
    let progress: Vec<f64> = q.iter().map(|&v| (v - start) / step).collect();
    JointMetrics {
        step,
        settling_time_s: moving.then(|| settling_time(t, &progress)).flatten(),
        overshoot_pct: moving
            .then(|| 100.0 * progress.iter().fold(0.0, |m: f64, &p| m.max(p - 1.0))),
        rise_time_s: moving
            .then(|| Some(first_crossing(t, &progress, 0.9)? - first_crossing(t, &progress, 0.1)?))
            .flatten(),
        steady_state_error: q[q.len() - 1] - goal,
        peak_torque_nm: peak(&trajectory.tau),
        peak_velocity: peak(&trajectory.qd),
    }
}

/// Time from t₀ to the first sample after the last one outside |p − 1| ≤ band.
fn settling_time(t: &[f64], progress: &[f64]) -> Option<f64> {
    let outside = |p: f64| (p - 1.0).abs() > SETTLING_BAND;
    match progress.iter().rposition(|&p| outside(p)) {
        None => Some(0.0),
        Some(last) => t.get(last + 1).map(|&tk| tk - t[0]),
    }
}

/// Time from t₀ at which the progress first reaches `level`, interpolated.
fn first_crossing(t: &[f64], progress: &[f64], level: f64) -> Option<f64> {
    if progress[0] >= level {
        return Some(0.0);
    }
    let k = progress.iter().position(|&p| p >= level)?;
    let fraction = (level - progress[k - 1]) / (progress[k] - progress[k - 1]);
    Some(t[k - 1] + fraction * (t[k] - t[k - 1]) - t[0])
}

/// Σ_k f(τ_k) (t_{k+1} − t_k): the exact integral of f under the held torque.
fn held_integral(trajectory: &Trajectory, f: impl Fn(&DVector<f64>) -> f64) -> f64 {
    trajectory
        .t
        .windows(2)
        .zip(&trajectory.tau)
        .map(|(w, tau)| f(tau) * (w[1] - w[0]))
        .sum()
}

/// ∫ (x − x*)ᵀ Q (x − x*) dt by the trapezoid rule, x* = [goal; 0].
fn state_cost(trajectory: &Trajectory, goal: &DVector<f64>, weights: &LqrWeights) -> f64 {
    let n = goal.len();
    let running: Vec<f64> = trajectory
        .q
        .iter()
        .zip(&trajectory.qd)
        .map(|(q, qd)| {
            let mut dx = DVector::zeros(2 * n);
            dx.rows_mut(0, n).copy_from(&(q - goal));
            dx.rows_mut(n, n).copy_from(qd);
            dx.dot(&(&weights.q * &dx))
        })
        .collect();
    trajectory
        .t
        .windows(2)
        .zip(running.windows(2))
        .map(|(t, c)| 0.5 * (c[0] + c[1]) * (t[1] - t[0]))
        .sum()
}
