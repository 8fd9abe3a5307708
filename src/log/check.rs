//! How far a model is from the robot: the torques a dynamics model predicts
//! along a measured log, against the torques measured.
//!
//! Per joint, with r = τ_measured − τ_model over the log's samples:
//! the RMS of τ and of r, max |r|, both relative to τ's RMS; the share of
//! τ's variance the model explains, 1 − var(r)/var(τ); r's least-squares fit
//! to friction, r ≈ f_c·tanh(q̇/δ) + f_v·q̇ + f_0 (a smooth Coulomb step of
//! width δ = [`COULOMB_WIDTH`], viscous, offset), and the RMS left after it;
//! the window of [`WORST_WINDOW_S`] where r's RMS is largest; and a verdict.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::Serialize;

use crate::dynamics::DynamicsError;
use crate::log::{JointLog, LogReport};
use crate::registry::ModelBuilder;

/// Width δ of the smooth Coulomb step tanh(q̇/δ) (rad/s or m/s): 0.01 rad/s,
/// about ten times the noise of the Panda's logged velocities at rest, so
/// the step is as sharp as the data can place it; at |q̇| = 0.03 it is
/// within 0.5 % of its full height.
pub const COULOMB_WIDTH: f64 = 0.01;

/// Length of the window in which the worst stretch of the residual is found (s).
pub const WORST_WINDOW_S: f64 = 0.5;

/// A joint's model "holds" when its residual RMS is at most this share of
/// the measured torque's RMS: the model then explains at least 99 % of the
/// torque's mean square.
pub const HOLDS_RELATIVE: f64 = 0.1;

/// Coulomb, viscous and offset terms of a joint's friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Friction {
    /// f_c, the height of the smooth step (N·m or N).
    pub coulomb: f64,
    /// f_v (N·m·s/rad or N·s/m).
    pub viscous: f64,
    /// f_0, a constant (N·m or N).
    pub offset: f64,
}

impl Friction {
    /// The friction torque at velocity `qd`.
    pub fn torque(&self, qd: f64) -> f64 {
        self.coulomb * (qd / COULOMB_WIDTH).tanh() + self.viscous * qd + self.offset
    }
}

/// The least-squares fit of `residual` to [`Friction`] at velocities `qd`,
/// and the RMS of what it leaves. A joint that never moves has a
/// rank-deficient fit; the minimum-norm solution is returned.
pub fn fit_friction(qd: &[f64], residual: &[f64]) -> (Friction, f64) {
    // Normal equations of three columns: tanh(q̇/δ), q̇, 1.
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for (&v, &r) in qd.iter().zip(residual) {
        let x = Vector3::new((v / COULOMB_WIDTH).tanh(), v, 1.0);
        a += x * x.transpose();
        b += x * r;
    }
    let solution = a
        .svd(true, true)
        .solve(&b, 1e-12 * a.norm())
        .unwrap_or_else(|_| Vector3::zeros());
    let friction = Friction {
        coulomb: solution[0],
        viscous: solution[1],
        offset: solution[2],
    };
    let left: Vec<f64> = qd
        .iter()
        .zip(residual)
        .map(|(&v, &r)| r - friction.torque(v))
        .collect();
    (friction, rms(&left))
}

/// A stretch of time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stretch {
    /// Its start (s).
    pub start_s: f64,
    /// Its end (s).
    pub end_s: f64,
    /// The residual's RMS over it.
    pub residual_rms: f64,
}

/// The verdict on one joint: `holds` when the residual RMS is at most
/// [`HOLDS_RELATIVE`] of the torque's; `holds-if` only with the fitted
/// friction added; `wrong` otherwise.
pub use crate::verdict::Verdict;

