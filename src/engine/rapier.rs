//! The arm as a Rapier (`rapier3d-f64`) reduced-coordinate multibody, built
//! from the same [`ArmModel`] as every analytic model.
//!
//! * `bodies[0]` becomes a fixed root body; `bodies[i + 1]` a dynamic body with
//!   exactly the URDF mass, centre of mass and inertia (principal moments and
//!   principal axes from an eigen-decomposition). There are no colliders, so
//!   nothing else adds mass and nothing can touch.
//! * Joint `i` is a multibody joint whose parent frame is `Joint::origin`
//!   turned so that its x axis is `Joint::axis`, and whose child frame is the
//!   same turn in the child body: the child body frame is the joint frame at
//!   q = 0, and Rapier's coordinate is the URDF joint position.
//! * Joint torques are equal and opposite body torques about the world joint
//!   axis (+τ on the child, −τ on the parent); prismatic forces are equal and
//!   opposite forces along the axis with one line of action. They are reset
//!   before every step (Rapier keeps user forces between steps).
//! * Rapier's default joint damping (0.1 per angular DoF) is replaced by the
//!   URDF's `<dynamics damping>`; sleeping, self-contacts and joint contacts are
//!   off; gravity is `model.gravity`.
//!
//! Rapier's time stepping is first order: a step of length `dt` is
//! `solver_iterations` substeps of semi-implicit Euler.
//!
//! Accuracy of the dynamics terms: Rapier keeps each body's inverse principal
//! moments, rotates them into the world and inverts that tensor by cofactors,
//! which loses accuracy as κ²·ε in the inertia's condition number κ. On
//! well-conditioned arms M(q) and q̈ agree with the analytic models to
//! ~1e-14 and ~1e-11; the paper's rods (polar moment 1e-9 kg·m², κ ≈ 5e6)
//! leave ~1e-5 relative on M and ~1e-4 on q̈ (see `tests/engine.rs`).

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::prelude::{
    GenericJointBuilder, JointAxesMask, JointAxis, MassProperties, MultibodyJointHandle,
    PhysicsWorld, RigidBodyBuilder, RigidBodyHandle,
};
use thiserror::Error;

use crate::model::{ArmModel, Inertial, JointKind, WrongLength, check_len};

/// Why the multibody could not be built or driven.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum EngineError {
    /// Rapier refused to attach a joint.
    #[error("Rapier refused joint '{joint}' between links '{parent}' and '{child}'")]
    JointRejected {
        /// The joint.
        joint: String,
        /// The parent link.
        parent: String,
        /// The child link.
        child: String,
    },
    /// A link's mass properties are not finite or not positive.
    #[error("link '{link}': {reason}")]
    BadMassProperties {
        /// The link.
        link: String,
        /// Why.
        reason: String,
    },
    /// A state or torque vector of the wrong length.
    #[error(transparent)]
    WrongLength(#[from] WrongLength),
    /// The model has no moving joint to build a multibody from.
    #[error("model '{model}' has no moving joint")]
    NoMovingJoint {
        /// The model.
        model: String,
    },
    /// The solver iteration count must be at least one.
    #[error("solver_iterations must be at least 1")]
    NoSolverIterations,
}

/// How the multibody is built and stepped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineOptions {
    /// Enforce the URDF position limits as joint-limit constraints (off by
    /// default: the analytic models have no limits).
    pub joint_limits: bool,
    /// Rapier solver iterations per step; each is one substep of `dt / n`.
    pub solver_iterations: usize,
    /// Apply the URDF joint damping (on by default); off gives the rigid-body
    /// terms alone.
    pub joint_damping: bool,
}

impl Default for EngineOptions {
    fn default() -> Self {
        EngineOptions {
            joint_limits: false,
            solver_iterations: 1,
            joint_damping: true,
        }
    }
}

/// What the engine needs to know about one moving joint.
#[derive(Debug, Clone, Copy)]
struct JointInfo {
    kind: JointKind,
    /// Unit axis in the child body frame (the same as in the joint frame).
    axis: Vector,
    /// Link id of the child body inside the multibody; the parent is `link - 1`.
    link: usize,
}

