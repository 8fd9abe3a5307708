//! `audit`: are a set of derived equations right for this arm?
//!
//! Each item of an [`Equations`] file is evaluated at many random states and
//! compared with a reference: a dynamics model built from the URDF
//! (`recursive` by default) for M, b and G, the chain's forward kinematics
//! for fk items, and the sampled configuration itself for ik items (the
//! target is the forward kinematics of a sampled q on the file's branch).
//!
//! Verdicts: `holds` when the largest error over the states stays within the
//! tolerance times each state's scale, both at the URDF's parameters and on
//! random arms of the same shape ([`family`]); `holds-if` when it holds at the
//! URDF's parameters only, with the equality of two same-kind parameters
//! under which it holds when one is found; `wrong` otherwise.
//!
//! Each state is judged against its own scale: the largest entry of the
//! matrix or vector the term belongs to at that state (for a relation, the
//! larger side; for fk, the position's largest coordinate; π for an angle;
//! 1 for a rotation entry). A structurally zero term (M12) is so judged
//! against its neighbours' size rather than against rounding noise, and a
//! term that grows large somewhere (exp(10 q1)) cannot hide an error where
//! it is small. `max_rel_error` is the largest of the
//! states' relative errors; `scale` is the largest |reference value|.

pub mod coriolis;
pub mod diagnose;
pub mod equations;
pub mod expr;
pub mod family;
pub mod ideal;

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{DMatrix, DVector, Isometry3};
use serde::Serialize;
use thiserror::Error;

use crate::dynamics::{Dynamics, DynamicsError};
use crate::kinematics::body_poses;
use crate::model::{ArmModel, JointKind};
use crate::registry::{ModelBuilder, RECURSIVE};
use crate::rng::SplitMix64;
use equations::{Binding, Equations, EquationsError, Item, Term};
use family::{Family, body_length, body_of, body_offset};

/// Why an audit could not run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum AuditError {
    /// The equations file is wrong.
    #[error(transparent)]
    Equations(#[from] EquationsError),
    /// A parameter names a link the chain does not have.
    #[error(
        "{file}: parameter '{parameter}' names link '{link}', which is not a body of the chain in {urdf}"
    )]
    UnknownLink {
        /// The file.
        file: String,
        /// The URDF.
        urdf: String,
        /// The parameter.
        parameter: String,
        /// The link.
        link: String,
    },
    /// An fk item or the `[ik]` section names a frame the chain does not have.
    #[error("{file}: {place} names frame '{frame}'; frames are the chain's bodies and the tip")]
    UnknownFrame {
        /// The file.
        file: String,
        /// Where in the file (item and key).
        place: String,
        /// The frame.
        frame: String,
    },
    /// The reference model failed.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// An edited arm (a random family member, an idealisation) that is not valid.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// The exact derivation of a reference term failed.
    #[error("{urdf}: cannot derive the Christoffel matrix: {message}")]
    Derivation {
        /// The URDF.
        urdf: String,
        /// What is wrong.
        message: String,
    },
    /// The `[ik]` section's requirement rejects every sample.
    #[error("{file}: [ik] require is never positive in the sampled box")]
    NoSample {
        /// The file.
        file: String,
    },
}

/// How the audit samples and judges.
#[derive(Debug, Clone, PartialEq)]
pub struct AuditOptions {
    /// Relative tolerance of `holds` (of the term's scale).
    pub tolerance: f64,
    /// States per item at the URDF's parameters.
    pub states: usize,
    /// Random arms of the same shape, for `holds` versus `holds-if`.
    pub families: usize,
    /// States per item on each random arm (at most `states`).
    pub family_states: usize,
    /// Seed of every random draw.
    pub seed: u64,
    /// The reference dynamics model.
    pub reference: ModelBuilder,
}

impl Default for AuditOptions {
    fn default() -> Self {
        AuditOptions {
            tolerance: 1e-6,
            states: 1000,
            families: 12,
            family_states: 100,
            seed: 2024,
            reference: RECURSIVE,
        }
    }
}

/// The verdict on one item: `holds` within tolerance everywhere sampled,
/// for any parameters; `holds-if` at this URDF's parameters only; `wrong`
/// beyond tolerance at this URDF's parameters.
pub use crate::verdict::Verdict;

