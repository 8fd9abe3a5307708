//! Forward kinematics of the URDF chain against the paper's DH frames, and the
//! geometric Jacobian against finite differences of the forward kinematics.

mod fixtures;

use armcheck::ArmModel;
use armcheck::kinematics::{body_poses, point_jacobian, tool_jacobian, tool_pose};
use armcheck::paper::SphericalArm;
use armcheck::rng::SplitMix64;
use fixtures::{mixed_model, random_q, spherical_model};
use nalgebra::{DVector, Isometry3, Matrix6xX, Point3, UnitQuaternion, Vector3};

/// Both chains compose the same three elementary transforms in floating point:
/// a few ulps of 0.55 m and of 1 rad.
const FK_TOL: f64 = 1e-12;

#[test]
fn urdf_chain_equals_dh_frames_and_eq2_at_random_q() {
    let model = spherical_model();
    let arm = SphericalArm::from_model(&model).unwrap();
    let mut rng = SplitMix64::new(11);
    let mut poses = [Isometry3::identity(); 4];
    for _ in 0..1000 {
        let q = random_q(&model, &mut rng);
        let qa = [q[0], q[1], q[2]];
        body_poses(&model, &q, &mut poses);
        let dh = arm.dh_frames(&qa);
        for k in 1..4 {
            // URDF body k is DH frame k−1 turned by θk about its z axis.
            let expected =
                dh[k - 1] * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), qa[k - 1]);
            let dp = (poses[k].translation.vector - expected.translation.vector).norm();
            let dr = poses[k].rotation.angle_to(&expected.rotation);
            assert!(
                dp <= FK_TOL && dr <= FK_TOL,
                "body {k} at {qa:?}: {dp:e} m, {dr:e} rad"
            );
        }
        let tool = tool_pose(&model, &q);
        let dp = (tool.translation.vector - dh[3].translation.vector).norm();
        let dr = tool.rotation.angle_to(&dh[3].rotation);
        assert!(
            dp <= FK_TOL && dr <= FK_TOL,
            "tool at {qa:?}: {dp:e} m, {dr:e} rad"
        );
        let eq2 = (tool.translation.vector - arm.tool_position(&qa)).norm();
        assert!(eq2 <= FK_TOL, "eq. 2 at {qa:?}: {eq2:e} m");
    }
}

/// Central-difference step. Truncation error h²/6 · |p'''| ≈ 2e-13 for links of
/// 0.1–0.3 m, rounding eps · |p| / h ≈ 1e-10: the sum is far below `FD_TOL`.
const H: f64 = 1e-6;
const FD_TOL: f64 = 1e-8;

/// Jacobian of the world pose of a body point by central differences: linear
/// rows from positions, angular rows from log(R(q + h) R(q − h)ᵀ) / 2h.
fn finite_difference_jacobian(
    model: &ArmModel,
    q: &DVector<f64>,
    pose_of: impl Fn(&DVector<f64>) -> Isometry3<f64>,
) -> Matrix6xX<f64> {
    let mut jac = Matrix6xX::zeros(model.dof());
    for i in 0..model.dof() {
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[i] += H;
        qm[i] -= H;
        let (tp, tm) = (pose_of(&qp), pose_of(&qm));
        let v = (tp.translation.vector - tm.translation.vector) / (2.0 * H);
        let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * H);
        jac.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
        jac.fixed_view_mut::<3, 1>(3, i).copy_from(&w);
    }
    jac
}

fn check_tool_jacobian(model: &ArmModel, seed: u64) {
    let mut rng = SplitMix64::new(seed);
    for _ in 0..200 {
        let q = random_q(model, &mut rng);
        let fd = finite_difference_jacobian(model, &q, |q| tool_pose(model, q));
        let err = (tool_jacobian(model, &q) - &fd).amax();
        assert!(err <= FD_TOL, "{}: at q = {q}: {err:e}", model.name());
    }
}

#[test]
fn tool_jacobian_equals_finite_differences_on_the_spherical_arm() {
    check_tool_jacobian(&spherical_model(), 21);
}

#[test]
fn tool_jacobian_equals_finite_differences_on_a_chain_with_a_prismatic_joint() {
    let model = mixed_model();
    assert!(
        model
            .joints()
            .iter()
            .any(|j| j.kind == armcheck::model::JointKind::Prismatic)
    );
    check_tool_jacobian(&model, 22);
}

#[test]
fn body_point_jacobian_equals_finite_differences_and_ignores_later_joints() {
    let model = mixed_model();
    let n = model.dof();
    let point = Point3::new(0.03, -0.02, 0.05);
    let body = 3; // carried by joints 0, 1, 2
    let mut rng = SplitMix64::new(23);
    let mut poses = vec![Isometry3::identity(); n + 1];
    let mut jac = Matrix6xX::zeros(n);
    for _ in 0..200 {
        let q = random_q(&model, &mut rng);
        body_poses(&model, &q, &mut poses);
        point_jacobian(&model, &poses, body, &point, &mut jac);
        let fd = finite_difference_jacobian(&model, &q, |q| {
            let mut p = vec![Isometry3::identity(); n + 1];
            body_poses(&model, q, &mut p);
            p[body] * Isometry3::translation(point.x, point.y, point.z)
        });
        let err = (&jac - &fd).amax();
        assert!(err <= FD_TOL, "at q = {q}: {err:e}");
        // Joints beyond the body do not move it: exactly zero columns.
        assert_eq!(jac.columns(body, n - body).amax(), 0.0);
    }
}
