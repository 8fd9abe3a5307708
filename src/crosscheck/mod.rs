//! `crosscheck`: every dynamics model of an arm against a reference model,
//! term by term, at random states ([`compare_terms`], in the lean library),
//! and with the feature `runs` the analytic plant against an engine's in
//! closed loop ([`compare_trajectories`], [`crosscheck`]: both halves).
//!
//! A quantity's error is the largest entry-wise difference over the states
//! divided by the largest entry of the reference over the same states (the
//! quantity's scale), so that one number per quantity and model says how far
//! two models are apart.

#[cfg(feature = "runs")]
pub mod convergence;
#[cfg(feature = "runs")]
pub mod friction;
#[cfg(feature = "runs")]
mod trajectory;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::dynamics::{Dynamics, DynamicsError, RandomState, recursive};
use crate::model::ArmModel;
use crate::par;
use crate::registry::{ModelBuilder, RECURSIVE};
use crate::rng::SplitMix64;
#[cfg(feature = "runs")]
pub use trajectory::*;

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
    pub reference: ModelBuilder,
    /// How MuJoCo reads the URDF and which integrator its closed-loop plant
    /// uses (the `mujoco` term model comes with the model list).
    #[cfg(feature = "mujoco")]
    pub mujoco: crate::engine::mujoco::MujocoOptions,
}

