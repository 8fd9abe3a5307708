//! MuJoCo's reading of A's URDF (feature `mujoco`): bodies, joints and poses
//! from its compiled model, terms from `mj_fullM` and `qfrc_bias`.
//!
//! MuJoCo's bodies are grouped as armcheck groups links: a chain body is its
//! defining link plus the links fixed to it, summed as rigid unions, so that
//! `fusestatic` (which merges them inside MuJoCo) changes nothing here.

use nalgebra::{DMatrix, DVector, Vector3};

use super::{BodyReading, DiffError, JointReading, Reading, StateTerms, States};
use crate::dynamics::Dynamics;
use crate::engine::mujoco::{MujocoBody, MujocoDynamics, MujocoOptions};
use crate::model::{ArmModel, Inertial};

fn find<'a>(
    bodies: &'a [MujocoBody],
    name: &str,
    source: &str,
) -> Result<&'a MujocoBody, DiffError> {
    bodies
        .iter()
        .find(|b| b.name == name)
        .ok_or_else(|| DiffError::Unmatched {
            what: "body",
            name: name.to_string(),
            mapped: name.to_string(),
            source_b: source.to_string(),
        })
}

/// MuJoCo's reading of `model`'s URDF at `states`.
pub fn read_mujoco(
    model: &ArmModel,
    options: &MujocoOptions,
    states: &States,
) -> Result<Reading, DiffError> {
    let source = format!(
        "mujoco {}:{}",
        crate::engine::mujoco::version(),
        model.source
    );
    let mut dynamics = MujocoDynamics::new(model, options)?;
    let n = model.dof();
    let rest = dynamics.arm().bodies_at(&vec![0.0; n])?;
    let mut bodies = Vec::with_capacity(n);
    for body in &model.bodies[1..] {
        let main = find(&rest, &body.name, &source)?;
        let mut union = Inertial::zero();
        for b in rest
            .iter()
            .filter(|b| b.name == body.name || body.merged.contains(&b.name))
        {
            let part = Inertial {
                mass: b.mass,
                com: b.com.coords,
                inertia: b.inertia,
            };
            union = union.combined(&part);
        }
        bodies.push(BodyReading {
            name: body.name.clone(),
            pose: main.pose,
            mass: union.mass,
            com: union.com.into(),
            inertia: union.inertia,
        });
    }
    let compiled = dynamics.arm().joints();
    let mut joints = Vec::with_capacity(n);
    for joint in &model.joints {
        let j = compiled
            .iter()
            .find(|j| j.name == joint.name)
            .ok_or_else(|| DiffError::Unmatched {
                what: "joint",
                name: joint.name.clone(),
                mapped: joint.name.clone(),
                source_b: source.clone(),
            })?;
        let frame = find(&rest, &j.body, &source)?;
        joints.push(JointReading {
            name: joint.name.clone(),
            axis: (frame.pose.rotation * Vector3::from(j.axis)).normalize(),
            limits: j.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]),
            damping: j.damping,
            friction: j.frictionloss,
            armature: j.armature,
        });
    }
    let mut poses = Vec::with_capacity(states.states.len());
    let mut terms = Vec::with_capacity(states.states.len());
    for (q, qd) in &states.states {
        let at = dynamics.arm().bodies_at(q.as_slice())?;
        poses.push(
            model.bodies[1..]
                .iter()
                .map(|b| find(&at, &b.name, &source).map(|m| m.pose))
                .collect::<Result<Vec<_>, _>>()?,
        );
        let mut t = StateTerms {
            m: DMatrix::zeros(n, n),
            g: DVector::zeros(n),
            b: DVector::zeros(n),
        };
        dynamics.mass_matrix(q, &mut t.m)?;
        dynamics.gravity(q, &mut t.g)?;
        dynamics.bias(q, qd, &mut t.b)?;
        terms.push(t);
    }
    Ok(Reading {
        source,
        bodies,
        joints,
        poses,
        terms,
    })
}
