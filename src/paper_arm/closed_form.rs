//! `closed-form`: the paper's 3-DoF Lagrange–Euler equations (16)–(30),
//! derived again, correctly, for the arm's actual parameters.
//!
//! # Derivation
//!
//! With the frames of Table II (see [`crate::paper_arm::spherical`]), link 1 turns about
//! the vertical; links 2 and 3 have their centres of mass at `c2`, `c3` along
//! their own x axes and diagonal inertias `(Ix, Iy, Iz)` about those centres
//! in their own frames. The angular velocities in the link frames are
//! `ω2 = θ̇1 (S2, C2, 0) + θ̇2 ẑ` and `ω3 = θ̇1 (S23, C23, 0) + (θ̇2 + θ̇3) ẑ`;
//! the centre of mass of link 3 lies at horizontal radius `ρ = a2 C2 + c3 C23`
//! and height `a1 + h`, `h = a2 S2 + c3 S23`. The kinetic energy then gives
//!
//! ```text
//! M11 = I1 + Ix2 S2² + (Iy2 + m2 c2²) C2² + Ix3 S23² + Iy3 C23² + m3 ρ²
//! M22 = Iz2 + m2 c2² + Iz3 + m3 (a2² + c3² + 2 a2 c3 C3)
//! M23 = Iz3 + m3 (c3² + a2 c3 C3)          M33 = Iz3 + m3 c3²
//! M12 = M13 = 0
//! ```
//!
//! where `I1` is link 1's inertia about the joint-1 axis. With
//! `D2 = ∂M11/∂θ2`, `D3 = ∂M11/∂θ3` and `E = m3 a2 c3 S3`, the Christoffel
//! symbols give `b = C(θ, θ̇) θ̇`:
//!
//! ```text
//! b1 = D2 θ̇1 θ̇2 + D3 θ̇1 θ̇3
//! b2 = −½ D2 θ̇1² − 2 E θ̇2 θ̇3 − E θ̇3²
//! b3 = −½ D3 θ̇1² + E θ̇2²
//! ```
//!
//! and the potential `V = m2 g (a1 + c2 S2) + m3 g (a1 + h)` gives
//! `G = (0, m2 g c2 C2 + m3 g (a2 C2 + c3 C23), m3 g c3 C23)`.
//!
//! # Against the print
//!
//! For uniform rods (`c = a/2`, `Iy = Iz = m a²/12`, `Ix = 0`) these reduce
//! to the paper's terms except:
//! * (17) M11: the print's `½ m1 a1² + ½ m1 a2²` is its constant for link 1;
//!   here it is `I1` from the URDF (the shipped URDF sets exactly that value).
//! * (21) M23: the print has `⅓ a3² m3 + a2² m3 + ⅓ a2 a3 m3 C3`; the
//!   derivation gives `⅓ a3² m3 + ½ a2 a3 m3 C3`: no `a2² m3` term, and ½ not ⅓.
//! * (24) V11: the print's `−(4/3) m2 a2² sin 2θ2` is `−(⅓ m2 + m3) a2² sin 2θ2`,
//!   equal only when m2 = m3.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

use crate::dynamics::DynamicsError;
use crate::model::ArmModel;
use crate::paper_arm::spherical::SphericalArm;
use crate::paper_arm::three_dof::ThreeDof;
use crate::spatial::sin_cos;

const NAME: &str = "closed-form";

/// Relative size below which an off-diagonal inertia or an off-axis centre of
/// mass counts as zero (the closed form assumes them zero).
const FORM_TOLERANCE: f64 = 1e-12;

/// Mass properties of link 2 or 3 as the closed form needs them.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RodLink {
    /// Mass (kg).
    pub m: f64,
    /// Centre of mass along the link's x axis (m).
    pub c: f64,
    /// Inertia about the centre of mass, about the link's x, y, z axes (kg·m²).
    pub ix: f64,
    /// See `ix`.
    pub iy: f64,
    /// See `ix`.
    pub iz: f64,
}

/// The paper's arm with its parameters, in closed form.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ClosedForm {
    /// Link lengths.
    pub arm: SphericalArm,
    /// Link 1's inertia about the joint-1 axis (kg·m²).
    pub i1: f64,
    /// Link 2.
    pub link2: RodLink,
    /// Link 3.
    pub link3: RodLink,
    /// Gravitational acceleration, pointing down (m/s²).
    pub g: f64,
}

/// The sines and cosines the closed form reads: θ2, θ2 + θ3 from two
/// `sin_cos`, θ3 from them by the difference formulas (6 flops).
struct Trig {
    s2: f64,
    c2: f64,
    s23: f64,
    c23: f64,
    s3: f64,
    c3: f64,
}

