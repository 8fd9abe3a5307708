//! Computed torque: a PID on the acceleration, mapped to torques through the
//! arm's own inverse dynamics at the measured state,
//!
//! ```text
//! v = q̈_r + ω² e + (ω³/ratio) ∫e dt + 2ζω ė,   e = q_r − q,
//! τ = ID(q, q̇, v) + D q̇        (ID = M(q) v + C(q, q̇) q̇ + G(q), RNEA)
//! ```
//!
//! with D the URDF's joint damping, which the plants apply as −D q̇. When the
//! model is the plant's, the closed loop is exactly q̈ = v, so every joint's
//! error obeys e⃛ + 2ζω ë + ω² ė + (ω³/ratio) e = 0 at every configuration:
//! the poles the tuning rule chooses (for the defaults −1.2 and −7.4 ± 5.2i
//! /s) hold along the whole move, not only at its goal. About the goal at
//! rest, the torque's gains are those of [`super::PidRule::Decoupled`]
//! (Kp = ω² M(q*), Kd = 2ζω M(q*) − D); away from it they follow M(q).
//!
//! The reference is a [`Reference`]: a fixed goal at rest ([`Hold`]; then
//! the law is the default PID toward it) or a sampled trajectory
//! (the file `simulate --follow` reads). Saturation, when
//! given, clamps the output, with the integral frozen on a clamped joint
//! whose integral's push (M(q) Ki e)_i drives it further out.

use nalgebra::DVector;

use super::{ControlError, PidTuning, TorqueLimits, check_len};
use super::{Controller, State};
use crate::dynamics::Dynamics;

/// Where the arm should be at time t: position, velocity, acceleration.
pub trait Reference {
    /// Writes q_r(t), q̇_r(t), q̈_r(t).
    fn at(&mut self, t: f64, q: &mut DVector<f64>, qd: &mut DVector<f64>, qdd: &mut DVector<f64>);
}

/// A fixed goal, at rest.
#[derive(Debug, Clone, PartialEq)]
pub struct Hold(pub DVector<f64>);

impl Reference for Hold {
    fn at(&mut self, _t: f64, q: &mut DVector<f64>, qd: &mut DVector<f64>, qdd: &mut DVector<f64>) {
        q.copy_from(&self.0);
        qd.fill(0.0);
        qdd.fill(0.0);
    }
}

/// The computed-torque controller (see the module).
pub struct ComputedTorque<R: Reference> {
    reference: R,
    dynamics: Box<dyn Dynamics>,
    damping: DVector<f64>,
    limits: Option<TorqueLimits>,
    gains: Gains,
    integral: DVector<f64>,
    last_t: Option<f64>,
    scratch: Scratch,
    /// Calls in which the inverse dynamics failed and the previous torque was kept.
    failures: usize,
}

/// The acceleration gains: ω², ω³/ratio, 2ζω (1/s², 1/s³, 1/s).
#[derive(Debug, Clone, Copy)]
struct Gains {
    kp: f64,
    ki: f64,
    kd: f64,
}

/// Per-call vectors, allocated once.
struct Scratch {
    q_r: DVector<f64>,
    qd_r: DVector<f64>,
    qdd_r: DVector<f64>,
    /// e = q_r − q.
    e: DVector<f64>,
    /// ∫e + e dt.
    candidate: DVector<f64>,
    /// The commanded acceleration.
    v: DVector<f64>,
    /// The integral's push M(q) Ki e, and ID at zero acceleration.
    push: DVector<f64>,
    base: DVector<f64>,
    zero: DVector<f64>,
}

/// τ = ID(q, q̇, q̈_r + Kp e + Kd (q̇_r − q̇) + Ki ∫) + D q̇ into `tau`; false
/// when ID failed.
#[allow(clippy::too_many_arguments)]
fn law(
    dynamics: &mut dyn Dynamics,
    damping: &DVector<f64>,
    g: Gains,
    s: &mut Scratch,
    integral_is_candidate: bool,
    integral: &DVector<f64>,
    x: &State,
    tau: &mut DVector<f64>,
) -> bool {
    s.v.copy_from(&s.qdd_r);
    s.v.axpy(g.kp, &s.e, 1.0);
    s.v.axpy(g.kd, &s.qd_r, 1.0);
    s.v.axpy(-g.kd, &x.qd, 1.0);
    s.v.axpy(
        g.ki,
        if integral_is_candidate {
            &s.candidate
        } else {
            integral
        },
        1.0,
    );
    if dynamics.inverse_dynamics(&x.q, &x.qd, &s.v, tau).is_err() {
        return false;
    }
    tau.cmpy(1.0, damping, &x.qd, 1.0);
    true
}

