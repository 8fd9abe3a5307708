//! The model registry: every dynamics model by the name `--model` gives it.
//!
//! It sits above the layers whose models it names (the general models in
//! [`crate::dynamics`], the engine, the paper's closed forms), so that those
//! layers, and the checks that take a list of models, need not know each
//! other.

use nalgebra::DVector;

use crate::ArmModel;
use crate::dynamics::{DynamicsError, LAGRANGE_EULER, ModelBuilder, RECURSIVE, Terms};
#[cfg(feature = "rapier")]
use crate::engine::RapierDynamics;
use crate::paper::{ClosedForm, PaperPrinted, ThreeDof};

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
        .map(|d| Box::new(d) as Box<dyn crate::dynamics::Dynamics>)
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
) -> Result<Box<dyn crate::dynamics::Dynamics>, DynamicsError> {
    MujocoDynamics::new(arm, options)
        .map(|d| Box::new(d) as Box<dyn crate::dynamics::Dynamics>)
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
pub fn by_name(name: &str) -> Result<ModelBuilder, DynamicsError> {
    by_name_in(ALL, name)
}

/// The model called `name` among `models`.
pub fn by_name_in(models: &[ModelBuilder], name: &str) -> Result<ModelBuilder, DynamicsError> {
    models
        .iter()
        .find(|b| b.name() == name)
        .cloned()
        .ok_or_else(|| DynamicsError::Unknown {
            name: name.to_string(),
            known: models
                .iter()
                .map(ModelBuilder::name)
                .collect::<Vec<_>>()
                .join(", "),
        })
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

/// Evaluates `models` at (q, q̇). With `skip_unavailable`, a model that does
/// not apply gets a [`ModelTerms::Unavailable`] entry; otherwise its error is
/// returned.
pub fn evaluate_terms(
    arm: &ArmModel,
    models: &[ModelBuilder],
    q: &DVector<f64>,
    qd: &DVector<f64>,
    skip_unavailable: bool,
) -> Result<DynamicsReport, DynamicsError> {
    let mut out = Vec::new();
    for builder in models {
        let entry = match builder
            .build(arm)
            .and_then(|mut d| Terms::evaluate(d.as_mut(), q, qd))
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
