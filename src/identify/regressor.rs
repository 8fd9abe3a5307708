//! The numeric regressor Y(q, q̇, q̈) of a serial chain, τ = Y π, by the
//! recursive Newton–Euler algorithm, and the friction columns beside it.
//!
//! π holds the ten standard parameters of every moving body in the order of
//! [`crate::symbolic::regressor`] (`m, MX, MY, MZ, XX, XY, XZ, YY, YZ, ZZ`:
//! mass, first moment h = m·c, inertia Ī about the body-frame origin in body
//! axes). A body's wrench `f = I a + v ×* I v` is linear in its π: with
//! `v = [ω; u]`, `a = [α; a_u]` (gravity folded into the base's acceleration),
//! `g = a_u + ω × u` and `K = [α]× + [ω]×²`,
//!
//! ```text
//! f = [ Ī α + ω × Ī ω + h × g ;  m g + K h ]
//! ```
//!
//! Joint `l` carries body `k ≥ l` through `τ_l = S_lᵀ ˡX_kᵀ f_k = s · f_k`
//! with `s = [s_ω; s_u] = ᵏX_l S_l`, so the forward pass also carries every
//! joint's axis `S_l` out to the current body (one motion transform per
//! pair), and the ten entries `Y[l, 10k..10k+10]` are the coefficients of π
//! in `s · f_k`: `s_u · g` for m; `g × s_ω + Kᵀ s_u` for h; and for Ī the
//! coefficients of `s_ωᵀ Ī α + pᵀ Ī ω`, `p = s_ω × ω`. About 70 flops a
//! pair (l, k) and 40 a body, where stacking the ten unit bodies' wrenches
//! of the body and transporting them up the chain, as Pinocchio's
//! `computeJointTorqueRegressor` does, costs about 300 a pair.
//! Nothing is differentiated and nothing is allocated per sample.

use nalgebra::{DMatrix, Matrix3, Vector3};

use crate::dynamics::recursive::Chain;
use crate::model::ArmModel;
use crate::spatial::{JointMotion, Motion, RigidInertia, skew};

/// Standard parameters per body.
pub const PER_BODY: usize = 10;

/// Friction parameters per joint: Coulomb, viscous, offset.
pub const FRICTION_PER_JOINT: usize = 3;

/// The ten standard parameters of a rigid inertia, in π's order.
pub fn parameters_of(inertia: &RigidInertia) -> [f64; PER_BODY] {
    let (h, i) = (&inertia.first_moment, &inertia.rotational);
    [
        inertia.mass,
        h.x,
        h.y,
        h.z,
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)],
    ]
}

/// The rigid inertia of ten standard parameters.
pub fn inertia_of(p: &[f64]) -> RigidInertia {
    RigidInertia {
        mass: p[0],
        first_moment: Vector3::new(p[1], p[2], p[3]),
        rotational: Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]),
    }
}

/// π of the arm as its URDF describes it (10 per moving body, root first).
pub fn standard_vector(model: &ArmModel) -> Vec<f64> {
    model.bodies()[1..]
        .iter()
        .flat_map(|b| parameters_of(&RigidInertia::from_inertial(&b.inertial)))
        .collect()
}

/// The regressor's evaluator: the chain and its per-sample scratch.
#[derive(Debug, Clone)]
pub struct Regressor {
    chain: Chain,
    /// Joint axes `S_l` carried out to the current body.
    axes: Vec<Motion>,
}

impl Regressor {
    /// The regressor of `model`'s chain (its inertials play no part).
    pub fn new(model: &ArmModel) -> Self {
        let chain = Chain::new(model);
        let n = chain.dof();
        Regressor {
            chain,
            axes: vec![Motion::zero(); n],
        }
    }

