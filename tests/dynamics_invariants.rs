//! Properties every rigid-body model must have, checked on every model of
//! every test arm (`common::models` takes the library's registry: a model
//! added there is checked here too). Each check is a function of (model, arm).
//!
//! A check that relates two of a model's own terms is only a check where the
//! model computes them independently. Models whose inverse and forward
//! dynamics are the trait's defaults (M q̈ + b + G, and M⁻¹(τ − b − G)) would
//! pass "M columns = ID differences" and "FD ∘ ID = identity" whatever their
//! M, so those checks take the inverse dynamics (and C q̇ = b its bias) from
//! the recursive model's RNEA, an independent algorithm, for every model.

mod common;

use armcheck::ArmModel;
use armcheck::dynamics::Dynamics;
use armcheck::dynamics::recursive::Recursive;
use armcheck::kinematics::body_poses;
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Vector3};

use common::{RandomState, arms, models, random_states};

/// States per check and arm.
const STATES: usize = 50;

/// Tolerance for identities exact in exact arithmetic (both sides are sums of
/// ~100 flops; rounding leaves ~1e-14 relative, 1e-10 leaves a wide margin).
const EXACT_TOL: f64 = 1e-10;

/// Runs `check` on every model of every arm that has a Coriolis matrix
/// (MuJoCo, feature `mujoco`, gives M, b and G but no C); at least the
/// recursive and Lagrange–Euler models have one, so none of these runs is empty.
fn for_every_coriolis_model(seed: u64, check: fn(&mut dyn Dynamics, &ArmModel, &RandomState)) {
    for arm in arms() {
        let n = arm.dof();
        let mut with_c = models(&arm);
        with_c.retain_mut(|m| {
            let (zero, mut c) = (DVector::zeros(n), DMatrix::zeros(n, n));
            !matches!(
                m.coriolis_matrix(&zero, &zero, &mut c),
                Err(armcheck::dynamics::DynamicsError::Unavailable { .. })
            )
        });
        assert!(with_c.len() >= 2, "{}: models with C", arm.name());
        for mut model in with_c {
            for s in random_states(seed, &arm, STATES) {
                check(model.as_mut(), &arm, &s);
            }
        }
    }
}

/// Floor on the norms that relative errors are taken against (SI units).
const FLOOR: f64 = 1e-3;

