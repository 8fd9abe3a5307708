//! The [`Dynamics`] interface and the general models of any serial chain:
//! [`recursive`] (RNEA, CRBA, ABA in spatial algebra) and [`lagrange_euler`]
//! (the textbook formulation). Other models implement the same trait in the
//! layers above: the paper's closed forms in [`crate::paper_arm`], Rapier in
//! [`crate::engine`]; [`crate::registry`] names them all.
//!
//! # Example
//!
//! ```
//! use armcheck::dynamics::{Dynamics, recursive::Recursive};
//! use armcheck::{ArmModel, LoadOptions};
//! use nalgebra::{DMatrix, DVector};
//!
//! let arm = ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "arm", &LoadOptions::default())?;
//! let mut model = Recursive::new(&arm);
//! let q = DVector::from_vec(vec![0.3, -0.5, 1.2]);
//! let mut m = DMatrix::zeros(3, 3);
//! model.mass_matrix(&q, &mut m)?;
//! assert!((m[(1, 2)] - m[(2, 1)]).abs() < 1e-15);
//! // A vector of the wrong length is refused, by every model alike.
//! assert!(model.mass_matrix(&DVector::zeros(2), &mut m).is_err());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

pub mod derivatives;
pub mod gravity;
pub mod lagrange_euler;
pub(crate) mod mdh;
mod product;
mod random_state;
pub mod recursive;

#[cfg(test)]
mod derivative_tests;
#[cfg(test)]
mod kernel_tests;

pub use random_state::RandomState;

use crate::model::WrongLength;

/// Why a dynamics query failed.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum DynamicsError {
    /// The model cannot give this quantity.
    #[error("model '{model}' does not provide {what}")]
    Unavailable {
        /// The model.
        model: &'static str,
        /// The quantity.
        what: &'static str,
    },
    /// The mass matrix could not be factorised at this configuration.
    #[error("model '{model}': the mass matrix is not positive definite at q = {q:?}")]
    NotPositiveDefinite {
        /// The model.
        model: &'static str,
        /// The configuration.
        q: Vec<f64>,
    },
    /// The model does not fit the arm.
    #[error("model '{model}' does not fit this arm: {reason}")]
    DoesNotFit {
        /// The model.
        model: &'static str,
        /// What does not fit.
        reason: String,
    },
    /// A vector or matrix of the wrong size.
    #[error("model '{model}': {source}")]
    WrongLength {
        /// The model.
        model: &'static str,
        /// Which argument, and its size.
        #[source]
        source: WrongLength,
    },
    /// A term came out NaN or infinite: the input is beyond what f64 holds.
    #[error("model '{model}': {term} is not finite at {input}")]
    NotFinite {
        /// The model.
        model: &'static str,
        /// The term: "M", "bias C(q, q̇)q̇" or "gravity G(q)".
        term: &'static str,
        /// The joint positions and velocities, and why (boxed: errors stay small).
        input: Box<str>,
    },
    /// The physics engine refused the query.
    #[error("model '{model}': {reason}")]
    Engine {
        /// The model.
        model: &'static str,
        /// The engine's words.
        reason: String,
    },
}

impl DynamicsError {
    /// Why a model does not apply, without the "model 'NAME'" the caller
    /// prints beside it (`closed-form  not available: does not fit …`).
    pub fn reason(&self) -> String {
        match self {
            DynamicsError::DoesNotFit { reason, .. } => format!("does not fit this arm: {reason}"),
            DynamicsError::Engine { reason, .. } => reason.clone(),
            other => other.to_string(),
        }
    }
}

/// Rigid-body dynamics τ = M(q) q̈ + C(q, q̇) q̇ + G(q) of one arm.
///
/// All vectors are in chain order, one entry per moving joint. Outputs are
/// written into caller-owned buffers so that the hot paths need not allocate.
///
/// A model implements the `*_unchecked` kernels, which may assume that every
/// argument has the right size; callers use the provided methods
/// ([`mass_matrix`](Dynamics::mass_matrix), …), which check the sizes once, for
/// every model alike, and return [`DynamicsError::WrongLength`]. Inverse and
/// forward dynamics, the gravity stiffness and the Coriolis matrix have
/// defaults (from M, b and G, by central differences of G, and unavailable);
/// a model overrides them where it has an algorithm of its own.
pub trait Dynamics {
    /// The model's name, as `--model` spells it.
    fn name(&self) -> &'static str;

    /// Number of moving joints.
    fn dof(&self) -> usize;

    /// M(q) into `m` (sizes already checked).
    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError>;

    /// b = C(q, q̇) q̇ into `b` (sizes already checked).
    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError>;

    /// G(q) into `g` (sizes already checked).
    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError>;

