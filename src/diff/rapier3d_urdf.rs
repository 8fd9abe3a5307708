//! Rapier's official URDF importer (feature `rapier3d-urdf`, f32 only) as a
//! reader: the crate loads A's file into a multibody, and this module reads
//! back each body's pose at q = 0 and at the sampled q (joint coordinates
//! set, then Rapier's own forward kinematics), its mass properties and its
//! joints.
//!
//! * Loader options: the crate's defaults, except no colliders (so geometry
//!   and meshes play no part) and fixed roots.
//! * The terms M, G and b are those of the rigid bodies Rapier holds,
//!   evaluated in f64 by armcheck's recursive model on a chain rebuilt from
//!   the poses, joint axes and mass properties read back; Rapier's f32 has
//!   no generalized-force API to ask it directly.
//! * A chain body is its defining link plus the links fixed to it, as
//!   armcheck groups them (rigid unions of Rapier's bodies).

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use rapier3d::prelude::{
    ColliderSet, JointAxis, MultibodyJointHandle, MultibodyJointSet, RigidBodyHandle, RigidBodySet,
};
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};

use super::{DiffError, Reading, States, read_urdf};
use crate::model::{ArmModel, Body, Inertial, Joint, JointKind, Limits};

fn pose(p: &rapier3d::math::Pose) -> Isometry3<f64> {
    let t = p.translation;
    let r = p.rotation;
    Isometry3::from_parts(
        Translation3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)),
        UnitQuaternion::from_quaternion(Quaternion::new(
            f64::from(r.w),
            f64::from(r.x),
            f64::from(r.y),
            f64::from(r.z),
        )),
    )
}

/// The loaded multibody and where each chain link and joint went.
struct Loaded {
    bodies: RigidBodySet,
    joints: MultibodyJointSet,
    /// Rapier body of each URDF link still present.
    link_body: HashMap<String, RigidBodyHandle>,
    /// Multibody joint of each chain joint.
    chain: Vec<MultibodyJointHandle>,
    /// Rapier's frame of each chain joint in its parent body (x is the axis).
    frames: Vec<rapier3d::math::Pose>,
    /// The URDF link of that parent body.
    parents: Vec<String>,
    limits: Vec<[f64; 2]>,
}

fn unmatched(what: &'static str, name: &str, source: &str) -> DiffError {
    DiffError::Unmatched {
        what,
        name: name.to_string(),
        mapped: name.to_string(),
        source_b: source.to_string(),
    }
}

fn load(text: &str, model: &ArmModel, source: &str) -> Result<Loaded, DiffError> {
    let options = UrdfLoaderOptions {
        create_colliders_from_collision_shapes: false,
        create_colliders_from_visual_shapes: false,
        make_roots_fixed: true,
        ..UrdfLoaderOptions::default()
    };
    let (robot, urdf) = UrdfRobot::from_str(text, options, Path::new("."))
        .map_err(|e| DiffError::Usage(format!("{source}: rapier3d-urdf refused it: {e}")))?;
    let links: Vec<usize> = robot.links.iter().map(|l| l.urdf_link_index).collect();
    let joint_info: Vec<(usize, rapier3d::math::Pose, [f64; 2], String)> = robot
        .joints
        .iter()
        .map(|j| {
            let parent = urdf.links[robot.links[j.link1].urdf_link_index]
                .name
                .clone();
            let lim = j
                .joint
                .limits(JointAxis::AngX)
                .or_else(|| j.joint.limits(JointAxis::LinX))
                .map_or([f64::NEG_INFINITY, f64::INFINITY], |l| {
                    [f64::from(l.min), f64::from(l.max)]
                });
            (j.urdf_joint_index, j.joint.local_frame1, lim, parent)
        })
        .collect();
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut joints = MultibodyJointSet::new();
    let handles = robot.insert_using_multibody_joints(
        &mut bodies,
        &mut colliders,
        &mut joints,
        UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
    );
    let mut link_body = HashMap::new();
    for (h, &li) in handles.links.iter().zip(&links) {
        if let Some(b) = bodies.get_mut(h.body) {
            b.recompute_mass_properties_from_colliders(&colliders);
        }
        link_body.insert(urdf.links[li].name.clone(), h.body);
    }
    let mut chain = Vec::new();
    let mut frames = Vec::new();
    let mut parents = Vec::new();
    let mut limits = Vec::new();
    for joint in model.joints() {
        let k = joint_info
            .iter()
            .position(|(ji, _, _, _)| urdf.joints[*ji].name == joint.name)
            .ok_or_else(|| unmatched("joint", &joint.name, source))?;
        let handle = handles.joints[k]
            .joint
            .ok_or_else(|| unmatched("joint", &joint.name, source))?;
        chain.push(handle);
        parents.push(joint_info[k].3.clone());
        frames.push(joint_info[k].1);
        limits.push(joint_info[k].2);
    }
    Ok(Loaded {
        bodies,
        joints,
        link_body,
        chain,
        frames,
        parents,
        limits,
    })
}