/// One joint's numbers for one model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointCheck {
    /// The URDF joint.
    pub name: String,
    /// RMS of the measured torque.
    pub torque_rms: f64,
    /// RMS of τ_measured − τ_model.
    pub residual_rms: f64,
    /// The same over `torque_rms`.
    pub residual_rms_relative: f64,
    /// Largest |τ_measured − τ_model|.
    pub residual_max: f64,
    /// The same over `torque_rms`.
    pub residual_max_relative: f64,
    /// Share of the measured torque's variance the model explains.
    pub explained: f64,
    /// The residual's fit to friction.
    pub friction: Friction,
    /// RMS of the residual less the fitted friction.
    pub residual_rms_after_friction: f64,
    /// The same over `torque_rms`.
    pub residual_rms_after_friction_relative: f64,
    /// The [`WORST_WINDOW_S`] window with the largest residual RMS.
    pub worst: Stretch,
    /// `holds`, `holds-if` or `wrong`.
    pub verdict: Verdict,
    /// The condition of a `holds-if`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub condition: Option<&'static str>,
}

/// One model along the log, or why it could not run.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ModelCheck {
    /// The model ran.
    Ran {
        /// Per joint, in chain order.
        joints: Vec<JointCheck>,
        /// Its torques at every sample (samples × joints), for figures.
        #[serde(skip)]
        predicted: DMatrix<f64>,
    },
    /// It did not.
    Unavailable {
        /// Always `false`.
        available: bool,
        /// Why.
        reason: String,
    },
}

/// The thresholds and widths the numbers use.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thresholds {
    /// [`HOLDS_RELATIVE`].
    pub holds_relative: f64,
    /// [`COULOMB_WIDTH`].
    pub coulomb_width: f64,
    /// [`WORST_WINDOW_S`].
    pub window_s: f64,
}

/// Every model against one log, as `armcheck log-check` reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogCheckReport {
    /// Samples compared.
    pub samples: usize,
    /// Stale rows dropped by the reader.
    pub dropped_stale: usize,
    /// The grid step (s).
    pub resampled_dt: f64,
    /// The filter's cutoff (Hz).
    pub cutoff_hz: f64,
    /// How the numbers are judged.
    pub thresholds: Thresholds,
    /// Everything the reader did.
    pub log: LogReport,
    /// Each model by name, in registry order (a JSON object).
    #[serde(serialize_with = "as_map")]
    pub models: Vec<(String, ModelCheck)>,
}

fn as_map<S: serde::Serializer>(entries: &[(String, ModelCheck)], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut map = s.serialize_map(Some(entries.len()))?;
    for (name, check) in entries {
        map.serialize_entry(name, check)?;
    }
    map.end()
}

/// Runs every model of `models` along `log` (a model that cannot be built
/// for the arm, or fails on a sample, is reported as unavailable).
pub fn check_log(arm: &crate::ArmModel, log: &JointLog, models: &[ModelBuilder]) -> LogCheckReport {
    let entries = models
        .iter()
        .map(|builder| {
            let check = match predict(arm, log, builder) {
                Ok(predicted) => ModelCheck::Ran {
                    joints: (0..log.joint_names.len())
                        .map(|j| judge_joint(log, &predicted, j))
                        .collect(),
                    predicted,
                },
                Err(e) => ModelCheck::Unavailable {
                    available: false,
                    reason: e.to_string(),
                },
            };
            (builder.name().to_string(), check)
        })
        .collect();
    LogCheckReport {
        samples: log.report.samples,
        dropped_stale: log.report.dropped_stale,
        resampled_dt: log.report.resampled_dt,
        cutoff_hz: log.report.cutoff_hz,
        thresholds: Thresholds {
            holds_relative: HOLDS_RELATIVE,
            coulomb_width: COULOMB_WIDTH,
            window_s: WORST_WINDOW_S,
        },
        log: log.report.clone(),
        models: entries,
    }
}