/// Where an item is furthest from the truth.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Worst {
    /// Joint positions there.
    pub q: Vec<f64>,
    /// Joint velocities there (dynamics items).
    pub qd: Option<Vec<f64>>,
    /// The target position there (ik items).
    pub target: Option<[f64; 3]>,
    /// The correct value there.
    pub expected: f64,
    /// The item's value there (null when not a number).
    pub claimed: f64,
}

/// The audit of one item.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ItemReport {
    /// The item id.
    pub id: String,
    /// The term it claims, as written.
    pub term: String,
    /// The expression, as written.
    pub expr: String,
    /// holds, holds-if or wrong.
    pub verdict: Verdict,
    /// Largest |claimed − expected| at the URDF's parameters.
    pub max_abs_error: f64,
    /// The largest error of a state over that state's scale.
    pub max_rel_error: f64,
    /// The term's scale: its largest |reference value| over the states.
    pub scale: f64,
    /// For holds-if: the condition found, or a sentence saying none was.
    pub condition: Option<String>,
    /// Largest relative error seen on random arms of the same shape.
    pub family_rel_error: Option<f64>,
    /// The worst state at the URDF's parameters.
    pub worst: Option<Worst>,
    /// The file's note.
    pub note: Option<String>,
    /// For wrong and holds-if items whose expression is a trigonometric
    /// polynomial: yours − correct, exact, in the equations language.
    pub difference: Option<String>,
    /// The correct term in the file's parameters (with `difference`).
    pub correct: Option<String>,
}

/// The whole audit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AuditReport {
    /// The equations file.
    pub equations: String,
    /// Its title.
    pub title: Option<String>,
    /// The URDF.
    pub urdf: String,
    /// The reference dynamics model.
    pub reference: String,
    /// The tolerance used.
    pub tolerance: f64,
    /// States per item at the URDF's parameters.
    pub states: usize,
    /// Random arms per item.
    pub families: usize,
    /// Parameter values at the URDF.
    pub parameters: Vec<(String, f64)>,
    /// One entry per item, in file order.
    pub items: Vec<ItemReport>,
}

impl AuditReport {
    /// Number of items with a given verdict.
    pub fn count(&self, verdict: Verdict) -> usize {
        self.items.iter().filter(|i| i.verdict == verdict).count()
    }

    /// The wrong items, split by the equations format's convention for a
    /// print that can be read two ways: each reading is an item of its own,
    /// `X.literal` (as the characters stand) or `X.intended` (as the
    /// derivation needs). A wrong reading whose other reading of the same `X`
    /// holds (or holds under a condition) is an alternative reading; every
    /// other wrong item is a misprint: no reading of what is printed holds.
    pub fn wrong_split(&self) -> WrongSplit {
        let stem = |id: &str| {
            id.strip_suffix(".literal")
                .or_else(|| id.strip_suffix(".intended"))
                .map(str::to_string)
        };
        let mut split = WrongSplit::default();
        for item in self.items.iter().filter(|i| i.verdict == Verdict::Wrong) {
            let other = stem(&item.id).and_then(|x| {
                self.items.iter().find(|o| {
                    o.id != item.id
                        && stem(&o.id).as_deref() == Some(x.as_str())
                        && o.verdict != Verdict::Wrong
                })
            });
            match other {
                Some(o) => split.alternative_readings.push(AlternativeReading {
                    item: item.id.clone(),
                    other_reading: o.id.clone(),
                    other_verdict: o.verdict,
                }),
                None => split.misprints.push(item.id.clone()),
            }
        }
        split
    }
}

/// The wrong items of an audit, as [`AuditReport::wrong_split`] splits them.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct WrongSplit {
    /// Items no reading of whose print holds.
    pub misprints: Vec<String>,
    /// Wrong readings of a print whose other reading holds.
    pub alternative_readings: Vec<AlternativeReading>,
}

/// A wrong reading of a print that can be read two ways, and the reading
/// that holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlternativeReading {
    /// The wrong reading's item.
    pub item: String,
    /// The other reading's item.
    pub other_reading: String,
    /// Its verdict (holds or holds-if).
    pub other_verdict: Verdict,
}

