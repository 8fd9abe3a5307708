//! Recursive rigid-body algorithms over spatial algebra, Pinocchio-style: a
//! constant [`Chain`] built once from the [`ArmModel`], a mutable
//! [`Workspace`] preallocated for it, and free functions over
//! (chain, workspace, q, q̇, q̈) with a forward and a backward pass that read
//! like Featherstone's *Rigid Body Dynamics Algorithms* (RNEA §5.3, CRBA §6.2,
//! ABA §7.3) and spatial_v2 (`ID.m`, `HandC.m`, `FDab.m`).
//!
//! Body `i` (0-based) is carried by joint `i`; its parent is body `i − 1`, or
//! the fixed base for `i = 0`. Quantities live in each body's own frame.
//! Gravity enters as a fictitious base acceleration `a₀ = −g`.
//!
//! The terms are rigid-body only: joint damping and friction from the URDF are
//! not part of M, C or G here; plants apply them.
//!
//! The free functions `debug_assert` the vector sizes; [`Recursive`] checks
//! them and returns an error.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Vector3};

use crate::dynamics::derivatives::{self, DerivativesWorkspace};
use crate::dynamics::gravity::gravity_jacobian;
use crate::dynamics::mdh::{MdhFrames, MdhStep};
use crate::dynamics::{Dynamics, DynamicsError};
use crate::model::ArmModel;
use crate::spatial::{ArticulatedInertia, Force, JointMotion, Motion, RigidInertia, Transform};

/// The arm in spatial form: what the algorithms read and never change
/// (built once by [`Chain::new`]; its parts are read-only).
#[derive(Debug, Clone)]
pub struct Chain {
    /// Joint `i`: its origin in body `i − 1` and its motion subspace.
    joints: Vec<JointMotion>,
    /// Body `i`'s spatial inertia in its own frame.
    inertias: Vec<RigidInertia>,
    /// Gravity in the base frame (m/s²).
    gravity: Vector3<f64>,
    /// The mass of bodies `i..n`, carried by joint `i` (kg).
    subtree_mass: Vec<f64>,
    /// The chain in modified Denavit–Hartenberg frames, where its geometry
    /// gives them (CRBA).
    mdh: Option<MdhFrames>,
}

impl Chain {
    /// The chain of `model` (the fixed base's own mass plays no part).
    pub fn new(model: &ArmModel) -> Self {
        let inertias: Vec<RigidInertia> = model.bodies()[1..]
            .iter()
            .map(|b| RigidInertia::from_inertial(&b.inertial))
            .collect();
        let mut subtree_mass: Vec<f64> = inertias
            .iter()
            .rev()
            .scan(0.0, |sum, inertia| {
                *sum += inertia.mass;
                Some(*sum)
            })
            .collect();
        subtree_mass.reverse();
        Chain {
            joints: model.joints().iter().map(JointMotion::from_joint).collect(),
            inertias,
            gravity: model.gravity(),
            subtree_mass,
            mdh: MdhFrames::new(model),
        }
    }

    /// Number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Joint `i`: its origin in body `i − 1` and its motion subspace.
    pub(crate) fn joints(&self) -> &[JointMotion] {
        &self.joints
    }

    /// Gravity in the base frame (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The chain in modified Denavit–Hartenberg frames, unless its geometry
    /// does not give them to 1e-12 ([`MdhFrames::new`]); the kernel tests ask.
    #[cfg(test)]
    pub(crate) fn mdh(&self) -> Option<&MdhFrames> {
        self.mdh.as_ref()
    }

    /// The base acceleration that stands for gravity: `a₀ = [0; −g]`.
    pub(crate) fn gravity_acceleration(&self) -> Motion {
        Motion::new(Vector3::zeros(), -self.gravity)
    }
}

