//! The textbook Lagrange–Euler formulation (Fu, Gonzalez & Lee, *Robotics*,
//! §3.2; Paul 1981) with 4x4 homogeneous matrices, for any serial chain of an
//! [`ArmModel`].
//!
//! With ⁰Tᵢ the pose of body i, the derivative of ⁰Tᵢ along joint j ≤ i is
//! `U_ij = ⁰T_{j−1} Q̃_j ʲ⁻¹Tᵢ`, where `Q̃_j = O_j Q_j O_j⁻¹` is joint j's
//! derivative generator in body j−1's frame (the URDF puts the joint frame
//! `O_j` between the bodies: `ʲ⁻¹T_j = O_j · motion(q_j)`; `Q_j` is
//! `[[k]× 0; 0 0]` for rotation about the unit axis k and `[0 k; 0 0]` for
//! sliding along it). Equivalently `U_ij = Δ_j ⁰Tᵢ` with
//! `Δ_j = ⁰T_{j−1} Q̃_j ⁰T_{j−1}⁻¹`, the form used below, and
//! `U_ijk = Δ_min(j,k) Δ_max(j,k) ⁰Tᵢ`. Then, with the pseudo-inertias Jᵢ,
//!
//! * `M_ik = Σ_{j ≥ max(i,k)} Tr(U_jk J_j U_jiᵀ)`,
//! * `h_ikm = Σ_{j ≥ max(i,k,m)} Tr(U_jkm J_j U_jiᵀ)`, `h_i = Σ_{k,m} h_ikm q̇_k q̇_m`,
//! * `G_i = −Σ_{j ≥ i} m_j gᵀ U_ji r̄_j`.
//!
//! Because h_ikm is symmetric in k and m, it is exactly the Christoffel symbol
//! ½(∂M_ik/∂q_m + ∂M_im/∂q_k − ∂M_km/∂q_i), so `C_ik = Σ_m h_ikm q̇_m` is the
//! Christoffel Coriolis matrix: C q̇ = h and Ṁ − 2C is skew-symmetric.
//!
//! This is the slow, allocating reference (O(n⁴) traces); the terms are
//! rigid-body only (no joint damping).

use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Vector3, Vector4};

use crate::dynamics::{Dynamics, DynamicsError};
use crate::model::{ArmModel, Inertial};
use crate::spatial::skew;

/// One joint and the body it carries, as 4x4 matrices.
#[derive(Debug, Clone)]
struct Link {
    /// `O_j`: the joint frame in the previous body's frame.
    origin: Matrix4<f64>,
    /// Unit axis in the joint frame.
    axis: Vector3<f64>,
    /// Rotation (true) or translation along the axis.
    rotational: bool,
    /// `Q̃_j = O_j Q_j O_j⁻¹`.
    generator: Matrix4<f64>,
    /// Pseudo-inertia J (body frame).
    pseudo_inertia: Matrix4<f64>,
    /// Mass m (kg).
    mass: f64,
    /// Centre of mass r̄ = (c, 1) in the body frame.
    com: Vector4<f64>,
}

/// The Lagrange–Euler model behind the [`Dynamics`] trait ("lagrange-euler").
#[derive(Debug, Clone)]
pub struct LagrangeEuler {
    links: Vec<Link>,
    /// Gravity as a free vector (g, 0) in the base frame.
    gravity: Vector4<f64>,
}

/// The pseudo-inertia `J = [½ tr(Ī) 1 − Ī, m c; m cᵀ, m]` (= ∫ r̄ r̄ᵀ dm) of a
/// body, with Ī its inertia about the frame origin.
pub(crate) fn pseudo_inertia(inertial: &Inertial) -> Matrix4<f64> {
    let i_o = inertial.inertia_about_origin();
    let second_moment = Matrix3::identity() * (0.5 * i_o.trace()) - i_o;
    let first_moment = inertial.com * inertial.mass;
    let mut j = Matrix4::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&second_moment);
    j.fixed_view_mut::<3, 1>(0, 3).copy_from(&first_moment);
    j.fixed_view_mut::<1, 3>(3, 0)
        .copy_from(&first_moment.transpose());
    j[(3, 3)] = inertial.mass;
    j
}

