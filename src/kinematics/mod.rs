//! Kinematics of the chain: forward kinematics, the geometric Jacobian, DH
//! frames and a damped least-squares inverse kinematics for any chain.

pub mod dh;
mod jacobian;
mod numerical;

pub use jacobian::{point_jacobian, tool_jacobian};
pub use numerical::{IkError, IkOptions, IkSolution, IkTarget, solve_ik};

use nalgebra::{DVector, Isometry3};

use crate::model::ArmModel;

/// Writes the world pose of every body frame: `poses[0]` is the base,
/// `poses[i + 1]` the body carried by joint `i`. `poses` has `dof + 1` entries.
pub fn body_poses(model: &ArmModel, q: &DVector<f64>, poses: &mut [Isometry3<f64>]) {
    debug_assert_eq!(poses.len(), model.dof() + 1);
    poses[0] = Isometry3::identity();
    for (i, joint) in model.joints().iter().enumerate() {
        poses[i + 1] = poses[i] * joint.transform(q[i]);
    }
}

/// The tool frame at one configuration, as `armcheck fk` reports it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ToolFrame {
    /// The tip link.
    pub tip: String,
    /// Joint positions (chain order).
    pub q: Vec<f64>,
    /// Tool position in the root frame (m).
    pub position: [f64; 3],
    /// Tool orientation in the root frame, rows.
    pub rotation: [[f64; 3]; 3],
}

impl ToolFrame {
    /// Forward kinematics of `model` at `q` (one value per moving joint).
    pub fn at(model: &ArmModel, q: &DVector<f64>) -> Result<Self, crate::model::WrongLength> {
        model.check_len("q", q.len())?;
        let pose = tool_pose(model, q);
        let p = pose.translation.vector;
        Ok(ToolFrame {
            tip: model.tip().to_string(),
            q: q.iter().copied().collect(),
            position: [p.x, p.y, p.z],
            rotation: crate::model::rows3(pose.rotation.to_rotation_matrix().matrix()),
        })
    }
}

/// World pose of the tip (tool) frame.
pub fn tool_pose(model: &ArmModel, q: &DVector<f64>) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    for (joint, &qi) in model.joints().iter().zip(q.iter()) {
        pose *= joint.transform(qi);
    }
    pose * model.tool()
}
