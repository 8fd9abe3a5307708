//! The geometric Jacobian: world-frame linear and angular velocity of a point
//! of a body per unit joint velocity.

use nalgebra::{DVector, Isometry3, Matrix6xX, Point3, Vector3};

use super::body_poses;
use crate::model::{ArmModel, JointKind};

/// Writes into `jac` (6 × dof) the geometric Jacobian of the point `point`
/// (given in body `body`'s frame) of body `body` (`0` is the base, `i + 1` the
/// body carried by joint `i`), from the world body poses `poses` of
/// [`body_poses`]. Rows are `[linear; angular]` in world axes; column `i` is
/// `(zᵢ × (p − oᵢ), zᵢ)` for a rotational joint and `(zᵢ, 0)` for a prismatic
/// one, with `zᵢ` the world joint axis and `oᵢ` a point on it. Joints that do
/// not carry the body give zero columns. Does not allocate.
pub fn point_jacobian(
    model: &ArmModel,
    poses: &[Isometry3<f64>],
    body: usize,
    point: &Point3<f64>,
    jac: &mut Matrix6xX<f64>,
) {
    debug_assert_eq!(poses.len(), model.dof() + 1);
    debug_assert_eq!(jac.ncols(), model.dof());
    let p = (poses[body] * point).coords;
    jac.fill(0.0);
    for (i, joint) in model.joints().iter().enumerate().take(body) {
        // The child frame's origin lies on the axis, and the joint's motion keeps the axis fixed.
        let child = &poses[i + 1];
        let z = child.rotation * joint.axis.into_inner();
        let (linear, angular) = match joint.kind {
            JointKind::Prismatic => (z, Vector3::zeros()),
            _ => (z.cross(&(p - child.translation.vector)), z),
        };
        jac.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
        jac.fixed_view_mut::<3, 1>(3, i).copy_from(&angular);
    }
}

/// The geometric Jacobian (6 × dof, `[linear; angular]`, world axes) of the
/// tool frame at `q`. Allocates; use [`body_poses`] and [`point_jacobian`]
/// with reused buffers in loops.
pub fn tool_jacobian(model: &ArmModel, q: &DVector<f64>) -> Matrix6xX<f64> {
    let n = model.dof();
    let mut poses = vec![Isometry3::identity(); n + 1];
    body_poses(model, q, &mut poses);
    let mut jac = Matrix6xX::zeros(n);
    let tool_point = Point3::from(model.tool().translation.vector);
    point_jacobian(model, &poses, n, &tool_point, &mut jac);
    jac
}