/// Scratch space for the algorithms, one entry per body.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// `ⁱX_{i−1}`: parent-to-body transforms.
    pub(crate) x: Vec<Transform>,
    /// Body velocities vᵢ.
    pub(crate) v: Vec<Motion>,
    /// Body accelerations aᵢ (including the fictitious −g).
    pub(crate) a: Vec<Motion>,
    /// Velocity-product accelerations cᵢ = vᵢ × Sᵢ q̇ᵢ (ABA).
    pub(crate) c: Vec<Motion>,
    /// Body forces fᵢ (RNEA) and articulated bias forces pᴬᵢ (ABA).
    pub(crate) f: Vec<Force>,
    /// Articulated-body inertias (ABA).
    pub(crate) articulated: Vec<ArticulatedInertia>,
    /// Uᵢ = Iᴬᵢ Sᵢ (ABA).
    pub(crate) u: Vec<Force>,
    /// Dᵢ = Sᵢᵀ Uᵢ (ABA).
    pub(crate) d: Vec<f64>,
    /// uᵢ = τᵢ − Sᵢᵀ pᴬᵢ (ABA).
    pub(crate) joint_force: Vec<f64>,
    /// `ⁱX_0`: base-to-body transforms (forward kinematics, CRBA, Coriolis matrix).
    pub(crate) world: Vec<Transform>,
    /// Joint subspaces Sᵢ in base coordinates (CRBA, Coriolis matrix).
    pub(crate) s_world: Vec<Motion>,
    /// Body velocities in base coordinates (Coriolis matrix).
    pub(crate) v_world: Vec<Motion>,
    /// Body inertias in base coordinates ([`to_base`]).
    pub(crate) inertia_world: Vec<RigidInertia>,
    /// Poses of MDH frame i in frame i − 1 (CRBA).
    pub(crate) mdh_steps: Vec<MdhStep>,
}

impl Workspace {
    /// Scratch space sized for `chain`.
    pub fn new(chain: &Chain) -> Self {
        let n = chain.dof();
        let zero_inertia = RigidInertia {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            rotational: nalgebra::Matrix3::zeros(),
        };
        Workspace {
            x: vec![Transform::identity(); n],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            c: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            articulated: vec![ArticulatedInertia::from_rigid(&zero_inertia); n],
            u: vec![Force::zero(); n],
            d: vec![0.0; n],
            joint_force: vec![0.0; n],
            world: vec![Transform::identity(); n],
            s_world: vec![Motion::zero(); n],
            v_world: vec![Motion::zero(); n],
            inertia_world: vec![zero_inertia; n],
            mdh_steps: vec![MdhStep::default(); n],
        }
    }
}

/// Inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + G(q) (RNEA, gravity from the chain).
pub fn rnea(
    chain: &Chain,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
    tau: &mut DVector<f64>,
) {
    newton_euler(
        chain,
        ws,
        q,
        qd,
        Some(qdd),
        chain.gravity_acceleration(),
        tau,
    );
}

/// The bias b = C(q, q̇) q̇ = RNEA(q, q̇, 0) − G(q): RNEA without gravity.
pub fn bias(
    chain: &Chain,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    b: &mut DVector<f64>,
) {
    newton_euler(chain, ws, q, qd, None, Motion::zero(), b);
}

/// The nonlinear effects C(q, q̇) q̇ + G(q) = RNEA(q, q̇, 0) (Pinocchio's
/// `nonLinearEffects`).
pub fn nonlinear_effects(
    chain: &Chain,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    out: &mut DVector<f64>,
) {
    newton_euler(chain, ws, q, qd, None, chain.gravity_acceleration(), out);
}

