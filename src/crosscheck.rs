//! `crosscheck`: every dynamics model of an arm against a reference model,
//! term by term, at random states.
//!
//! A quantity's error is the largest entry-wise difference over the states
//! divided by the largest entry of the reference over the same states (the
//! quantity's scale), so that one number per quantity and model says how far
//! two models are apart.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::dynamics::{self, Dynamics, DynamicsError, MODEL_NAMES};
use crate::model::{ArmModel, JointKind};
use crate::rng::SplitMix64;

/// How the term comparison samples and judges.
#[derive(Debug, Clone, PartialEq)]
pub struct TermOptions {
    /// Random states.
    pub states: usize,
    /// Seed of the states.
    pub seed: u64,
    /// Largest relative error that still counts as agreement.
    pub tolerance: f64,
    /// The model the others are compared with.
    pub reference: String,
}

impl Default for TermOptions {
    fn default() -> Self {
        TermOptions {
            states: 200,
            seed: 7,
            tolerance: 1e-9,
            reference: "recursive".to_string(),
        }
    }
}

/// One model against the reference.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelAgreement {
    /// The model.
    pub model: String,
    /// False when the model does not apply to this arm.
    pub available: bool,
    /// Why not, when unavailable.
    pub reason: Option<String>,
    /// Relative errors of M, b, G, τ (inverse dynamics) and q̈ (forward dynamics).
    pub errors: Option<TermErrors>,
    /// Whether every error is within tolerance; `None` for a model that is
    /// not expected to agree (`paper-printed`, which the audit judges).
    pub agrees: Option<bool>,
}

/// Relative error of each quantity over the states.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TermErrors {
    /// Mass matrix.
    #[serde(rename = "M")]
    pub mass: f64,
    /// b = C(q, q̇) q̇.
    pub bias: f64,
    /// G(q).
    pub gravity: f64,
    /// τ = M q̈ + b + G.
    pub inverse_dynamics: f64,
    /// q̈ = M⁻¹(τ − b − G).
    pub forward_dynamics: f64,
}

impl TermErrors {
    fn max(&self) -> f64 {
        self.mass
            .max(self.bias)
            .max(self.gravity)
            .max(self.inverse_dynamics)
            .max(self.forward_dynamics)
    }
}

/// A random state: q within the joint limits (±π or ±0.5 m where unlimited),
/// q̇ in ±2, q̈ in ±5, τ in ±5 per joint.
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
            model.joints.iter().map(|j| {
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
}

/// Largest |difference| and largest |reference| seen, per quantity.
#[derive(Default, Clone, Copy)]
struct Gap {
    diff: f64,
    scale: f64,
}

impl Gap {
    fn add(&mut self, value: &[f64], reference: &[f64]) {
        for (v, r) in value.iter().zip(reference) {
            self.diff = self.diff.max((v - r).abs());
            self.scale = self.scale.max(r.abs());
        }
    }

    fn relative(&self) -> f64 {
        if self.diff == 0.0 {
            0.0
        } else {
            self.diff / self.scale.max(f64::MIN_POSITIVE)
        }
    }
}

/// Outputs of one model at one state.
struct Outputs {
    m: DMatrix<f64>,
    b: DVector<f64>,
    g: DVector<f64>,
    tau: DVector<f64>,
    qdd: DVector<f64>,
}

impl Outputs {
    fn new(n: usize) -> Self {
        Outputs {
            m: DMatrix::zeros(n, n),
            b: DVector::zeros(n),
            g: DVector::zeros(n),
            tau: DVector::zeros(n),
            qdd: DVector::zeros(n),
        }
    }

    fn evaluate(&mut self, d: &mut dyn Dynamics, s: &RandomState) -> Result<(), DynamicsError> {
        d.mass_matrix(&s.q, &mut self.m)?;
        d.bias(&s.q, &s.qd, &mut self.b)?;
        d.gravity(&s.q, &mut self.g)?;
        d.inverse_dynamics(&s.q, &s.qd, &s.qdd, &mut self.tau)?;
        d.forward_dynamics(&s.q, &s.qd, &s.tau, &mut self.qdd)
    }
}

/// Compares one model with the reference at the same states.
fn compare(
    model: &ArmModel,
    candidate: &mut dyn Dynamics,
    reference: &mut dyn Dynamics,
    options: &TermOptions,
) -> Result<TermErrors, DynamicsError> {
    let n = model.dof();
    let (mut a, mut r) = (Outputs::new(n), Outputs::new(n));
    let mut gaps = [Gap::default(); 5];
    let mut rng = SplitMix64::new(options.seed);
    for _ in 0..options.states {
        let s = RandomState::draw(model, &mut rng);
        a.evaluate(candidate, &s)?;
        r.evaluate(reference, &s)?;
        gaps[0].add(a.m.as_slice(), r.m.as_slice());
        gaps[1].add(a.b.as_slice(), r.b.as_slice());
        gaps[2].add(a.g.as_slice(), r.g.as_slice());
        gaps[3].add(a.tau.as_slice(), r.tau.as_slice());
        gaps[4].add(a.qdd.as_slice(), r.qdd.as_slice());
    }
    Ok(TermErrors {
        mass: gaps[0].relative(),
        bias: gaps[1].relative(),
        gravity: gaps[2].relative(),
        inverse_dynamics: gaps[3].relative(),
        forward_dynamics: gaps[4].relative(),
    })
}

/// Every model of [`MODEL_NAMES`] other than the reference, against it.
pub fn compare_terms(
    model: &ArmModel,
    options: &TermOptions,
) -> Result<Vec<ModelAgreement>, DynamicsError> {
    let mut reference = dynamics::build(&options.reference, model)?;
    let mut rows = Vec::new();
    for name in MODEL_NAMES.iter().filter(|n| **n != options.reference) {
        let row = match dynamics::build(name, model) {
            Err(e) => ModelAgreement {
                model: name.to_string(),
                available: false,
                reason: Some(e.to_string()),
                errors: None,
                agrees: None,
            },
            Ok(mut candidate) => {
                let errors = compare(model, candidate.as_mut(), reference.as_mut(), options)?;
                let judged = *name != "paper-printed";
                ModelAgreement {
                    model: name.to_string(),
                    available: true,
                    reason: (!judged).then(|| {
                        "the equations as printed: judged item by item by `audit`".to_string()
                    }),
                    agrees: judged.then(|| errors.max() <= options.tolerance),
                    errors: Some(errors),
                }
            }
        };
        rows.push(row);
    }
    Ok(rows)
}
