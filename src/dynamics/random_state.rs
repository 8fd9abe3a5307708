//! Random joint states for the checks, drawn within the arm's joint limits.

use nalgebra::DVector;

use crate::model::{ArmModel, JointKind};
use crate::rng::SplitMix64;

/// A random state: q within the joint limits (±π or ±0.5 m where unlimited),
/// q̇ in ±2, q̈ in ±5, τ in ±5 per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomState {
    /// Joint positions.
    pub q: DVector<f64>,
    /// Joint velocities.
    pub qd: DVector<f64>,
    /// Joint accelerations.
    pub qdd: DVector<f64>,
    /// Joint torques.
    pub tau: DVector<f64>,
}

impl RandomState {
    /// Draws one state for `model`.
    pub fn draw(model: &ArmModel, rng: &mut SplitMix64) -> Self {
        let n = model.dof();
        let q = DVector::from_iterator(
            n,
            model.joints().iter().map(|j| {
                let reach = if j.kind == JointKind::Prismatic {
                    0.5
                } else {
                    std::f64::consts::PI
                };
                rng.uniform(j.limits.lower.max(-reach), j.limits.upper.min(reach))
            }),
        );
        let mut draw = |scale: f64| DVector::from_fn(n, |_, _| rng.uniform(-scale, scale));
        let (qd, qdd, tau) = (draw(2.0), draw(5.0), draw(5.0));
        RandomState { q, qd, qdd, tau }
    }

    /// `count` states of `model` from seed `seed`.
    pub fn many(model: &ArmModel, seed: u64, count: usize) -> Vec<Self> {
        let mut rng = SplitMix64::new(seed);
        (0..count).map(|_| Self::draw(model, &mut rng)).collect()
    }
}