/// RNEA from a base acceleration `a0`; `qdd = None` means q̈ = 0.
fn newton_euler(
    chain: &Chain,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: Option<&DVector<f64>>,
    a0: Motion,
    tau: &mut DVector<f64>,
) {
    let n = chain.dof();
    debug_assert!(q.len() == n && qd.len() == n && tau.len() == n);
    for (i, joint) in chain.joints.iter().enumerate() {
        let x = joint.transform(q[i]);
        let vj = joint.velocity(qd[i]);
        let (v_parent, a_parent) = if i == 0 {
            (Motion::zero(), a0)
        } else {
            (ws.v[i - 1], ws.a[i - 1])
        };
        let v = x.apply_motion(&v_parent) + vj;
        let mut a = x.apply_motion(&a_parent) + v.cross_motion(&vj);
        if let Some(qdd) = qdd {
            a += joint.velocity(qdd[i]);
        }
        let inertia = &chain.inertias[i];
        ws.f[i] = inertia.apply(&a) + v.cross_force(&inertia.apply(&v));
        ws.x[i] = x;
        ws.v[i] = v;
        ws.a[i] = a;
    }
    backward_forces(chain, ws, tau);
}

/// τᵢ = Sᵢᵀ fᵢ, then fᵢ₋₁ += ⁱXᵢ₋₁ᵀ fᵢ, from the tip down.
fn backward_forces(chain: &Chain, ws: &mut Workspace, tau: &mut DVector<f64>) {
    for i in (0..chain.dof()).rev() {
        tau[i] = chain.joints[i].project(&ws.f[i]);
        if i > 0 {
            let f_parent = ws.x[i].transpose_force(&ws.f[i]);
            ws.f[i - 1] += f_parent;
        }
    }
}

/// The gravity torques G(q) = RNEA(q, 0, 0).
///
/// At rest every body's acceleration is the base's −g seen in its frame,
/// `aᵢ = Eᵢ aᵢ₋₁`, with no angular part, and its force is `[hᵢ × aᵢ; mᵢ aᵢ]`.
/// The linear force that joint `i` carries is then the subtree's weight
/// `m_{i..n} aᵢ`, so only the moments are carried to the parent:
/// `nᵢ₋₁ += Eᵢᵀ nᵢ + m_{i..n} (rᵢ × aᵢ₋₁)` (`Eᵢᵀ aᵢ = aᵢ₋₁`). That is about
/// 60 flops a joint besides its transform, against about 135 for RNEA's general
/// forward and backward steps.
pub fn gravity(chain: &Chain, ws: &mut Workspace, q: &DVector<f64>, g: &mut DVector<f64>) {
    gravity_of(chain, ws, q, chain.gravity, g);
}

/// The largest |G_i(q)| over every direction of a gravity of the chain's
/// magnitude, joint by joint, into `bound` (`scratch`: one more vector of
/// n). G is linear in the gravity vector, G_i = g·w_i(q), so over the
/// directions of one magnitude its largest is |g| |w_i(q)| =
/// √(Σ_k G_i(|g| e_k)²): three passes of [`gravity`]. On an arm whose axes
/// are all parallel to gravity (G ≡ 0) it is the torque its links' weights
/// would make with gravity turned sideways, the size of what G's rounding
/// comes from.
pub fn gravity_bound(
    chain: &Chain,
    ws: &mut Workspace,
    q: &DVector<f64>,
    bound: &mut DVector<f64>,
    scratch: &mut DVector<f64>,
) {
    let magnitude = chain.gravity.norm();
    bound.fill(0.0);
    for axis in 0..3 {
        let mut g = Vector3::zeros();
        g[axis] = magnitude;
        gravity_of(chain, ws, q, g, scratch);
        bound.zip_apply(scratch, |b, s| *b += s * s);
    }
    bound.apply(|b| *b = b.sqrt());
}

