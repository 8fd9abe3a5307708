//! The model's bodies and joints in spatial algebra: the constructors of
//! [`RigidInertia`] and [`JointMotion`] from model types (here, so that
//! `spatial` depends on nothing of the crate).

use crate::spatial::{JointMotion, RigidInertia, Transform};

use super::{Inertial, Joint, JointKind};

impl RigidInertia {
    /// The spatial inertia of a body whose mass properties are `inertial`
    /// (mass, centre of mass and inertia about it, all in this frame).
    pub fn from_inertial(inertial: &Inertial) -> Self {
        RigidInertia {
            mass: inertial.mass,
            first_moment: inertial.com * inertial.mass,
            rotational: inertial.inertia_about_origin(),
        }
    }
}

impl JointMotion {
    /// From a chain joint of the model.
    pub fn from_joint(joint: &Joint) -> Self {
        JointMotion::new(
            joint.kind != JointKind::Prismatic,
            joint.axis.into_inner(),
            Transform::from_pose(&joint.origin),
        )
    }
}
