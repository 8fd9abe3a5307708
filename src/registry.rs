//! The model registry: every dynamics model by the name `--model` gives it
//! ([`ModelBuilder`], one constant each, [`ALL`]), the lookup by name and
//! its error, and the terms of several models at one state
//! (`armcheck dynamics`).
//!
//! It sits above the layers whose models it names (the general models in
//! [`crate::dynamics`], the engines, the paper's closed forms in
//! [`crate::paper_arm`]) and below the scenarios and the checks, which are
//! told which model to build without knowing the models themselves.

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

use crate::ArmModel;
use crate::dynamics::{Dynamics, DynamicsError, LAGRANGE_EULER_MAX_DOF, lagrange_euler, recursive};
#[cfg(feature = "rapier")]
use crate::engine::RapierDynamics;
use crate::number::list;
use crate::paper_arm::{ClosedForm, PaperPrinted, ThreeDof};

/// No model has the name asked for.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum RegistryError {
    /// No model has this name (or `mujoco`, in a build without its feature).
    #[error(
        "{}; the models are {known}",
        if name == "mujoco" && !cfg!(feature = "mujoco") {
            format!("model '{name}' is not built in: rebuild armcheck with `--features mujoco`")
        } else {
            format!("no dynamics model is called '{name}'")
        }
    )]
    Unknown {
        /// The name asked for.
        name: String,
        /// The names there are.
        known: String,
    },
}

/// A named way to build a dynamics model of an arm. The registry hands
/// these out, so that the layers above it (the scenarios, the checks) can be
/// told which model to build without knowing the models below it.
#[derive(Clone)]
pub struct ModelBuilder {
    name: &'static str,
    build: Build,
    judged: bool,
}

/// A builder function that carries settings (e.g. MuJoCo's compiler options).
pub type ConfiguredBuild =
    dyn Fn(&ArmModel) -> Result<Box<dyn Dynamics>, DynamicsError> + Send + Sync;

/// How a [`ModelBuilder`] builds: a plain function, or one with settings.
#[derive(Clone)]
enum Build {
    Plain(fn(&ArmModel) -> Result<Box<dyn Dynamics>, DynamicsError>),
    Configured(std::sync::Arc<ConfiguredBuild>),
}

impl ModelBuilder {
    /// A builder called `name` (as `--model` spells it).
    pub const fn new(
        name: &'static str,
        build: fn(&ArmModel) -> Result<Box<dyn Dynamics>, DynamicsError>,
    ) -> Self {
        ModelBuilder {
            name,
            build: Build::Plain(build),
            judged: true,
        }
    }

    /// A builder called `name` whose function carries settings, such as
    /// the `mujoco` model with `--mujoco-compiler` options.
    pub fn configured(
        name: &'static str,
        build: impl Fn(&ArmModel) -> Result<Box<dyn Dynamics>, DynamicsError> + Send + Sync + 'static,
    ) -> Self {
        ModelBuilder {
            name,
            build: Build::Configured(std::sync::Arc::new(build)),
            judged: true,
        }
    }

    /// The same builder, for a model that the cross-check compares but does
    /// not judge (equations as printed, which the audit judges item by item).
    #[must_use]
    pub const fn unjudged(mut self) -> Self {
        self.judged = false;
        self
    }

    /// Whether the cross-check holds this model to its tolerance.
    pub fn judged(&self) -> bool {
        self.judged
    }

    /// The model's name.
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// Builds the model for `arm`; an error says why it does not apply.
    pub fn build(&self, arm: &ArmModel) -> Result<Box<dyn Dynamics>, DynamicsError> {
        match &self.build {
            Build::Plain(build) => build(arm),
            Build::Configured(build) => build(arm),
        }
    }
}

/// Two builders are the same model when they have the same name.
impl PartialEq for ModelBuilder {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl std::fmt::Debug for ModelBuilder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ModelBuilder({})", self.name)
    }
}

/// The `recursive` model: the reference of the checks.
pub const RECURSIVE: ModelBuilder = ModelBuilder::new(recursive::Recursive::NAME, |arm| {
    Ok(Box::new(recursive::Recursive::new(arm)))
});

