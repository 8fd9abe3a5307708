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
    /// The state (q₀, q̇₀) the closed loop's LQR is linearised about, from
    /// the derivatives of forward dynamics (its move goes to q₀); `None`, the
    /// default, is the equilibrium in the middle of the joint ranges.
    pub about: Option<(DVector<f64>, DVector<f64>)>,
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
            about: None,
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
    /// Relative errors of M, b, G, τ (inverse dynamics) and q̈ (forward
    /// dynamics), and the largest of the derivatives'.
    pub errors: Option<TermErrors>,
    /// Relative errors of each derivative of inverse and forward dynamics.
    pub derivative_errors: Option<DerivativeErrors>,
    /// The tolerance this model is held to.
    pub tolerance: f64,
    /// The tolerance its derivatives are held to: `tolerance`, or above it
    /// the [`derivative_floor`] of central differences where either model's
    /// derivatives are differenced (at most [`MAX_RAPIER_FLOOR`]).
    pub derivative_tolerance: f64,
    /// False when the floor of the differences exceeds [`MAX_RAPIER_FLOOR`]:
    /// the model's values are too noisy (Rapier's on the paper's ideal rods,
    /// 2.9e-5 of q̈, over a step of ∛ε ≈ 6e-6) for central differences to
    /// resolve its derivatives, which are then shown but not judged (no
    /// floor makes an error of order one agree).
    pub derivatives_judged: bool,
    /// How the model's derivatives come: `analytic` or `central differences`
    /// (`None` when the model is unavailable).
    pub derivatives_by: Option<&'static str>,
    /// The states (a stride through the others, [`derivative_states`]) at
    /// which the derivatives are compared.
    pub derivative_states: usize,
    /// Whether every error is within tolerance, the derivatives' within
    /// theirs; `None` for a model that is not expected to agree
    /// (`paper-printed`, which the audit judges).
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
    /// The largest of the [`DerivativeErrors`] (`None` for a model that is
    /// not judged, whose derivatives are not compared).
    pub derivatives: Option<f64>,
}

impl TermErrors {
    /// The largest error of the values (M, b, G, τ, q̈), the derivatives apart.
    fn values_max(&self) -> f64 {
        self.mass
            .max(self.bias)
            .max(self.gravity)
            .max(self.inverse_dynamics)
            .max(self.forward_dynamics)
    }
}

/// Relative error of each derivative over the derivative states, each
/// against the reference's scale of the same derivative.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DerivativeErrors {
    /// ∂τ/∂q of inverse dynamics at (q, q̇, q̈).
    pub dtau_dq: f64,
    /// ∂τ/∂q̇.
    pub dtau_dqd: f64,
    /// ∂q̈/∂q of forward dynamics at (q, q̇, τ).
    pub dqdd_dq: f64,
    /// ∂q̈/∂q̇.
    pub dqdd_dqd: f64,
    /// ∂q̈/∂τ = M⁻¹.
    #[serde(rename = "Minv")]
    pub minv: f64,
}