    /// ∂G/∂q into `dg` (sizes already checked). The default differences the
    /// model's own G centrally with step h = ∛ε·max(1, |q_j|) ≈ 6e-6, whose
    /// truncation and rounding errors are both about ε^(2/3) ≈ 4e-11 of G's
    /// scale; models with an analytic form override it.
    fn gravity_jacobian_unchecked(
        &mut self,
        q: &DVector<f64>,
        dg: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        central_jacobian(|x, g| self.gravity_unchecked(x, g), q, dg)
    }

    /// τ = M q̈ + b + G into `tau` (sizes already checked).
    fn inverse_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        let n = q.len();
        let (mut m, mut b, mut g) = (DMatrix::zeros(n, n), DVector::zeros(n), DVector::zeros(n));
        self.mass_matrix_unchecked(q, &mut m)?;
        self.bias_unchecked(q, qd, &mut b)?;
        self.gravity_unchecked(q, &mut g)?;
        tau.copy_from(&(m * qdd + b + g));
        Ok(())
    }

    /// q̈ = M⁻¹ (τ − b − G) into `qdd` (sizes already checked), by Cholesky.
    fn forward_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        let n = q.len();
        let (mut m, mut b, mut g) = (DMatrix::zeros(n, n), DVector::zeros(n), DVector::zeros(n));
        self.mass_matrix_unchecked(q, &mut m)?;
        self.bias_unchecked(q, qd, &mut b)?;
        self.gravity_unchecked(q, &mut g)?;
        let cholesky = m
            .cholesky()
            .ok_or_else(|| DynamicsError::NotPositiveDefinite {
                model: self.name(),
                q: q.iter().copied().collect(),
            })?;
        qdd.copy_from(&cholesky.solve(&(tau - b - g)));
        Ok(())
    }

    /// A Coriolis matrix C(q, q̇) with C q̇ = b into `c` (sizes already
    /// checked), where the model can give one.
    fn coriolis_matrix_unchecked(
        &mut self,
        _q: &DVector<f64>,
        _qd: &DVector<f64>,
        _c: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        Err(DynamicsError::Unavailable {
            model: self.name(),
            what: "a Coriolis matrix",
        })
    }

    /// ∂τ/∂q into `dtau_dq` and ∂τ/∂q̇ into `dtau_dqd` of inverse dynamics at
    /// `state` = (q, q̇, q̈) (sizes already checked). The default differences
    /// the model's own inverse dynamics centrally, coordinate by coordinate,
    /// with G's step h = ∛ε·max(1, |x_j|) (truncation and rounding both about
    /// ε^(2/3) ≈ 4e-11 of τ's scale; in q̇, where τ is quadratic, the
    /// difference has no truncation error at all); models with an analytic
    /// form override it.
    fn rnea_derivatives_unchecked(
        &mut self,
        state: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
        dtau_dq: &mut DMatrix<f64>,
        dtau_dqd: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        let (q, qd, qdd) = state;
        central_jacobian(
            |x, tau| self.inverse_dynamics_unchecked(x, qd, qdd, tau),
            q,
            dtau_dq,
        )?;
        central_jacobian(
            |x, tau| self.inverse_dynamics_unchecked(q, x, qdd, tau),
            qd,
            dtau_dqd,
        )
    }

    /// ∂q̈/∂q, ∂q̈/∂q̇ and ∂q̈/∂τ = M⁻¹ of forward dynamics at `state` =
    /// (q, q̇, τ) into `outputs` in that order (sizes already checked). The
    /// default differences the model's own forward dynamics centrally as
    /// [`rnea_derivatives_unchecked`](Dynamics::rnea_derivatives_unchecked)
    /// does, and takes M⁻¹ from
    /// [`minverse_unchecked`](Dynamics::minverse_unchecked).
    fn aba_derivatives_unchecked(
        &mut self,
        state: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
        outputs: (&mut DMatrix<f64>, &mut DMatrix<f64>, &mut DMatrix<f64>),
    ) -> Result<(), DynamicsError> {
        let (q, qd, tau) = state;
        let (dqdd_dq, dqdd_dqd, minv) = outputs;
        central_jacobian(
            |x, qdd| self.forward_dynamics_unchecked(x, qd, tau, qdd),
            q,
            dqdd_dq,
        )?;
        central_jacobian(
            |x, qdd| self.forward_dynamics_unchecked(q, x, tau, qdd),
            qd,
            dqdd_dqd,
        )?;
        self.minverse_unchecked(q, minv)
    }

    /// Whether the model's derivatives of inverse and forward dynamics are
    /// the central differences of the defaults (true unless it overrides
    /// them with an analytic form): the cross-check then holds them to the
    /// differences' accuracy floor.
    fn derivatives_by_differences(&self) -> bool {
        true
    }

    /// M(q)⁻¹ into `minv` (sizes already checked). The default inverts the
    /// model's own M by Cholesky.
    fn minverse_unchecked(
        &mut self,
        q: &DVector<f64>,
        minv: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.mass_matrix_unchecked(q, minv)?;
        let cholesky =
            minv.clone()
                .cholesky()
                .ok_or_else(|| DynamicsError::NotPositiveDefinite {
                    model: self.name(),
                    q: q.iter().copied().collect(),
                })?;
        minv.copy_from(&cholesky.inverse());
        Ok(())
    }

    /// The joint-space mass matrix M(q).
    fn mass_matrix(&mut self, q: &DVector<f64>, m: &mut DMatrix<f64>) -> Result<(), DynamicsError> {
        self.check(&[("q", q.len())])?;
        self.check_square("the mass matrix output", m)?;
        self.mass_matrix_unchecked(q, m)
    }

    /// The bias b = C(q, q̇) q̇ (Coriolis and centrifugal; no gravity).
    fn bias(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.check(&[
            ("q", q.len()),
            ("q̇", qd.len()),
            ("the bias output", b.len()),
        ])?;
        self.bias_unchecked(q, qd, b)
    }

    /// The gravity torques G(q) = ∂V/∂q.
    fn gravity(&mut self, q: &DVector<f64>, g: &mut DVector<f64>) -> Result<(), DynamicsError> {
        self.check(&[("q", q.len()), ("the gravity output", g.len())])?;
        self.gravity_unchecked(q, g)
    }

    /// The gravity stiffness ∂G/∂q (symmetric), which the linearisation uses.
    fn gravity_jacobian(
        &mut self,
        q: &DVector<f64>,
        dg: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.check(&[("q", q.len())])?;
        self.check_square("the gravity Jacobian output", dg)?;
        self.gravity_jacobian_unchecked(q, dg)
    }

    /// Inverse dynamics τ = M q̈ + b + G.
    fn inverse_dynamics(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.check(&[
            ("q", q.len()),
            ("q̇", qd.len()),
            ("q̈", qdd.len()),
            ("the torque output", tau.len()),
        ])?;
        self.inverse_dynamics_unchecked(q, qd, qdd, tau)
    }

    /// Forward dynamics q̈ = M⁻¹ (τ − b − G).
    fn forward_dynamics(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.check(&[
            ("q", q.len()),
            ("q̇", qd.len()),
            ("τ", tau.len()),
            ("the acceleration output", qdd.len()),
        ])?;
        self.forward_dynamics_unchecked(q, qd, tau, qdd)
    }

    /// A Coriolis matrix C(q, q̇) with C q̇ = b, where the model can give one.
    fn coriolis_matrix(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        c: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.check(&[("q", q.len()), ("q̇", qd.len())])?;
        self.check_square("the Coriolis matrix output", c)?;
        self.coriolis_matrix_unchecked(q, qd, c)
    }

    /// The derivatives of inverse dynamics τ(q, q̇, q̈): ∂τ/∂q and ∂τ/∂q̇
    /// (∂τ/∂q̈ is M).
    fn rnea_derivatives(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        dtau_dq: &mut DMatrix<f64>,
        dtau_dqd: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.check(&[("q", q.len()), ("q̇", qd.len()), ("q̈", qdd.len())])?;
        self.check_square("the ∂τ/∂q output", dtau_dq)?;
        self.check_square("the ∂τ/∂q̇ output", dtau_dqd)?;
        self.rnea_derivatives_unchecked((q, qd, qdd), dtau_dq, dtau_dqd)
    }

    /// The derivatives of forward dynamics q̈(q, q̇, τ): ∂q̈/∂q, ∂q̈/∂q̇ and
    /// ∂q̈/∂τ = M⁻¹.
    fn aba_derivatives(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        dqdd_dq: &mut DMatrix<f64>,
        dqdd_dqd: &mut DMatrix<f64>,
        minv: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.check(&[("q", q.len()), ("q̇", qd.len()), ("τ", tau.len())])?;
        self.check_square("the ∂q̈/∂q output", dqdd_dq)?;
        self.check_square("the ∂q̈/∂q̇ output", dqdd_dqd)?;
        self.check_square("the M⁻¹ output", minv)?;
        self.aba_derivatives_unchecked((q, qd, tau), (dqdd_dq, dqdd_dqd, minv))
    }

    /// The inverse mass matrix M(q)⁻¹.
    fn minverse(&mut self, q: &DVector<f64>, minv: &mut DMatrix<f64>) -> Result<(), DynamicsError> {
        self.check(&[("q", q.len())])?;
        self.check_square("the M⁻¹ output", minv)?;
        self.minverse_unchecked(q, minv)
    }

    /// Checks that each named argument has one entry per moving joint.
    fn check(&self, sizes: &[(&str, usize)]) -> Result<(), DynamicsError> {
        for &(what, got) in sizes {
            crate::model::check_len(what, got, self.dof()).map_err(|source| {
                DynamicsError::WrongLength {
                    model: self.name(),
                    source,
                }
            })?;
        }
        Ok(())
    }

    /// Checks that an output matrix is dof × dof.
    fn check_square(&self, what: &str, m: &DMatrix<f64>) -> Result<(), DynamicsError> {
        let n = self.dof();
        if m.nrows() == n && m.ncols() == n {
            return Ok(());
        }
        let (rows, cols) = m.shape();
        self.check(&[(
            &format!("{what} ({rows}×{cols})"),
            if rows == n { cols } else { rows },
        )])
    }
}