/// The parameter values of an arm.
pub(crate) fn bind(model: &ArmModel, eq: &Equations) -> Result<Vec<f64>, AuditError> {
    eq.bindings
        .iter()
        .map(|(name, binding)| {
            let body = |link: &str| {
                body_of(model, link).ok_or_else(|| AuditError::UnknownLink {
                    file: eq.file.clone(),
                    urdf: model.source().to_string(),
                    parameter: name.clone(),
                    link: link.to_string(),
                })
            };
            Ok(match binding {
                Binding::Value(v) => *v,
                Binding::Gravity => model.gravity().norm(),
                Binding::Mass(l) => model.bodies()[body(l)?].inertial.mass,
                Binding::Length(l) => body_length(model, body(l)?),
                Binding::Offset(l, i) => body_offset(model, body(l)?)[*i],
                Binding::Com(l, i) => model.bodies()[body(l)?].inertial.com[*i],
                Binding::Inertia(l, r, c) => model.bodies()[body(l)?].inertial.inertia[(*r, *c)],
                Binding::InertiaOrigin(l, r, c) => {
                    model.bodies()[body(l)?].inertial.inertia_about_origin()[(*r, *c)]
                }
            })
        })
        .collect()
}

/// Error and scale of one item over a set of states.
#[derive(Debug, Clone, Default)]
struct Measure {
    max_abs: f64,
    /// The largest error of a state over that state's scale.
    max_rel: f64,
    term_scale: f64,
    group_scale: f64,
    worst: Option<Worst>,
}

impl Measure {
    /// The term's scale over all states (reported; the verdict uses each
    /// state's own).
    fn scale(&self) -> f64 {
        self.term_scale
            .max(1e-6 * self.group_scale)
            .max(f64::MIN_POSITIVE)
    }

    fn relative(&self) -> f64 {
        self.max_rel
    }

    fn record(
        &mut self,
        expected: f64,
        claimed: f64,
        group: f64,
        error: f64,
        at: impl FnOnce() -> Worst,
    ) {
        let error = if error.is_nan() { f64::INFINITY } else { error };
        self.term_scale = self.term_scale.max(expected.abs());
        self.group_scale = self.group_scale.max(group);
        // This state's own scale: a constant offset of 1 is wrong wherever
        // the term is of order 1, however large it grows elsewhere.
        let scale = expected.abs().max(group).max(f64::MIN_POSITIVE);
        let relative = if scale.is_finite() {
            error / scale
        } else {
            f64::INFINITY
        };
        let relative = if relative.is_nan() {
            f64::INFINITY
        } else {
            relative
        };
        self.max_abs = self.max_abs.max(error);
        if relative > self.max_rel || self.worst.is_none() {
            self.max_rel = self.max_rel.max(relative);
            let mut w = at();
            w.expected = expected;
            w.claimed = claimed;
            self.worst = Some(w);
        }
    }
}

/// Evaluates items on one arm: its parameters, its reference model, buffers.
struct Evaluator<'a> {
    model: ArmModel,
    eq: &'a Equations,
    reference: Box<dyn Dynamics>,
    table: Vec<f64>,
    m: DMatrix<f64>,
    v: DVector<f64>,
    poses: Vec<Isometry3<f64>>,
    /// Scratch of the items' programs.
    stack: Vec<f64>,
    /// The exact Christoffel matrix, when the file has C items (made on
    /// first use from `shape_of` when that is given).
    coriolis: Option<coriolis::Reference>,
    /// Another arm's Christoffel terms, to be taken at this arm's values.
    shape_of: Option<&'a coriolis::Reference>,
}

/// A frame by link name, else by chain position: `tip`, or `body N` (also
/// written `bodyN`; 0 is the base).
fn frame_index(model: &ArmModel, frame: &str) -> Option<usize> {
    if frame == model.tip() {
        return Some(model.dof() + 1);
    }
    if let Some(k) = model.bodies().iter().position(|b| b.name == frame) {
        return Some(k);
    }
    if frame == "tip" {
        return Some(model.dof() + 1);
    }
    frame
        .strip_prefix("body")?
        .trim()
        .parse::<usize>()
        .ok()
        .filter(|&k| k < model.bodies().len())
}

