//! Linearisation about any state from the derivatives of forward dynamics
//! (`linearize_about`, `lqr --about`, `crosscheck --about`): at an
//! equilibrium the same model as the equilibrium path; about a moving state
//! the central differences of forward dynamics.

use std::process::Command;

use armcheck::control::{
    Controller, Lqr, LqrWeights, State, linearize_about, linearize_analytic, lqr::StateFeedback,
};
use armcheck::crosscheck::{TermOptions, compare_plant_trajectories, derivative_floor};
use armcheck::dynamics::Dynamics;
use armcheck::dynamics::recursive::Recursive;
use armcheck::scenario::PlantKind;
use armcheck::{ArmModel, LoadOptions};
use nalgebra::{DMatrix, DVector, dvector};
use serde_json::Value;

fn shipped(name: &str) -> ArmModel {
    ArmModel::from_urdf_file(
        format!("{}/urdf/{name}", env!("CARGO_MANIFEST_DIR")),
        &LoadOptions::default(),
    )
    .unwrap()
}

/// Largest entry-wise difference relative to the largest entry of `y`.
fn relative(x: &DMatrix<f64>, y: &DMatrix<f64>) -> f64 {
    (x - y).amax() / y.amax()
}

/// κ(M(q)), the ratio of M's largest to smallest eigenvalue.
fn condition(arm: &ArmModel, q: &DVector<f64>) -> f64 {
    let mut m = DMatrix::zeros(arm.dof(), arm.dof());
    Recursive::new(arm).mass_matrix(q, &mut m).unwrap();
    let e = m.symmetric_eigenvalues();
    e.max() / e.min()
}

/// A state within the joint ranges of every shipped arm, and velocities.
fn state(n: usize) -> (DVector<f64>, DVector<f64>) {
    (
        DVector::from_fn(n, |i, _| 0.4 - 0.23 * i as f64),
        DVector::from_fn(n, |i, _| 0.9 - 0.37 * i as f64),
    )
}

/// The arms: the paper's, one with URDF damping (so that −M⁻¹D is in
/// ∂q̈/∂q̇), a 6-joint industrial arm, and a 48-joint chain with damping.
const ARMS: [&str; 4] = [
    "spherical_arm.urdf",
    "test_rotated_inertials.urdf",
    "ur5.urdf",
    "chain48.urdf",
];

#[test]
fn at_an_equilibrium_the_derivative_path_is_the_equilibrium_path_to_1e_12() {
    // Two routes to one model: −M⁻¹ ∂G/∂q with M⁻¹ by Cholesky, against
    // ABA's analytic ∂q̈/∂q at (q, 0, G) with Carpentier's M⁻¹. Both are
    // rounding away from the exact blocks, by up to κ(M)·nε of their scale.
    // On the arms of 3 to 6 joints that is below 1e-12, the bound,
    // which holds; on the 48-joint chain κ(M)·nε is above it, and so is the
    // measured 1.2e-12: there the bound is κ(M)·nε.
    for name in ARMS {
        let arm = shipped(name);
        let (q, _) = state(arm.dof());
        let kappa = condition(&arm, &q);
        let bound = if arm.dof() <= 6 {
            1e-12
        } else {
            kappa * arm.dof() as f64 * f64::EPSILON
        };
        assert!(bound >= 1e-12, "{name}: κ = {kappa:e}");
        let mut model = Recursive::new(&arm);
        let old = linearize_analytic(&arm, &mut model, &q).unwrap();
        let new = linearize_about(&arm, &mut model, &q, &DVector::zeros(arm.dof())).unwrap();
        let (da, db) = (relative(&new.a, &old.a), relative(&new.b, &old.b));
        let du = (&new.u_eq - &old.u_eq).amax() / old.u_eq.amax();
        assert!(
            da < bound && db < bound && du < bound,
            "{name}: A {da:e}, B {db:e}, u* {du:e}, κ {kappa:e}"
        );
        assert_eq!(new.q_eq, old.q_eq);
        assert!(new.qd_eq.iter().all(|v| *v == 0.0));
        // The LQR of each: K = R⁻¹BᵀS, the CARE solved from each (A, B), on
        // the arms of up to 6 joints. On the 48-joint chain the default
        // weights (1e4 on every position, R = I) make the CARE itself so
        // ill-conditioned that A's 1.2e-12 moves K by 2.7e-7: that is the
        // Riccati solve's sensitivity, not the linearisation's.
        if arm.dof() > 6 {
            continue;
        }
        let weights = LqrWeights::default_for(arm.dof());
        let (k_old, k_new) = (
            Lqr::design(&old, &weights).unwrap(),
            Lqr::design(&new, &weights).unwrap(),
        );
        let dk = relative(k_new.gain(), k_old.gain());
        assert!(dk < bound, "{name}: K {dk:e}, κ {kappa:e}");
    }
}