/// The Jacobian of `f: ℝⁿ → ℝⁿ` at `q` into `jac` by central differences,
/// with step h = ∛ε·max(1, |q_j|) per coordinate.
pub(crate) fn central_jacobian<E>(
    mut f: impl FnMut(&DVector<f64>, &mut DVector<f64>) -> Result<(), E>,
    q: &DVector<f64>,
    jac: &mut DMatrix<f64>,
) -> Result<(), E> {
    let n = q.len();
    let (mut plus, mut minus) = (DVector::zeros(n), DVector::zeros(n));
    let mut x = q.clone();
    for j in 0..n {
        let h = f64::EPSILON.cbrt() * q[j].abs().max(1.0);
        x[j] = q[j] + h;
        f(&x, &mut plus)?;
        x[j] = q[j] - h;
        f(&x, &mut minus)?;
        x[j] = q[j];
        jac.set_column(j, &((&plus - &minus) / (2.0 * h)));
    }
    Ok(())
}

/// A boxed model is a model, so plants and controllers can hold any of them.
impl Dynamics for Box<dyn Dynamics> {
    fn name(&self) -> &'static str {
        (**self).name()
    }

    fn dof(&self) -> usize {
        (**self).dof()
    }

    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).mass_matrix_unchecked(q, m)
    }

    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).bias_unchecked(q, qd, b)
    }

    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).gravity_unchecked(q, g)
    }

    fn gravity_jacobian_unchecked(
        &mut self,
        q: &DVector<f64>,
        dg: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).gravity_jacobian_unchecked(q, dg)
    }

    fn inverse_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).inverse_dynamics_unchecked(q, qd, qdd, tau)
    }

    fn forward_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).forward_dynamics_unchecked(q, qd, tau, qdd)
    }

    fn coriolis_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        c: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).coriolis_matrix_unchecked(q, qd, c)
    }

    fn rnea_derivatives_unchecked(
        &mut self,
        state: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
        dtau_dq: &mut DMatrix<f64>,
        dtau_dqd: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).rnea_derivatives_unchecked(state, dtau_dq, dtau_dqd)
    }

    fn aba_derivatives_unchecked(
        &mut self,
        state: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
        outputs: (&mut DMatrix<f64>, &mut DMatrix<f64>, &mut DMatrix<f64>),
    ) -> Result<(), DynamicsError> {
        (**self).aba_derivatives_unchecked(state, outputs)
    }

    fn derivatives_by_differences(&self) -> bool {
        (**self).derivatives_by_differences()
    }

    fn minverse_unchecked(
        &mut self,
        q: &DVector<f64>,
        minv: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        (**self).minverse_unchecked(q, minv)
    }
}