/// [`gravity`] under the gravity vector `gravity` (base frame) instead of the chain's.
fn gravity_of(
    chain: &Chain,
    ws: &mut Workspace,
    q: &DVector<f64>,
    gravity: Vector3<f64>,
    g: &mut DVector<f64>,
) {
    let n = chain.dof();
    debug_assert!(q.len() == n && g.len() == n);
    // ws.a[i].lin = aᵢ; ws.f[i].ang = hᵢ × aᵢ, then the moment about body
    // i's origin of the forces on bodies i..n.
    let mut a = -gravity;
    for i in 0..n {
        let x = chain.joints[i].transform(q[i]);
        a = x.rot * a;
        ws.a[i].lin = a;
        ws.f[i].ang = chain.inertias[i].first_moment.cross(&a);
        ws.x[i] = x;
    }
    for i in (0..n).rev() {
        let joint = &chain.joints[i];
        let moment = ws.f[i].ang;
        g[i] = if joint.rotational {
            joint.axis.dot(&moment)
        } else {
            chain.subtree_mass[i] * joint.axis.dot(&ws.a[i].lin)
        };
        if i > 0 {
            let x = &ws.x[i];
            let parent =
                x.rot.tr_mul(&moment) + x.trans.cross(&ws.a[i - 1].lin) * chain.subtree_mass[i];
            ws.f[i - 1].ang += parent;
        }
    }
}

/// Forward kinematics: `ws.world[i] = ⁱX_0`, the base-to-body transform of
/// every body (its rotation and the body origin in base coordinates), and
/// `ws.x[i] = ⁱX_{i−1}`.
pub fn forward_kinematics(chain: &Chain, ws: &mut Workspace, q: &DVector<f64>) {
    debug_assert!(q.len() == chain.dof());
    for (i, joint) in chain.joints.iter().enumerate() {
        let x = joint.transform(q[i]);
        ws.world[i] = if i == 0 {
            x
        } else {
            x.compose(&ws.world[i - 1])
        };
        ws.x[i] = x;
    }
}

/// Chains up to this many joints take [`crba_mdh`], longer ones
/// [`crba_mdh_base`]: a force column carried to the parent (32 flops per
/// pair of joints) against a dot product per pair (11 flops) but a pose, an
/// axis and a force in base coordinates per body (≈ 100 flops more); the
/// two were timed side by side for this bound (`docs/guide/speed.md`).
pub(crate) const CRBA_MDH_LOCAL_MAX_DOF: usize = 12;

/// The joint-space mass matrix M(q) by the composite-rigid-body algorithm in
/// MDH frames; both triangles are filled. Up to 12 joints it carries force
/// columns to the parent in each body's frame, beyond in base coordinates;
/// a chain without MDH frames takes the same two forms in the URDF's body
/// frames. (The forms are tested against each other and RNEA differences in
/// the crate's unit tests.)
pub fn crba(chain: &Chain, ws: &mut Workspace, q: &DVector<f64>, m: &mut DMatrix<f64>) {
    if chain.dof() <= CRBA_MDH_LOCAL_MAX_DOF {
        crba_mdh(chain, ws, q, m);
    } else {
        crba_mdh_base(chain, ws, q, m);
    }
}

/// CRBA in body coordinates (Featherstone's `HandC.m`): from the tip, the
/// column `Fᵢ = Iᶜᵢ Sᵢ` walks down to the base, `F ← ʲXⱼ₋₁ᵀ F`, giving
/// `Mⱼᵢ = Sⱼᵀ F` on the way, and `Iᶜᵢ₋₁ += ⁱXᵢ₋₁ᵀ Iᶜᵢ ⁱXᵢ₋₁`. Both triangles
/// are filled. It is [`crba_mdh`]'s fallback and the reference it is tested
/// against. (Moving the block of a subtree's columns to the parent at once
/// instead, as Pinocchio does, was measured slower: `docs/guide/speed.md`.)
pub(crate) fn crba_local(
    chain: &Chain,
    ws: &mut Workspace,
    q: &DVector<f64>,
    m: &mut DMatrix<f64>,
) {
    let n = chain.dof();
    debug_assert!(q.len() == n && m.nrows() == n && m.ncols() == n);
    for (i, joint) in chain.joints.iter().enumerate() {
        ws.x[i] = joint.transform(q[i]);
    }
    let Some(&tip) = chain.inertias.last() else {
        return;
    };
    let mut composite = tip;
    for i in (0..n).rev() {
        let joint = &chain.joints[i];
        let mut f = joint.momentum(&composite);
        // Column i, rows i down to 0.
        let column = &mut m.as_mut_slice()[i * n..=i * n + i];
        column[i] = joint.project(&f);
        for j in (0..i).rev() {
            f = ws.x[j + 1].transpose_force(&f);
            column[j] = chain.joints[j].project(&f);
        }
        if i > 0 {
            let carried = composite.transpose_transform(&ws.x[i]);
            composite = chain.inertias[i - 1];
            composite += carried;
        }
    }
    m.fill_lower_triangle_with_upper_triangle();
}