#[test]
fn about_a_moving_state_the_blocks_are_central_differences_of_forward_dynamics() {
    // q̈(q, q̇, u) = ABA(q, q̇, u − D q̇), differenced centrally in each
    // coordinate with h = ∛ε·max(1, |x|): the bound for derivatives
    // against differences is 1e-7, and above it the floor of central
    // differences the cross-check derives (`derivative_floor`: truncation
    // (4/3)h²·S_f in q, rounding η·S_f/∛ε, with q̈'s noise η = κ(M)·nε): on
    // the 48-joint chain ∂q̈/∂q̇ differs by 1.1e-7 at h = 1e-5.
    for name in ARMS {
        let arm = shipped(name);
        let n = arm.dof();
        let (q0, qd0) = state(n);
        let mut model = Recursive::new(&arm);
        let lin = linearize_about(&arm, &mut model, &q0, &qd0).unwrap();
        assert_eq!(lin.qd_eq, qd0);
        let d = DVector::from_iterator(n, arm.joints().iter().map(|j| j.damping));
        let mut accel = |q: &DVector<f64>, qd: &DVector<f64>, u: &DVector<f64>| {
            let mut qdd = DVector::zeros(n);
            model
                .forward_dynamics(q, qd, &(u - d.component_mul(qd)), &mut qdd)
                .unwrap();
            qdd
        };
        // u* holds the arm at q̈ = 0 while it moves: the rounding of RNEA then
        // ABA, κ(M)·nε of the acceleration scale M⁻¹u*.
        let at = accel(&q0, &qd0, &lin.u_eq);
        let scale = (lin.b.rows(n, n) * &lin.u_eq).amax();
        assert!(at.amax() < 1e-10 * scale, "{name}: q̈ = {at}");
        let mut blocks = [
            DMatrix::zeros(n, n),
            DMatrix::zeros(n, n),
            DMatrix::zeros(n, n),
        ];
        for j in 0..n {
            for (which, centre) in [&q0, &qd0, &lin.u_eq].into_iter().enumerate() {
                let h = f64::EPSILON.cbrt() * centre[j].abs().max(1.0);
                let mut plus = [q0.clone(), qd0.clone(), lin.u_eq.clone()];
                let mut minus = plus.clone();
                plus[which][j] += h;
                minus[which][j] -= h;
                let f = (accel(&plus[0], &plus[1], &plus[2])
                    - accel(&minus[0], &minus[1], &minus[2]))
                    / (2.0 * h);
                blocks[which].set_column(j, &f);
            }
        }
        let a = &lin.a;
        let lower = |c: usize| a.view((n, c), (n, n)).into_owned();
        let eta = condition(&arm, &q0) * n as f64 * f64::EPSILON;
        let h_max = f64::EPSILON.cbrt() * q0.amax().max(1.0);
        let floor = |d: &DMatrix<f64>, in_q: bool| {
            derivative_floor((scale, eta), d.amax(), in_q.then_some(h_max)).max(1e-7)
        };
        for (what, analytic, differenced, bound) in [
            ("∂q̈/∂q", lower(0), &blocks[0], floor(&blocks[0], true)),
            ("∂q̈/∂q̇", lower(n), &blocks[1], floor(&blocks[1], false)),
            ("M⁻¹", lin.b.rows(n, n).into_owned(), &blocks[2], 1e-7),
        ] {
            let e = relative(&analytic, differenced);
            assert!(e < bound, "{name}: {what} {e:e} (bound {bound:e})");
        }
        assert_eq!(a.view((0, n), (n, n)).into_owned(), DMatrix::identity(n, n));
        assert!(a.view((0, 0), (n, n)).iter().all(|v| *v == 0.0));
        // The damping's −M⁻¹D is in ∂q̈/∂q̇ (this arm's damping is not zero).
        if name == "test_rotated_inertials.urdf" {
            assert!(d.amax() > 0.0);
        }
    }
}

#[test]
fn the_state_feedback_about_a_moving_state_gives_u_star_there() {
    let k = DMatrix::from_fn(2, 4, |i, j| 1.0 + i as f64 + 0.5 * j as f64);
    let mut law = StateFeedback::new(dvector![0.1, 0.2], dvector![3.0, -4.0], k.clone())
        .unwrap()
        .with_velocity(dvector![0.5, -0.7])
        .unwrap();
    let mut tau = DVector::zeros(2);
    let at = State {
        q: dvector![0.1, 0.2],
        qd: dvector![0.5, -0.7],
    };
    law.torque(0.0, &at, &mut tau);
    assert_eq!(tau, dvector![3.0, -4.0]);
    // 0.01 above q̇* on joint 2: −K's fourth column times 0.01.
    let off = State {
        q: at.q.clone(),
        qd: dvector![0.5, -0.69],
    };
    law.torque(0.0, &off, &mut tau);
    let expected = dvector![3.0, -4.0] - k.column(3) * (-0.69f64 - -0.7);
    assert!((&tau - &expected).amax() < 1e-15, "{tau} vs {expected}");
    assert!(
        StateFeedback::new(dvector![0.1, 0.2], dvector![3.0, -4.0], k)
            .unwrap()
            .with_velocity(dvector![1.0])
            .is_err()
    );
}

