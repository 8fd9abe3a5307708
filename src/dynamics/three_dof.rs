//! The [`Dynamics`](crate::dynamics::Dynamics) interface for closed forms of a
//! 3-joint arm, written once: a model gives its terms as fixed-size 3-vectors
//! and 3×3 matrices ([`ThreeDof`]); the functions here check the lengths and
//! copy into the caller's buffers, and [`three_dof_dynamics!`](crate::three_dof_dynamics)
//! forwards the trait to them. (A macro, not a blanket impl, which would
//! overlap the impl for `Box<dyn Dynamics>`.)

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::dynamics::{DynamicsError, check_len};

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

/// Copies a joint vector into a 3-vector, checking its length.
fn vec3<T: ThreeDof>(v: &DVector<f64>) -> Result<Vector3<f64>, DynamicsError> {
    check_len(T::NAME, "a joint vector", v.len(), 3)?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// `Dynamics::mass_matrix`.
pub fn mass_matrix<T: ThreeDof>(
    t: &T,
    q: &DVector<f64>,
    m: &mut DMatrix<f64>,
) -> Result<(), DynamicsError> {
    m.copy_from(&t.mass3(&vec3::<T>(q)?));
    Ok(())
}

/// `Dynamics::bias`.
pub fn bias<T: ThreeDof>(
    t: &T,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    b: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    b.copy_from(&t.bias3(&vec3::<T>(q)?, &vec3::<T>(qd)?));
    Ok(())
}

/// `Dynamics::gravity`.
pub fn gravity<T: ThreeDof>(
    t: &T,
    q: &DVector<f64>,
    g: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    g.copy_from(&t.gravity3(&vec3::<T>(q)?));
    Ok(())
}

/// `Dynamics::inverse_dynamics`: τ = M q̈ + b + G.
pub fn inverse_dynamics<T: ThreeDof>(
    t: &T,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
    tau: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    let (m, b, g) = t.terms3(&vec3::<T>(q)?, &vec3::<T>(qd)?);
    tau.copy_from(&(m * vec3::<T>(qdd)? + b + g));
    Ok(())
}

/// `Dynamics::forward_dynamics`: q̈ = M⁻¹ (τ − b − G).
pub fn forward_dynamics<T: ThreeDof>(
    t: &T,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    tau: &DVector<f64>,
    qdd: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    let (m, b, g) = t.terms3(&vec3::<T>(q)?, &vec3::<T>(qd)?);
    let a = t.solve3(&m, &(vec3::<T>(tau)? - b - g)).ok_or_else(|| {
        DynamicsError::NotPositiveDefinite {
            model: T::NAME,
            q: q.iter().copied().collect(),
        }
    })?;
    qdd.copy_from(&a);
    Ok(())
}

/// `Dynamics::coriolis_matrix`.
pub fn coriolis_matrix<T: ThreeDof>(
    t: &T,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    c: &mut DMatrix<f64>,
) -> Result<(), DynamicsError> {
    let cm = t
        .coriolis3(&vec3::<T>(q)?, &vec3::<T>(qd)?)
        .ok_or(DynamicsError::Unavailable {
            model: T::NAME,
            what: "a Coriolis matrix",
        })?;
    c.copy_from(&cm);
    Ok(())
}

/// Implements `Dynamics` for a [`ThreeDof`] model by forwarding to this module.
#[macro_export]
macro_rules! three_dof_dynamics {
    ($t:ty) => {
        impl $crate::dynamics::Dynamics for $t {
            fn name(&self) -> &'static str {
                <$t as $crate::dynamics::three_dof::ThreeDof>::NAME
            }

            fn dof(&self) -> usize {
                3
            }

            fn mass_matrix(
                &mut self,
                q: &nalgebra::DVector<f64>,
                m: &mut nalgebra::DMatrix<f64>,
            ) -> Result<(), $crate::dynamics::DynamicsError> {
                $crate::dynamics::three_dof::mass_matrix(self, q, m)
            }

            fn bias(
                &mut self,
                q: &nalgebra::DVector<f64>,
                qd: &nalgebra::DVector<f64>,
                b: &mut nalgebra::DVector<f64>,
            ) -> Result<(), $crate::dynamics::DynamicsError> {
                $crate::dynamics::three_dof::bias(self, q, qd, b)
            }

            fn gravity(
                &mut self,
                q: &nalgebra::DVector<f64>,
                g: &mut nalgebra::DVector<f64>,
            ) -> Result<(), $crate::dynamics::DynamicsError> {
                $crate::dynamics::three_dof::gravity(self, q, g)
            }

            fn inverse_dynamics(
                &mut self,
                q: &nalgebra::DVector<f64>,
                qd: &nalgebra::DVector<f64>,
                qdd: &nalgebra::DVector<f64>,
                tau: &mut nalgebra::DVector<f64>,
            ) -> Result<(), $crate::dynamics::DynamicsError> {
                $crate::dynamics::three_dof::inverse_dynamics(self, q, qd, qdd, tau)
            }

            fn forward_dynamics(
                &mut self,
                q: &nalgebra::DVector<f64>,
                qd: &nalgebra::DVector<f64>,
                tau: &nalgebra::DVector<f64>,
                qdd: &mut nalgebra::DVector<f64>,
            ) -> Result<(), $crate::dynamics::DynamicsError> {
                $crate::dynamics::three_dof::forward_dynamics(self, q, qd, tau, qdd)
            }

            fn coriolis_matrix(
                &mut self,
                q: &nalgebra::DVector<f64>,
                qd: &nalgebra::DVector<f64>,
                c: &mut nalgebra::DMatrix<f64>,
            ) -> Result<(), $crate::dynamics::DynamicsError> {
                $crate::dynamics::three_dof::coriolis_matrix(self, q, qd, c)
            }
        }
    };
}