impl DerivativeErrors {
    fn max(&self) -> f64 {
        self.dtau_dq
            .max(self.dtau_dqd)
            .max(self.dqdd_dq)
            .max(self.dqdd_dqd)
            .max(self.minv)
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

    fn merge(&mut self, other: &Gap) {
        self.diff = self.diff.max(other.diff);
        self.scale = self.scale.max(other.scale);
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

/// The quantities compared: five values, then five derivatives.
const VALUES: usize = 5;
const QUANTITIES: usize = VALUES + 5;

/// The gaps of every quantity, and the largest |q_j| of the derivative
/// states (the largest step of their central differences is ∛ε times it).
#[derive(Default, Clone, Copy)]
struct Gaps {
    terms: [Gap; QUANTITIES],
    q_max: f64,
    /// The largest gravity torque over every direction of gravity
    /// ([`recursive::gravity_bound`]) seen at the states.
    gravity_bound: f64,
}

impl Gaps {
    fn merge(&mut self, other: &Gaps) {
        for (total, gap) in self.terms.iter_mut().zip(&other.terms) {
            total.merge(gap);
        }
        self.q_max = self.q_max.max(other.q_max);
        self.gravity_bound = self.gravity_bound.max(other.gravity_bound);
    }
}

/// Outputs of one model at one state.
struct Outputs {
    m: DMatrix<f64>,
    b: DVector<f64>,
    g: DVector<f64>,
    tau: DVector<f64>,
    qdd: DVector<f64>,
    /// ∂τ/∂q, ∂τ/∂q̇, ∂q̈/∂q, ∂q̈/∂q̇, M⁻¹.
    derivatives: [DMatrix<f64>; 5],
}

impl Outputs {
    fn new(n: usize) -> Self {
        Outputs {
            m: DMatrix::zeros(n, n),
            b: DVector::zeros(n),
            g: DVector::zeros(n),
            tau: DVector::zeros(n),
            qdd: DVector::zeros(n),
            derivatives: std::array::from_fn(|_| DMatrix::zeros(n, n)),
        }
    }

    fn evaluate(&mut self, d: &mut dyn Dynamics, s: &RandomState) -> Result<(), DynamicsError> {
        d.mass_matrix(&s.q, &mut self.m)?;
        d.bias(&s.q, &s.qd, &mut self.b)?;
        d.gravity(&s.q, &mut self.g)?;
        d.inverse_dynamics(&s.q, &s.qd, &s.qdd, &mut self.tau)?;
        d.forward_dynamics(&s.q, &s.qd, &s.tau, &mut self.qdd)
    }

    /// The derivatives of inverse dynamics at (q, q̇, q̈) and of forward
    /// dynamics at (q, q̇, τ), the states the values are taken at.
    fn differentiate(
        &mut self,
        d: &mut dyn Dynamics,
        s: &RandomState,
    ) -> Result<(), DynamicsError> {
        let [dtau_dq, dtau_dqd, dqdd_dq, dqdd_dqd, minv] = &mut self.derivatives;
        d.rnea_derivatives(&s.q, &s.qd, &s.qdd, dtau_dq, dtau_dqd)?;
        d.aba_derivatives(&s.q, &s.qd, &s.tau, dqdd_dq, dqdd_dqd, minv)
    }
}

/// The largest block of states drawn at a time: about 2^20 joint values,
/// so that memory stays bounded whatever `--states` and the arm's size.
fn block_states(dof: usize) -> usize {
    ((1 << 20) / (4 * dof.max(1))).max(1)
}

/// The fewest states the derivatives are compared at (all of them when
/// there are fewer): a wrong derivative shows at almost every state, and on
/// the 48-joint chain each state costs Rapier 384 engine queries (at 8
/// states the cross-check took 13 s instead of 8).
pub const MIN_DERIVATIVE_STATES: usize = 4;

/// The stride through the states at which the derivatives are compared: a
/// model without analytic derivatives differences its inverse and forward
/// dynamics centrally, 2n evaluations each for ∂/∂q and ∂/∂q̇ (8n in all),
/// against the 5 evaluations of its values at a state; at 5/(8n) of the
/// states, at least [`MIN_DERIVATIVE_STATES`], its derivatives cost about as
/// much as its values, so the term comparison takes at most about twice as
/// long as without them.
fn derivative_stride(states: usize, dof: usize) -> usize {
    let wanted = (5 * states)
        .div_ceil(8 * dof.max(1))
        .max(MIN_DERIVATIVE_STATES)
        .min(states)
        .max(1);
    states.div_ceil(wanted).max(1)
}

/// The number of states (every stride-th, the first among
/// them) at which the derivatives are compared.
pub fn derivative_states(states: usize, dof: usize) -> usize {
    states.div_ceil(derivative_stride(states, dof))
}

/// The gaps of `candidate` against `reference` over `states`, numbered from
/// `first` in the whole stream, each model built afresh (one workspace per
/// thread), and the largest gravity torque over every direction of gravity
/// ([`recursive::gravity_bound`]) seen at those states.
fn gaps_over(
    model: &ArmModel,
    (candidate, reference): (&ModelBuilder, &ModelBuilder),
    (first, stride): (usize, usize),
    states: &[RandomState],
) -> Result<Gaps, DynamicsError> {
    let n = model.dof();
    let (mut c, mut r) = (candidate.build(model)?, reference.build(model)?);
    // The derivatives on models of their own: an engine's values may depend
    // on the states it was queried at before (Rapier's at rounding level,
    // 1e-6 on the paper's rods), and the values stay as they were without
    // the derivatives.
    let (mut dc, mut dr) = (candidate.build(model)?, reference.build(model)?);
    let (mut a, mut b) = (Outputs::new(n), Outputs::new(n));
    let chain = recursive::Chain::new(model);
    let mut ws = recursive::Workspace::new(&chain);
    let (mut bound, mut scratch) = (DVector::zeros(n), DVector::zeros(n));
    let mut gaps = Gaps::default();
    for (k, s) in states.iter().enumerate() {
        a.evaluate(c.as_mut(), s)?;
        b.evaluate(r.as_mut(), s)?;
        let g = &mut gaps.terms;
        g[0].add(a.m.as_slice(), b.m.as_slice());
        g[1].add(a.b.as_slice(), b.b.as_slice());
        g[2].add(a.g.as_slice(), b.g.as_slice());
        g[3].add(a.tau.as_slice(), b.tau.as_slice());
        g[4].add(a.qdd.as_slice(), b.qdd.as_slice());
        if candidate.judged() && (first + k) % stride == 0 {
            a.differentiate(dc.as_mut(), s)?;
            b.differentiate(dr.as_mut(), s)?;
            for (gap, (x, y)) in g[VALUES..]
                .iter_mut()
                .zip(a.derivatives.iter().zip(&b.derivatives))
            {
                gap.add(x.as_slice(), y.as_slice());
            }
            gaps.q_max = gaps.q_max.max(s.q.amax());
        }
        recursive::gravity_bound(&chain, &mut ws, &s.q, &mut bound, &mut scratch);
        gaps.gravity_bound = gaps.gravity_bound.max(bound.amax());
    }
    Ok(gaps)
}

/// What [`compare`] finds: the errors, and the floor of the derivatives'
/// central differences ([`derivative_floor`]).
struct Comparison {
    errors: TermErrors,
    derivatives: DerivativeErrors,
    floor: f64,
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
) -> Result<Comparison, DynamicsError> {
    let mut gaps = Gaps::default();
    let mut rng = SplitMix64::new(options.seed);
    let threads = par::threads();
    let stride = derivative_stride(options.states, model.dof());
    let mut left = options.states;
    while left > 0 {
        let first = options.states - left;
        let block: Vec<RandomState> = (0..left.min(block_states(model.dof())))
            .map(|_| RandomState::draw(model, &mut rng))
            .collect();
        left -= block.len();
        let size = block.len().div_ceil(threads);
        let chunks: Vec<&[RandomState]> = block.chunks(size).collect();
        let parts = par::map_init(
            &chunks,
            || (),
            |(), k, states| {
                gaps_over(
                    model,
                    (candidate, reference),
                    (first + k * size, stride),
                    states,
                )
            },
        );
        for part in parts {
            gaps.merge(&part?);
        }
    }
    let g = &gaps.terms;
    // b, G and τ are all joint torques: a term whose reference is zero (b of
    // a one-joint arm, G without gravity) is judged against its neighbours'
    // scale, floored as the audit floors a zero entry.
    let torques = g[1].scale.max(g[2].scale).max(g[3].scale);
    let neighbours = NEIGHBOUR_FLOOR * torques;
    // G of an arm whose axes are parallel to gravity (a planar arm lying
    // flat, example-robot-data's TwoDofs) is zero, but its rounding is
    // that of its links' weights: judged against a fraction of them.
    let weights = GRAVITY_BOUND_FLOOR * gaps.gravity_bound;
    let errors = |k: usize| g[k].relative(0.0);
    let derivatives = DerivativeErrors {
        dtau_dq: errors(5),
        dtau_dqd: errors(6),
        dqdd_dq: errors(7),
        dqdd_dqd: errors(8),
        minv: errors(9),
    };
    let values = TermErrors {
        mass: g[0].relative(0.0),
        bias: g[1].relative(neighbours),
        gravity: g[2].relative(neighbours.max(weights)),
        inverse_dynamics: g[3].relative(neighbours),
        forward_dynamics: g[4].relative(0.0),
        derivatives: candidate.judged().then(|| derivatives.max()),
    };
    let n = model.dof() as f64;
    let h_max = f64::EPSILON.cbrt() * gaps.q_max.max(1.0);
    // (function's scale, its noise: the candidate's error plus the reference's own rounding nε)
    let tau = (g[3].scale, values.inverse_dynamics + n * f64::EPSILON);
    let qdd = (g[4].scale, values.forward_dynamics + n * f64::EPSILON);
    let floor: [f64; 5] = [
        derivative_floor(tau, g[5].scale, Some(h_max)),
        derivative_floor(tau, g[6].scale, None),
        derivative_floor(qdd, g[7].scale, Some(h_max)),
        derivative_floor(qdd, g[8].scale, None),
        // M⁻¹ is not differenced: it carries q̈'s relative error.
        qdd.1,
    ];
    let floor = floor.into_iter().fold(0.0, f64::max);
    Ok(Comparison {
        errors: values,
        derivatives,
        floor,
    })
}

/// The error of a central difference of f, relative to the scale `s_d` of
/// the derivative, at steps h = ∛ε·max(1, |x_j|) (the trait's defaults):
///
/// ```text
/// |D_h f − f'| ≤ h²/6 |f‴| + η S_f / h
/// ```
///
/// truncation plus the noise δ of the two values, |δ| ≤ η S_f with
/// `(S_f, η)` = `function`, f's scale over the states and its relative
/// noise, each value's error against the reference plus the reference's own
/// rounding nε (the rounding term is largest at the smallest step, ∛ε). In q̇
/// (`h_max` None) τ and q̈ are quadratic and f‴ = 0. In a revolute angle q_j,
/// τ is a trigonometric polynomial of degree 2 (M is a sum of Jᵀ I J, each J
/// linear in cos q_j, sin q_j), so Bernstein's inequality bounds
/// |f‴| ≤ 2³ S_f; in a prismatic displacement it is a polynomial of degree 2,
/// f‴ = 0. So the truncation is at most (4/3) h_max² S_f, h_max = ∛ε·max(1,
/// max |q_j|) (π∛ε on a full turn: 4.8e-10 of S_f). q̈ = M⁻¹(τ − b − G) is
/// not such a polynomial; it is given τ's bound, which the measured errors
/// of every shipped arm sit below (tests/crosscheck_derivatives.rs).
pub fn derivative_floor(function: (f64, f64), s_d: f64, h_max: Option<f64>) -> f64 {
    let (s_f, eta) = function;
    let truncation = h_max.map_or(0.0, |h| 4.0 / 3.0 * h * h * s_f);
    let rounding = eta * s_f / f64::EPSILON.cbrt();
    (truncation + rounding) / s_d.max(f64::MIN_POSITIVE)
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
    let reference_differenced = options.reference.build(model)?.derivatives_by_differences();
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
                derivative_errors: None,
                tolerance: options.tolerance,
                derivative_tolerance: options.tolerance,
                derivatives_judged: false,
                derivatives_by: None,
                derivative_states: 0,
                agrees: None,
            },
            Ok(built) => {
                let found = compare(model, builder, &options.reference, options)?;
                let judged = builder.judged();
                let tolerance = if is_rapier(name) {
                    options.tolerance.max(rapier_floor(model))
                } else {
                    options.tolerance
                };
                let differenced = built.derivatives_by_differences();
                let floor = if differenced || reference_differenced {
                    found.floor
                } else {
                    0.0
                };
                let derivative_tolerance = tolerance.max(floor.min(MAX_RAPIER_FLOOR));
                let derivatives_judged = judged && floor <= MAX_RAPIER_FLOOR;
                let errors = found.errors;
                ModelAgreement {
                    model: name.to_string(),
                    available: true,
                    reason: (!judged).then(|| {
                        "the equations as printed: judged item by item by `audit`".to_string()
                    }),
                    agrees: judged.then(|| {
                        errors.values_max() <= tolerance
                            && (!derivatives_judged
                                || errors.derivatives.is_none_or(|e| e <= derivative_tolerance))
                    }),
                    tolerance,
                    derivative_tolerance,
                    derivatives_judged,
                    derivatives_by: Some(if differenced {
                        "central differences"
                    } else {
                        "analytic"
                    }),
                    derivative_states: if judged {
                        derivative_states(options.states, model.dof())
                    } else {
                        0
                    },
                    errors: Some(errors),
                    derivative_errors: judged.then_some(found.derivatives),
                }
            }
        };
        rows.push(row);
    }
    Ok(rows)
}