impl Trig {
    fn new(q: &Vector3<f64>) -> Self {
        let (s2, c2) = sin_cos(q[1]);
        let (s23, c23) = sin_cos(q[1] + q[2]);
        Trig {
            s2,
            c2,
            s23,
            c23,
            s3: s23 * c2 - c23 * s2,
            c3: c23 * c2 + s23 * s2,
        }
    }
}

impl ClosedForm {
    /// Takes the parameters from the model, or says what does not fit the form.
    pub fn from_model(model: &ArmModel) -> Result<Self, DynamicsError> {
        let does_not_fit = |reason: String| DynamicsError::DoesNotFit {
            model: NAME,
            reason,
        };
        let arm = SphericalArm::from_model(model).map_err(|e| does_not_fit(e.reason))?;
        let gv = model.gravity();
        if gv.x.abs() + gv.y.abs() > FORM_TOLERANCE * gv.norm().max(1.0) || gv.z > 0.0 {
            return Err(does_not_fit(format!(
                "gravity {:?} is not vertical and downward",
                gv.as_slice()
            )));
        }
        let rod = |k: usize| -> Result<RodLink, DynamicsError> {
            let body = &model.bodies()[k];
            let i = &body.inertial;
            let scale = i.inertia.norm().max(f64::MIN_POSITIVE);
            let off_diagonal =
                i.inertia[(0, 1)].abs() + i.inertia[(0, 2)].abs() + i.inertia[(1, 2)].abs();
            if off_diagonal > FORM_TOLERANCE * scale {
                return Err(does_not_fit(format!(
                    "link '{}' has products of inertia {:?} in its frame; the closed form needs a diagonal inertia",
                    body.name,
                    [i.inertia[(0, 1)], i.inertia[(0, 2)], i.inertia[(1, 2)]]
                )));
            }
            let length = if k == 2 { arm.a2 } else { arm.a3 };
            if i.com.y.abs() + i.com.z.abs() > FORM_TOLERANCE * length {
                return Err(does_not_fit(format!(
                    "link '{}' has its centre of mass at {:?}, off its x axis",
                    body.name,
                    i.com.as_slice()
                )));
            }
            Ok(RodLink {
                m: i.mass,
                c: i.com.x,
                ix: i.inertia[(0, 0)],
                iy: i.inertia[(1, 1)],
                iz: i.inertia[(2, 2)],
            })
        };
        Ok(ClosedForm {
            arm,
            i1: model.bodies()[1].inertial.inertia_about_origin()[(2, 2)],
            link2: rod(2)?,
            link3: rod(3)?,
            g: -gv.z,
        })
    }

    /// M(θ), eqs (16)–(22) derived correctly.
    pub fn mass(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        self.mass_at(&Trig::new(q))
    }