/// The `lagrange-euler` model.
/// Above [`LAGRANGE_EULER_MAX_DOF`] joints it does not build: its cost grows
/// about as n⁵.
pub const LAGRANGE_EULER: ModelBuilder = ModelBuilder::new(
    lagrange_euler::LagrangeEuler::NAME,
    |arm| {
        if arm.dof() > LAGRANGE_EULER_MAX_DOF {
            return Err(DynamicsError::DoesNotFit {
                model: lagrange_euler::LagrangeEuler::NAME,
                reason: format!(
                    "{} moving joints: skipped above {LAGRANGE_EULER_MAX_DOF}, where crosscheck's 200 states would take over 1 s in it (measured on one core: 0.59 s at 32 joints, 1.0 s at 36, 2.7 s at 48; one evaluation of M, b and G takes 0.09 s at 96 joints, 3.0 s at 192); the recursive model gives the same terms",
                    arm.dof()
                ),
            });
        }
        Ok(Box::new(lagrange_euler::LagrangeEuler::new(arm)))
    },
);

/// The paper's closed form, derived again (the paper's arm form only).
pub const CLOSED_FORM: ModelBuilder = ModelBuilder::new(ClosedForm::NAME, |arm| {
    Ok(Box::new(ClosedForm::from_model(arm)?))
});

/// The paper's equations exactly as printed (the paper's arm form only);
/// compared but not judged by the cross-check: the audit judges them.
pub const PAPER_PRINTED: ModelBuilder = ModelBuilder::new(PaperPrinted::NAME, |arm| {
    Ok(Box::new(PaperPrinted::from_model(arm)?))
})
.unjudged();

/// The most joints for which [`RAPIER`] builds: its M(q) costs about n³
/// (timed in `docs/guide/speed.md`).
#[cfg(feature = "rapier")]
pub const RAPIER_MAX_DOF: usize = 256;

/// Rapier's multibody: its M(q) and its accelerations (up to
/// [`RAPIER_MAX_DOF`] joints).
#[cfg(feature = "rapier")]
pub const RAPIER: ModelBuilder = ModelBuilder::new(RapierDynamics::NAME, |arm| {
    if arm.dof() > RAPIER_MAX_DOF {
        return Err(DynamicsError::DoesNotFit {
            model: RapierDynamics::NAME,
            reason: format!(
                "{} moving joints: skipped above {RAPIER_MAX_DOF}, where Rapier's M(q), cubic in the joints, is too slow to evaluate; the recursive model gives the same terms",
                arm.dof()
            ),
        });
    }
    RapierDynamics::new(arm)
        .map(|d| Box::new(d) as Box<dyn Dynamics>)
        .map_err(|e| DynamicsError::Engine {
            model: RapierDynamics::NAME,
            reason: e.to_string(),
        })
});

/// MuJoCo's reading of the URDF (feature `mujoco`) with the default
/// [`MujocoOptions`]; [`mujoco`] takes other options.
#[cfg(feature = "mujoco")]
pub const MUJOCO: ModelBuilder = ModelBuilder::new(crate::engine::mujoco::NAME, |arm| {
    build_mujoco(arm, &MujocoOptions::default())
});

#[cfg(feature = "mujoco")]
use crate::engine::mujoco::{MujocoDynamics, MujocoOptions};

#[cfg(feature = "mujoco")]
fn build_mujoco(
    arm: &ArmModel,
    options: &MujocoOptions,
) -> Result<Box<dyn Dynamics>, DynamicsError> {
    MujocoDynamics::new(arm, options)
        .map(|d| Box::new(d) as Box<dyn Dynamics>)
        .map_err(crate::engine::mujoco::engine)
}

/// The `mujoco` model read with `options` (`--mujoco-compiler`).
#[cfg(feature = "mujoco")]
pub fn mujoco(options: MujocoOptions) -> ModelBuilder {
    ModelBuilder::configured(crate::engine::mujoco::NAME, move |arm| {
        build_mujoco(arm, &options)
    })
}

/// [`ALL`] with the `mujoco` model read with `options`.
#[cfg(feature = "mujoco")]
pub fn with_mujoco(options: &MujocoOptions) -> Vec<ModelBuilder> {
    ALL.iter()
        .map(|b| {
            if b.name() == crate::engine::mujoco::NAME {
                mujoco(options.clone())
            } else {
                b.clone()
            }
        })
        .collect()
}

/// Every model, in report order (`mujoco` with the feature of that name).
pub const ALL: &[ModelBuilder] = &[
    CLOSED_FORM,
    PAPER_PRINTED,
    LAGRANGE_EULER,
    RECURSIVE,
    #[cfg(feature = "rapier")]
    RAPIER,
    #[cfg(feature = "mujoco")]
    MUJOCO,
];

/// The names of [`ALL`], as `--model` accepts them.
pub fn names() -> Vec<&'static str> {
    ALL.iter().map(ModelBuilder::name).collect()
}

/// The model called `name`.
pub fn by_name(name: &str) -> Result<ModelBuilder, RegistryError> {
    by_name_in(ALL, name)
}

