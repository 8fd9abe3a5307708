//! The linear-quadratic regulator about an equilibrium (or any state
//! linearised about): u = u* − K (x − x*), K = R⁻¹ Bᵀ S from the CARE.

use nalgebra::{DMatrix, DVector};

use super::riccati::{CareSolution, solve_care};
use super::{ControlError, Linearization, TorqueLimits, check_len};
use super::{Controller, State};

/// The weights of J = ∫ (x − x*)ᵀ Q (x − x*) + (u − u*)ᵀ R (u − u*) dt.
#[derive(Debug, Clone, PartialEq)]
pub struct LqrWeights {
    /// State weight (2n × 2n), x = [q; q̇].
    pub q: DMatrix<f64>,
    /// Input weight (n × n).
    pub r: DMatrix<f64>,
}

/// The paper's state weights for its 3-DoF arm (eq. 42): positions, then velocities.
pub const PAPER_Q_DIAGONAL: [f64; 6] = [1e4, 1e4, 1e4, 800.0, 500.0, 500.0];
/// Position weight of the generalisation to n joints.
pub const DEFAULT_POSITION_WEIGHT: f64 = 1e4;
/// Velocity weight of the generalisation to n joints.
pub const DEFAULT_VELOCITY_WEIGHT: f64 = 500.0;

impl LqrWeights {
    /// Diagonal weights from the entries of diag(Q) and diag(R).
    pub fn diagonal(q: &[f64], r: &[f64]) -> Self {
        LqrWeights {
            q: DMatrix::from_diagonal(&DVector::from_column_slice(q)),
            r: DMatrix::from_diagonal(&DVector::from_column_slice(r)),
        }
    }

    /// The defaults for an arm of `dof` joints, R = I throughout: for 3 joints
    /// the paper's Q = diag(1e4, 1e4, 1e4, 800, 500, 500); otherwise 1e4 on
    /// every position and 500 on every velocity (the paper's pattern with its
    /// one distinct velocity weight, 800 on the base joint, dropped).
    pub fn default_for(dof: usize) -> Self {
        let q: Vec<f64> = if dof == 3 {
            PAPER_Q_DIAGONAL.to_vec()
        } else {
            let positions = std::iter::repeat_n(DEFAULT_POSITION_WEIGHT, dof);
            positions
                .chain(std::iter::repeat_n(DEFAULT_VELOCITY_WEIGHT, dof))
                .collect()
        };
        Self::diagonal(&q, &vec![1.0; dof])
    }
}

/// A state-feedback law u = u* − K (x − x*) about x* = [q*; q̇*] (q̇* = 0
/// unless [`with_velocity`](StateFeedback::with_velocity) says otherwise),
/// optionally clamped: the LQR's, or any printed gain to be tried on an arm.
#[derive(Debug, Clone)]
pub struct StateFeedback {
    q_eq: DVector<f64>,
    qd_eq: DVector<f64>,
    u_eq: DVector<f64>,
    k: DMatrix<f64>,
    limits: Option<TorqueLimits>,
    /// Scratch for x − x*.
    error: DVector<f64>,
}

impl StateFeedback {
    /// The law with gain `k` (n × 2n) about `q_eq`, `u_eq`.
    pub fn new(
        q_eq: DVector<f64>,
        u_eq: DVector<f64>,
        k: DMatrix<f64>,
    ) -> Result<Self, ControlError> {
        let n = q_eq.len();
        check_len("u*", &u_eq, n)?;
        if k.shape() != (n, 2 * n) {
            return Err(ControlError::WrongSize {
                what: "the gain K",
                expected: format!("{n}×{}", 2 * n),
                got: format!("{:?}", k.shape()),
            });
        }
        Ok(StateFeedback {
            qd_eq: DVector::zeros(n),
            q_eq,
            u_eq,
            k,
            limits: None,
            error: DVector::zeros(2 * n),
        })
    }

    /// The same law about the velocities `qd_eq` (a state linearised about
    /// while moving) instead of rest.
    pub fn with_velocity(mut self, qd_eq: DVector<f64>) -> Result<Self, ControlError> {
        check_len("q̇*", &qd_eq, self.q_eq.len())?;
        self.qd_eq = qd_eq;
        Ok(self)
    }

    /// The same law with its torques clamped to `limits`.
    pub fn with_saturation(mut self, limits: TorqueLimits) -> Result<Self, ControlError> {
        if limits.len() != self.u_eq.len() {
            return Err(ControlError::WrongSize {
                what: "the torque limits",
                expected: self.u_eq.len().to_string(),
                got: limits.len().to_string(),
            });
        }
        self.limits = Some(limits);
        Ok(self)
    }

    /// The gain K (n × 2n).
    pub fn gain(&self) -> &DMatrix<f64> {
        &self.k
    }