fn armcheck_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

#[test]
fn lqr_about_the_goal_at_rest_is_lqr_at_the_goal_to_1e_12() {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/spherical_arm.urdf");
    let goal = "1.0304,-0.3373,0.3349";
    let old = armcheck_json(&["lqr", urdf, "--goal-q", goal]);
    let new = armcheck_json(&["lqr", urdf, "--about", &format!("{goal},0,0,0")]);
    assert_eq!(old["goal_q"], new["goal_q"]);
    assert_eq!(new["about_qd"], serde_json::json!([0.0, 0.0, 0.0]));
    // The same bound as the library's, and for the same reason (the CARE
    // solved from each (A, B) keeps the difference at rounding: measured
    // below 1e-14 on this arm).
    for key in ["A", "B", "K"] {
        let e = relative(&matrix(&new[key]), &matrix(&old[key]));
        assert!(e < 1e-12, "{key}: {e:e}");
    }
    // About a moving state: a different A (the Coriolis terms of ∂q̈/∂q̇),
    // the velocities reported, and u* = RNEA(q, q̇, 0) (no damping here).
    let moving = armcheck_json(&["lqr", urdf, "--about", &format!("{goal},0.5,-1,0.8")]);
    assert_eq!(moving["about_qd"], serde_json::json!([0.5, -1.0, 0.8]));
    let e = relative(&matrix(&moving["A"]), &matrix(&old["A"]));
    assert!(e > 1e-3, "A moved by {e:e} only");
    let arm = shipped("spherical_arm.urdf");
    let mut tau = DVector::zeros(3);
    Recursive::new(&arm)
        .inverse_dynamics(
            &dvector![1.0304, -0.3373, 0.3349],
            &dvector![0.5, -1.0, 0.8],
            &DVector::zeros(3),
            &mut tau,
        )
        .unwrap();
    let u: Vec<f64> = serde_json::from_value(moving["u_eq"].clone()).unwrap();
    // To rounding: the command's model has computed G at q first (its
    // workspace then holds other intermediate values), ~ε of the scale.
    let e = (DVector::from_vec(u) - &tau).amax() / tau.amax();
    assert!(e < 4.0 * f64::EPSILON, "u* {e:e}");
    // 2n values are needed.
    let out = Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(["lqr", urdf, "--about", goal])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("2 × 3 are needed"));
}

#[test]
fn crosschecks_closed_loop_linearised_about_a_moving_state_still_converges_at_order_1() {
    // The LQR about (q₀, q̇₀) holds the arm near q₀ (its steady offset is
    // −(A − BK)⁻¹[q̇₀; 0]); the convergence study of the two plants is the
    // same study: order 1 within 0.2.
    let arm = shipped("planar_2link.urdf");
    let options = TermOptions {
        about: Some((dvector![0.3, -0.4], dvector![0.6, -0.2])),
        ..TermOptions::default()
    };
    let t = compare_plant_trajectories(&arm, PlantKind::Rapier, &options).unwrap();
    assert_eq!(t.goal, vec![0.3, -0.4]);
    assert_eq!(t.about_qd, Some(vec![0.6, -0.2]));
    assert!(t.converges, "order {}", t.observed_order);
    let rest =
        compare_plant_trajectories(&arm, PlantKind::Rapier, &TermOptions::default()).unwrap();
    assert_eq!(rest.about_qd, None);
}

#[test]
fn crosscheck_about_reports_the_state_and_refuses_a_wrong_length() {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/planar_2link.urdf");
    let v = armcheck_json(&[
        "crosscheck",
        urdf,
        "--states",
        "20",
        "--about",
        "0.3,-0.4,0.6,-0.2",
    ]);
    assert_eq!(v["trajectory"]["goal"], serde_json::json!([0.3, -0.4]));
    assert_eq!(v["trajectory"]["about_qd"], serde_json::json!([0.6, -0.2]));
    assert_eq!(v["agree"], true);
    let plain = armcheck_json(&["crosscheck", urdf, "--states", "20"]);
    assert!(plain["trajectory"].get("about_qd").is_none());
    let out = Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(["crosscheck", urdf, "--about", "0.3"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("2 × 2 are needed"));
}