/// The model called `name`, or every model of [`ALL`] for `all`.
pub fn by_name_or_all(name: &str) -> Result<Vec<ModelBuilder>, RegistryError> {
    match name {
        "all" => Ok(ALL.to_vec()),
        name => Ok(vec![by_name(name)?]),
    }
}

/// The model called `name` among `models`.
pub fn by_name_in(models: &[ModelBuilder], name: &str) -> Result<ModelBuilder, RegistryError> {
    models
        .iter()
        .find(|b| b.name() == name)
        .cloned()
        .ok_or_else(|| RegistryError::Unknown {
            name: name.to_string(),
            known: models
                .iter()
                .map(ModelBuilder::name)
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// M, b and G of one model at one state, as `armcheck dynamics` reports them.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Terms {
    /// Mass matrix, rows.
    #[serde(rename = "M")]
    pub m: Vec<Vec<f64>>,
    /// b = C(q, q̇) q̇.
    pub bias: Vec<f64>,
    /// G(q).
    pub gravity: Vec<f64>,
    /// The derivatives of inverse and forward dynamics, when asked for
    /// (boxed: most reports have none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub derivatives: Option<Box<Derivatives>>,
}

/// Where along the dynamics the derivatives are taken: at a given
/// acceleration q̈ (τ from inverse dynamics) or a given torque τ (q̈ from
/// forward dynamics).
#[derive(Debug, Clone, PartialEq)]
pub enum DerivativesAt {
    /// At q̈.
    Acceleration(DVector<f64>),
    /// At τ.
    Torque(DVector<f64>),
}

/// The derivatives of τ(q, q̇, q̈) and q̈(q, q̇, τ) at one state, matrices
/// by rows.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Derivatives {
    /// The acceleration of the state.
    pub qdd: Vec<f64>,
    /// The torque of the state (τ = RNEA(q, q̇, q̈)).
    pub tau: Vec<f64>,
    /// ∂τ/∂q.
    pub dtau_dq: Vec<Vec<f64>>,
    /// ∂τ/∂q̇.
    pub dtau_dqd: Vec<Vec<f64>>,
    /// ∂q̈/∂q.
    pub dqdd_dq: Vec<Vec<f64>>,
    /// ∂q̈/∂q̇.
    pub dqdd_dqd: Vec<Vec<f64>>,
    /// ∂q̈/∂τ = M⁻¹.
    #[serde(rename = "Minv")]
    pub minv: Vec<Vec<f64>>,
}

/// A matrix by rows.
fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

impl Derivatives {
    /// The derivatives of `dynamics` at (q, q̇) and `at`.
    pub fn evaluate(
        dynamics: &mut dyn Dynamics,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        at: &DerivativesAt,
    ) -> Result<Self, DynamicsError> {
        let n = dynamics.dof();
        let (qdd, tau) = match at {
            DerivativesAt::Acceleration(qdd) => {
                let mut tau = DVector::zeros(n);
                dynamics.inverse_dynamics(q, qd, qdd, &mut tau)?;
                (qdd.clone(), tau)
            }
            DerivativesAt::Torque(tau) => {
                let mut qdd = DVector::zeros(n);
                dynamics.forward_dynamics(q, qd, tau, &mut qdd)?;
                (qdd, tau.clone())
            }
        };
        let zero = || DMatrix::zeros(n, n);
        let (mut dtau_dq, mut dtau_dqd) = (zero(), zero());
        let (mut dqdd_dq, mut dqdd_dqd, mut minv) = (zero(), zero(), zero());
        dynamics.rnea_derivatives(q, qd, &qdd, &mut dtau_dq, &mut dtau_dqd)?;
        dynamics.aba_derivatives(q, qd, &tau, &mut dqdd_dq, &mut dqdd_dqd, &mut minv)?;
        let all = [&dtau_dq, &dtau_dqd, &dqdd_dq, &dqdd_dqd, &minv];
        if !all.iter().all(|m| m.iter().all(|v| v.is_finite()))
            || !qdd.iter().chain(tau.iter()).all(|v| v.is_finite())
        {
            return Err(DynamicsError::NotFinite {
                model: dynamics.name(),
                term: "the derivatives",
                input: format!(
                    "q = [{}], q̇ = [{}], q̈ = [{}], τ = [{}]",
                    list(q.as_slice()),
                    list(qd.as_slice()),
                    list(qdd.as_slice()),
                    list(tau.as_slice())
                )
                .into(),
            });
        }
        Ok(Derivatives {
            qdd: qdd.iter().copied().collect(),
            tau: tau.iter().copied().collect(),
            dtau_dq: rows(&dtau_dq),
            dtau_dqd: rows(&dtau_dqd),
            dqdd_dq: rows(&dqdd_dq),
            dqdd_dqd: rows(&dqdd_dqd),
            minv: rows(&minv),
        })
    }
}

impl Terms {
    /// Evaluates a model at (q, q̇), and its derivatives when `derivatives`
    /// says where.
    pub fn evaluate(
        dynamics: &mut dyn Dynamics,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        derivatives: Option<&DerivativesAt>,
    ) -> Result<Self, DynamicsError> {
        let n = dynamics.dof();
        let mut m = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        let mut g = DVector::zeros(n);
        let velocity_overflows = qd.iter().any(|v| !(v * v).is_finite());
        let model = dynamics.name();
        let not_finite = |term| DynamicsError::NotFinite {
            model,
            term,
            input: format!(
                "q = [{}], q̇ = [{}]{}",
                list(q.as_slice()),
                list(qd.as_slice()),
                if velocity_overflows {
                    " (q̇² overflows f64: velocities above 1.34e154 cannot be squared)"
                } else {
                    " (the result overflows f64)"
                }
            )
            .into(),
        };
        dynamics.mass_matrix(q, &mut m)?;
        if !m.iter().all(|v| v.is_finite()) {
            return Err(not_finite("M"));
        }
        // An engine may clamp what it cannot hold (Rapier gives a bias of 0
        // at q̇ = 1e200): a square that overflows is refused for every model.
        if velocity_overflows {
            return Err(not_finite("bias C(q, q̇)q̇"));
        }
        dynamics.bias(q, qd, &mut b)?;
        if !b.iter().all(|v| v.is_finite()) {
            return Err(not_finite("bias C(q, q̇)q̇"));
        }
        dynamics.gravity(q, &mut g)?;
        if !g.iter().all(|v| v.is_finite()) {
            return Err(not_finite("gravity G(q)"));
        }
        let derivatives = derivatives
            .map(|at| Derivatives::evaluate(dynamics, q, qd, at).map(Box::new))
            .transpose()?;
        Ok(Terms {
            m: rows(&m),
            bias: b.iter().copied().collect(),
            gravity: g.iter().copied().collect(),
            derivatives,
        })
    }
}

/// One model's terms at a state, or why the model does not apply.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum ModelTerms {
    /// M, b and G.
    Terms(Terms),
    /// The model does not apply to this arm.
    Unavailable {
        /// Always `false`.
        available: bool,
        /// Why not.
        reason: String,
    },
}

