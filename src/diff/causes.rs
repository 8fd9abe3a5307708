//! The candidate causes of a divergence, each an edit of A's URDF at one
//! body or joint, and the test that keeps a cause only when the edited A
//! agrees with B at that body.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;

use super::{DiffError, NameMap, Reading, States, compare, read_urdf};
use crate::model::{ArmModel, pose_to_isometry};

/// A likely cause of a divergence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cause {
    /// A joint's `rpy` read as intrinsic X-Y-Z instead of URDF's fixed-axis roll-pitch-yaw.
    RpyConvention,
    /// `<inertial><origin rpy>` ignored: the tensor used in the link frame as written.
    InertialRotationDropped,
    /// The joint axis reversed.
    AxisSign,
    /// The joint's zero moved by a constant angle (or length).
    JointZeroOffset,
    /// A link of mass 0 with a nonzero inertia, merged into this body: A adds
    /// its rotational inertia, as the URDF writes it; B drops it (MuJoCo's
    /// importer does, on bolt's feet).
    MasslessInertiaDropped,
    /// A fixed joint merged (or an empty fixed link squeezed out) without its
    /// rotation, or without its whole origin.
    FixedJointMerge,
    /// Joint limits converted between degrees and radians.
    DegreesRadians,
    /// `<dynamics damping>` ignored and the engine's default damping in its
    /// place: [`RAPIER_DEFAULT_DAMPING`] (rapier3d-urdf 0.36 ignores `<dynamics>`).
    DampingDefault,
    /// Another damping than the file's, not an engine default.
    DampingChanged,
    /// Armature (rotor inertia) added on M's diagonal.
    Armature,
    /// None of the above reproduces B (a cause that would only restate the
    /// quantity, such as another mass, is this).
    Unknown,
}

/// The damping Rapier gives every free angular degree of freedom of a
/// multibody joint (rapier3d's `multibody_joint.rs`, `default_damping`).
pub const RAPIER_DEFAULT_DAMPING: f64 = 0.1;

impl Cause {
    /// The causes that can make `quantity` differ, most specific first.
    pub fn candidates(quantity: &str) -> &'static [Cause] {
        use Cause::*;
        match quantity {
            "axis" => &[AxisSign, RpyConvention, FixedJointMerge],
            "limits" => &[DegreesRadians],
            "damping" => &[DampingDefault, DampingChanged],
            "armature" => &[Armature],
            "pose" => &[RpyConvention, JointZeroOffset, FixedJointMerge],
            "com" => &[FixedJointMerge],
            "inertia" => &[
                InertialRotationDropped,
                MasslessInertiaDropped,
                FixedJointMerge,
            ],
            "pose-at-q" => &[AxisSign, JointZeroOffset, RpyConvention],
            _ => &[],
        }
    }
}

fn write_pose(pose: &mut urdf_rs::Pose, iso: &Isometry3<f64>) {
    let (r, p, y) = iso.rotation.euler_angles();
    pose.xyz = urdf_rs::Vec3(iso.translation.vector.into());
    pose.rpy = urdf_rs::Vec3([r, p, y]);
}

/// The URDF joints whose transforms are folded into chain joint `i`'s
/// origin: the fixed joints from body i − 1's links down to joint i, then joint i.
fn path_joints(robot: &urdf_rs::Robot, model: &ArmModel, i: usize) -> Vec<usize> {
    let Some(moving) = robot
        .joints
        .iter()
        .position(|j| j.name == model.joints()[i].name)
    else {
        return Vec::new();
    };
    let parent_body = &model.bodies()[i];
    let mut path = vec![moving];
    let mut link = robot.joints[moving].parent.link.clone();
    while link != parent_body.name && !parent_body.merged.contains(&link) {
        match robot.joints.iter().position(|j| j.child.link == link) {
            Some(k) => {
                path.push(k);
                link = robot.joints[k].parent.link.clone();
            }
            None => break,
        }
    }
    path
}

