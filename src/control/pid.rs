//! PID loops toward a fixed goal:
//!
//! ```text
//! τ = G(q) + Kp e + Ki ∫ e dt − Kd q̇,   e = q* − q,
//! ```
//!
//! with n × n gain matrices: diagonal for independent loops, one per joint
//! (given gains, and the rule [`PidRule::PerJoint`]), or full when the rule
//! decouples the joints through M(q*) ([`PidRule::Decoupled`]). The derivative
//! acts on the measurement (no kick when the goal steps), the gravity term is
//! optional, and the output optionally clamped.
//!
//! Anti-windup is conditional integration (clamping): while a joint's output
//! is clamped, its integral is frozen if the integral's push (Ki e)_i would
//! drive the output further into the limit. Without saturation the integral
//! always runs.

use nalgebra::{Complex, DMatrix, DVector};

use super::riccati::eigenvalues;
use super::{ControlError, Linearization, TorqueLimits, check_len};
use super::{Controller, State};
use crate::dynamics::Dynamics;

/// The gains (n × n): τ = G + Kp e + Ki ∫e − Kd q̇.
#[derive(Debug, Clone, PartialEq)]
pub struct PidGains {
    /// Proportional gains (N·m/rad).
    pub kp: DMatrix<f64>,
    /// Integral gains (N·m/(rad·s)).
    pub ki: DMatrix<f64>,
    /// Derivative gains on −q̇ (N·m·s/rad).
    pub kd: DMatrix<f64>,
}

/// How the tuning rule shapes the gains from M(q*) and the URDF damping D.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PidRule {
    /// Computed-torque gains, the joints decoupled through M(q*):
    /// Kp = ω² M, Kd = 2ζω M − D, Ki = Kp ω / integral_ratio. About the goal,
    /// with gravity cancelled, M q̈ + D q̇ = τ − G becomes
    /// q̈ = ω² e + (ω³/ratio) ∫e − 2ζω q̇ for every joint at once: every mode
    /// of the arm gets the one joint's poles, whatever M's coupling (the
    /// 48-joint random chain's D^{-1/2} M D^{-1/2} has a condition number of
    /// 2.3e4, which no diagonal rule serves) and whatever the damping (it is
    /// cancelled, not fought: the xArm7's d/M = 1.5e4 /s on its wrist).
    /// Away from the goal the arm is M(q) q̈ + C(q, q̇) q̇ = M(q*) v, not
    /// q̈ = v, and the modes move with it:
    /// on TIAGo the light wrist joint 6 overshoots by 40 % (not 16 %) and
    /// settles at 3.02 s (not 2.2 s). [`PidRule::ComputedTorque`] keeps them.
    Decoupled,
    /// The decoupled rule's gains scheduled with the arm's inertia as it
    /// moves: [`super::ComputedTorque`], τ = ID(q, q̇, ω² e + (ω³/ratio) ∫e
    /// − 2ζω q̇) + D q̇. With the model the plant's, every joint's error
    /// follows the one joint's poles at every configuration, so the
    /// designed settling time holds along the whole move. The gains it
    /// reports (Kp, Ki, Kd) are its torque gains about the goal at rest,
    /// the decoupled rule's. The default.
    #[default]
    ComputedTorque,
    /// Independent joints, each taken alone with its inertia M_ii(q*) and
    /// damping d_i: Kp = M_ii ω², Kd = 2ζ M_ii ω − d_i, Ki = Kp ω / ratio; a
    /// joint whose own damping exceeds 2ζ M_ii ω gets Kd = 0 and
    /// Kp = d_i ω / (2ζ) instead, the same ratio of stiffness to damping. The
    /// paper's PID ("three feedback loops" for 3 DoF) and the one of
    /// `reproduce`.
    PerJoint,
}

impl PidRule {
    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            PidRule::Decoupled => "decoupled",
            PidRule::ComputedTorque => "computed-torque",
            PidRule::PerJoint => "per-joint",
        }
    }
}

/// The default tuning rule: a second-order pair of natural frequency ω and
/// damping ζ (the URDF's damping counted in) plus an integral corner
/// integral_ratio times slower, per joint or per mode as `rule` says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidTuning {
    /// Target natural frequency ω (rad/s).
    pub omega: f64,
    /// Target damping ratio ζ.
    pub zeta: f64,
    /// How much slower than ω the integral acts (Ki = Kp ω / ratio).
    pub integral_ratio: f64,
    /// Per joint, or decoupled through M(q*).
    pub rule: PidRule,
}