/// CRBA in MDH frames ([`crba_local`]'s recursion, with every joint
/// transform a turn about or a slide along a coordinate axis and every
/// motion subspace a coordinate vector); both triangles are filled. M does
/// not depend on where the base is, so joint 0's pose is never formed.
/// Columns go two at a time, with two independent chains of dependent
/// products in flight, and each entry is written to both triangles as it
/// comes (both measured faster than the alternatives: `docs/guide/speed.md`).
/// Falls back to
/// [`crba_local`] when the chain has no MDH frames.
pub(crate) fn crba_mdh(chain: &Chain, ws: &mut Workspace, q: &DVector<f64>, m: &mut DMatrix<f64>) {
    let Some(frames) = chain.mdh.as_ref() else {
        return crba_local(chain, ws, q, m);
    };
    let n = chain.dof();
    debug_assert!(q.len() == n && m.nrows() == n && m.ncols() == n);
    for k in 1..n {
        ws.mdh_steps[k] = frames.step(k, q[k]);
    }
    if n == 0 {
        return;
    }
    // Two columns at a time (i and i − 1), so that the two walks down to the
    // base, each a chain of dependent products, overlap.
    let mut composite = *frames.inertia(n - 1);
    let mut i = n - 1;
    loop {
        let mut a = frames.momentum(i, &composite);
        m[(i, i)] = frames.project(i, &a);
        if i == 0 {
            break;
        }
        let carried = ws.mdh_steps[i].inertia_to_parent(&composite);
        composite = *frames.inertia(i - 1);
        composite += carried;
        let mut b = frames.momentum(i - 1, &composite);
        a = ws.mdh_steps[i].force_to_parent(&a);
        let mia = frames.project(i - 1, &a);
        m[(i - 1, i)] = mia;
        m[(i, i - 1)] = mia;
        m[(i - 1, i - 1)] = frames.project(i - 1, &b);
        for j in (0..i - 1).rev() {
            let step = &ws.mdh_steps[j + 1];
            a = step.force_to_parent(&a);
            b = step.force_to_parent(&b);
            let (mja, mjb) = (frames.project(j, &a), frames.project(j, &b));
            m[(j, i)] = mja;
            m[(i, j)] = mja;
            m[(j, i - 1)] = mjb;
            m[(i - 1, j)] = mjb;
        }
        if i == 1 {
            break;
        }
        let carried = ws.mdh_steps[i - 1].inertia_to_parent(&composite);
        composite = *frames.inertia(i - 2);
        composite += carried;
        i -= 2;
    }
}