/// The fixed joints that attach a link merged into `model.bodies[body]`.
fn merged_joints(robot: &urdf_rs::Robot, model: &ArmModel, body: usize) -> Vec<usize> {
    let merged = &model.bodies()[body].merged;
    robot
        .joints
        .iter()
        .enumerate()
        .filter(|(_, j)| merged.contains(&j.child.link))
        .map(|(k, _)| k)
        .collect()
}

fn link_index(robot: &urdf_rs::Robot, name: &str) -> Option<usize> {
    robot.links.iter().position(|l| l.name == name)
}

/// Every edited copy of A's robot that `cause` suggests at chain body `i`.
fn edits(
    cause: Cause,
    robot: &urdf_rs::Robot,
    model: &ArmModel,
    reading_a: &Reading,
    b: &Reading,
    k: usize,
    i: usize,
) -> Vec<urdf_rs::Robot> {
    let joint = &model.joints()[i];
    let Some(jm) = robot.joints.iter().position(|j| j.name == joint.name) else {
        return Vec::new();
    };
    let body = &model.bodies()[i + 1];
    let one = |f: &dyn Fn(&mut urdf_rs::Robot) -> bool| {
        let mut r = robot.clone();
        if f(&mut r) { vec![r] } else { Vec::new() }
    };
    let (ba, bb) = (&reading_a.bodies[i], &b.bodies[k]);
    match cause {
        Cause::RpyConvention => path_joints(robot, model, i)
            .into_iter()
            .filter_map(|jk| {
                let mut r = robot.clone();
                let rpy = r.joints[jk].origin.rpy;
                let intrinsic = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), rpy[0])
                    * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), rpy[1])
                    * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rpy[2]);
                let origin = &mut r.joints[jk].origin;
                let iso = Isometry3::from_parts(
                    Translation3::from(Vector3::from(*origin.xyz)),
                    intrinsic,
                );
                write_pose(origin, &iso);
                (rpy.iter().filter(|v| **v != 0.0).count() >= 2).then_some(r)
            })
            .collect(),
        Cause::InertialRotationDropped => one(&|r| {
            let mut changed = false;
            for name in std::iter::once(&body.name).chain(&body.merged) {
                if let Some(l) = link_index(r, name) {
                    let rpy = &mut r.links[l].inertial.origin.rpy;
                    changed |= rpy.iter().any(|v| *v != 0.0);
                    *rpy = urdf_rs::Vec3([0.0; 3]);
                }
            }
            changed
        }),
        Cause::MasslessInertiaDropped => one(&|r| {
            let mut changed = false;
            for name in std::iter::once(&body.name).chain(&body.merged) {
                if let Some(l) = link_index(r, name) {
                    let inertial = &mut r.links[l].inertial;
                    let i = &mut inertial.inertia;
                    let inertia = [i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz];
                    if inertial.mass.value == 0.0 && inertia.iter().any(|v| *v != 0.0) {
                        *i = urdf_rs::Inertia::default();
                        changed = true;
                    }
                }
            }
            changed
        }),
        Cause::AxisSign => one(&|r| {
            let a = &mut r.joints[jm].axis.xyz;
            *a = urdf_rs::Vec3([-a[0], -a[1], -a[2]]);
            true
        }),
        Cause::JointZeroOffset => {
            let axis = joint.axis.into_inner();
            let delta = if joint.kind.is_rotational() {
                (ba.pose.rotation.inverse() * bb.pose.rotation)
                    .scaled_axis()
                    .dot(&axis)
            } else {
                (ba.pose.rotation.inverse()
                    * (bb.pose.translation.vector - ba.pose.translation.vector))
                    .dot(&axis)
            };
            one(&|r| {
                let origin = &mut r.joints[jm].origin;
                let shifted = pose_to_isometry(origin) * joint.motion(delta);
                write_pose(origin, &shifted);
                delta.abs() > 0.0
            })
        }
        // This body's fixed links, the fixed joints before its joint, and (for
        // the first body) the base's fixed links.
        Cause::FixedJointMerge => merged_joints(robot, model, i + 1)
            .into_iter()
            .chain(path_joints(robot, model, i).into_iter().skip(1))
            .chain(if i == 0 {
                merged_joints(robot, model, 0)
            } else {
                Vec::new()
            })
            .flat_map(|jk| {
                // Merged without its rotation, or without its whole origin.
                let origin = robot.joints[jk].origin.clone();
                let turned = origin.rpy.iter().any(|v| *v != 0.0);
                let moved = turned || origin.xyz.iter().any(|v| *v != 0.0);
                let mut no_rotation = robot.clone();
                no_rotation.joints[jk].origin.rpy = urdf_rs::Vec3([0.0; 3]);
                let mut no_origin = robot.clone();
                no_origin.joints[jk].origin = urdf_rs::Pose::default();
                [turned.then_some(no_rotation), moved.then_some(no_origin)]
            })
            .flatten()
            .collect(),
        Cause::DegreesRadians => [std::f64::consts::PI / 180.0, 180.0 / std::f64::consts::PI]
            .into_iter()
            .filter_map(|scale| {
                let mut r = robot.clone();
                let limit = &mut r.joints[jm].limit;
                limit.lower *= scale;
                limit.upper *= scale;
                (limit.lower != 0.0 || limit.upper != 0.0).then_some(r)
            })
            .collect(),
        Cause::DampingDefault | Cause::DampingChanged => {
            // The file's damping replaced by B's: Rapier's default (within
            // f32 rounding, 1.5e-9 for 0.1), or another value.
            let theirs = b.joints[k].damping;
            let default = (theirs - RAPIER_DEFAULT_DAMPING).abs() <= 1e-6;
            if default != (cause == Cause::DampingDefault) {
                return Vec::new();
            }
            one(&|r| {
                let d = r.joints[jm].dynamics.get_or_insert(urdf_rs::Dynamics {
                    damping: 0.0,
                    friction: 0.0,
                });
                let changed = d.damping != theirs;
                d.damping = theirs;
                changed
            })
        }
        Cause::Armature | Cause::Unknown => Vec::new(),
    }
}