impl Default for PidTuning {
    /// ω = 10 rad/s, ζ = 0.8, ratio 10, computed torque. For one joint alone, or
    /// each mode under the decoupled rule (the loop s³ + 16 s² + 100 s + 100,
    /// roots −1.2 and −7.4 ± 5.2i /s) the step response overshoots by about
    /// 16 % (the integral zero at −1 /s lifts it above the 1.5 % of the bare
    /// ζ = 0.8 pair) and enters the 2 % band after about 2.2 s, close to the
    /// 1.8–2.1 s of the paper's PID.
    fn default() -> Self {
        PidTuning {
            omega: 10.0,
            zeta: 0.8,
            integral_ratio: 10.0,
            rule: PidRule::ComputedTorque,
        }
    }
}

impl PidGains {
    /// Independent loops with the given per-joint gains, each finite and ≥ 0.
    pub fn per_joint(
        kp: &DVector<f64>,
        ki: &DVector<f64>,
        kd: &DVector<f64>,
    ) -> Result<Self, ControlError> {
        for (what, gains) in [
            ("the PID gain Kp", kp),
            ("the PID gain Ki", ki),
            ("the PID gain Kd", kd),
        ] {
            check_len(what, gains, kp.len())?;
            if let Some((joint, &value)) = gains
                .iter()
                .enumerate()
                .find(|(_, g)| !(g.is_finite() && **g >= 0.0))
            {
                return Err(ControlError::BadValue { what, joint, value });
            }
        }
        Ok(PidGains {
            kp: DMatrix::from_diagonal(kp),
            ki: DMatrix::from_diagonal(ki),
            kd: DMatrix::from_diagonal(kd),
        })
    }

    /// Gains by `tuning` from M(q*), without damping.
    pub fn from_inertia(mass_matrix: &DMatrix<f64>, tuning: &PidTuning) -> Self {
        Self::from_inertia_and_damping(mass_matrix, &DVector::zeros(mass_matrix.nrows()), tuning)
    }

    /// Gains by `tuning` from M(q*) and the joints' damping.
    pub fn from_inertia_and_damping(
        mass_matrix: &DMatrix<f64>,
        damping: &DVector<f64>,
        tuning: &PidTuning,
    ) -> Self {
        let (w, z) = (tuning.omega, tuning.zeta);
        let (kp, kd) = match tuning.rule {
            PidRule::Decoupled | PidRule::ComputedTorque => (
                mass_matrix * (w * w),
                mass_matrix * (2.0 * z * w) - DMatrix::from_diagonal(damping),
            ),
            PidRule::PerJoint => {
                let m = mass_matrix.diagonal();
                (
                    DMatrix::from_diagonal(
                        &m.zip_map(damping, |m, d| (m * w * w).max(d * w / (2.0 * z))),
                    ),
                    DMatrix::from_diagonal(
                        &m.zip_map(damping, |m, d| (2.0 * z * m * w - d).max(0.0)),
                    ),
                )
            }
        };
        PidGains {
            ki: &kp * (w / tuning.integral_ratio),
            kd,
            kp,
        }
    }

    /// Gains by `tuning` from the inertia of `dynamics` at `goal`, without
    /// damping.
    pub fn tuned(
        dynamics: &mut dyn Dynamics,
        goal: &DVector<f64>,
        tuning: &PidTuning,
    ) -> Result<Self, ControlError> {
        let damping = DVector::zeros(dynamics.dof());
        Self::tuned_with_damping(dynamics, goal, &damping, tuning)
    }

    /// Gains by `tuning` from the inertia of `dynamics` at `goal` and the
    /// joints' damping (N·m·s/rad).
    pub fn tuned_with_damping(
        dynamics: &mut dyn Dynamics,
        goal: &DVector<f64>,
        damping: &DVector<f64>,
        tuning: &PidTuning,
    ) -> Result<Self, ControlError> {
        check_len("the PID goal", goal, dynamics.dof())?;
        check_len("the joint damping", damping, dynamics.dof())?;
        let n = dynamics.dof();
        let mut m = DMatrix::zeros(n, n);
        dynamics.mass_matrix(goal, &mut m)?;
        Ok(Self::from_inertia_and_damping(&m, damping, tuning))
    }