/// The derivative generator `Q` of a joint: `d/dq motion(q) = Q motion(q)`.
fn joint_generator(axis: &Vector3<f64>, rotational: bool) -> Matrix4<f64> {
    let mut q = Matrix4::zeros();
    if rotational {
        q.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(axis));
    } else {
        q.fixed_view_mut::<3, 1>(0, 3).copy_from(axis);
    }
    q
}

/// `motion(q)` as a 4x4 matrix: rotation about or translation along the axis.
fn joint_motion(axis: &Vector3<f64>, rotational: bool, q: f64) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    if rotational {
        let (s, c) = q.sin_cos();
        let rot = Matrix3::identity() * c + skew(axis) * s + axis * axis.transpose() * (1.0 - c);
        t.fixed_view_mut::<3, 3>(0, 0).copy_from(&rot);
    } else {
        t.fixed_view_mut::<3, 1>(0, 3).copy_from(&(axis * q));
    }
    t
}

/// Inverse of a rigid homogeneous transform.
fn rigid_inverse(t: &Matrix4<f64>) -> Matrix4<f64> {
    let r_t = t.fixed_view::<3, 3>(0, 0).transpose();
    let p = t.fixed_view::<3, 1>(0, 3);
    let mut inv = Matrix4::identity();
    inv.fixed_view_mut::<3, 3>(0, 0).copy_from(&r_t);
    inv.fixed_view_mut::<3, 1>(0, 3).copy_from(&(-(r_t * p)));
    inv
}

/// `Tr(A J Bᵀ)`.
fn trace_product(a: &Matrix4<f64>, j: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a * j).component_mul(b).sum()
}

/// ⁰Tᵢ, Δ_j and U_ij at one configuration.
struct Kinematics {
    /// ⁰Tᵢ, body i carried by joint i.
    pose: Vec<Matrix4<f64>>,
    /// Δ_j = ⁰T_{j−1} Q̃_j ⁰T_{j−1}⁻¹.
    delta: Vec<Matrix4<f64>>,
    /// U_ij = Δ_j ⁰Tᵢ for j ≤ i, stored at `i * n + j` (zero for j > i).
    u: Vec<Matrix4<f64>>,
}

impl Kinematics {
    /// `U_ij = ∂⁰Tᵢ/∂q_j`.
    fn u(&self, i: usize, j: usize) -> &Matrix4<f64> {
        &self.u[i * self.pose.len() + j]
    }

    /// `U_ijk = ∂²⁰Tᵢ/∂q_j∂q_k` for j, k ≤ i.
    fn u2(&self, i: usize, j: usize, k: usize) -> Matrix4<f64> {
        self.delta[j.min(k)] * self.u(i, j.max(k))
    }
}

impl LagrangeEuler {
    /// The name `--model` uses.
    pub const NAME: &'static str = "lagrange-euler";

    /// The model of `model`'s chain.
    pub fn new(model: &ArmModel) -> Self {
        let links = model
            .joints()
            .iter()
            .zip(&model.bodies()[1..])
            .map(|(joint, body)| {
                let origin = joint.origin.to_homogeneous();
                let axis = joint.axis.into_inner();
                let rotational = joint.kind.is_rotational();
                let generator =
                    origin * joint_generator(&axis, rotational) * rigid_inverse(&origin);
                Link {
                    origin,
                    axis,
                    rotational,
                    generator,
                    pseudo_inertia: pseudo_inertia(&body.inertial),
                    mass: body.inertial.mass,
                    com: body.inertial.com.push(1.0),
                }
            })
            .collect();
        LagrangeEuler {
            links,
            gravity: model.gravity().push(0.0),
        }
    }