/// A model's values with the trait's central-difference derivatives in place
/// of its own: ∂τ and ∂q̈ by differences of its RNEA and ABA, M⁻¹ from its M,
/// ∂G/∂q by differences of its G. Holding a model's analytic derivatives
/// against `Differenced` of the same model checks them by its own values.
pub struct Differenced<D>(pub D);

impl<D: Dynamics> Dynamics for Differenced<D> {
    fn name(&self) -> &'static str {
        "differenced"
    }

    fn dof(&self) -> usize {
        self.0.dof()
    }

    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.mass_matrix_unchecked(q, m)
    }

    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.bias_unchecked(q, qd, b)
    }

    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.gravity_unchecked(q, g)
    }

    fn inverse_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.inverse_dynamics_unchecked(q, qd, qdd, tau)
    }

    fn forward_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.forward_dynamics_unchecked(q, qd, tau, qdd)
    }

    fn coriolis_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        c: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        self.0.coriolis_matrix_unchecked(q, qd, c)
    }
}

/// The most joints for which the registry builds the `lagrange-euler` model:
/// its cost grows about as n⁴·⁵, and up to here crosscheck's term comparison
/// (M, b, G, τ and q̈ at 200 states) stays short (`cargo bench --bench
/// crosscheck`; the times are in `docs/guide/speed.md`).
pub const LAGRANGE_EULER_MAX_DOF: usize = 32;