impl<R: Reference> ComputedTorque<R> {
    /// The law of `tuning` (ω, ζ, integral ratio; its `rule` is not used)
    /// on `dynamics`, toward `reference`, the plants' joint damping
    /// `damping` cancelled. The model is evaluated once here, so that one
    /// that cannot give the inverse dynamics fails now.
    pub fn new(
        mut reference: R,
        mut dynamics: Box<dyn Dynamics>,
        damping: DVector<f64>,
        tuning: &PidTuning,
    ) -> Result<Self, ControlError> {
        let n = dynamics.dof();
        check_len("the joint damping", &damping, n)?;
        let (w, z) = (tuning.omega, tuning.zeta);
        let zero = DVector::zeros(n);
        let mut s = Scratch {
            q_r: zero.clone(),
            qd_r: zero.clone(),
            qdd_r: zero.clone(),
            e: zero.clone(),
            candidate: zero.clone(),
            v: zero.clone(),
            push: zero.clone(),
            base: zero.clone(),
            zero: zero.clone(),
        };
        reference.at(0.0, &mut s.q_r, &mut s.qd_r, &mut s.qdd_r);
        dynamics.inverse_dynamics(&s.q_r, &s.qd_r, &s.qdd_r, &mut s.v)?;
        Ok(ComputedTorque {
            reference,
            dynamics,
            damping,
            limits: None,
            gains: Gains {
                kp: w * w,
                ki: w * w * w / tuning.integral_ratio,
                kd: 2.0 * z * w,
            },
            integral: zero,
            last_t: None,
            scratch: s,
            failures: 0,
        })
    }

    /// The same controller with its torques clamped to `limits`.
    pub fn with_saturation(mut self, limits: TorqueLimits) -> Result<Self, ControlError> {
        if limits.len() != self.damping.len() {
            return Err(ControlError::WrongSize {
                what: "the torque limits",
                expected: self.damping.len().to_string(),
                got: limits.len().to_string(),
            });
        }
        self.limits = Some(limits);
        Ok(self)
    }

    /// Calls in which the inverse dynamics failed and the previous torque was kept.
    pub fn failures(&self) -> usize {
        self.failures
    }

    /// The reference.
    pub fn reference(&self) -> &R {
        &self.reference
    }
}

impl<R: Reference> Controller for ComputedTorque<R> {
    fn name(&self) -> &str {
        "computed-torque"
    }

    fn torque(&mut self, t: f64, x: &State, tau: &mut DVector<f64>) {
        let dt = self.last_t.map_or(0.0, |last| (t - last).max(0.0));
        self.last_t = Some(t);
        let s = &mut self.scratch;
        self.reference.at(t, &mut s.q_r, &mut s.qd_r, &mut s.qdd_r);
        s.e.copy_from(&s.q_r);
        s.e -= &x.q;
        s.candidate.copy_from(&self.integral);
        s.candidate.axpy(dt, &s.e, 1.0);
        let dynamics = self.dynamics.as_mut();
        if !law(
            dynamics,
            &self.damping,
            self.gains,
            s,
            true,
            &self.integral,
            x,
            tau,
        ) {
            self.failures += 1;
            return;
        }
        let Some(limits) = self.limits.as_ref() else {
            self.integral.copy_from(&s.candidate);
            return;
        };
        let l = limits.limits();
        if (0..tau.len()).all(|i| tau[i].abs() <= l[i]) {
            self.integral.copy_from(&s.candidate);
            return;
        }
        // Clamped: the integral's push M(q) Ki e, as ID is affine in the
        // acceleration (two calls at zero velocity).
        s.v.copy_from(&s.e);
        s.v *= self.gains.ki;
        let pushed = dynamics
            .inverse_dynamics(&x.q, &s.zero, &s.v, &mut s.push)
            .and_then(|()| dynamics.inverse_dynamics(&x.q, &s.zero, &s.zero, &mut s.base))
            .is_ok();
        s.push -= &s.base;
        for i in 0..tau.len() {
            let winding_up = pushed && tau[i].abs() > l[i] && s.push[i] * tau[i].signum() > 0.0;
            if !winding_up {
                self.integral[i] = s.candidate[i];
            }
        }
        if !law(
            dynamics,
            &self.damping,
            self.gains,
            s,
            false,
            &self.integral,
            x,
            tau,
        ) {
            self.failures += 1;
        }
        limits.clamp(tau);
    }

    fn reset(&mut self) {
        self.integral.fill(0.0);
        self.last_t = None;
    }
}