impl Loaded {
    fn pose_of(&self, link: &str, source: &str) -> Result<Isometry3<f64>, DiffError> {
        let h = self
            .link_body
            .get(link)
            .ok_or_else(|| unmatched("body", link, source))?;
        Ok(pose(self.bodies[*h].position()))
    }

    /// Rigid union, in the world, of the Rapier bodies of `body`'s links.
    fn inertial_of(&self, body: &Body) -> Inertial {
        let mut union = Inertial::zero();
        for name in std::iter::once(&body.name).chain(&body.merged) {
            let Some(h) = self.link_body.get(name) else {
                continue;
            };
            let rb = &self.bodies[*h];
            let props = rb.mass_properties().local_mprops;
            let frame = pose(rb.position());
            let local_inertia = props.reconstruct_inertia_matrix();
            let c = props.local_com;
            // Rebuilt in f32 from a rotation and principal moments, the
            // tensor is symmetric only to about 1e-7; its symmetric part is
            // the tensor (an ArmModel holds symmetric tensors, ArmEdit::build).
            let m = Matrix3::from_fn(|i, j| f64::from(local_inertia.col(j)[i]));
            let m = (m + m.transpose()) / 2.0;
            let part = Inertial {
                mass: f64::from(props.mass()),
                com: Vector3::new(f64::from(c.x), f64::from(c.y), f64::from(c.z)),
                inertia: m,
            };
            union = union.combined(&part.transformed(&frame));
        }
        union
    }

    /// Sets the chain's joint coordinates and runs Rapier's forward kinematics.
    fn set_q(&mut self, q: &[f64]) {
        for (i, &h) in self.chain.iter().enumerate() {
            let Some((multibody, link)) = self.joints.get_mut(h) else {
                continue;
            };
            if let Some(l) = multibody.link_mut(link) {
                let coords = l.joint.coords();
                let locked = l.joint.data.locked_axes;
                let now = if locked.contains(rapier3d::prelude::JointAxesMask::LIN_X) {
                    coords[3]
                } else {
                    coords[0]
                };
                l.joint.apply_displacement(&[q[i] as f32 - now]);
            }
            multibody.forward_kinematics(&self.bodies, false);
            multibody.update_rigid_bodies(&mut self.bodies, false);
        }
    }

    fn damping(&self, i: usize) -> f64 {
        self.joints
            .get(self.chain[i])
            .map_or(f64::NAN, |(multibody, link)| {
                multibody.link(link).map_or(f64::NAN, |l| {
                    f64::from(multibody.damping()[l.assembly_id()])
                })
            })
    }
}

/// rapier3d-urdf's reading of A's URDF `text` (describing `model`).
pub fn read_rapier3d_urdf(
    text: &str,
    model: &ArmModel,
    states: &States,
) -> Result<Reading, DiffError> {
    let source = format!("rapier3d-urdf 0.36:{}", model.source());
    let mut loaded = load(text, model, &source)?;
    let n = model.dof();
    loaded.set_q(&vec![0.0; n]);
    let mut rest = Vec::with_capacity(n + 1);
    rest.push(Isometry3::identity());
    for body in &model.bodies()[1..] {
        rest.push(loaded.pose_of(&body.name, &source)?);
    }
    // The chain Rapier holds, rebuilt in f64 for the recursive terms.
    let mut chain = model.edit();
    for (i, joint) in model.joints().iter().enumerate() {
        let frame = pose(&loaded.frames[i]);
        let parent = loaded.pose_of(&loaded.parents[i], &source)?;
        let axis =
            rest[i + 1].rotation.inverse() * (parent.rotation * (frame.rotation * Vector3::x()));
        let mut read = Joint {
            origin: rest[i].inverse() * rest[i + 1],
            axis: Unit::new_normalize(axis),
            limits: Limits {
                lower: loaded.limits[i][0],
                upper: loaded.limits[i][1],
                ..joint.limits
            },
            damping: loaded.damping(i),
            friction: 0.0,
            kind: joint.kind,
            name: joint.name.clone(),
        };
        if joint.kind == JointKind::Continuous {
            read.limits.lower = f64::NEG_INFINITY;
            read.limits.upper = f64::INFINITY;
        }
        chain = chain.joint(i, |j| *j = read);
    }
    for (i, body) in model.bodies().iter().enumerate().skip(1) {
        let inertial = loaded.inertial_of(body).transformed(&rest[i].inverse());
        chain = chain.body(i, |b| b.inertial = inertial);
    }
    let chain = chain.build()?;
    let mut reading = read_urdf(&chain, &states.states)?;
    reading.source = source.clone();
    // Poses at the sampled q from Rapier's own forward kinematics.
    for (k, (q, _)) in states.states.iter().enumerate() {
        loaded.set_q(q.as_slice());
        for (i, body) in model.bodies()[1..].iter().enumerate() {
            reading.poses[k][i] = loaded.pose_of(&body.name, &source)?;
        }
    }
    Ok(reading)
}