/// Runs `check` on every model of every arm.
fn for_every_model(seed: u64, check: fn(&mut dyn Dynamics, &ArmModel, &RandomState)) {
    for arm in arms() {
        for mut model in models(&arm) {
            for s in random_states(seed, &arm, STATES) {
                check(model.as_mut(), &arm, &s);
            }
        }
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Asserts ‖a − b‖ ≤ tol · max(‖b‖, FLOOR).
fn assert_close(what: &str, model: &dyn Dynamics, a: &[f64], b: &[f64], tol: f64) {
    let diff: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let err = norm(&diff) / norm(b).max(FLOOR);
    assert!(
        err <= tol,
        "{}: {what}: relative error {err:.3e} > {tol:.1e}",
        model.name()
    );
}

fn mass_matrix(model: &mut dyn Dynamics, q: &DVector<f64>) -> DMatrix<f64> {
    let n = model.dof();
    let mut m = DMatrix::zeros(n, n);
    model.mass_matrix(q, &mut m).unwrap();
    m
}

fn inverse_dynamics(
    model: &mut dyn Dynamics,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
) -> DVector<f64> {
    let mut tau = DVector::zeros(model.dof());
    model.inverse_dynamics(q, qd, qdd, &mut tau).unwrap();
    tau
}

fn coriolis(model: &mut dyn Dynamics, q: &DVector<f64>, qd: &DVector<f64>) -> DMatrix<f64> {
    let n = model.dof();
    let mut c = DMatrix::zeros(n, n);
    model.coriolis_matrix(q, qd, &mut c).unwrap();
    c
}

/// M = Mᵀ (to rounding) and M ≻ 0 (Cholesky succeeds, smallest eigenvalue > 0).
fn check_mass_matrix_spd(model: &mut dyn Dynamics, _arm: &ArmModel, s: &RandomState) {
    let m = mass_matrix(model, &s.q);
    let mt = m.transpose();
    assert_close("M symmetric", model, m.as_slice(), mt.as_slice(), 1e-14);
    assert!(
        m.clone().cholesky().is_some(),
        "{}: M not SPD",
        model.name()
    );
    assert!(m.symmetric_eigen().eigenvalues.min() > 0.0);
}

/// Column i of the model's M is RNEA(q, 0, eᵢ) − RNEA(q, 0, 0).
fn check_mass_columns_are_rnea_differences(
    model: &mut dyn Dynamics,
    arm: &ArmModel,
    s: &RandomState,
) {
    let n = model.dof();
    let m = mass_matrix(model, &s.q);
    let mut rnea = Recursive::new(arm);
    let zero = DVector::zeros(n);
    let g = inverse_dynamics(&mut rnea, &s.q, &zero, &zero);
    for i in 0..n {
        let column = inverse_dynamics(
            &mut rnea,
            &s.q,
            &zero,
            &DVector::from_fn(n, |k, _| f64::from(k == i)),
        ) - &g;
        assert_close(
            "M column",
            model,
            column.as_slice(),
            m.column(i).as_slice(),
            EXACT_TOL,
        );
    }
}

/// The model's FD(q, q̇, RNEA(q, q̇, q̈)) = q̈, to κ(M) times rounding.
fn check_forward_inverts_inverse(model: &mut dyn Dynamics, arm: &ArmModel, s: &RandomState) {
    let tau = inverse_dynamics(&mut Recursive::new(arm), &s.q, &s.qd, &s.qdd);
    let mut qdd = DVector::zeros(model.dof());
    model.forward_dynamics(&s.q, &s.qd, &tau, &mut qdd).unwrap();
    let eig = mass_matrix(model, &s.q).symmetric_eigen().eigenvalues;
    let tol = EXACT_TOL.max(100.0 * eig.max() / eig.min() * f64::EPSILON);
    assert_close("FD(ID(qdd))", model, qdd.as_slice(), s.qdd.as_slice(), tol);
}

/// V(q) = −Σ m_k gᵀ p_com,k from the chain's forward kinematics.
fn potential_energy(arm: &ArmModel, q: &DVector<f64>) -> f64 {
    let mut poses = vec![Isometry3::identity(); arm.dof() + 1];
    body_poses(arm, q, &mut poses);
    arm.bodies()[1..]
        .iter()
        .zip(&poses[1..])
        .map(|(body, pose)| {
            let com = pose * nalgebra::Point3::from(body.inertial.com);
            -body.inertial.mass * arm.gravity().dot(&com.coords)
        })
        .sum()
}

/// G = ∂V/∂q by central differences. Step 1e-5: truncation h² V'''/6 ≈ 2e-9
/// N·m (V''' ≲ 100 N·m for the UR5) and rounding ε |V| / h ≈ 1e-9 N·m, so
/// 1e-7 relative (floor 1 N·m) holds with margin and still catches a wrong
/// lever arm or sign (≥ 1e-3).
fn check_gravity_is_potential_gradient(model: &mut dyn Dynamics, arm: &ArmModel, s: &RandomState) {
    let n = model.dof();
    let h = 1e-5;
    let mut g = DVector::zeros(n);
    model.gravity(&s.q, &mut g).unwrap();
    let numeric = DVector::from_fn(n, |i, _| {
        let mut plus = s.q.clone();
        let mut minus = s.q.clone();
        plus[i] += h;
        minus[i] -= h;
        (potential_energy(arm, &plus) - potential_energy(arm, &minus)) / (2.0 * h)
    });
    let err = (&g - &numeric).norm() / g.norm().max(1.0);
    assert!(err <= 1e-7, "{}: G vs dV/dq: {err:.3e}", model.name());
}

/// Ṁ − 2C is skew-symmetric, with Ṁ = (M(q + h q̇) − M(q − h q̇)) / 2h.
/// Step 1e-5: truncation h² |q̇|³ M''' ≈ 1e-9 and rounding ε ‖M‖ / h ≈ 1e-10
/// relative to ‖M‖|q̇|; 1e-7 relative to ‖Ṁ‖ + ‖C‖ leaves a margin, while a
/// Coriolis matrix that is not Christoffel-consistent fails by O(1).
fn check_mdot_minus_2c_skew(model: &mut dyn Dynamics, _arm: &ArmModel, s: &RandomState) {
    let h = 1e-5;
    let m_plus = mass_matrix(model, &(&s.q + &s.qd * h));
    let m_minus = mass_matrix(model, &(&s.q - &s.qd * h));
    let m_dot = (m_plus - m_minus) / (2.0 * h);
    let c = coriolis(model, &s.q, &s.qd);
    let n = &m_dot - &c * 2.0;
    let symmetric_part = (&n + n.transpose()) * 0.5;
    let scale = m_dot.norm() + c.norm() + FLOOR;
    let err = symmetric_part.norm() / scale;
    assert!(
        err <= 1e-7,
        "{}: Mdot - 2C not skew: {err:.3e}",
        model.name()
    );
}

/// C(q, 0) = 0 (exactly: every term carries a factor of q̇).
fn check_coriolis_vanishes_at_rest(model: &mut dyn Dynamics, _arm: &ArmModel, s: &RandomState) {
    let zero = DVector::zeros(model.dof());
    let c = coriolis(model, &s.q, &zero);
    assert!(c.norm() <= 1e-15, "{}: C(q, 0) = {c}", model.name());
}

/// The model's C(q, q̇) q̇ = RNEA(q, q̇, 0) without gravity.
fn check_coriolis_times_velocity_is_bias(
    model: &mut dyn Dynamics,
    arm: &ArmModel,
    s: &RandomState,
) {
    let c = coriolis(model, &s.q, &s.qd);
    let mut b = DVector::zeros(model.dof());
    Recursive::new(arm).bias(&s.q, &s.qd, &mut b).unwrap();
    assert_close(
        "C qd vs bias",
        model,
        (c * &s.qd).as_slice(),
        b.as_slice(),
        EXACT_TOL,
    );
}

/// Σ ½ m v_com² + ½ ωᵀ I ω over the links, with the link velocities from a
/// geometric Jacobian built here from the world poses and joint axes.
fn link_kinetic_energy(arm: &ArmModel, q: &DVector<f64>, qd: &DVector<f64>) -> f64 {
    let mut poses = vec![Isometry3::identity(); arm.dof() + 1];
    body_poses(arm, q, &mut poses);
    // World axis and anchor of joint j: the child frame carries both unchanged.
    let axes: Vec<(Vector3<f64>, Vector3<f64>)> = arm
        .joints()
        .iter()
        .zip(&poses[1..])
        .map(|(joint, pose)| {
            (
                pose.rotation * joint.axis.into_inner(),
                pose.translation.vector,
            )
        })
        .collect();
    let mut energy = 0.0;
    for (k, (body, pose)) in arm.bodies()[1..].iter().zip(&poses[1..]).enumerate() {
        let com = (pose * nalgebra::Point3::from(body.inertial.com)).coords;
        let mut omega = Vector3::zeros();
        let mut v = Vector3::zeros();
        for (j, (axis, anchor)) in axes.iter().enumerate().take(k + 1) {
            if arm.joints()[j].kind.is_rotational() {
                omega += axis * qd[j];
                v += axis.cross(&(com - anchor)) * qd[j];
            } else {
                v += axis * qd[j];
            }
        }
        let r: Matrix3<f64> = pose.rotation.to_rotation_matrix().into_inner();
        let inertia = r * body.inertial.inertia * r.transpose();
        energy += 0.5 * body.inertial.mass * v.norm_squared() + 0.5 * omega.dot(&(inertia * omega));
    }
    energy
}

/// ½ q̇ᵀ M q̇ equals the sum of the link kinetic energies (exact identity).
fn check_kinetic_energy(model: &mut dyn Dynamics, arm: &ArmModel, s: &RandomState) {
    let m = mass_matrix(model, &s.q);
    let from_m = 0.5 * s.qd.dot(&(m * &s.qd));
    let from_links = link_kinetic_energy(arm, &s.q, &s.qd);
    assert_close("kinetic energy", model, &[from_m], &[from_links], EXACT_TOL);
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for_every_model(1, check_mass_matrix_spd);
}

#[test]
fn mass_matrix_columns_are_rnea_differences() {
    for_every_model(2, check_mass_columns_are_rnea_differences);
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    for_every_model(3, check_forward_inverts_inverse);
}

#[test]
fn gravity_is_the_gradient_of_the_potential_energy() {
    for_every_model(4, check_gravity_is_potential_gradient);
}

#[test]
fn mdot_minus_twice_coriolis_is_skew_symmetric() {
    for_every_coriolis_model(5, check_mdot_minus_2c_skew);
}

#[test]
fn coriolis_matrix_vanishes_at_rest() {
    for_every_coriolis_model(6, check_coriolis_vanishes_at_rest);
}

#[test]
fn coriolis_matrix_times_velocity_is_the_bias() {
    for_every_coriolis_model(7, check_coriolis_times_velocity_is_bias);
}

#[test]
fn kinetic_energy_is_the_sum_over_links() {
    for_every_model(8, check_kinetic_energy);
}