    /// Number of moving joints.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// Y(q, q̇, q̈) into `y` (n × 10n; every entry written), gravity from the model.
    /// The slices have one value per joint.
    ///
    /// # Panics
    ///
    /// If a slice does not have [`Self::dof`] values or `y` is not n × 10n.
    pub fn evaluate(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], y: &mut DMatrix<f64>) {
        let n = self.chain.dof();
        assert!(q.len() == n && qd.len() == n && qdd.len() == n);
        assert!(y.nrows() == n && y.ncols() == PER_BODY * n);
        let data = y.as_mut_slice();
        let mut v = Motion::zero();
        let mut a = Motion::new(Vector3::zeros(), -self.chain.gravity());
        for (k, joint) in self.chain.joints().iter().enumerate() {
            let x = joint.transform(q[k]);
            let vj = joint.velocity(qd[k]);
            v = x.apply_motion(&v) + vj;
            a = x.apply_motion(&a) + v.cross_motion(&vj) + joint.velocity(qdd[k]);
            let body = BodyMotion::new(&v, &a);
            // Body k's ten columns, each n long (column-major).
            let block = &mut data[PER_BODY * n * k..PER_BODY * n * (k + 1)];
            for (l, s) in self.axes[..k].iter_mut().enumerate() {
                *s = x.apply_motion(s);
                for (j, value) in body.row(s).into_iter().enumerate() {
                    block[j * n + l] = value;
                }
            }
            self.axes[k] = joint.subspace();
            for (j, value) in body.own_row(joint).into_iter().enumerate() {
                block[j * n + k] = value;
            }
            // Body k moves no joint after it (row by row: a fill of each
            // column's tail is a memset call of a few entries each).
            for l in k + 1..n {
                for j in 0..PER_BODY {
                    block[j * n + l] = 0.0;
                }
            }
        }
    }
}

/// What a body's wrench takes from its motion `v = [ω; u]`, `a = [α; a_u]`
/// (see the module documentation).
struct BodyMotion {
    omega: Vector3<f64>,
    alpha: Vector3<f64>,
    /// `g = a_u + ω × u`: the mass's coefficient in the force.
    g: Vector3<f64>,
    /// `Kᵀ = ω ωᵀ − |ω|² 1 − [α]×`: the first moment's coefficient in the force, transposed.
    kt: Matrix3<f64>,
}

impl BodyMotion {
    #[inline]
    fn new(v: &Motion, a: &Motion) -> Self {
        let omega = v.ang;
        let kt = omega * omega.transpose()
            - Matrix3::from_diagonal_element(omega.norm_squared())
            - skew(&a.ang);
        BodyMotion {
            omega,
            alpha: a.ang,
            g: a.lin + omega.cross(&v.lin),
            kt,
        }
    }

    /// The coefficients of π in `s · f` for the axis `s` seen in the body.
    #[inline]
    fn row(&self, s: &Motion) -> [f64; PER_BODY] {
        let mut row = self.angular(&s.ang);
        let (m, h) = self.linear(&s.lin);
        row[0] = m;
        row[1] += h.x;
        row[2] += h.y;
        row[3] += h.z;
        row
    }

    /// [`Self::row`] for the body's own joint, whose axis is half zeros.
    #[inline]
    fn own_row(&self, joint: &JointMotion) -> [f64; PER_BODY] {
        if joint.rotational {
            self.angular(&joint.axis)
        } else {
            let (m, h) = self.linear(&joint.axis);
            [m, h.x, h.y, h.z, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        }
    }

    /// [`Self::row`] for `s = [w; 0]`: h's coefficients `g × w`, and Ī's in
    /// `wᵀ Ī α + pᵀ Ī ω`, `p = w × ω`.
    #[inline]
    fn angular(&self, w: &Vector3<f64>) -> [f64; PER_BODY] {
        let (al, o) = (&self.alpha, &self.omega);
        let h = self.g.cross(w);
        let p = w.cross(o);
        [
            0.0,
            h.x,
            h.y,
            h.z,
            w.x * al.x + p.x * o.x,
            w.x * al.y + w.y * al.x + p.x * o.y + p.y * o.x,
            w.x * al.z + w.z * al.x + p.x * o.z + p.z * o.x,
            w.y * al.y + p.y * o.y,
            w.y * al.z + w.z * al.y + p.y * o.z + p.z * o.y,
            w.z * al.z + p.z * o.z,
        ]
    }

    /// m's and h's coefficients for `s = [0; u]`: `u · g` and `Kᵀ u` (Ī has none).
    #[inline]
    fn linear(&self, u: &Vector3<f64>) -> (f64, Vector3<f64>) {
        (u.dot(&self.g), self.kt * u)
    }
}

/// A smooth sign, tanh(x / width): the Coulomb friction's shape.
pub fn smooth_sign(x: f64, width: f64) -> f64 {
    (x / width).tanh()
}

/// The friction columns of joint `j`: Coulomb `tanh(q̇/width)`, viscous `q̇`, offset `1`.
pub fn friction_columns(qd: f64, width: f64) -> [f64; FRICTION_PER_JOINT] {
    [smooth_sign(qd, width), qd, 1.0]
}