/// CRBA in MDH frames for long chains; both triangles are filled. The
/// composite inertias are carried to the parent in MDH frames (77 flops
/// each, against 135 to base coordinates), each `Fᵢ = Iᶜᵢ Sᵢ` is taken to
/// the base once, and `Mⱼᵢ = Sⱼᵀ Fᵢ` is then one dot product with the joint
/// axes in base coordinates, as in [`crba_base`]. Falls back to
/// [`crba_base`] when the chain has no MDH frames.
pub(crate) fn crba_mdh_base(
    chain: &Chain,
    ws: &mut Workspace,
    q: &DVector<f64>,
    m: &mut DMatrix<f64>,
) {
    let Some(frames) = chain.mdh.as_ref() else {
        return crba_base(chain, ws, q, m);
    };
    let n = chain.dof();
    debug_assert!(q.len() == n && m.nrows() == n && m.ncols() == n);
    let mut pose = Transform::identity();
    for k in 0..n {
        let step = frames.step(k, q[k]);
        pose = step.compose_base(&pose);
        ws.s_world[k] = frames.subspace_in_base(k, &pose);
        ws.world[k] = pose;
        ws.mdh_steps[k] = step;
    }
    if n == 0 {
        return;
    }
    let mut composite = *frames.inertia(n - 1);
    for i in (0..n).rev() {
        let f = ws.world[i].transpose_force(&frames.momentum(i, &composite));
        let mut column = m.column_mut(i);
        for (j, s) in ws.s_world[..=i].iter().enumerate() {
            column[j] = s.dot(&f);
        }
        if i > 0 {
            let carried = ws.mdh_steps[i].inertia_to_parent(&composite);
            composite = *frames.inertia(i - 1);
            composite += carried;
        }
    }
    m.fill_lower_triangle_with_upper_triangle();
}

/// CRBA in base coordinates (Pinocchio's `crbaWorldConvention`); both
/// triangles are filled. It is [`crba_mdh_base`]'s fallback.
///
/// With every inertia and joint axis in one frame, a composite inertia is a
/// plain sum, `Iᶜᵢ = Iᵢ + Iᶜᵢ₊₁`, and an entry of M is one dot product,
/// `Mⱼᵢ = Sⱼᵀ Iᶜᵢ Sᵢ` for `j ≤ i`: no force is carried from body to body, and
/// the n²/2 dot products are independent of each other.
pub(crate) fn crba_base(chain: &Chain, ws: &mut Workspace, q: &DVector<f64>, m: &mut DMatrix<f64>) {
    let n = chain.dof();
    debug_assert!(q.len() == n && m.nrows() == n && m.ncols() == n);
    for i in 0..n {
        to_base(chain, ws, q, i);
    }
    mass_matrix_in_base(ws, m);
}

/// M from the axes and inertias in base coordinates already in `ws`
/// ([`to_base`]), both triangles: [`crba_base`]'s sums, the composite
/// inertia carried from the tip without changing `ws`.
#[inline(always)]
pub(crate) fn mass_matrix_in_base(ws: &Workspace, m: &mut DMatrix<f64>) {
    let n = m.nrows();
    let Some(&tip) = ws.inertia_world.last() else {
        return;
    };
    let mut composite = tip;
    for i in (0..n).rev() {
        if i + 1 < n {
            composite += ws.inertia_world[i];
        }
        let f = composite.apply(&ws.s_world[i]);
        let mut column = m.column_mut(i);
        for (j, s) in ws.s_world[..=i].iter().enumerate() {
            column[j] = s.dot(&f);
        }
    }
    m.fill_lower_triangle_with_upper_triangle();
}

/// Body `i` in base coordinates: its pose `ws.world[i] = ⁱX_0` (from
/// `ws.world[i − 1]`), its joint axis `ws.s_world[i]` and its inertia
/// `ws.inertia_world[i]`.
#[inline(always)]
pub(crate) fn to_base(chain: &Chain, ws: &mut Workspace, q: &DVector<f64>, i: usize) {
    let joint = &chain.joints[i];
    let x = joint.transform(q[i]);
    let world = if i == 0 {
        x
    } else {
        x.compose(&ws.world[i - 1])
    };
    ws.s_world[i] = world.inverse_motion(&joint.subspace());
    ws.inertia_world[i] = chain.inertias[i].transpose_transform(&world);
    ws.world[i] = world;
}