    fn kinematics(&self, q: &DVector<f64>) -> Kinematics {
        let n = self.links.len();
        let mut pose = Vec::with_capacity(n);
        let mut delta = Vec::with_capacity(n);
        let mut previous = Matrix4::identity();
        for (link, &qj) in self.links.iter().zip(q.iter()) {
            delta.push(previous * link.generator * rigid_inverse(&previous));
            previous = previous * link.origin * joint_motion(&link.axis, link.rotational, qj);
            pose.push(previous);
        }
        let u = (0..n * n)
            .map(|index| {
                let (i, j) = (index / n, index % n);
                if j <= i {
                    delta[j] * pose[i]
                } else {
                    Matrix4::zeros()
                }
            })
            .collect();
        Kinematics { pose, delta, u }
    }

    /// M(q): `M_ik = Σ_{j ≥ max(i,k)} Tr(U_jk J_j U_jiᵀ)`.
    pub fn mass_matrix_at(&self, q: &DVector<f64>) -> DMatrix<f64> {
        let kin = self.kinematics(q);
        let n = self.links.len();
        DMatrix::from_fn(n, n, |i, k| {
            (i.max(k)..n)
                .map(|j| trace_product(kin.u(j, k), &self.links[j].pseudo_inertia, kin.u(j, i)))
                .sum()
        })
    }

    /// The tensor `h_ikm = Σ_{j ≥ max(i,k,m)} Tr(U_jkm J_j U_jiᵀ)`, as `h[i][(k, m)]`
    /// (the sum over bodies j outermost, so each U_jkm J_j is formed once).
    pub fn coriolis_tensor(&self, q: &DVector<f64>) -> Vec<DMatrix<f64>> {
        let kin = self.kinematics(q);
        let n = self.links.len();
        let mut h = vec![DMatrix::zeros(n, n); n];
        for (j, link) in self.links.iter().enumerate() {
            for k in 0..=j {
                for m in k..=j {
                    let ujkm_j = kin.u2(j, k, m) * link.pseudo_inertia;
                    for (i, hi) in h.iter_mut().enumerate().take(j + 1) {
                        let term = ujkm_j.component_mul(kin.u(j, i)).sum();
                        hi[(k, m)] += term;
                        if m != k {
                            hi[(m, k)] += term;
                        }
                    }
                }
            }
        }
        h
    }

    /// The Christoffel Coriolis matrix `C_ik = Σ_m h_ikm q̇_m`.
    pub fn coriolis_at(&self, q: &DVector<f64>, qd: &DVector<f64>) -> DMatrix<f64> {
        let h = self.coriolis_tensor(q);
        let n = self.links.len();
        DMatrix::from_fn(n, n, |i, k| h[i].row(k).transpose().dot(qd))
    }

    /// G(q): `G_i = −Σ_{j ≥ i} m_j gᵀ U_ji r̄_j`.
    pub fn gravity_at(&self, q: &DVector<f64>) -> DVector<f64> {
        let kin = self.kinematics(q);
        let n = self.links.len();
        DVector::from_fn(n, |i, _| {
            -(i..n)
                .map(|j| {
                    let link = &self.links[j];
                    link.mass * self.gravity.dot(&(kin.u(j, i) * link.com))
                })
                .sum::<f64>()
        })
    }
}

impl Dynamics for LagrangeEuler {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn dof(&self) -> usize {
        self.links.len()
    }

    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        m.copy_from(&self.mass_matrix_at(q));
        Ok(())
    }

    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        b.copy_from(&(self.coriolis_at(q, qd) * qd));
        Ok(())
    }

    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        g.copy_from(&self.gravity_at(q));
        Ok(())
    }

    fn coriolis_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        c: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        c.copy_from(&self.coriolis_at(q, qd));
        Ok(())
    }
}
