//! `paper-printed`: equations (16)–(30) exactly as the paper prints them,
//! misprints included, so that they can be audited against the derivation.
//!
//! Every coefficient and argument is the text's. Two readings had to be
//! chosen: `cos θ2²` in (17) is read as (cos θ2)², and `sin 2(θ2 + θ3)` as
//! sin(2(θ2 + θ3)); the audit's equations file carries the other readings as
//! items of their own. The masses m1, m2, m3 are the URDF's link masses and
//! a1, a2, a3 the chain's lengths. This model never drives a simulation
//! unless the user asks for it by name.

use nalgebra::{Matrix3, Vector3};

use crate::dynamics::DynamicsError;
use crate::model::ArmModel;
use crate::paper_arm::spherical::SphericalArm;
use crate::paper_arm::three_dof::ThreeDof;

const NAME: &str = "paper-printed";

/// The paper's printed symbols, bound to an arm.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PaperPrinted {
    /// Link masses m1, m2, m3 (kg).
    pub m: [f64; 3],
    /// Link lengths a1, a2, a3 (m).
    pub a: [f64; 3],
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl PaperPrinted {
    /// Binds the symbols to a model of the paper's form.
    pub fn from_model(model: &ArmModel) -> Result<Self, DynamicsError> {
        let arm = SphericalArm::from_model(model).map_err(|e| DynamicsError::DoesNotFit {
            model: NAME,
            reason: e.reason,
        })?;
        Ok(PaperPrinted {
            m: [1, 2, 3].map(|k| model.bodies()[k].inertial.mass),
            a: [arm.a1, arm.a2, arm.a3],
            g: -model.gravity().z,
        })
    }

    /// M(θ) of (16)–(22) as printed.
    pub fn mass(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        let ([m1, m2, m3], [a1, a2, a3]) = (self.m, self.a);
        let (c2, c3, c23) = (q[1].cos(), q[2].cos(), (q[1] + q[2]).cos());
        let m11 = 0.5 * m1 * a1 * a1
            + 0.5 * m1 * a2 * a2
            + m3 * (a2 * a2 * c2 * c2 + a3 * a3 * c23 * c23 / 3.0 + a2 * a3 * c23 * c2)
            + m2 * a2 * a2 * c2 * c2 / 3.0;
        let m22 = a2 * a2 * m2 / 3.0 + a2 * a2 * m3 + a3 * a3 * m3 / 3.0 + a2 * a3 * m3 * c3;
        let m23 = a3 * a3 * m3 / 3.0 + a2 * a2 * m3 + a2 * a3 * m3 * c3 / 3.0;
        let m33 = m3 * a3 * a3 / 3.0;
        Matrix3::new(m11, 0.0, 0.0, 0.0, m22, m23, 0.0, m23, m33)
    }

    /// V(θ, θ̇) of (23)–(26) as printed.
    pub fn coriolis_vector(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        let ([_, m2, m3], [_, a2, a3]) = (self.m, self.a);
        let (t2, t3) = (q[1], q[2]);
        let [w1, w2, w3] = [qd[0], qd[1], qd[2]];
        let (s3, c2) = (t3.sin(), t2.cos());
        let s2_23 = (2.0 * (t2 + t3)).sin();
        let s_22_3 = (2.0 * t2 + t3).sin();
        let s23 = (t2 + t3).sin();
        let s2_2 = (2.0 * t2).sin();
        let v11 =
            (-4.0 / 3.0 * m2 * a2 * a2 * s2_2 - m3 * a3 * a3 * s2_23 / 3.0 - m3 * a2 * a3 * s_22_3)
                * w1
                * w2
                + (-m3 * a3 * a3 * s2_23 / 3.0 - m3 * a2 * a3 * c2 * s23) * w1 * w3;
        let v21 = -m3 * a2 * a3 * s3 * w2 * w3 - 0.5 * m3 * a2 * a3 * s3 * w3 * w3
            + (m2 * a2 * a2 * s2_2 / 6.0
                + m3 * a3 * a3 * s2_23 / 6.0
                + 0.5 * m3 * a2 * a2 * s2_2
                + 0.5 * m3 * a2 * a3 * s_22_3)
                * w1
                * w1;
        let v31 = 0.5 * m3 * a2 * a3 * s3 * w2 * w2
            + (m3 * a3 * a3 * s2_23 / 6.0 + 0.5 * m3 * a2 * a3 * c2 * s23) * w1 * w1;
        Vector3::new(v11, v21, v31)
    }

    /// G(θ) of (27)–(30) as printed.
    pub fn gravity(&self, q: &Vector3<f64>) -> Vector3<f64> {
        let ([_, m2, m3], [_, a2, a3], g) = (self.m, self.a, self.g);
        let (c2, c23) = (q[1].cos(), (q[1] + q[2]).cos());
        Vector3::new(
            0.0,
            0.5 * m3 * g * a3 * c23 + 0.5 * m2 * g * a2 * c2 + m3 * g * a2 * c2,
            0.5 * m3 * g * a3 * c23,
        )
    }
}

impl ThreeDof for PaperPrinted {
    const NAME: &'static str = NAME;

    fn mass3(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        self.mass(q)
    }

    fn bias3(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        self.coriolis_vector(q, qd)
    }

    fn gravity3(&self, q: &Vector3<f64>) -> Vector3<f64> {
        self.gravity(q)
    }

    /// The printed M is indefinite (its M23 is too large: the 2–3 block has a
    /// negative determinant), so LU, not Cholesky.
    fn solve3(&self, m: &Matrix3<f64>, r: &Vector3<f64>) -> Option<Vector3<f64>> {
        m.lu().solve(r)
    }
}
