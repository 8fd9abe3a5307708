//! Gravity from the kinematics alone: G(q) and the gravity stiffness ∂G/∂q of
//! any serial chain, from the joint axes and the subtree mass moments.

use nalgebra::{DMatrix, DVector, Isometry3, Point3, Vector3};

use crate::kinematics::body_poses;
use crate::model::ArmModel;

/// Joint axes and the subtree mass moments of the chain at one configuration.
struct GravityLevers {
    /// World unit axis z_i of each joint.
    axis: Vec<Vector3<f64>>,
    /// w_i = Σ_{k ≥ i} m_k ∂p_k/∂q_i: z_i × (Σ m_k p_k − μ_i o_i) for a
    /// rotation about the line (o_i, z_i), μ_i z_i for a slide (μ_i the mass
    /// carried by joint i).
    lever: Vec<Vector3<f64>>,
}

impl GravityLevers {
    fn new(model: &ArmModel, q: &DVector<f64>) -> Self {
        let n = model.dof();
        let mut poses = vec![Isometry3::identity(); n + 1];
        body_poses(model, q, &mut poses);
        let mut axis = Vec::with_capacity(n);
        let mut lever = vec![Vector3::zeros(); n];
        for (i, joint) in model.joints().iter().enumerate() {
            axis.push(poses[i + 1].rotation * joint.axis.into_inner());
        }
        // Backward pass: mass μ and first moment s = Σ m_k p_k of bodies i+1..n.
        let (mut mass, mut moment) = (0.0, Vector3::zeros());
        for i in (0..n).rev() {
            let body = &model.bodies()[i + 1].inertial;
            mass += body.mass;
            moment += body.mass * (poses[i + 1] * Point3::from(body.com)).coords;
            let origin = (poses[i] * model.joints()[i].origin).translation.vector;
            lever[i] = if model.joints()[i].kind.is_rotational() {
                axis[i].cross(&(moment - mass * origin))
            } else {
                mass * axis[i]
            };
        }
        GravityLevers { axis, lever }
    }
}

/// The gravity torques G_i = −gᵀ Σ_k m_k ∂p_k/∂q_i from the kinematics alone
/// (p_k the world centre of mass of body k, g the model's gravity).
pub fn gravity_from_kinematics(model: &ArmModel, q: &DVector<f64>) -> DVector<f64> {
    let levers = GravityLevers::new(model, q);
    DVector::from_iterator(
        model.dof(),
        levers.lever.iter().map(|w| -model.gravity().dot(w)),
    )
}

/// The analytic gravity stiffness ∂G/∂q of any chain (symmetric n × n).
///
/// For a body k carried by joints i ≤ j (i.e. i ≤ j ≤ k), the axis z_i and its
/// point o_i depend only on joints before i, and joint j moves neither; so
/// ∂²p_k/∂q_i∂q_j = z_i × ∂p_k/∂q_j when joint i rotates (∂p_k/∂q_j being
/// z_j × (p_k − o_j) for a rotation, z_j for a slide) and 0 when joint i
/// slides (z_i is then constant in q_j). Summing over the bodies beyond j:
///
/// ```text
/// ∂G_i/∂q_j = ∂G_j/∂q_i = −gᵀ (z_i × w_j)   (joint i rotational), 0 (joint i prismatic),
/// ```
///
/// with w_j = Σ_{k ≥ j} m_k ∂p_k/∂q_j, i ≤ j.
pub fn gravity_jacobian(model: &ArmModel, q: &DVector<f64>) -> DMatrix<f64> {
    let n = model.dof();
    let levers = GravityLevers::new(model, q);
    let g = model.gravity();
    let mut dg = DMatrix::zeros(n, n);
    for i in 0..n {
        if !model.joints()[i].kind.is_rotational() {
            continue;
        }
        for j in i..n {
            let value = -g.dot(&levers.axis[i].cross(&levers.lever[j]));
            dg[(i, j)] = value;
            dg[(j, i)] = value;
        }
    }
    dg
}