impl<'a> Evaluator<'a> {
    /// The evaluator of `model`; its Christoffel reference is `christoffel`'s
    /// terms at this arm's values when given (see [`coriolis::Reference::for_arm`]).
    fn new(
        model: ArmModel,
        eq: &'a Equations,
        reference: ModelBuilder,
        christoffel: Option<&'a coriolis::Reference>,
    ) -> Result<Self, AuditError> {
        let params = bind(&model, eq)?;
        let mut table = vec![0.0; eq.layout.len()];
        table[..params.len()].copy_from_slice(&params);
        let n = model.dof();
        let has_c = eq
            .items
            .iter()
            .any(|i| matches!(i.term, Term::Coriolis(..)));
        Ok(Evaluator {
            coriolis: match christoffel {
                None if has_c => Some(coriolis::Reference::new(&model)?),
                _ => None,
            },
            shape_of: christoffel.filter(|_| has_c),
            reference: reference.build(&model)?,
            model,
            eq,
            table,
            m: DMatrix::zeros(n, n),
            v: DVector::zeros(n),
            poses: vec![Isometry3::identity(); n + 1],
            stack: Vec::new(),
        })
    }

    /// The Christoffel terms this evaluator has or will take at its values.
    fn christoffel(&self) -> Option<&coriolis::Reference> {
        self.coriolis.as_ref().or(self.shape_of)
    }

    fn frame(&self, index: usize) -> Isometry3<f64> {
        match self.poses.get(index) {
            Some(p) => *p,
            None => self.poses[self.model.dof()] * self.model.tool(),
        }
    }

    fn random_q(
        &self,
        rng: &mut SplitMix64,
        lower: Option<&[f64]>,
        upper: Option<&[f64]>,
    ) -> DVector<f64> {
        DVector::from_iterator(
            self.model.dof(),
            self.model.joints().iter().enumerate().map(|(i, j)| {
                let (lo, hi) = match (lower, upper) {
                    (Some(l), Some(u)) => (l[i], u[i]),
                    _ if j.kind == JointKind::Prismatic => {
                        (j.limits.lower.max(-0.5), j.limits.upper.min(0.5))
                    }
                    _ => (
                        j.limits.lower.max(-std::f64::consts::PI),
                        j.limits.upper.min(std::f64::consts::PI),
                    ),
                };
                rng.uniform(lo, hi)
            }),
        )
    }

    fn set_joints(&mut self, q: &DVector<f64>, qd: &DVector<f64>) {
        let (qs, qds) = (self.eq.layout.q_slot(), self.eq.layout.qd_slot());
        let n = q.len();
        self.table[qs..qs + n].copy_from_slice(q.as_slice());
        self.table[qds..qds + n].copy_from_slice(qd.as_slice());
    }

    /// A configuration on the [ik] branch, its target, and the definitions.
    fn ik_sample(&mut self, rng: &mut SplitMix64) -> Result<(DVector<f64>, [f64; 3]), AuditError> {
        let ik = self.eq.ik.as_ref().ok_or_else(|| AuditError::NoSample {
            file: self.eq.file.clone(),
        })?;
        let frame =
            frame_index(&self.model, &ik.frame).ok_or_else(|| AuditError::UnknownFrame {
                file: self.eq.file.clone(),
                place: "[ik] frame".into(),
                frame: ik.frame.clone(),
            })?;
        let zero = DVector::zeros(self.model.dof());
        for _ in 0..10_000 {
            let q = self.random_q(rng, Some(&ik.q_lower), Some(&ik.q_upper));
            self.set_joints(&q, &zero);
            if ik
                .require
                .as_ref()
                // NaN (a `require` of 0/0) fails as surely as ≤ 0.
                .is_some_and(|r| {
                    let v = r.eval(&self.table);
                    v.is_nan() || v <= 0.0
                })
            {
                continue;
            }
            body_poses(&self.model, &q, &mut self.poses);
            let p = self.frame(frame).translation.vector;
            let ts = self.eq.layout.target_slot();
            self.table[ts..ts + 3].copy_from_slice(p.as_slice());
            let ds = self.eq.layout.definition_slot();
            for (k, d) in ik.definitions.iter().enumerate() {
                self.table[ds + k] = d.eval(&self.table);
            }
            return Ok((q, [p.x, p.y, p.z]));
        }
        Err(AuditError::NoSample {
            file: self.eq.file.clone(),
        })
    }