/// The arm as a Rapier multibody with its world, in URDF joint coordinates.
pub struct RapierArm {
    world: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    /// Centre of mass of each body in its own frame.
    local_coms: Vec<Vector>,
    joints: Vec<JointInfo>,
    handle: MultibodyJointHandle,
    options: EngineOptions,
}

impl RapierArm {
    /// Builds the multibody of `model` (see the module docs for the mapping).
    pub fn new(model: &ArmModel, options: EngineOptions) -> Result<Self, EngineError> {
        if options.solver_iterations == 0 {
            return Err(EngineError::NoSolverIterations);
        }
        let mut world = PhysicsWorld::new();
        world.gravity = to_vector(&model.gravity());
        world.integration_parameters.num_solver_iterations = options.solver_iterations;

        let mut bodies = Vec::with_capacity(model.bodies().len());
        let mut local_coms = Vec::with_capacity(model.bodies().len());
        for (i, body) in model.bodies().iter().enumerate() {
            let builder = if i == 0 {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic()
                    .additional_mass_properties(mass_properties(&body.name, &body.inertial)?)
            };
            let handle = world.bodies.insert(builder.can_sleep(false));
            world.bodies[handle].recompute_mass_properties_from_colliders(&world.colliders);
            bodies.push(handle);
            local_coms.push(to_vector(&body.inertial.com));
        }

        let mut joints = Vec::with_capacity(model.dof());
        let mut handle = None;
        for (i, joint) in model.joints().iter().enumerate() {
            let axis = to_vector(&joint.axis);
            let turn = Rotation::from_rotation_arc(Vector::X, axis);
            let (locked, free) = match joint.kind {
                JointKind::Prismatic => (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX),
                _ => (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX),
            };
            let mut builder = GenericJointBuilder::new(locked)
                .local_frame1(to_pose(&joint.origin) * Pose::from_rotation(turn))
                .local_frame2(Pose::from_rotation(turn))
                .contacts_enabled(false);
            let limits = joint.limits;
            if options.joint_limits && limits.lower.is_finite() && limits.upper.is_finite() {
                builder = builder.limits(free, [limits.lower, limits.upper]);
            }
            let inserted = world
                .multibody_joints
                .insert(bodies[i], bodies[i + 1], builder.build(), true)
                .ok_or_else(|| EngineError::JointRejected {
                    joint: joint.name.clone(),
                    parent: model.bodies()[i].name.clone(),
                    child: model.bodies()[i + 1].name.clone(),
                })?;
            let link = world
                .multibody_joints
                .rigid_body_link(bodies[i + 1])
                .expect("a body just attached by a joint is a multibody link")
                .id;
            joints.push(JointInfo {
                kind: joint.kind,
                axis,
                link,
            });
            handle = Some(inserted);
        }
        let handle = handle.ok_or_else(|| EngineError::NoMovingJoint {
            model: model.name().to_string(),
        })?;

        let mut arm = RapierArm {
            world,
            bodies,
            local_coms,
            joints,
            handle,
            options,
        };
        let damping: Vec<f64> = model
            .joints()
            .iter()
            .map(|j| {
                if options.joint_damping {
                    j.damping
                } else {
                    0.0
                }
            })
            .collect();
        {
            let (multibody, _) = arm.multibody_mut();
            multibody.set_self_contacts_enabled(false);
        }
        // The fixed root's 6 DoF disappear only at the first forward kinematics.
        arm.update_kinematics();
        let (multibody, _) = arm.multibody_mut();
        multibody.damping_mut().copy_from_slice(&damping);
        Ok(arm)
    }

    /// Number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The options the arm was built with.
    pub fn options(&self) -> &EngineOptions {
        &self.options
    }