/// Forward dynamics q̈ = M⁻¹ (τ − C q̇ − G) by the articulated-body algorithm.
pub fn aba(
    chain: &Chain,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    tau: &DVector<f64>,
    qdd: &mut DVector<f64>,
) {
    let n = chain.dof();
    debug_assert!(q.len() == n && qd.len() == n && tau.len() == n && qdd.len() == n);
    // Velocities, velocity products and isolated-body terms, base to tip.
    for (i, joint) in chain.joints.iter().enumerate() {
        let x = joint.transform(q[i]);
        let vj = joint.velocity(qd[i]);
        let v_parent = if i == 0 { Motion::zero() } else { ws.v[i - 1] };
        let v = x.apply_motion(&v_parent) + vj;
        let inertia = &chain.inertias[i];
        ws.c[i] = v.cross_motion(&vj);
        ws.articulated[i] = ArticulatedInertia::from_rigid(inertia);
        ws.f[i] = v.cross_force(&inertia.apply(&v));
        ws.x[i] = x;
        ws.v[i] = v;
    }
    // Articulated inertias and bias forces, tip to base.
    for i in (0..n).rev() {
        let joint = &chain.joints[i];
        let u = ws.articulated[i].apply(&joint.subspace());
        let d = joint.project(&u);
        let joint_force = tau[i] - joint.project(&ws.f[i]);
        if i > 0 {
            let ia = ws.articulated[i].minus_outer(&u, d);
            let pa = ws.f[i] + ia.apply(&ws.c[i]) + u * (joint_force / d);
            let ia_parent = ia.transpose_transform(&ws.x[i]);
            ws.articulated[i - 1] += ia_parent;
            let pa_parent = ws.x[i].transpose_force(&pa);
            ws.f[i - 1] += pa_parent;
        }
        ws.u[i] = u;
        ws.d[i] = d;
        ws.joint_force[i] = joint_force;
    }
    // Accelerations, base to tip.
    let mut a = chain.gravity_acceleration();
    for (i, joint) in chain.joints.iter().enumerate() {
        let a_pre = ws.x[i].apply_motion(&a) + ws.c[i];
        qdd[i] = (ws.joint_force[i] - a_pre.dot(&ws.u[i])) / ws.d[i];
        a = a_pre + joint.velocity(qdd[i]);
    }
}

/// A Coriolis matrix with C(q, q̇) q̇ = b and Ṁ − 2C skew-symmetric.
///
/// Built per body in base coordinates (Echeandia & Wensing 2021): with Jᵢ the
/// body's spatial Jacobian, whose column k is S_k, and J̇ᵢ's column k
/// v_k × S_k,
/// `C = Σᵢ Jᵢᵀ (Iᵢ J̇ᵢ + B(Iᵢ, vᵢ) Jᵢ)`,
/// `B(I, v) s = ½ (v ×* I s − I (v × s) + s ×* I v)`.
/// Then C q̇ = Σ Jᵢᵀ (Iᵢ J̇ᵢ q̇ + vᵢ ×* Iᵢ vᵢ) is the RNEA bias, and
/// Ṁ − 2C = Σ (J̇ᵢᵀ Iᵢ Jᵢ − Jᵢᵀ Iᵢ J̇ᵢ − Jᵢᵀ [(Iᵢvᵢ) ×̄*] Jᵢ) is skew.
pub fn coriolis_matrix(
    chain: &Chain,
    ws: &mut Workspace,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    c: &mut DMatrix<f64>,
) {
    let n = chain.dof();
    debug_assert!(q.len() == n && qd.len() == n && c.nrows() == n && c.ncols() == n);
    // Body poses, joint axes, velocities and inertias in base coordinates;
    // ws.c holds J̇ columns v_k × S_k.
    for i in 0..n {
        to_base(chain, ws, q, i);
        let s = ws.s_world[i];
        let v_parent = if i == 0 {
            Motion::zero()
        } else {
            ws.v_world[i - 1]
        };
        let v = v_parent + s * qd[i];
        ws.v_world[i] = v;
        ws.c[i] = v.cross_motion(&s);
    }
    c.fill(0.0);
    for i in 0..n {
        let inertia = &ws.inertia_world[i];
        let v = &ws.v_world[i];
        let momentum = inertia.apply(v);
        for k in 0..=i {
            let s = &ws.s_world[k];
            let b_s = (v.cross_force(&inertia.apply(s)) - inertia.apply(&v.cross_motion(s))
                + s.cross_force(&momentum))
                * 0.5;
            let column = inertia.apply(&ws.c[k]) + b_s;
            for j in 0..=i {
                c[(j, k)] += ws.s_world[j].dot(&column);
            }
        }
    }
}