    fn measure(&mut self, item: &Item, states: usize, seed: u64) -> Result<Measure, AuditError> {
        let mut rng = SplitMix64::new(seed);
        let mut out = Measure::default();
        let frame = match &item.term {
            Term::Position(f, _) | Term::Rotation(f, ..) => Some(
                frame_index(&self.model, f).ok_or_else(|| AuditError::UnknownFrame {
                    file: self.eq.file.clone(),
                    place: format!("item '{}'", item.id),
                    frame: f.clone(),
                })?,
            ),
            _ => None,
        };
        if let (Term::Coriolis(..), None, Some(shape)) = (&item.term, &self.coriolis, self.shape_of)
        {
            self.coriolis = Some(shape.for_arm(&self.model)?);
        }
        for _ in 0..states {
            if item.term.is_inverse_kinematics() {
                let (q, target) = self.ik_sample(&mut rng)?;
                let claimed = item.program.eval(&self.table, &mut self.stack);
                let (expected, value, error, group) = match item.term {
                    Term::Ik(j) => {
                        let mut d = claimed - q[j];
                        if self.model.joints()[j].kind.is_rotational() {
                            d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                                - std::f64::consts::PI;
                        }
                        (q[j], claimed, d.abs(), std::f64::consts::PI)
                    }
                    _ => {
                        let rhs = item.rhs.as_ref().map_or(0.0, |r| r.eval(&self.table));
                        (
                            claimed,
                            rhs,
                            (claimed - rhs).abs(),
                            claimed.abs().max(rhs.abs()),
                        )
                    }
                };
                out.record(expected, value, group, error, || Worst {
                    q: q.iter().copied().collect(),
                    qd: None,
                    target: Some(target),
                    expected,
                    claimed: value,
                });
                continue;
            }
            let q = self.random_q(&mut rng, None, None);
            let qd = if item.term.is_dynamics() {
                DVector::from_fn(q.len(), |_, _| rng.uniform(-2.0, 2.0))
            } else {
                DVector::zeros(q.len())
            };
            self.set_joints(&q, &qd);
            let claimed = item.program.eval(&self.table, &mut self.stack);
            let (expected, group) = match &item.term {
                Term::Mass(i, j) => {
                    self.reference.mass_matrix(&q, &mut self.m)?;
                    (self.m[(*i, *j)], self.m.amax())
                }
                Term::Coriolis(i, j) => match &mut self.coriolis {
                    Some(c) => c.entry(*i, *j, &q, &qd),
                    None => {
                        return Err(AuditError::Derivation {
                            urdf: self.model.source().to_string(),
                            message: "no Christoffel reference".into(),
                        });
                    }
                },
                Term::Bias(i) => {
                    self.reference.bias(&q, &qd, &mut self.v)?;
                    (self.v[*i], self.v.amax())
                }
                Term::Gravity(i) => {
                    self.reference.gravity(&q, &mut self.v)?;
                    (self.v[*i], self.v.amax())
                }
                Term::Position(_, c) => {
                    body_poses(&self.model, &q, &mut self.poses);
                    let p = self.frame(frame.unwrap_or(0)).translation.vector;
                    (p[*c], p.amax())
                }
                Term::Rotation(_, r, c) => {
                    body_poses(&self.model, &q, &mut self.poses);
                    let rot = self.frame(frame.unwrap_or(0)).rotation.to_rotation_matrix();
                    (rot.matrix()[(*r, *c)], 1.0)
                }
                // Sampled by their own routines before this loop is reached.
                Term::Ik(_) | Term::Relation => {
                    return Err(AuditError::Derivation {
                        urdf: self.model.source().to_string(),
                        message: format!("item {} is not sampled as a term", item.id),
                    });
                }
            };
            let dynamic = item.term.is_dynamics();
            out.record(expected, claimed, group, (claimed - expected).abs(), || {
                Worst {
                    q: q.iter().copied().collect(),
                    qd: dynamic.then(|| qd.iter().copied().collect()),
                    target: None,
                    expected,
                    claimed,
                }
            });
        }
        Ok(out)
    }
}

/// Runs the audit of every item of `eq` on `model`.
///
/// # Example
///
/// ```
/// use armcheck::audit::{AuditOptions, Verdict, audit, equations::Equations};
/// use armcheck::{ArmModel, LoadOptions};
///
/// let arm = ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "arm", &LoadOptions::default())?;
/// // G3 of the paper, eq (30): right; M33 of eq (22) with ½ for ⅓: wrong (no
/// // idealisation gives ½: a slender rod gives ⅓, a point mass at mid-length ¼).
/// let mine = r#"
/// [parameters]
/// m3 = "mass(link3)"
/// a3 = "length(link3)"
/// g = "gravity"
///
/// [[item]]
/// id = "G3"
/// term = "G[3]"
/// expr = "1/2*m3*g*a3*cos(q2 + q3)"
///
/// [[item]]
/// id = "M33"
/// term = "M[3,3]"
/// expr = "1/2*m3*a3^2"
/// "#;
/// let eq = Equations::from_str(mine, "mine.toml", arm.dof())?;
/// let options = AuditOptions { states: 50, families: 2, ..AuditOptions::default() };
/// let report = audit(&arm, &eq, &options)?;
/// assert_eq!(report.items[0].verdict, Verdict::Holds);
/// assert_eq!(report.items[1].verdict, Verdict::Wrong);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn audit(
    model: &ArmModel,
    eq: &Equations,
    options: &AuditOptions,
) -> Result<AuditReport, AuditError> {
    audit_with_progress(model, eq, options, &|_, _| {})
}