    /// The Rapier world (bodies, multibody, pipeline), for direct use.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// The Rapier world, mutable: changes made here bypass the joint mapping.
    pub fn world_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.world
    }

    /// The rigid bodies: `[i]` carries `ArmModel::bodies[i]`.
    pub fn body_handles(&self) -> &[RigidBodyHandle] {
        &self.bodies
    }

    /// Sets the gravity vector (m/s²) in the root frame.
    pub fn set_gravity(&mut self, gravity: &Vector3<f64>) {
        self.world.gravity = to_vector(gravity);
    }

    /// Writes the joint positions and velocities (URDF convention, chain order).
    pub fn read_state(&self, q: &mut DVector<f64>, qd: &mut DVector<f64>) {
        let (multibody, _) = self
            .world
            .multibody_joints
            .get(self.handle)
            .expect("the arm's multibody exists for the arm's lifetime");
        let velocity = multibody.generalized_velocity();
        for (i, info) in self.joints.iter().enumerate() {
            let link = multibody.link(info.link).expect("link ids are fixed");
            q[i] = link.joint().coords()[coordinate(info.kind)];
            qd[i] = velocity[link.assembly_id()];
        }
    }

    /// Puts the arm at (q, q̇), then runs the forward kinematics and moves the
    /// rigid bodies there, so that poses, Jacobians and world inertias match.
    pub fn write_state(&mut self, q: &DVector<f64>, qd: &DVector<f64>) -> Result<(), EngineError> {
        self.check_len("q", q.len())?;
        self.check_len("qd", qd.len())?;
        let (multibody, _) = self
            .world
            .multibody_joints
            .get_mut(self.handle)
            .expect("the arm's multibody exists for the arm's lifetime");
        for (i, info) in self.joints.iter().enumerate() {
            let link = multibody.link_mut(info.link).expect("link ids are fixed");
            let now = link.joint.coords()[coordinate(info.kind)];
            link.joint.apply_displacement(&[q[i] - now]);
            let dof = link.assembly_id();
            multibody.generalized_velocity_mut()[dof] = qd[i];
        }
        self.update_kinematics();
        Ok(())
    }

    /// Replaces the joint torques (forces for prismatic joints) applied during
    /// the next steps: +τ about the world axis on the child, −τ on the parent.
    pub fn apply_joint_torques(&mut self, tau: &DVector<f64>) -> Result<(), EngineError> {
        self.check_len("tau", tau.len())?;
        for &handle in &self.bodies {
            let body = &mut self.world.bodies[handle];
            body.reset_forces(false);
            body.reset_torques(false);
        }
        let (multibody, _) = self
            .world
            .multibody_joints
            .get(self.handle)
            .expect("the arm's multibody exists for the arm's lifetime");
        for (i, info) in self.joints.iter().enumerate() {
            let child = multibody.link(info.link).expect("link ids are fixed");
            let parent = multibody.link(info.link - 1).expect("link ids are fixed");
            let axis = child.local_to_world().rotation * info.axis * tau[i];
            match info.kind {
                JointKind::Prismatic => {
                    // One line of action through the child's centre of mass, so
                    // that the pair does no work on the joints before this one.
                    let point = child.local_to_world() * self.local_coms[i + 1];
                    let parent_com = parent.local_to_world() * self.local_coms[i];
                    self.world.bodies[self.bodies[i + 1]].add_force(axis, false);
                    let parent_body = &mut self.world.bodies[self.bodies[i]];
                    parent_body.add_force(-axis, false);
                    parent_body.add_torque((point - parent_com).cross(-axis), false);
                }
                _ => {
                    self.world.bodies[self.bodies[i + 1]].add_torque(axis, false);
                    self.world.bodies[self.bodies[i]].add_torque(-axis, false);
                }
            }
        }
        Ok(())
    }

    /// Advances the world by `dt` seconds with the torques last applied.
    pub fn step(&mut self, dt: f64) {
        self.world.integration_parameters.dt = dt;
        self.world.step();
    }

    /// Writes Rapier's joint-space mass matrix M(q) at the current state.
    ///
    /// Calls `Multibody::dof_inverse_inertia`, which reruns the forward
    /// kinematics and assembles the augmented mass matrix with dt = 0 (so
    /// without the dt·damping diagonal), then rebuilds M = P⁻¹ L U from the LU
    /// factors `Multibody::inv_augmented_mass` keeps.
    pub fn mass_matrix(&mut self, m: &mut DMatrix<f64>) {
        let world = &mut self.world;
        let (multibody, _) = world
            .multibody_joints
            .get_mut(self.handle)
            .expect("the arm's multibody exists for the arm's lifetime");
        multibody.dof_inverse_inertia(&world.bodies);
        let lu = multibody.inv_augmented_mass();
        let mut product = lu.l() * lu.u();
        lu.p().inv_permute_rows(&mut product);
        for (i, a) in self.joints.iter().enumerate() {
            let row = multibody
                .link(a.link)
                .expect("link ids are fixed")
                .assembly_id();
            for (j, b) in self.joints.iter().enumerate() {
                let col = multibody
                    .link(b.link)
                    .expect("link ids are fixed")
                    .assembly_id();
                m[(i, j)] = product[(row, col)];
            }
        }
    }

    /// Writes the joint accelerations Rapier computed in the last step
    /// (`Multibody::generalized_acceleration`, at the start of its last substep).
    pub fn read_accelerations(&self, qdd: &mut DVector<f64>) {
        let (multibody, _) = self
            .world
            .multibody_joints
            .get(self.handle)
            .expect("the arm's multibody exists for the arm's lifetime");
        let acceleration = multibody.generalized_acceleration();
        for (i, info) in self.joints.iter().enumerate() {
            let link = multibody.link(info.link).expect("link ids are fixed");
            qdd[i] = acceleration[link.assembly_id()];
        }
    }

    /// True when Rapier quarantined a body for a non-finite state in the last step.
    pub fn quarantined(&self) -> bool {
        !self.world.quarantine().is_empty()
    }

    fn multibody_mut(&mut self) -> (&mut rapier3d_f64::prelude::Multibody, usize) {
        self.world
            .multibody_joints
            .get_mut(self.handle)
            .expect("the arm's multibody exists for the arm's lifetime")
    }

    fn update_kinematics(&mut self) {
        let world = &mut self.world;
        let (multibody, _) = world
            .multibody_joints
            .get_mut(self.handle)
            .expect("the arm's multibody exists for the arm's lifetime");
        multibody.forward_kinematics(&world.bodies, false);
        multibody.update_rigid_bodies(&mut world.bodies, true);
    }

    fn check_len(&self, what: &'static str, got: usize) -> Result<(), EngineError> {
        Ok(check_len(what, got, self.dof())?)
    }
}