    /// M(θ), b = C(θ, θ̇) θ̇ and G(θ) together, from one evaluation of the
    /// sines and cosines (the cheapest way to all three terms; the flop
    /// count is in `benches/dynamics.rs`).
    pub fn terms(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
    ) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        let t = Trig::new(q);
        (self.mass_at(&t), self.bias_at(&t, qd), self.gravity_at(&t))
    }

    fn mass_at(&self, t: &Trig) -> Matrix3<f64> {
        let (l2, l3, a2) = (&self.link2, &self.link3, self.arm.a2);
        let rho = a2 * t.c2 + l3.c * t.c23;
        let m11 = self.i1
            + l2.ix * t.s2 * t.s2
            + (l2.iy + l2.m * l2.c * l2.c) * t.c2 * t.c2
            + l3.ix * t.s23 * t.s23
            + l3.iy * t.c23 * t.c23
            + l3.m * rho * rho;
        let m33 = l3.iz + l3.m * l3.c * l3.c;
        let m23 = m33 + l3.m * a2 * l3.c * t.c3;
        let m22 = l2.iz + l2.m * l2.c * l2.c + m33 + l3.m * (a2 * a2 + 2.0 * a2 * l3.c * t.c3);
        Matrix3::new(m11, 0.0, 0.0, 0.0, m22, m23, 0.0, m23, m33)
    }

    /// (D2, D3, E): ∂M11/∂θ2, ∂M11/∂θ3 and m3 a2 c3 S3, from which b and C follow.
    fn mass_derivatives(&self, t: &Trig) -> (f64, f64, f64) {
        let (l2, l3, a2) = (&self.link2, &self.link3, self.arm.a2);
        let sin_2q2 = 2.0 * t.s2 * t.c2;
        let sin_2q23 = 2.0 * t.s23 * t.c23;
        let rho = a2 * t.c2 + l3.c * t.c23;
        let d2 = (l2.ix - l2.iy - l2.m * l2.c * l2.c) * sin_2q2 + (l3.ix - l3.iy) * sin_2q23
            - 2.0 * l3.m * rho * (a2 * t.s2 + l3.c * t.s23);
        let d3 = (l3.ix - l3.iy) * sin_2q23 - 2.0 * l3.m * rho * l3.c * t.s23;
        let e = l3.m * a2 * l3.c * t.s3;
        (d2, d3, e)
    }

    /// b = C(θ, θ̇) θ̇, eqs (23)–(26) derived correctly.
    pub fn bias(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        self.bias_at(&Trig::new(q), qd)
    }

    fn bias_at(&self, t: &Trig, qd: &Vector3<f64>) -> Vector3<f64> {
        let (d2, d3, e) = self.mass_derivatives(t);
        let [w1, w2, w3] = [qd[0], qd[1], qd[2]];
        Vector3::new(
            d2 * w1 * w2 + d3 * w1 * w3,
            -0.5 * d2 * w1 * w1 - 2.0 * e * w2 * w3 - e * w3 * w3,
            -0.5 * d3 * w1 * w1 + e * w2 * w2,
        )
    }

    /// The Christoffel-symbol Coriolis matrix: C θ̇ = b and Ṁ − 2C skew.
    pub fn coriolis(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Matrix3<f64> {
        let (d2, d3, e) = self.mass_derivatives(&Trig::new(q));
        let [w1, w2, w3] = [qd[0], qd[1], qd[2]];
        Matrix3::new(
            0.5 * (d2 * w2 + d3 * w3),
            0.5 * d2 * w1,
            0.5 * d3 * w1,
            -0.5 * d2 * w1,
            -e * w3,
            -e * (w2 + w3),
            -0.5 * d3 * w1,
            e * w2,
            0.0,
        )
    }

    /// G(θ), eqs (27)–(30).
    pub fn gravity(&self, q: &Vector3<f64>) -> Vector3<f64> {
        self.gravity_at(&Trig::new(q))
    }

    fn gravity_at(&self, t: &Trig) -> Vector3<f64> {
        let (l2, l3, a2) = (&self.link2, &self.link3, self.arm.a2);
        let g3 = l3.m * self.g * l3.c * t.c23;
        Vector3::new(
            0.0,
            l2.m * self.g * l2.c * t.c2 + l3.m * self.g * a2 * t.c2 + g3,
            g3,
        )
    }
}

impl ClosedForm {
    /// ∂G/∂θ of (27)–(30), by hand: G depends on θ2 and θ3 only, and
    /// ∂(C2, C23)/∂θ2 = −(S2, S23), ∂C23/∂θ3 = −S23.
    pub fn gravity_jacobian(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        let (l2, l3, a2) = (&self.link2, &self.link3, self.arm.a2);
        let s2 = q[1].sin();
        let s23 = (q[1] + q[2]).sin();
        let d3 = -l3.m * self.g * l3.c * s23;
        let d22 = -(l2.m * l2.c + l3.m * a2) * self.g * s2 + d3;
        Matrix3::new(0.0, 0.0, 0.0, 0.0, d22, d3, 0.0, d3, d3)
    }
}

/// q̈ = M⁻¹ r for a mass matrix with M12 = M13 = 0: joint 1 alone, joints
/// 2–3 a 2×2 Cholesky solve; `None` unless M is positive definite.
fn solve_decoupled(m: &Matrix3<f64>, r: &Vector3<f64>) -> Option<Vector3<f64>> {
    let block = Matrix2::new(m[(1, 1)], m[(1, 2)], m[(2, 1)], m[(2, 2)]);
    let x23 = block.cholesky()?.solve(&Vector2::new(r[1], r[2]));
    (m[(0, 0)] > 0.0).then(|| Vector3::new(r[0] / m[(0, 0)], x23[0], x23[1]))
}

impl ThreeDof for ClosedForm {
    const NAME: &'static str = NAME;

    fn mass3(&self, q: &Vector3<f64>) -> Matrix3<f64> {
        self.mass(q)
    }

    fn bias3(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Vector3<f64> {
        self.bias(q, qd)
    }

    fn gravity3(&self, q: &Vector3<f64>) -> Vector3<f64> {
        self.gravity(q)
    }

    fn gravity_jacobian3(&self, q: &Vector3<f64>) -> Option<Matrix3<f64>> {
        Some(self.gravity_jacobian(q))
    }

    fn terms3(
        &self,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
    ) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        self.terms(q, qd)
    }

    fn solve3(&self, m: &Matrix3<f64>, r: &Vector3<f64>) -> Option<Vector3<f64>> {
        solve_decoupled(m, r)
    }

    fn coriolis3(&self, q: &Vector3<f64>, qd: &Vector3<f64>) -> Option<Matrix3<f64>> {
        Some(self.coriolis(q, qd))
    }
}
