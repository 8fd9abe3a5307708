//! Kinematics of the chain: forward kinematics, the geometric Jacobian, the
//! paper's closed-form inverse kinematics (eqs 3–12) and a damped
//! least-squares inverse kinematics for any chain.

mod closed_form;
mod jacobian;
mod numerical;

pub use closed_form::{Branch, Reach, UnknownBranch, Unreachable, spherical_ik, spherical_ik_all};
pub use jacobian::{point_jacobian, tool_jacobian};
pub use numerical::{IkError, IkOptions, IkSolution, IkTarget, pose_error, solve_ik};

use nalgebra::{DVector, Isometry3};

use crate::model::ArmModel;

/// Writes the world pose of every body frame: `poses[0]` is the base,
/// `poses[i + 1]` the body carried by joint `i`. `poses` has `dof + 1` entries.
pub fn body_poses(model: &ArmModel, q: &DVector<f64>, poses: &mut [Isometry3<f64>]) {
    debug_assert_eq!(poses.len(), model.dof() + 1);
    poses[0] = Isometry3::identity();
    for (i, joint) in model.joints.iter().enumerate() {
        poses[i + 1] = poses[i] * joint.transform(q[i]);
    }
}

/// World pose of the tip (tool) frame.
pub fn tool_pose(model: &ArmModel, q: &DVector<f64>) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    for (joint, &qi) in model.joints.iter().zip(q.iter()) {
        pose *= joint.transform(qi);
    }
    pose * model.tool
}
