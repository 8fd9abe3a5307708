//! Independent PID loops, one per joint:
//!
//! ```text
//! τ_i = G_i(q) + Kp_i e_i + Ki_i ∫ e_i dt − Kd_i q̇_i,   e = q* − q,
//! ```
//!
//! with the derivative on the measurement (no kick when the goal steps), the
//! gravity term optional, and the output optionally clamped.
//!
//! Anti-windup is conditional integration (clamping): while a joint's output
//! is clamped, its integral is frozen if the error would push the output
//! further into the limit. Without saturation the integral always runs.

use nalgebra::{Complex, DMatrix, DVector};

use super::riccati::eigenvalues;
use super::{ControlError, Linearization, TorqueLimits, check_len};
use super::{Controller, State};
use crate::dynamics::Dynamics;

/// Per-joint gains.
#[derive(Debug, Clone, PartialEq)]
pub struct PidGains {
    /// Proportional gains (N·m/rad).
    pub kp: DVector<f64>,
    /// Integral gains (N·m/(rad·s)).
    pub ki: DVector<f64>,
    /// Derivative gains on −q̇ (N·m·s/rad).
    pub kd: DVector<f64>,
}

/// The default tuning rule: every joint, taken alone with its inertia
/// M_ii(q*) and its URDF damping d_i, gets the closed loop
/// M_ii s³ + (Kd + d_i) s² + Kp s + Ki with
/// Kp = M_ii ω², Kd = 2ζ M_ii ω − d_i, Ki = Kp ω / integral_ratio, i.e. a
/// second-order pair of natural frequency ω and damping ζ (the URDF's
/// damping counted in) plus an integral corner integral_ratio times slower.
/// A joint whose own damping exceeds 2ζ M_ii ω (the xArm7's wrist: d/M =
/// 1.5e4 /s) gets Kd = 0 and Kp = d_i ω / (2ζ) instead, the same ratio of
/// stiffness to damping: its slow pole stays near −ω/(2ζ) rather than
/// −M_ii ω²/d_i (a time constant of 150 s there under Kp = M_ii ω²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidTuning {
    /// Target natural frequency ω (rad/s).
    pub omega: f64,
    /// Target damping ratio ζ.
    pub zeta: f64,
    /// How much slower than ω the integral acts (Ki = Kp ω / ratio).
    pub integral_ratio: f64,
}

impl Default for PidTuning {
    /// ω = 10 rad/s, ζ = 0.8, ratio 10. For one joint alone (the loop
    /// s³ + 16 s² + 100 s + 100, roots −1.2 and −7.4 ± 5.2i /s) the step
    /// response overshoots by about 16 % (the integral zero at −1 /s lifts it
    /// above the 1.5 % of the bare ζ = 0.8 pair) and enters the 2 % band after
    /// about 2.2 s, close to the 1.8–2.1 s of the paper's PID.
    fn default() -> Self {
        PidTuning {
            omega: 10.0,
            zeta: 0.8,
            integral_ratio: 10.0,
        }
    }
}

impl PidGains {
    /// Gains by `tuning` from the diagonal of M(q*), without damping.
    pub fn from_inertia(mass_matrix: &DMatrix<f64>, tuning: &PidTuning) -> Self {
        Self::from_inertia_and_damping(mass_matrix, &DVector::zeros(mass_matrix.nrows()), tuning)
    }

    /// Gains by `tuning` from the diagonal of M(q*) and the joints' damping.
    pub fn from_inertia_and_damping(
        mass_matrix: &DMatrix<f64>,
        damping: &DVector<f64>,
        tuning: &PidTuning,
    ) -> Self {
        let m = mass_matrix.diagonal();
        let (w, z) = (tuning.omega, tuning.zeta);
        let kp = m.zip_map(damping, |m, d| (m * w * w).max(d * w / (2.0 * z)));
        PidGains {
            ki: &kp * (w / tuning.integral_ratio),
            kd: m.zip_map(damping, |m, d| (2.0 * z * m * w - d).max(0.0)),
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

    /// Each joint's loop taken alone, M_ii s² + (Kd + d_i) s + Kp: its
    /// natural frequency √(Kp/M_ii) (rad/s) and damping ratio
    /// (Kd + d_i)/(2√(Kp M_ii)).
    pub fn joint_loops(
        &self,
        mass_matrix: &DMatrix<f64>,
        damping: &DVector<f64>,
    ) -> (DVector<f64>, DVector<f64>) {
        let m = mass_matrix.diagonal();
        let omega = self.kp.zip_map(&m, |kp, m| (kp / m).sqrt());
        let c = self.kd.zip_map(damping, |kd, d| kd + d);
        let zeta = DVector::from_iterator(
            m.len(),
            (0..m.len()).map(|i| c[i] / (2.0 * (self.kp[i] * m[i]).sqrt())),
        );
        (omega, zeta)
    }

    fn check(&self, n: usize) -> Result<(), ControlError> {
        for (what, gains) in [
            ("the PID gain Kp", &self.kp),
            ("the PID gain Ki", &self.ki),
            ("the PID gain Kd", &self.kd),
        ] {
            check_len(what, gains, n)?;
            if let Some((joint, &value)) = gains
                .iter()
                .enumerate()
                .find(|(_, g)| !(g.is_finite() && **g >= 0.0))
            {
                return Err(ControlError::BadValue { what, joint, value });
            }
        }
        Ok(())
    }
}

/// A per-joint PID controller toward a fixed goal.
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
        for i in 0..self.goal.len() {
            let e = self.goal[i] - x.q[i];
            let feedforward = if self.gravity.is_some() {
                self.g[i]
            } else {
                0.0
            };
            let without_integral = feedforward + kp[i] * e - kd[i] * x.qd[i];
            let candidate = self.integral[i] + e * dt;
            let raw = without_integral + ki[i] * candidate;
            let limit = self
                .limits
                .as_ref()
                .map_or(f64::INFINITY, |l| l.limits()[i]);
            // Conditional integration: freeze ∫e when clamped and e pushes further out.
            let winding_up = raw.abs() > limit && e * raw.signum() > 0.0;
            if !winding_up {
                self.integral[i] = candidate;
            }
            tau[i] = (without_integral + ki[i] * self.integral[i]).clamp(-limit, limit);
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
        let diag = |g: &DVector<f64>| DMatrix::from_diagonal(g);
        closed
            .view_mut((2 * n, 0), (n, n))
            .copy_from(&(m_inv * diag(&self.ki)));
        let stiffness = if gravity_compensation {
            DMatrix::zeros(n, n)
        } else {
            a.view((n, 0), (n, n)).clone_owned()
        };
        closed
            .view_mut((2 * n, n), (n, n))
            .copy_from(&(stiffness - m_inv * diag(&self.kp)));
        closed
            .view_mut((2 * n, 2 * n), (n, n))
            .copy_from(&(a.view((n, n), (n, n)) - m_inv * diag(&self.kd)));
        Ok(eigenvalues(
            &closed,
            "eigenvalues of the PID's closed loop",
        )?)
    }
}