/// Whether `cause`, applied to A at chain body `i` (B's index `order[i]`),
/// makes `quantity` of the divergence at `name` (that body, its joint, or
/// the base) agree with B without making any other of its quantities part.
#[allow(clippy::too_many_arguments)]
pub fn reproduces(
    cause: Cause,
    a: &super::Described,
    reading_a: &Reading,
    b: &Reading,
    order: &[usize],
    (i, name, quantity): (usize, &str, &str),
    states: &States,
    map: &NameMap,
    tol: f64,
) -> Result<bool, DiffError> {
    let differing_at_i = |r: &Reading| -> Result<Vec<&'static str>, DiffError> {
        let report = compare(r, b, map, tol)?;
        Ok(report
            .divergences
            .iter()
            .filter(|d| d.body == *name)
            .map(|d| d.quantity)
            .collect())
    };
    let before = differing_at_i(reading_a)?;
    // The quantity agrees after the edit, and nothing that agreed before parts.
    let agrees_at_i = |edited: &Reading| -> Result<bool, DiffError> {
        let after = differing_at_i(edited)?;
        Ok(!after.contains(&quantity) && after.iter().all(|q| before.contains(q)))
    };
    if cause == Cause::Armature {
        // MuJoCo-style armature: M_B = M_A + diag(armature_B), joint by joint.
        let mut edited = reading_a.clone();
        for (ja, &k) in edited.joints.iter_mut().zip(order) {
            ja.armature = b.joints[k].armature;
        }
        for t in &mut edited.terms {
            for (j, &k) in order.iter().enumerate() {
                t.m[(j, j)] += b.joints[k].armature;
            }
        }
        let report = compare(&edited, b, map, tol)?;
        return Ok(agrees_at_i(&edited)? && report.terms.m.max_rel <= tol);
    }
    for edited in edits(cause, a.urdf.robot(), a.model, reading_a, b, order[i], i) {
        let text =
            urdf_rs::write_to_string(&edited).map_err(|e| DiffError::Usage(e.to_string()))?;
        let Ok(model) = ArmModel::from_urdf_str(&text, a.model.source(), a.options) else {
            continue;
        };
        if model.dof() != a.model.dof() {
            continue;
        }
        if agrees_at_i(&read_urdf(&model, &states.states)?)? {
            return Ok(true);
        }
    }
    Ok(false)
}
