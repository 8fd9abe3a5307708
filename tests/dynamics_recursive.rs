//! The recursive model (RNEA, CRBA, ABA) against the Lagrange–Euler model on
//! every test arm: two independent derivations of the same rigid-body terms.

mod common;

use armcheck::dynamics::Dynamics;
use armcheck::dynamics::lagrange_euler::LagrangeEuler;
use armcheck::dynamics::recursive::Recursive;
use armcheck::paper::ClosedForm;
use nalgebra::{DMatrix, DVector};

use common::{RandomState, arms, random_states};

/// Number of random states per arm.
const STATES: usize = 1000;

/// Tolerance on ‖a − b‖ / max(‖b‖, floor). Each entry of M, b, G or τ is a
/// sum of ~100 flops in either model (more in Lagrange–Euler's traces), so
/// rounding leaves ~1e-14 relative to the magnitude of the terms summed;
/// 1e-10 leaves four orders of margin yet catches any modelling error (a
/// wrong frame or a missing term is off by ≥ 1e-3).
const TOL: f64 = 1e-10;

/// The floor on the reference norm: terms that cancel to nearly zero (b at
/// small q̇, G near a balanced pose) are compared against 1e-3 in SI units
/// (N·m, kg·m²), far below every torque and inertia these arms have.
const FLOOR: f64 = 1e-3;

/// For q̈ the error is amplified by the conditioning of M: solving M q̈ = r
/// loses up to κ(M) ε relative. The tolerance is TOL or 100 κ(M) ε,
/// whichever is larger (κ(M) reaches ~1e4 on the UR5 with its light wrist).
fn qdd_tolerance(m: &DMatrix<f64>) -> f64 {
    let eig = m.clone().symmetric_eigen().eigenvalues;
    let kappa = eig.max() / eig.min();
    TOL.max(100.0 * kappa * f64::EPSILON)
}

fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    let diff: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let norm: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    diff / norm.max(FLOOR)
}

/// All five quantities of both models at one state; returns the worst
/// relative error per quantity.
fn compare(
    rec: &mut dyn Dynamics,
    le: &mut dyn Dynamics,
    s: &RandomState,
    worst: &mut [f64; 5],
    label: &str,
) {
    let n = rec.dof();
    let (mut m1, mut m2) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    rec.mass_matrix(&s.q, &mut m1).unwrap();
    le.mass_matrix(&s.q, &mut m2).unwrap();
    let mut pair = |f: &dyn Fn(&mut dyn Dynamics, &mut DVector<f64>)| {
        let (mut a, mut b) = (DVector::zeros(n), DVector::zeros(n));
        f(&mut *rec, &mut a);
        f(&mut *le, &mut b);
        relative_error(a.as_slice(), b.as_slice())
    };
    let errors = [
        relative_error(m1.as_slice(), m2.as_slice()),
        pair(&|d, out| d.bias(&s.q, &s.qd, out).unwrap()),
        pair(&|d, out| d.gravity(&s.q, out).unwrap()),
        pair(&|d, out| d.inverse_dynamics(&s.q, &s.qd, &s.qdd, out).unwrap()),
        pair(&|d, out| d.forward_dynamics(&s.q, &s.qd, &s.tau, out).unwrap()),
    ];
    let limits = [TOL, TOL, TOL, TOL, qdd_tolerance(&m2)];
    let names = ["M", "bias", "G", "tau", "qdd"];
    for k in 0..5 {
        assert!(
            errors[k] <= limits[k],
            "{label}: {} differs by {:.3e} relative (limit {:.1e}) at q = {:?}",
            names[k],
            errors[k],
            limits[k],
            s.q.as_slice()
        );
        worst[k] = worst[k].max(errors[k]);
    }
}

#[test]
fn recursive_agrees_with_lagrange_euler_on_every_term() {
    for (seed, arm) in arms().iter().enumerate() {
        let mut rec = Recursive::new(arm);
        let mut le = LagrangeEuler::new(arm);
        let mut worst = [0.0; 5];
        for s in random_states(100 + seed as u64, arm, STATES) {
            compare(&mut rec, &mut le, &s, &mut worst, arm.name());
        }
        eprintln!(
            "{}: worst relative differences M {:.1e}, bias {:.1e}, G {:.1e}, tau {:.1e}, qdd {:.1e}",
            arm.name(),
            worst[0],
            worst[1],
            worst[2],
            worst[3],
            worst[4]
        );
    }
}

#[test]
fn closed_form_agrees_with_recursive_on_every_term() {
    let arm = &arms()[0];
    let mut rec = Recursive::new(arm);
    let mut closed = ClosedForm::from_model(arm).expect("the paper's arm has the closed form");
    let mut worst = [0.0; 5];
    for s in random_states(300, arm, STATES) {
        compare(&mut closed, &mut rec, &s, &mut worst, arm.name());
    }
    eprintln!(
        "closed-form vs recursive: worst relative differences M {:.1e}, bias {:.1e}, G {:.1e}, tau {:.1e}, qdd {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4]
    );
}

#[test]
fn wrong_lengths_are_errors_not_panics() {
    let arm = &arms()[0];
    let short = DVector::zeros(arm.dof() - 1);
    let mut out = DVector::zeros(arm.dof());
    for mut model in common::models(arm) {
        assert!(model.gravity(&short, &mut out).is_err(), "{}", model.name());
    }
}

/// The UR5 stretched out along −x (all DH angles zero): joints 2 and 3 hold
/// the links beyond them, |G₂| = g Σ m_k |x_k| about the shoulder and |G₃| the
/// same about the elbow, with the centres of mass at UR's published
/// distances (link 2 at 0.2125 m from the shoulder, link 3 at 0.15 m from the
/// wrist, wrist links on the wrist axis x = −0.81725 m).
#[test]
fn ur5_gravity_at_the_stretched_pose_matches_a_hand_computation() {
    let arm = common::load_urdf("ur5.urdf");
    let mut g = DVector::zeros(6);
    Recursive::new(&arm)
        .gravity(&DVector::zeros(6), &mut g)
        .unwrap();
    let wrist = 1.219 + 1.219 + 0.1879;
    let shoulder = 9.81 * (8.393 * 0.2125 + 2.275 * (0.81725 - 0.15) + wrist * 0.81725);
    let elbow = 9.81 * (2.275 * (0.39225 - 0.15) + wrist * 0.39225);
    // Exact arithmetic on both sides; 1e-12 relative covers rounding.
    assert!(
        (g[1].abs() - shoulder).abs() <= 1e-12 * shoulder,
        "G2 = {}, expected ±{shoulder}",
        g[1]
    );
    assert!(
        (g[2].abs() - elbow).abs() <= 1e-12 * elbow,
        "G3 = {}, expected ±{elbow}",
        g[2]
    );
    // Joint 1 turns about the vertical: no gravity torque.
    assert!(g[0].abs() <= 1e-12, "G1 = {}", g[0]);
}