/// The model's inverse dynamics τ(q, q̇, q̈) at every sample.
fn predict(
    arm: &crate::ArmModel,
    log: &JointLog,
    builder: &ModelBuilder,
) -> Result<DMatrix<f64>, DynamicsError> {
    let mut model = builder.build(arm)?;
    let (samples, n) = log.q.shape();
    let mut out = DMatrix::zeros(samples, n);
    let (mut q, mut qd, mut qdd, mut tau) = (
        DVector::zeros(n),
        DVector::zeros(n),
        DVector::zeros(n),
        DVector::zeros(n),
    );
    for k in 0..samples {
        q.copy_from(&log.q.row(k).transpose());
        qd.copy_from(&log.qd.row(k).transpose());
        qdd.copy_from(&log.qdd.row(k).transpose());
        model.inverse_dynamics(&q, &qd, &qdd, &mut tau)?;
        out.row_mut(k).copy_from(&tau.transpose());
    }
    Ok(out)
}

fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn variance(x: &[f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64
}

/// `value / scale`, or 0 when the scale is 0 (a joint whose torque is zero throughout).
fn relative(value: f64, scale: f64) -> f64 {
    if scale > 0.0 { value / scale } else { 0.0 }
}

fn judge_joint(log: &JointLog, predicted: &DMatrix<f64>, j: usize) -> JointCheck {
    let tau: Vec<f64> = log.tau.column(j).iter().copied().collect();
    let qd: Vec<f64> = log.qd.column(j).iter().copied().collect();
    let residual: Vec<f64> = tau
        .iter()
        .zip(predicted.column(j).iter())
        .map(|(m, p)| m - p)
        .collect();
    let torque_rms = rms(&tau);
    let residual_rms = rms(&residual);
    let residual_max = residual.iter().fold(0.0_f64, |m, r| m.max(r.abs()));
    let (friction, after) = fit_friction(&qd, &residual);
    let var_tau = variance(&tau);
    let explained = if var_tau > 0.0 {
        1.0 - variance(&residual) / var_tau
    } else {
        0.0
    };
    let (verdict, condition) = if residual_rms <= HOLDS_RELATIVE * torque_rms {
        (Verdict::Holds, None)
    } else if after <= HOLDS_RELATIVE * torque_rms {
        (Verdict::HoldsIf, Some("with the fitted friction added"))
    } else {
        (Verdict::Wrong, None)
    };
    JointCheck {
        name: log.joint_names[j].clone(),
        torque_rms,
        residual_rms,
        residual_rms_relative: relative(residual_rms, torque_rms),
        residual_max,
        residual_max_relative: relative(residual_max, torque_rms),
        explained,
        friction,
        residual_rms_after_friction: after,
        residual_rms_after_friction_relative: relative(after, torque_rms),
        worst: worst_stretch(&log.t, log.dt, &residual),
        verdict,
        condition,
    }
}

/// The window of [`WORST_WINDOW_S`] (or the whole log when shorter) with the
/// largest residual RMS, among windows of consecutive grid samples that do
/// not span a gap.
fn worst_stretch(t: &[f64], dt: f64, residual: &[f64]) -> Stretch {
    let width = ((WORST_WINDOW_S / dt).round() as usize).clamp(1, residual.len());
    let mut sums = Vec::with_capacity(residual.len() + 1);
    sums.push(0.0);
    for r in residual {
        sums.push(sums[sums.len() - 1] + r * r);
    }
    let window = |k: usize| {
        let end = k + width - 1;
        Stretch {
            start_s: t[k],
            end_s: t[end],
            residual_rms: ((sums[end + 1] - sums[k]).max(0.0) / width as f64).sqrt(),
        }
    };
    (0..=residual.len() - width)
        .filter(|&k| t[k + width - 1] - t[k] <= (width as f64 - 0.5) * dt)
        .map(window)
        .max_by(|a, b| a.residual_rms.total_cmp(&b.residual_rms))
        // Every window spans a gap (segments shorter than the window): the first.
        .unwrap_or_else(|| window(0))
}