    /// The equilibrium torques u*.
    pub fn u_eq(&self) -> &DVector<f64> {
        &self.u_eq
    }

    /// The torque limits, when saturation is on.
    pub fn saturation(&self) -> Option<&TorqueLimits> {
        self.limits.as_ref()
    }
}

impl Controller for StateFeedback {
    fn name(&self) -> &str {
        "state-feedback"
    }

    fn torque(&mut self, _t: f64, x: &State, tau: &mut DVector<f64>) {
        let n = self.q_eq.len();
        self.error.rows_mut(0, n).copy_from(&x.q);
        self.error.rows_mut(0, n).axpy(-1.0, &self.q_eq, 1.0);
        self.error.rows_mut(n, n).copy_from(&x.qd);
        self.error.rows_mut(n, n).axpy(-1.0, &self.qd_eq, 1.0);
        tau.copy_from(&self.u_eq);
        tau.gemv(-1.0, &self.k, &self.error, 1.0);
        if let Some(limits) = &self.limits {
            limits.clamp(tau);
        }
    }
}

/// The LQR: the [`StateFeedback`] whose K = R⁻¹ Bᵀ S solves the CARE.
#[derive(Debug, Clone)]
pub struct Lqr {
    feedback: StateFeedback,
    care: CareSolution,
}

impl Lqr {
    /// Designs the regulator for `linearization` with `weights` (no saturation).
    pub fn design(
        linearization: &Linearization,
        weights: &LqrWeights,
    ) -> Result<Self, ControlError> {
        let n = linearization.dof();
        check_len("u*", &linearization.u_eq, n)?;
        let (a, b) = (&linearization.a, &linearization.b);
        if a.shape() != (2 * n, 2 * n) || b.shape() != (2 * n, n) {
            return Err(ControlError::WrongSize {
                what: "the linearisation (A, B)",
                expected: format!("{0}×{0}, {0}×{n}", 2 * n),
                got: format!("{:?}, {:?}", a.shape(), b.shape()),
            });
        }
        let care = solve_care(a, b, &weights.q, &weights.r)?;
        let feedback = StateFeedback::new(
            linearization.q_eq.clone(),
            linearization.u_eq.clone(),
            care.k.clone(),
        )?
        .with_velocity(linearization.qd_eq.clone())?;
        Ok(Lqr { feedback, care })
    }

    /// The same regulator with its torques clamped to `limits`.
    pub fn with_saturation(mut self, limits: TorqueLimits) -> Result<Self, ControlError> {
        self.feedback = self.feedback.with_saturation(limits)?;
        Ok(self)
    }

    /// The gain K (n × 2n).
    pub fn gain(&self) -> &DMatrix<f64> {
        self.feedback.gain()
    }

    /// The Riccati solution behind the gain (S, poles, residual).
    pub fn care(&self) -> &CareSolution {
        &self.care
    }

    /// The equilibrium torques u*.
    pub fn u_eq(&self) -> &DVector<f64> {
        self.feedback.u_eq()
    }

    /// The torque limits, when saturation is on.
    pub fn saturation(&self) -> Option<&TorqueLimits> {
        self.feedback.saturation()
    }
}

impl Controller for Lqr {
    fn name(&self) -> &str {
        "lqr"
    }

    fn torque(&mut self, t: f64, x: &State, tau: &mut DVector<f64>) {
        self.feedback.torque(t, x, tau);
    }
}

impl LqrWeights {
    /// Weights that price a torque by the acceleration it gives:
    /// R = M⁻², so that uᵀRu = |v|² with v = M⁻¹u, and Q = diag(ω⁴ I, 2ω² I).
    /// In terms of v the arm without gravity and damping is n decoupled unit
    /// double integrators ẍ = v, and the cost ω⁴ x² + 2ω² ẋ² + v² of each has
    /// the LQR gain (ω², 2ω): the critically damped s² + 2ω s + ω², poles at
    /// −ω whatever the arm's scale and coupling. For a diagonal M this is
    /// R = diag(1/Mᵢᵢ²); the diagonal of a coupled M alone would leave the
    /// coupling unpriced (its fastest pole at 1.05e4 /s on a 24-joint chain).
    /// `None` when `mass` (n × n, M at the equilibrium) is not positive
    /// definite.
    pub fn inertia_scaled(mass: &DMatrix<f64>, omega: f64) -> Option<Self> {
        let n = mass.nrows();
        let m_inv = mass.clone().cholesky()?.inverse();
        let q: Vec<f64> = std::iter::repeat_n(omega.powi(4), n)
            .chain(std::iter::repeat_n(2.0 * omega * omega, n))
            .collect();
        let r = &m_inv * &m_inv;
        Some(LqrWeights {
            q: DMatrix::from_diagonal(&DVector::from_vec(q)),
            r: (&r + r.transpose()) * 0.5,
        })
    }
}