/// M, b and G of several models at one state, as `armcheck dynamics` reports them.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DynamicsReport {
    /// Joint positions.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qd: Vec<f64>,
    /// Each model by name, in report order (a JSON object).
    #[serde(serialize_with = "as_map")]
    pub models: Vec<(String, ModelTerms)>,
}

/// Serialises name–value pairs as a JSON object, in their order.
fn as_map<S: serde::Serializer>(entries: &[(String, ModelTerms)], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut map = s.serialize_map(Some(entries.len()))?;
    for (name, terms) in entries {
        map.serialize_entry(name, terms)?;
    }
    map.end()
}

/// Evaluates `models` at (q, q̇), with their derivatives where `derivatives`
/// says ([`DerivativesAt`]). With `skip_unavailable`, a model that does
/// not apply gets a [`ModelTerms::Unavailable`] entry; otherwise its error is
/// returned.
pub fn evaluate_terms(
    arm: &ArmModel,
    models: &[ModelBuilder],
    q: &DVector<f64>,
    qd: &DVector<f64>,
    derivatives: Option<&DerivativesAt>,
    skip_unavailable: bool,
) -> Result<DynamicsReport, DynamicsError> {
    let mut out = Vec::new();
    for builder in models {
        let entry = match builder
            .build(arm)
            .and_then(|mut d| Terms::evaluate(d.as_mut(), q, qd, derivatives))
        {
            Ok(terms) => ModelTerms::Terms(terms),
            // A result beyond f64 is the input's fault, not the model's: an error.
            Err(e @ DynamicsError::NotFinite { .. }) => return Err(e),
            Err(e) if skip_unavailable => ModelTerms::Unavailable {
                available: false,
                reason: e.reason(),
            },
            Err(e) => return Err(e),
        };
        out.push((builder.name().to_string(), entry));
    }
    Ok(DynamicsReport {
        q: q.iter().copied().collect(),
        qd: qd.iter().copied().collect(),
        models: out,
    })
}