/// [`audit`], calling `progress(done, total)` as each item is judged (from any thread).
pub fn audit_with_progress(
    model: &ArmModel,
    eq: &Equations,
    options: &AuditOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<AuditReport, AuditError> {
    let params = bind(model, eq)?;
    // Built once here so that a file that cannot be evaluated fails first;
    // its exact Christoffel terms serve every other arm of the same shape.
    let first = Evaluator::new(model.clone(), eq, options.reference.clone(), None)?;
    let christoffel = first.christoffel();
    let mut rng = SplitMix64::new(options.seed);
    let families: Vec<Family> = (0..options.families)
        .map(|_| Family::random(model, &mut rng))
        .collect();
    // Items are independent (each has its own seed): with the feature
    // `parallel` they run on all cores, each thread with its own evaluator
    // and diagnoser, and come out in file order, identical to a sequential run.
    let judged = AtomicUsize::new(0);
    let results: Vec<Result<ItemReport, AuditError>> = crate::par::map_init(
        &eq.items,
        || (None, None),
        |(evaluator, diagnoser), k, item| {
            let at_urdf = match evaluator {
                Some(e) => e,
                None => evaluator.insert(Evaluator::new(
                    model.clone(),
                    eq,
                    options.reference.clone(),
                    christoffel,
                )?),
            };
            let report = audit_item(model, eq, options, &families, (k, item), at_urdf, diagnoser);
            progress(judged.fetch_add(1, Ordering::Relaxed) + 1, eq.items.len());
            report
        },
    );
    let mut items = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    coriolis::judge_matrix(model, eq, options, &mut items)?;
    Ok(AuditReport {
        equations: eq.file.clone(),
        title: eq.title.clone(),
        urdf: model.source().to_string(),
        reference: options.reference.name().to_string(),
        tolerance: options.tolerance,
        states: options.states,
        families: options.families,
        parameters: eq.layout.parameters.iter().cloned().zip(params).collect(),
        items,
    })
}

/// One item's verdict, errors, condition and diagnosis.
fn audit_item<'a>(
    model: &ArmModel,
    eq: &'a Equations,
    options: &AuditOptions,
    families: &[Family],
    (k, item): (usize, &Item),
    at_urdf: &mut Evaluator<'a>,
    diagnoser: &mut Option<Option<diagnose::Diagnoser<'a>>>,
) -> Result<ItemReport, AuditError> {
    let seed = options.seed.wrapping_add(k as u64);
    let measure = at_urdf.measure(item, options.states, seed)?;
    let holds_here = measure.relative() <= options.tolerance;
    let (verdict, condition, family_rel_error) = if !holds_here {
        // Idealising links changes only their inertia: kinematic and IK
        // items cannot be helped.
        let ideal = if item.term.is_dynamics() {
            find_idealisation(model, eq, item, options, seed, &measure, at_urdf)?
        } else {
            None
        };
        match ideal {
            Some(condition) => (Verdict::HoldsIf, Some(condition), None),
            None => (Verdict::Wrong, None, None),
        }
    } else {
        let christoffel = at_urdf.christoffel();
        let worst = worst_on_families(model, eq, item, families, options, seed, christoffel)?;
        if worst <= options.tolerance {
            (Verdict::Holds, None, Some(worst))
        } else {
            let condition = find_condition(model, eq, item, families, options, seed, christoffel)?;
            (Verdict::HoldsIf, Some(condition), Some(worst))
        }
    };
    let diagnosis = if verdict == Verdict::Holds {
        None
    } else {
        diagnoser
            .get_or_insert_with(|| diagnose::Diagnoser::new(model, eq))
            .as_ref()
            .and_then(|d| d.diagnose(item, model.tip()))
    };
    let (difference, correct) =
        diagnosis.map_or((None, None), |d| (Some(d.difference), Some(d.correct)));
    Ok(ItemReport {
        id: item.id.clone(),
        term: term_text(&item.term),
        expr: item.text.clone(),
        verdict,
        max_abs_error: measure.max_abs,
        max_rel_error: measure.relative(),
        scale: measure.scale(),
        condition,
        family_rel_error,
        worst: measure.worst,
        note: item.note.clone(),
        difference,
        correct,
    })
}