/// The recursive model behind the [`Dynamics`] trait ("recursive").
#[derive(Debug, Clone)]
pub struct Recursive {
    chain: Arc<Chain>,
    model: Arc<ArmModel>,
    ws: Workspace,
    derivatives: DerivativesWorkspace,
}

impl Recursive {
    /// The name `--model` uses.
    pub const NAME: &'static str = "recursive";

    /// Builds the chain of `model` and a workspace for it.
    pub fn new(model: &ArmModel) -> Self {
        let chain = Chain::new(model);
        let ws = Workspace::new(&chain);
        let derivatives = DerivativesWorkspace::new(&chain);
        Recursive {
            chain: Arc::new(chain),
            model: Arc::new(model.clone()),
            ws,
            derivatives,
        }
    }

    /// The chain the algorithms run on.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }
}

impl Dynamics for Recursive {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn dof(&self) -> usize {
        self.chain.dof()
    }

    fn mass_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        m: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        crba(&self.chain, &mut self.ws, q, m);
        Ok(())
    }

    fn bias_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        b: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        bias(&self.chain, &mut self.ws, q, qd, b);
        Ok(())
    }

    fn gravity_unchecked(
        &mut self,
        q: &DVector<f64>,
        g: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        gravity(&self.chain, &mut self.ws, q, g);
        Ok(())
    }

    /// Analytic, from the joint axes and subtree mass moments
    /// ([`crate::dynamics::gravity::gravity_jacobian`]).
    fn gravity_jacobian_unchecked(
        &mut self,
        q: &DVector<f64>,
        dg: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        dg.copy_from(&gravity_jacobian(&self.model, q));
        Ok(())
    }

    fn inverse_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        tau: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        rnea(&self.chain, &mut self.ws, q, qd, qdd, tau);
        Ok(())
    }

    fn forward_dynamics_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &DVector<f64>,
        qdd: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        aba(&self.chain, &mut self.ws, q, qd, tau, qdd);
        Ok(())
    }

    fn coriolis_matrix_unchecked(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        c: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        coriolis_matrix(&self.chain, &mut self.ws, q, qd, c);
        Ok(())
    }

    /// Analytic, as are those of forward dynamics.
    fn derivatives_by_differences(&self) -> bool {
        false
    }

    /// Analytic ([`derivatives::rnea_derivatives`]).
    fn rnea_derivatives_unchecked(
        &mut self,
        state: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
        dtau_dq: &mut DMatrix<f64>,
        dtau_dqd: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        derivatives::rnea_derivatives(
            &self.chain,
            &mut self.ws,
            &mut self.derivatives,
            state,
            dtau_dq,
            dtau_dqd,
        );
        Ok(())
    }

    /// Analytic ([`derivatives::aba_derivatives`]).
    fn aba_derivatives_unchecked(
        &mut self,
        state: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
        outputs: (&mut DMatrix<f64>, &mut DMatrix<f64>, &mut DMatrix<f64>),
    ) -> Result<(), DynamicsError> {
        derivatives::aba_derivatives(
            &self.chain,
            &mut self.ws,
            &mut self.derivatives,
            state,
            outputs,
        );
        Ok(())
    }

    /// In O(n²) ([`derivatives::minverse`]).
    fn minverse_unchecked(
        &mut self,
        q: &DVector<f64>,
        minv: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        derivatives::minverse(&self.chain, &mut self.ws, &mut self.derivatives, q, minv);
        Ok(())
    }
}
