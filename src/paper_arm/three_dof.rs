//! The [`Dynamics`] interface for closed forms of a 3-joint arm, written once:
//! a model gives its terms as fixed-size 3-vectors and 3×3 matrices
//! ([`ThreeDof`]), and every such model is a [`Dynamics`] through the blanket
//! implementation here, which copies between the caller's buffers and the
//! fixed-size values.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::dynamics::{Dynamics, DynamicsError, central_jacobian};

/// A dynamics model of a 3-joint arm in closed form.
pub trait ThreeDof {
    /// The model's name, as `--model` spells it.
    const NAME: &'static str;
    /// M(q).
    fn mass3(&self, q: &Vector3<f64>) -> Matrix3<f64>;
    /// b = C(q, q̇) q̇.
    fn bias3(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64>;
    /// G(q).
    fn gravity3(&self, q: &Vector3<f64>) -> Vector3<f64>;
    /// ∂G/∂q, where the model has it in closed form (else G is differenced
    /// centrally, as [`Dynamics::gravity_jacobian`] does by default).
    fn gravity_jacobian3(&self, _q: &Vector3<f64>) -> Option<Matrix3<f64>> {
        None
    }
    /// M, b and G at once (a model that shares work between them overrides it).
    fn terms3(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
    ) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        (self.mass3(q), self.bias3(q, qd), self.gravity3(q))
    }
    /// M⁻¹ r for `m` = M(q), `None` when M is singular.
    fn solve3(&self, m: &Matrix3<f64>, r: &Vector3<f64>) -> Option<Vector3<f64>>;
    /// C(q, q̇), where the model has one.
    fn coriolis3(&self, _q: &Vector3<f64>, _qd: &Vector3<f64>) -> Option<Matrix3<f64>> {
        None
    }
}

/// The first three entries of a joint vector (its length is checked by the
/// provided [`Dynamics`] methods before a kernel runs).
fn v3(v: &DVector<f64>) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

impl<T: ThreeDof> Dynamics for T {
    fn name(&self) -> &'static str {
        T::NAME
    }

    fn dof(&self) -> usize {
        3
    }

    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        m.copy_from(&self.mass3(&v3(q)));
        Ok(())
    }

    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        b.copy_from(&self.bias3(&v3(q), &v3(qd)));
        Ok(())
    }

    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        g.copy_from(&self.gravity3(&v3(q)));
        Ok(())
    }

    fn gravity_jacobian_unchecked(
        &mut self,
        q: &DVector<f64>,
        dg: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        match self.gravity_jacobian3(&v3(q)) {
            Some(j) => {
                dg.copy_from(&j);
                Ok(())
            }
            None => central_jacobian(
                |x, g| {
                    g.copy_from(&self.gravity3(&v3(x)));
                    Ok(())
                },
                q,
                dg,
            ),
        }
    }

    fn inverse_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        let (m, b, g) = self.terms3(&v3(q), &v3(qd));
        tau.copy_from(&(m * v3(qdd) + b + g));
        Ok(())
    }

    fn forward_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        let (m, b, g) = self.terms3(&v3(q), &v3(qd));
        let a = self.solve3(&m, &(v3(tau) - b - g)).ok_or_else(|| {
            DynamicsError::NotPositiveDefinite {
                model: T::NAME,
                q: q.iter().copied().collect(),
            }
        })?;
        qdd.copy_from(&a);
        Ok(())
    }

    fn coriolis_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        c: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        let cm = self
            .coriolis3(&v3(q), &v3(qd))
            .ok_or(DynamicsError::Unavailable {
                model: T::NAME,
                what: "a Coriolis matrix",
            })?;
        c.copy_from(&cm);
        Ok(())
    }
}