/// Index of a joint's free coordinate in Rapier's 6-vector of joint coordinates.
fn coordinate(kind: JointKind) -> usize {
    match kind {
        JointKind::Prismatic => JointAxis::LinX as usize,
        _ => JointAxis::AngX as usize,
    }
}

/// Rapier mass properties from a URDF inertial: principal moments and the
/// principal-axes frame (a proper rotation) from the symmetric eigen-decomposition.
fn mass_properties(link: &str, inertial: &Inertial) -> Result<MassProperties, EngineError> {
    let bad = |reason: String| EngineError::BadMassProperties {
        link: link.to_string(),
        reason,
    };
    if !(inertial.mass > 0.0 && inertial.mass.is_finite()) {
        return Err(bad(format!("mass {} kg is not positive", inertial.mass)));
    }
    let eigen = inertial.inertia.symmetric_eigen();
    let mut axes: Matrix3<f64> = eigen.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    let moments = eigen.eigenvalues;
    if !moments.iter().all(|m| *m > 0.0 && m.is_finite()) {
        return Err(bad(format!(
            "principal moments {moments:?} are not all positive"
        )));
    }
    let frame = UnitQuaternion::from_matrix(&axes);
    Ok(MassProperties::with_principal_inertia_frame(
        to_vector(&inertial.com),
        inertial.mass,
        Vector::new(moments[0], moments[1], moments[2]),
        to_rotation(&frame),
    ))
}

fn to_vector(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

fn to_rotation(r: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(r.i, r.j, r.k, r.w)
}

fn to_pose(p: &Isometry3<f64>) -> Pose {
    Pose::from_parts(to_vector(&p.translation.vector), to_rotation(&p.rotation))
}
