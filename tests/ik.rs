//! Inverse kinematics: the paper's closed form (eqs 3–12, Table IV) and the
//! damped least-squares solver, against forward kinematics and each other.

mod fixtures;

use std::f64::consts::PI;

use armcheck::kinematics::{IkError, IkOptions, IkTarget, body_poses, solve_ik, tool_pose};
use armcheck::paper::{Branch, Reach, SphericalArm, spherical_ik, spherical_ik_all};
use armcheck::rng::SplitMix64;
use fixtures::{mixed_model, random_q, spherical_model};
use nalgebra::{DVector, Isometry3, Vector3};

fn arm() -> SphericalArm {
    SphericalArm::from_model(&spherical_model()).unwrap()
}

/// Table IV, converted from cm: (target, printed angles).
#[allow(clippy::approx_constant)] // 0.7854 is the paper's printed θ1, not π/4 typed short
const TABLE_IV: [([f64; 3], [f64; 3]); 2] = [
    ([0.10, 0.10, 0.10], [0.7854, -1.6280, 1.6264]),
    ([0.15, 0.25, 0.20], [1.0304, -0.3373, 0.3349]),
];

#[test]
fn closed_form_gives_table_iv_angles_to_the_printed_digits() {
    let arm = arm();
    for (p, printed) in TABLE_IV {
        let q = spherical_ik(&arm, &Vector3::from(p), Branch::default(), 0.0).unwrap();
        for k in 0..3 {
            // Printed to 4 decimals: half a unit of the last digit, plus rounding.
            assert!(
                (q[k] - printed[k]).abs() <= 0.5e-4 + 1e-12,
                "target {p:?}: θ{} = {:.6}, printed {}",
                k + 1,
                q[k],
                printed[k]
            );
        }
    }
}

#[test]
fn forward_kinematics_of_table_iv_angles_gives_back_the_points() {
    let model = spherical_model();
    for (p, printed) in TABLE_IV {
        let tool = tool_pose(&model, &DVector::from_row_slice(&printed));
        // Angles rounded by ≤ 5e-5 rad on lever arms ≤ 0.3 m, three joints: ≤ 4.5e-5 m.
        let err = (tool.translation.vector - Vector3::from(p)).norm();
        assert!(err <= 1e-4, "target {p:?}: {err:e} m");
    }
}

#[test]
fn table_iv_is_the_elbow_down_branch() {
    assert_eq!(Branch::default(), Branch::ElbowDown);
    assert_eq!(Branch::ElbowDown.to_string(), "elbow-down");
    assert_eq!(Branch::ElbowUp.to_string(), "elbow-up");
    assert_eq!("elbow-up".parse::<Branch>().unwrap(), Branch::ElbowUp);
    assert_eq!("elbow-down".parse::<Branch>().unwrap(), Branch::ElbowDown);
    let err = "elbow-sideways".parse::<Branch>().unwrap_err();
    assert!(err.to_string().contains("elbow-sideways"), "{err}");
}

/// Points uniform in direction and in distance from joint 2 inside the shell.
fn random_reachable_point(arm: &SphericalArm, rng: &mut SplitMix64) -> Vector3<f64> {
    let z = rng.uniform(-1.0, 1.0);
    let phi = rng.uniform(-PI, PI);
    let s = (1.0 - z * z).sqrt();
    let r3 = rng.uniform(1e-3, arm.a2 + arm.a3);
    Vector3::new(r3 * s * phi.cos(), r3 * s * phi.sin(), arm.a1 + r3 * z)
}

#[test]
fn forward_of_inverse_is_the_identity_on_all_four_solutions() {
    let model = spherical_model();
    let arm = arm();
    let mut rng = SplitMix64::new(31);
    let mut poses = [Isometry3::identity(); 4];
    for _ in 0..1000 {
        let p = random_reachable_point(&arm, &mut rng);
        let all = spherical_ik_all(&arm, &p, 0.0).unwrap();
        for branch in [Branch::ElbowDown, Branch::ElbowUp] {
            let q = spherical_ik(&arm, &p, branch, 0.0).unwrap();
            assert!(all.contains(&(Reach::Forward, branch, q)));
        }
        for (reach, branch, q) in all {
            let qv = DVector::from_row_slice(&q);
            // Rounding of atan2/acos (1e-16 rad) on 0.3 m lever arms, far below 1e-9 m.
            let err = (tool_pose(&model, &qv).translation.vector - p).norm();
            assert!(
                err <= 1e-9,
                "{reach:?} {branch} at {p}: q = {q:?}, {err:e} m"
            );
            assert!(q[0].abs() <= PI, "{q:?}");
            // The branch is what its name says: the elbow (joint 3) lies below
            // (elbow-down) or above the line from joint 2 to the target.
            body_poses(&model, &qv, &mut poses);
            let shoulder = poses[2].translation.vector;
            let elbow = poses[3].translation.vector - shoulder;
            let line = (p - shoulder).normalize();
            let height_off_line = (elbow - line * elbow.dot(&line)).z;
            // Facing the target, θ2 is the elevation of link 2 and θ3 ≥ 0 bends it back up.
            let forward = reach == Reach::Forward;
            match branch {
                Branch::ElbowDown => {
                    assert!(
                        height_off_line <= 1e-12,
                        "{reach:?} {branch} {p}: {height_off_line}"
                    );
                    assert_eq!(q[2] >= 0.0, forward, "{reach:?} {branch} {q:?}");
                }
                Branch::ElbowUp => {
                    assert!(
                        height_off_line >= -1e-12,
                        "{reach:?} {branch} {p}: {height_off_line}"
                    );
                    assert_eq!(q[2] <= 0.0, forward, "{reach:?} {branch} {q:?}");
                }
            }
        }
    }
}