    /// Each joint's loop taken alone, M_ii s² + (Kd_ii + d_i) s + Kp_ii: its
    /// natural frequency √(Kp_ii/M_ii) (rad/s) and damping ratio
    /// (Kd_ii + d_i)/(2√(Kp_ii M_ii)). Under the decoupled rule every joint
    /// reads ω and ζ.
    pub fn joint_loops(
        &self,
        mass_matrix: &DMatrix<f64>,
        damping: &DVector<f64>,
    ) -> (DVector<f64>, DVector<f64>) {
        let m = mass_matrix.diagonal();
        let (kp, kd) = (self.kp.diagonal(), self.kd.diagonal());
        let omega = kp.zip_map(&m, |kp, m| (kp / m).sqrt());
        let c = kd.zip_map(damping, |kd, d| kd + d);
        let zeta = DVector::from_iterator(
            m.len(),
            (0..m.len()).map(|i| c[i] / (2.0 * (kp[i] * m[i]).sqrt())),
        );
        (omega, zeta)
    }

    fn check(&self, n: usize) -> Result<(), ControlError> {
        for (what, gains) in [
            ("the PID gain Kp", &self.kp),
            ("the PID gain Ki", &self.ki),
            ("the PID gain Kd", &self.kd),
        ] {
            if gains.shape() != (n, n) {
                return Err(ControlError::WrongSize {
                    what,
                    expected: format!("{n} × {n}"),
                    got: format!("{} × {}", gains.nrows(), gains.ncols()),
                });
            }
            if let Some((k, &value)) = gains.iter().enumerate().find(|(_, g)| !g.is_finite()) {
                return Err(ControlError::BadValue {
                    what,
                    // Column-major: the row is the joint whose torque it feeds.
                    joint: k % n,
                    value,
                });
            }
        }
        Ok(())
    }
}

/// A PID controller toward a fixed goal.
pub struct Pid {
    goal: DVector<f64>,
    gains: PidGains,
    gravity: Option<Box<dyn Dynamics>>,
    limits: Option<TorqueLimits>,
    /// ∫ e dt per joint.
    integral: DVector<f64>,
    /// Time of the previous call (None before the first).
    last_t: Option<f64>,
    /// Scratch: G(q).
    g: DVector<f64>,
    /// Scratch: e, then ∫e + e dt.
    e: DVector<f64>,
    /// Scratch: G + Kp e − Kd q̇.
    without_integral: DVector<f64>,
    /// Scratch: Ki e, the integral's push.
    push: DVector<f64>,
    /// Scratch: the unclamped output.
    raw: DVector<f64>,
    /// Calls in which G(q) failed and the previous value was kept.
    gravity_failures: usize,
}

impl Pid {
    /// A PID toward `goal` with `gains`, no gravity compensation, no saturation.
    pub fn new(goal: DVector<f64>, gains: PidGains) -> Result<Self, ControlError> {
        let n = goal.len();
        gains.check(n)?;
        Ok(Pid {
            goal,
            gains,
            gravity: None,
            limits: None,
            integral: DVector::zeros(n),
            last_t: None,
            g: DVector::zeros(n),
            e: DVector::zeros(n),
            without_integral: DVector::zeros(n),
            push: DVector::zeros(n),
            raw: DVector::zeros(n),
            gravity_failures: 0,
        })
    }

    /// Adds G(q) from `dynamics` to the output. G is evaluated once at the goal
    /// here, so that a model that cannot give it fails now; if a later call
    /// fails, the previous G is kept and [`Pid::gravity_failures`] counts it.
    pub fn with_gravity_compensation(
        mut self,
        mut dynamics: Box<dyn Dynamics>,
    ) -> Result<Self, ControlError> {
        if dynamics.dof() != self.goal.len() {
            return Err(ControlError::WrongSize {
                what: "the dynamics model's joint count",
                expected: self.goal.len().to_string(),
                got: dynamics.dof().to_string(),
            });
        }
        dynamics.gravity(&self.goal, &mut self.g)?;
        self.gravity = Some(dynamics);
        Ok(self)
    }

    /// The same controller with its torques clamped to `limits`.
    pub fn with_saturation(mut self, limits: TorqueLimits) -> Result<Self, ControlError> {
        if limits.len() != self.goal.len() {
            return Err(ControlError::WrongSize {
                what: "the torque limits",
                expected: self.goal.len().to_string(),
                got: limits.len().to_string(),
            });
        }
        self.limits = Some(limits);
        Ok(self)
    }

