//! The numeric regressor Y(q, q̇, q̈) of a serial chain, τ = Y π, by the
//! recursive Newton–Euler algorithm, and the friction columns beside it.
//!
//! π holds the ten standard parameters of every moving body in the order of
//! [`crate::symbolic::regressor`] (`m, MX, MY, MZ, XX, XY, XZ, YY, YZ, ZZ`:
//! mass, first moment m·c, inertia about the body-frame origin in body axes).
//! A body's wrench `f = I a + v ×* I v` is linear in its π, so each of the ten
//! parameters has a wrench column `A_j` (the wrench of a body whose only
//! non-zero parameter is the j-th, equal to 1). Joint `l` carries body `k ≥ l`
//! through `τ_l = S_lᵀ ˡX_kᵀ f_k = (ᵏX_l S_l) · f_k`, so the forward pass
//! also carries every joint's axis `S_l` out to the current body (one motion
//! transform per pair), and `Y[l, 10k + j] = (ᵏX_l S_l) · A_j`. Nothing is
//! differentiated and nothing is allocated per sample.

use nalgebra::{DMatrix, Matrix3, Vector3};

use crate::dynamics::recursive::Chain;
use crate::model::ArmModel;
use crate::spatial::{Motion, RigidInertia};

/// Standard parameters per body.
pub const PER_BODY: usize = 10;

/// Friction parameters per joint: Coulomb, viscous, offset.
pub const FRICTION_PER_JOINT: usize = 3;

/// The ten unit bodies: the j-th has parameter j equal to 1 and the others 0.
fn unit_bodies() -> [RigidInertia; PER_BODY] {
    let zero = RigidInertia {
        mass: 0.0,
        first_moment: Vector3::zeros(),
        rotational: Matrix3::zeros(),
    };
    let mut out = [zero; PER_BODY];
    out[0].mass = 1.0;
    for a in 0..3 {
        out[1 + a].first_moment[a] = 1.0;
    }
    for (j, (r, c)) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]
        .into_iter()
        .enumerate()
    {
        out[4 + j].rotational[(r, c)] = 1.0;
        out[4 + j].rotational[(c, r)] = 1.0;
    }
    out
}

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
    units: [RigidInertia; PER_BODY],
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
            units: unit_bodies(),
            axes: vec![Motion::zero(); n],
        }
    }

    /// Number of moving joints.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// Y(q, q̇, q̈) into `y` (n × 10n; every entry written), gravity from the model.
    /// The slices have one value per joint.
    pub fn evaluate(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], y: &mut DMatrix<f64>) {
        let n = self.chain.dof();
        debug_assert!(q.len() == n && qd.len() == n && qdd.len() == n);
        debug_assert!(y.nrows() == n && y.ncols() == PER_BODY * n);
        y.fill(0.0);
        let mut v = Motion::zero();
        let mut a = Motion::new(Vector3::zeros(), -self.chain.gravity());
        for k in 0..n {
            let joint = &self.chain.joints()[k];
            let x = joint.transform(q[k]);
            let vj = joint.velocity(qd[k]);
            v = x.apply_motion(&v) + vj;
            a = x.apply_motion(&a) + v.cross_motion(&vj) + joint.velocity(qdd[k]);
            for s in &mut self.axes[..k] {
                *s = x.apply_motion(s);
            }
            self.axes[k] = joint.subspace();
            for (j, unit) in self.units.iter().enumerate() {
                let f = unit.apply(&a) + v.cross_force(&unit.apply(&v));
                for (l, s) in self.axes[..=k].iter().enumerate() {
                    y[(l, PER_BODY * k + j)] = s.dot(&f);
                }
            }
        }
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
