//! What `armcheck info` shows: the chain, its joints and bodies, in SI units.

use nalgebra::{Isometry3, Matrix3, Vector3};
use serde::Serialize;

use crate::model::{ArmModel, JointKind};

/// A number that JSON can carry: `None` for ±∞ (no limit).
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Rows of a 3×3 matrix.
pub(crate) fn rows3(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)]])
}

fn array3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// An origin as position and fixed-axis roll, pitch, yaw (rad).
#[derive(Debug, Clone, Serialize)]
pub struct Pose {
    /// Position (m).
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    pub rpy: [f64; 3],
}

impl From<&Isometry3<f64>> for Pose {
    fn from(pose: &Isometry3<f64>) -> Self {
        let (r, p, y) = pose.rotation.euler_angles();
        Pose {
            xyz: array3(&pose.translation.vector),
            rpy: [r, p, y],
        }
    }
}

/// One moving joint.
#[derive(Debug, Clone, Serialize)]
pub struct JointSummary {
    /// URDF name.
    pub name: String,
    /// revolute, continuous or prismatic.
    pub kind: JointKind,
    /// The joint frame in the previous body's frame (fixed joints folded in).
    pub origin: Pose,
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    /// Position limits (null: none).
    pub lower: Option<f64>,
    /// See `lower`.
    pub upper: Option<f64>,
    /// Velocity limit (null: none).
    pub velocity_limit: Option<f64>,
    /// Effort limit (null: none).
    pub effort_limit: Option<f64>,
    /// Viscous damping.
    pub damping: f64,
    /// Coulomb friction (reported, not simulated).
    pub friction: f64,
}

/// One rigid body of the chain.
#[derive(Debug, Clone, Serialize)]
pub struct LinkSummary {
    /// The URDF link defining the body frame.
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: [f64; 3],
    /// Inertia about the centre of mass, body axes (kg·m²), rows.
    pub inertia: [[f64; 3]; 3],
    /// URDF links merged into this body.
    pub merged: Vec<String>,
}

/// The whole arm as `info` reports it.
#[derive(Debug, Clone, Serialize)]
pub struct ArmSummary {
    /// Robot name.
    pub name: String,
    /// The URDF.
    pub source: String,
    /// Root link.
    pub root: String,
    /// Tip link.
    pub tip: String,
    /// Number of moving joints.
    pub dof: usize,
    /// Gravity (m/s²).
    pub gravity: [f64; 3],
    /// Moving joints, root first.
    pub joints: Vec<JointSummary>,
    /// Base and moving bodies.
    pub links: Vec<LinkSummary>,
    /// The tip frame in the last body's frame.
    pub tool: Pose,
    /// Moving mass (kg).
    pub moving_mass: f64,
    /// What was ignored or assumed.
    pub warnings: Vec<String>,
}

impl ArmSummary {
    /// Summarises a model.
    pub fn new(model: &ArmModel) -> Self {
        ArmSummary {
            name: model.name.clone(),
            source: model.source.clone(),
            root: model.bodies[0].name.clone(),
            tip: model.tip.clone(),
            dof: model.dof(),
            gravity: array3(&model.gravity),
            joints: model
                .joints
                .iter()
                .map(|j| JointSummary {
                    name: j.name.clone(),
                    kind: j.kind,
                    origin: Pose::from(&j.origin),
                    axis: array3(&j.axis),
                    lower: finite(j.limits.lower),
                    upper: finite(j.limits.upper),
                    velocity_limit: finite(j.limits.velocity),
                    effort_limit: finite(j.limits.effort),
                    damping: j.damping,
                    friction: j.friction,
                })
                .collect(),
            links: model
                .bodies
                .iter()
                .map(|b| LinkSummary {
                    name: b.name.clone(),
                    mass: b.inertial.mass,
                    com: array3(&b.inertial.com),
                    inertia: rows3(&b.inertial.inertia),
                    merged: b.merged.clone(),
                })
                .collect(),
            tool: Pose::from(&model.tool),
            moving_mass: model.moving_mass(),
            warnings: model.warnings.clone(),
        }
    }
}