/// The smallest sets of links whose idealisation (slender rods, then point
/// masses) makes a failing item hold, as a condition naming them and the
/// error at the URDF's own parameters; None when no idealisation helps.
fn find_idealisation(
    model: &ArmModel,
    eq: &Equations,
    item: &Item,
    options: &AuditOptions,
    seed: u64,
    at_urdf: &Measure,
    base: &Evaluator,
) -> Result<Option<String>, AuditError> {
    let mut found: Vec<String> = Vec::new();
    let mut size = usize::MAX;
    for bodies in ideal::subsets(model.dof()) {
        if bodies.len() > size {
            break;
        }
        for how in ideal::Idealisation::ALL {
            let Some(arm) = ideal::idealise(model, &bodies, how)? else {
                continue;
            };
            let mut e = Evaluator::new(arm, eq, options.reference.clone(), base.christoffel())?;
            if e.measure(item, options.states, seed)?.relative() <= options.tolerance {
                found.push(ideal::describe(model, &bodies, how));
                size = bodies.len();
            }
        }
    }
    Ok((!found.is_empty()).then(|| {
        format!(
            "{} (at this URDF's parameters the error is {:.2e}, {:.2e} relative)",
            found.join(" or "),
            at_urdf.max_abs,
            at_urdf.relative()
        )
    }))
}

/// The largest relative error of an item over the random arms.
fn worst_on_families(
    model: &ArmModel,
    eq: &Equations,
    item: &Item,
    families: &[Family],
    options: &AuditOptions,
    seed: u64,
    christoffel: Option<&coriolis::Reference>,
) -> Result<f64, AuditError> {
    let mut worst: f64 = 0.0;
    for family in families {
        let arm = family.apply(model)?;
        let mut e = Evaluator::new(arm, eq, options.reference.clone(), christoffel)?;
        let states = options.family_states.min(options.states);
        worst = worst.max(e.measure(item, states, seed)?.relative());
    }
    Ok(worst)
}

/// Equalities "p = p'" between same-kind parameters under which the item holds on every random arm.
fn find_condition(
    model: &ArmModel,
    eq: &Equations,
    item: &Item,
    families: &[Family],
    options: &AuditOptions,
    seed: u64,
    christoffel: Option<&coriolis::Reference>,
) -> Result<String, AuditError> {
    let mut found = Vec::new();
    for (i, (name_a, a)) in eq.bindings.iter().enumerate() {
        for (name_b, b) in &eq.bindings[i + 1..] {
            if a.kind() != b.kind() {
                continue;
            }
            let mut constrained = Vec::with_capacity(families.len());
            for f in families {
                let mut f = f.clone();
                if !f.impose_equal(model, a, b) {
                    break;
                }
                constrained.push(f);
            }
            if constrained.len() == families.len()
                && worst_on_families(model, eq, item, &constrained, options, seed, christoffel)?
                    <= options.tolerance
            {
                found.push(format!("{name_a} = {name_b}"));
            }
        }
    }
    Ok(if found.is_empty() {
        "holds at this URDF's parameter values; no equality of two same-kind parameters makes it hold in general"
            .to_string()
    } else {
        found.join(" or ")
    })
}

fn term_text(term: &Term) -> String {
    match term {
        Term::Mass(i, j) => format!("M[{},{}]", i + 1, j + 1),
        Term::Coriolis(i, j) => format!("C[{},{}]", i + 1, j + 1),
        Term::Bias(i) => format!("b[{}]", i + 1),
        Term::Gravity(i) => format!("G[{}]", i + 1),
        Term::Position(f, c) => format!("fk[{f}].{}", ["x", "y", "z"][*c]),
        Term::Rotation(f, r, c) => format!("fk[{f}].R[{},{}]", r + 1, c + 1),
        Term::Ik(j) => format!("ik[{}]", j + 1),
        Term::Relation => "relation".to_string(),
    }
}