    /// Replaces the gains.
    pub fn set_gains(&mut self, gains: PidGains) -> Result<(), ControlError> {
        gains.check(self.goal.len())?;
        self.gains = gains;
        Ok(())
    }

    /// The gains in use.
    pub fn gains(&self) -> &PidGains {
        &self.gains
    }

    /// True when G(q) is added to the output.
    pub fn compensates_gravity(&self) -> bool {
        self.gravity.is_some()
    }

    /// The torque limits, when saturation is on.
    pub fn saturation(&self) -> Option<&TorqueLimits> {
        self.limits.as_ref()
    }

    /// Calls in which G(q) failed and the previous value was used.
    pub fn gravity_failures(&self) -> usize {
        self.gravity_failures
    }
}

impl Controller for Pid {
    fn name(&self) -> &str {
        "pid"
    }

    fn torque(&mut self, t: f64, x: &State, tau: &mut DVector<f64>) {
        let dt = self.last_t.map_or(0.0, |last| (t - last).max(0.0));
        self.last_t = Some(t);
        if let Some(dynamics) = self.gravity.as_mut()
            && dynamics.gravity(&x.q, &mut self.g).is_err()
        {
            self.gravity_failures += 1;
        }
        let PidGains { kp, ki, kd } = &self.gains;
        let n = self.goal.len();
        self.e.copy_from(&self.goal);
        self.e -= &x.q;
        if self.gravity.is_some() {
            self.without_integral.copy_from(&self.g);
        } else {
            self.without_integral.fill(0.0);
        }
        self.without_integral.gemv(1.0, kp, &self.e, 1.0);
        self.without_integral.gemv(-1.0, kd, &x.qd, 1.0);
        self.push.gemv(1.0, ki, &self.e, 0.0);
        // e becomes the candidate integral ∫e + e dt.
        self.e *= dt;
        self.e += &self.integral;
        self.raw.copy_from(&self.without_integral);
        self.raw.gemv(1.0, ki, &self.e, 1.0);
        for i in 0..n {
            let limit = self
                .limits
                .as_ref()
                .map_or(f64::INFINITY, |l| l.limits()[i]);
            // Conditional integration: freeze ∫e_i when clamped and the
            // integral's push drives the output further out.
            let winding_up = self.raw[i].abs() > limit && self.push[i] * self.raw[i].signum() > 0.0;
            if !winding_up {
                self.integral[i] = self.e[i];
            }
        }
        tau.copy_from(&self.without_integral);
        tau.gemv(1.0, ki, &self.integral, 1.0);
        if let Some(limits) = self.limits.as_ref() {
            for (t, &l) in tau.iter_mut().zip(limits.limits().iter()) {
                *t = t.clamp(-l, l);
            }
        }
    }

    fn reset(&mut self) {
        self.integral.fill(0.0);
        self.last_t = None;
    }
}

impl PidGains {
    /// The poles of the PID's closed loop about the goal of `linearization`
    /// (the state ∫e, q, q̇ with e = q* − q; 3n poles), with G(q) cancelled
    /// when `gravity_compensation`, else acting through ∂q̈/∂q.
    pub fn closed_loop_poles(
        &self,
        linearization: &Linearization,
        gravity_compensation: bool,
    ) -> Result<Vec<Complex<f64>>, ControlError> {
        let n = linearization.dof();
        self.check(n)?;
        let (a, b) = (&linearization.a, &linearization.b);
        let m_inv = b.view((n, 0), (n, n));
        let mut closed = DMatrix::zeros(3 * n, 3 * n);
        closed.view_mut((0, n), (n, n)).fill_diagonal(-1.0);
        closed.view_mut((n, 2 * n), (n, n)).fill_diagonal(1.0);
        closed
            .view_mut((2 * n, 0), (n, n))
            .copy_from(&(m_inv * &self.ki));
        let stiffness = if gravity_compensation {
            DMatrix::zeros(n, n)
        } else {
            a.view((n, 0), (n, n)).clone_owned()
        };
        closed
            .view_mut((2 * n, n), (n, n))
            .copy_from(&(stiffness - m_inv * &self.kp));
        closed
            .view_mut((2 * n, 2 * n), (n, n))
            .copy_from(&(a.view((n, n), (n, n)) - m_inv * &self.kd));
        Ok(eigenvalues(
            &closed,
            "eigenvalues of the PID's closed loop",
        )?)
    }
}
