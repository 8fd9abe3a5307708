//! MuJoCo's readings (feature `mujoco`): of A's URDF ([`read_mujoco`]) or of
//! an MJCF file B ([`read_mjcf`]); bodies, joints and poses from the
//! compiled model, terms from `mj_fullM` and `qfrc_bias`.
//!
//! MuJoCo's bodies are grouped as armcheck groups links: a chain body (one
//! that a chain joint moves) is summed, as a rigid union, with every body
//! below it that no chain joint moves, so that `fusestatic` (which merges
//! them inside MuJoCo) and an MJCF's welded child bodies change nothing here.

use nalgebra::{DMatrix, DVector, Vector3};

use super::{BodyReading, DiffError, JointReading, NameMap, Reading, StateTerms, States};
use crate::dynamics::Dynamics;
use crate::engine::mujoco::{MujocoArm, MujocoBody, MujocoDynamics, MujocoOptions};
use crate::model::{ArmModel, Inertial, UrdfRobot};

/// MuJoCo's reading of the URDF `urdf` that `model` was read from, through
/// MuJoCo's own importer ([`MujocoArm::from_urdf`]), at `states`.
pub fn read_mujoco(
    urdf: &UrdfRobot,
    model: &ArmModel,
    options: &MujocoOptions,
    states: &States,
) -> Result<Reading, DiffError> {
    let source = format!(
        "mujoco {}:{}",
        crate::engine::mujoco::version(),
        model.source()
    );
    let dynamics = MujocoDynamics::from_arm(MujocoArm::from_urdf(urdf, model, options)?);
    read_compiled(dynamics, source, model, &NameMap::default(), states)
}

/// MuJoCo's reading of the MJCF document `text` (file `file`) as B for A =
/// `model`: A's chain joints are found in it by name (mapped by `map`), it
/// must have no other degree of freedom, and gravity is A's (see
/// [`MujocoArm::from_mjcf`]). The reading lists B's joints and bodies in A's
/// chain order under B's names.
pub fn read_mjcf(
    text: &str,
    file: &str,
    model: &ArmModel,
    states: &States,
    map: &NameMap,
) -> Result<Reading, DiffError> {
    let source = format!("mujoco {}:{file}", crate::engine::mujoco::version());
    let names: Vec<String> = model.joints().iter().map(|j| map.to_b(&j.name)).collect();
    let arm = MujocoArm::from_mjcf(text, file, model, &names)?;
    read_compiled(MujocoDynamics::from_arm(arm), source, model, map, states)
}

/// Index of the chain body that carries body `k`: itself or its nearest
/// ancestor among `chain` (MuJoCo body indices); `None` below the first
/// chain joint (the base).
fn owner(bodies: &[MujocoBody], chain: &[usize], k: usize) -> Option<usize> {
    let mut at = k;
    // A parent precedes its child in MuJoCo's body order, so the walk ends.
    loop {
        if let Some(i) = chain.iter().position(|&c| c == at) {
            return Some(i);
        }
        let parent = bodies[at].parent.as_deref()?;
        at = bodies[..at].iter().rposition(|b| b.name == parent)?;
    }
}

/// The reading of a compiled model whose chain joints are A's, mapped.
fn read_compiled(
    mut dynamics: MujocoDynamics,
    source: String,
    model: &ArmModel,
    map: &NameMap,
    states: &States,
) -> Result<Reading, DiffError> {
    let n = model.dof();
    let rest = dynamics.arm().bodies_at(&vec![0.0; n])?;
    let compiled = dynamics.arm().joints();
    let mut joints = Vec::with_capacity(n);
    let mut chain = Vec::with_capacity(n);
    for joint in model.joints() {
        let name = map.to_b(&joint.name);
        let j = compiled
            .iter()
            .find(|j| j.name == name)
            .ok_or_else(|| DiffError::Unmatched {
                what: "joint",
                name: joint.name.clone(),
                mapped: name.clone(),
                source_b: source.clone(),
            })?;
        let body =
            rest.iter()
                .position(|b| b.name == j.body)
                .ok_or_else(|| DiffError::Unmatched {
                    what: "body",
                    name: joint.name.clone(),
                    mapped: j.body.clone(),
                    source_b: source.clone(),
                })?;
        chain.push(body);
        joints.push(JointReading {
            name,
            axis: (rest[body].pose.rotation * Vector3::from(j.axis)).normalize(),
            limits: j.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]),
            damping: j.damping,
            friction: j.frictionloss,
            armature: j.armature,
        });
    }
    let mut unions = vec![Inertial::zero(); n];
    for (k, b) in rest.iter().enumerate() {
        if let Some(i) = owner(&rest, &chain, k) {
            let part = Inertial {
                mass: b.mass,
                com: b.com.coords,
                inertia: b.inertia,
            };
            unions[i] = unions[i].combined(&part);
        }
    }
    let bodies = chain
        .iter()
        .zip(&unions)
        .map(|(&k, union)| BodyReading {
            name: rest[k].name.clone(),
            pose: rest[k].pose,
            mass: union.mass,
            com: union.com.into(),
            inertia: union.inertia,
        })
        .collect();
    let mut poses = Vec::with_capacity(states.states.len());
    let mut terms = Vec::with_capacity(states.states.len());
    for (q, qd) in &states.states {
        let at = dynamics.arm().bodies_at(q.as_slice())?;
        // The same bodies in the same order at every state.
        poses.push(chain.iter().map(|&k| at[k].pose).collect());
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
        base: "world".to_string(),
        bodies,
        joints,
        poses,
        terms,
    })
}