impl Default for TermOptions {
    fn default() -> Self {
        TermOptions {
            states: 200,
            seed: 7,
            tolerance: 1e-9,
            reference: RECURSIVE,
            #[cfg(feature = "mujoco")]
            mujoco: Default::default(),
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
    /// The tolerance this model is held to.
    pub tolerance: f64,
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

    /// The largest difference relative to the scale, the scale floored at
    /// `floor` (for a reference that is identically zero).
    fn relative(&self, floor: f64) -> f64 {
        if self.diff == 0.0 {
            0.0
        } else {
            self.diff / self.scale.max(floor).max(f64::MIN_POSITIVE)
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

/// The largest block of states drawn at a time: about 2^20 joint values,
/// so that memory stays bounded whatever `--states` and the arm's size.
fn block_states(dof: usize) -> usize {
    ((1 << 20) / (4 * dof.max(1))).max(1)
}

/// The gaps of `candidate` against `reference` over `states`, each model
/// built afresh (one workspace per thread), and the largest gravity torque over every direction of gravity
/// ([`recursive::gravity_bound`]) seen at those states.
fn gaps_over(
    model: &ArmModel,
    candidate: &ModelBuilder,
    reference: &ModelBuilder,
    states: &[RandomState],
) -> Result<([Gap; 5], f64), DynamicsError> {
    let n = model.dof();
    let (mut c, mut r) = (candidate.build(model)?, reference.build(model)?);
    let (mut a, mut b) = (Outputs::new(n), Outputs::new(n));
    let chain = recursive::Chain::new(model);
    let mut ws = recursive::Workspace::new(&chain);
    let (mut bound, mut scratch) = (DVector::zeros(n), DVector::zeros(n));
    let mut gravity_bound = 0.0f64;
    let mut gaps = [Gap::default(); 5];
    for s in states {
        a.evaluate(c.as_mut(), s)?;
        b.evaluate(r.as_mut(), s)?;
        gaps[0].add(a.m.as_slice(), b.m.as_slice());
        gaps[1].add(a.b.as_slice(), b.b.as_slice());
        gaps[2].add(a.g.as_slice(), b.g.as_slice());
        gaps[3].add(a.tau.as_slice(), b.tau.as_slice());
        gaps[4].add(a.qdd.as_slice(), b.qdd.as_slice());
        recursive::gravity_bound(&chain, &mut ws, &s.q, &mut bound, &mut scratch);
        gravity_bound = gravity_bound.max(bound.amax());
    }
    Ok((gaps, gravity_bound))
}

/// Compares one model with the reference at the same states. The states
/// are drawn in order from one seeded stream, in blocks; each block is cut
/// into one part per thread (rayon, with the feature `parallel`). A gap is a maximum, so the result is
/// the sequential one bit for bit, and an error is the first state's.
fn compare(
    model: &ArmModel,
    candidate: &ModelBuilder,
    reference: &ModelBuilder,
    options: &TermOptions,
) -> Result<TermErrors, DynamicsError> {
    let mut gaps = [Gap::default(); 5];
    let mut gravity_bound = 0.0f64;
    let mut rng = SplitMix64::new(options.seed);
    let threads = par::threads();
    let mut left = options.states;
    while left > 0 {
        let block: Vec<RandomState> = (0..left.min(block_states(model.dof())))
            .map(|_| RandomState::draw(model, &mut rng))
            .collect();
        left -= block.len();
        let chunks: Vec<&[RandomState]> = block.chunks(block.len().div_ceil(threads)).collect();
        let parts = par::map_init(
            &chunks,
            || (),
            |(), _, states| gaps_over(model, candidate, reference, states),
        );
        for part in parts {
            let (part, bound) = part?;
            gravity_bound = gravity_bound.max(bound);
            for (total, gap) in gaps.iter_mut().zip(part) {
                total.diff = total.diff.max(gap.diff);
                total.scale = total.scale.max(gap.scale);
            }
        }
    }
    // b, G and τ are all joint torques: a term whose reference is zero (b of
    // a one-joint arm, G without gravity) is judged against its neighbours'
    // scale, floored as the audit floors a zero entry.
    let torques = gaps[1].scale.max(gaps[2].scale).max(gaps[3].scale);
    let neighbours = NEIGHBOUR_FLOOR * torques;
    // G of an arm whose axes are parallel to gravity (a planar arm lying
    // flat, example-robot-data's TwoDofs) is zero, but its rounding is
    // that of its links' weights: judged against a fraction of them.
    let weights = GRAVITY_BOUND_FLOOR * gravity_bound;
    Ok(TermErrors {
        mass: gaps[0].relative(0.0),
        bias: gaps[1].relative(neighbours),
        gravity: gaps[2].relative(neighbours.max(weights)),
        inverse_dynamics: gaps[3].relative(neighbours),
        forward_dynamics: gaps[4].relative(0.0),
    })
}

/// The fraction of the largest torque scale (of b, G and τ) below which a
/// torque term's own scale is floored, as the audit floors a zero entry.
pub const NEIGHBOUR_FLOOR: f64 = 1e-6;

/// The fraction of the largest gravity torque over every direction of
/// gravity ([`recursive::gravity_bound`], the links' weights times their
/// levers) below which G's own scale is floored. G is that small only on an
/// arm whose axes are within about a milliradian of parallel to gravity;
/// there rounding is about 1e-16 of the weights' torques (TwoDofs:
/// Rapier's G is 3.6e-16 N·m off where the others' is exactly 0, against a
/// bound of 1.4 N·m: 2.5e-13 of the floor), while a wrong mass, lever or
/// axis tilt of more than 1e-12 of them (the default tolerance, 1e-9, of
/// the floor) still shows. Against the neighbours' floor alone (1e-6 of
/// b's and τ's scale, 0.14 N·m there) the same rounding read 2.5e-9, a
/// disagreement. On an arm
/// that gravity turns, G's scale is far above the floor, which then plays
/// no part.
pub const GRAVITY_BOUND_FLOOR: f64 = 1e-3;

/// The largest tolerance the Rapier floor may set: past it, an error is
/// never called agreement, however badly a link is conditioned.
pub const MAX_RAPIER_FLOOR: f64 = 1e-3;

/// The accuracy floor of Rapier's terms: κ²·ε, at most [`MAX_RAPIER_FLOOR`], with κ the largest ratio of
/// principal moments of a moving link. Rapier stores inverse principal
/// inertias, turns them into world axes and inverts that tensor by cofactors
/// every step, which can lose up to κ²·ε: 4.9e-3 on the paper's arm, whose
/// rods have κ ≈ 4.7e6, so that the cap is the tolerance in use there
/// (Rapier's measured errors on that arm are 3.4e-6 on M and 2.9e-5 on q̈,
/// `tests/crosscheck_floors.rs`). On well-conditioned links the floor is far
/// below 1e-9.
pub fn rapier_floor(model: &ArmModel) -> f64 {
    let kappa = model.bodies()[1..]
        .iter()
        .map(|b| {
            let e = b.inertial.inertia.symmetric_eigen().eigenvalues;
            e.max() / e.min().max(f64::MIN_POSITIVE)
        })
        .fold(1.0, f64::max);
    (kappa * kappa * f64::EPSILON).min(MAX_RAPIER_FLOOR)
}

/// Whether `name` is the Rapier model, held to [`rapier_floor`].
fn is_rapier(name: &str) -> bool {
    #[cfg(feature = "rapier")]
    {
        name == crate::engine::RapierDynamics::NAME
    }
    #[cfg(not(feature = "rapier"))]
    {
        let _ = name;
        false
    }
}

/// Every model of `models` other than the reference, against it. A model
/// that does not apply to the arm gets a row saying why; one marked
/// [`ModelBuilder::unjudged`] is compared but not judged.
///
/// # Example
///
/// In the lean library too (`default-features = false`):
///
/// ```
/// use armcheck::{ArmModel, LoadOptions, crosscheck, registry};
///
/// let arm = ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "arm", &LoadOptions::default())?;
/// let options = crosscheck::TermOptions { states: 20, ..Default::default() };
/// let rows = crosscheck::compare_terms(&arm, registry::ALL, &options)?;
/// let le = rows.iter().find(|r| r.model == "lagrange-euler").unwrap();
/// assert_eq!(le.agrees, Some(true)); // Lagrange–Euler agrees with RNEA/CRBA/ABA
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn compare_terms(
    model: &ArmModel,
    models: &[ModelBuilder],
    options: &TermOptions,
) -> Result<Vec<ModelAgreement>, DynamicsError> {
    // Built once here so that a reference that does not apply fails first.
    options.reference.build(model)?;
    let mut rows = Vec::new();
    for builder in models
        .iter()
        .filter(|b| b.name() != options.reference.name())
    {
        let name = builder.name();
        let row = match builder.build(model) {
            Err(e) => ModelAgreement {
                model: name.to_string(),
                available: false,
                reason: Some(e.reason()),
                errors: None,
                tolerance: options.tolerance,
                agrees: None,
            },
            Ok(_) => {
                let errors = compare(model, builder, &options.reference, options)?;
                let judged = builder.judged();
                let tolerance = if is_rapier(name) {
                    options.tolerance.max(rapier_floor(model))
                } else {
                    options.tolerance
                };
                ModelAgreement {
                    model: name.to_string(),
                    available: true,
                    reason: (!judged).then(|| {
                        "the equations as printed: judged item by item by `audit`".to_string()
                    }),
                    agrees: judged.then(|| errors.max() <= tolerance),
                    tolerance,
                    errors: Some(errors),
                }
            }
        };
        rows.push(row);
    }
    Ok(rows)
}