#[test]
fn shoulder_axis_target_uses_the_hint_without_nan() {
    let model = spherical_model();
    let arm = arm();
    let p = Vector3::new(0.0, 0.0, 0.4);
    for hint in [0.0, 1.2] {
        let q = spherical_ik(&arm, &p, Branch::ElbowDown, hint).unwrap();
        assert_eq!(q[0], hint);
        assert!(q.iter().all(|v| v.is_finite()), "{q:?}");
        let err = (tool_pose(&model, &DVector::from_row_slice(&q))
            .translation
            .vector
            - p)
            .norm();
        assert!(err <= 1e-12, "{err:e}");
    }
}

#[test]
fn unreachable_target_says_how_far_outside_the_shell() {
    let arm = arm();
    // 1 m from joint 2 (at z = a1), the shell ends at a2 + a3 = 0.3 m: 0.7 m outside.
    let err =
        spherical_ik(&arm, &Vector3::new(1.0, 0.0, 0.25), Branch::ElbowDown, 0.0).unwrap_err();
    assert!((err.outside_by - 0.7).abs() <= 1e-12, "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains("(1, 0, 0.25)"), "{msg}");
    assert!(msg.contains("0.7 m outside"), "{msg}");
}

#[test]
fn numerical_ik_agrees_with_the_closed_form() {
    let model = spherical_model();
    let arm = arm();
    let options = IkOptions::default();
    let mut rng = SplitMix64::new(41);
    let (mut solved, mut same_branch) = (0, 0);
    while solved < 300 {
        let p = tool_pose(&model, &random_q(&model, &mut rng))
            .translation
            .vector;
        let branch = if rng.unit() < 0.5 {
            Branch::ElbowDown
        } else {
            Branch::ElbowUp
        };
        let exact = spherical_ik(&arm, &p, branch, 0.0).unwrap();
        let within_limits = model
            .joints()
            .iter()
            .zip(exact)
            .all(|(j, v)| j.limits.lower < v && v < j.limits.upper);
        // Keep away from the elbow singularity (θ3 = 0), where branches meet.
        if !within_limits || exact[2].abs() < 0.05 {
            continue;
        }
        let q0 = DVector::from_iterator(3, exact.iter().map(|v| v + rng.uniform(-0.3, 0.3)));
        let sol = solve_ik(&model, &IkTarget::Position(p), &q0, &options).unwrap();
        let err = (tool_pose(&model, &sol.q).translation.vector - p).norm();
        assert!(
            err <= 1e-9,
            "{p}: {err:e} m after {} iterations",
            sol.iterations
        );
        // The start may sit across the elbow singularity: compare with the closed
        // form on the branch the solver reached. Same isolated solution: 1e-10 m
        // tolerance over a Jacobian whose smallest singular value stays above
        // ~1e-3 m/rad away from θ3 = 0 gives ≤ 1e-7 rad.
        let reached = if sol.q[2] >= 0.0 {
            Branch::ElbowDown
        } else {
            Branch::ElbowUp
        };
        let exact = spherical_ik(&arm, &p, reached, 0.0).unwrap();
        let dq = (sol.q.clone() - DVector::from_row_slice(&exact)).amax();
        assert!(
            dq <= 1e-6,
            "{p}: numerical {} vs closed form {exact:?}",
            sol.q
        );
        same_branch += usize::from(reached == branch);
        solved += 1;
    }
    // Most starts lie on the branch they were perturbed from.
    assert!(same_branch >= 250, "{same_branch} of 300");
}

#[test]
fn numerical_ik_reaches_full_poses_of_a_six_dof_chain() {
    let model = mixed_model();
    let options = IkOptions::default();
    let mut rng = SplitMix64::new(42);
    for _ in 0..100 {
        let q_true = random_q(&model, &mut rng);
        let target = tool_pose(&model, &q_true);
        let q0 = q_true.map(|v| v + rng.uniform(-0.2, 0.2));
        let sol = solve_ik(&model, &IkTarget::Pose(target), &q0, &options).unwrap();
        let tool = tool_pose(&model, &sol.q);
        let dp = (tool.translation.vector - target.translation.vector).norm();
        let dr = tool.rotation.angle_to(&target.rotation);
        assert!(dp <= 1e-9 && dr <= 1e-9, "{dp:e} m, {dr:e} rad");
        for (v, j) in sol.q.iter().zip(model.joints()) {
            assert!(
                j.limits.lower <= *v && *v <= j.limits.upper,
                "{} = {v}",
                j.name
            );
        }
    }
}

#[test]
fn numerical_ik_of_an_unreachable_target_reports_the_best_residual() {
    let model = spherical_model();
    let options = IkOptions::default();
    let q0 = DVector::from_row_slice(&[0.1, 0.2, 0.3]);
    let target = IkTarget::Position(Vector3::new(1.0, 0.0, 0.25));
    match solve_ik(&model, &target, &q0, &options) {
        Err(IkError::NotConverged {
            iterations,
            position_error,
            ..
        }) => {
            // The closest reachable point is the stretched arm, 0.3 m out: 0.7 m short.
            // The error is quadratic in the angle left: 1e-6 m needs only 1e-3 rad.
            assert!((position_error - 0.7).abs() <= 1e-6, "{position_error}");
            assert!(iterations >= 1 && iterations <= options.max_iterations);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
    let wrong = solve_ik(&model, &target, &DVector::zeros(2), &options).unwrap_err();
    assert!(wrong.to_string().contains("2 values"), "{wrong}");
}
