//! Coriolis-matrix items, `C[i,j]`: the file's C items together are one
//! matrix, judged as what it is.
//!
//! Each entry is first measured against the Christoffel matrix derived
//! exactly ([`crate::symbolic`]). When every entry holds, the matrix is
//! Christoffel's. Otherwise the whole matrix is checked at the URDF's
//! parameters, over the audit's random states: C q̇ = b (the reference
//! model's bias) and Ṁ − 2C skew-symmetric (Ṁ = Σₖ ∂M/∂qₖ q̇ₖ from the exact
//! M). Both hold: every C item `holds`, noted "a valid factorisation, not
//! Christoffel's". Either fails: every C item is `wrong`, and the note says
//! which. Entries the file does not give count as 0.

use nalgebra::{DMatrix, DVector};

use super::equations::{Equations, Term};
use super::{AuditError, AuditOptions, Evaluator, ItemReport, Verdict};
use crate::model::{ArmModel, JointKind};
use crate::rng::SplitMix64;
use std::sync::Arc;

use crate::symbolic::chain::{ChainPoly, Parameterisation};
use crate::symbolic::derive::TermSet;
use crate::symbolic::params::{ParameterTable, SymbolChoice};
use crate::symbolic::poly::{Compiled, VarKind, kind_of};
use crate::symbolic::report::derive_terms;

/// The exact ∂M/∂q and Christoffel C of one arm, over its symbols.
#[derive(Debug)]
struct Shape {
    /// The chain they were derived from (for [`Reference::for_arm`]).
    chain: ChainPoly,
    /// C, row-major, over the joint variables, each term's coefficient to be set.
    c: Compiled,
    /// The coefficient of each term of `c`, over the parameters.
    coefficients: Compiled,
    /// ∂M_ij/∂q_k at index (k n + i) n + j, flattened.
    d: Compiled,
}

/// The exact Christoffel C and ∂M/∂q of one arm, at its parameter values.
#[derive(Debug, Clone)]
pub struct Reference {
    shape: Arc<Shape>,
    /// The value of every parameter of the chain.
    parameters: Vec<f64>,
    /// C with those values folded in, flattened.
    c: Compiled,
}

/// Every quantity a symbol, so that coefficients stay small and the terms serve any values.
fn rule() -> Parameterisation {
    Parameterisation::Symbols(SymbolChoice::all())
}

impl Reference {
    /// Derives them for `model` (every quantity a symbol, so coefficients stay small).
    pub fn new(model: &ArmModel) -> Result<Self, AuditError> {
        let failed = |e: crate::symbolic::SymbolicError| AuditError::Derivation {
            urdf: model.source().to_string(),
            message: e.to_string(),
        };
        let set = TermSet {
            mass: true,
            coriolis: true,
            ..TermSet::default()
        };
        let (chain, terms) =
            derive_terms(model, &rule(), ParameterTable::default(), set).map_err(failed)?;
        let mut d = Vec::new();
        for (k, joint) in model.joints().iter().enumerate() {
            let prismatic = joint.kind == JointKind::Prismatic;
            for row in &terms.mass {
                for m in row {
                    d.push(m.derivative(k, prismatic).map_err(|e| failed(e.into()))?);
                }
            }
        }
        let parameters = chain.table.values();
        let (c, coefficients) = Compiled::split(terms.coriolis.iter().flatten(), |v| {
            kind_of(v).0 != VarKind::Param
        });
        let shape = Arc::new(Shape {
            c,
            coefficients: Compiled::new(&coefficients),
            d: Compiled::new(&d),
            chain,
        });
        Ok(Reference::at(shape, parameters))
    }

    /// The terms of `shape` at these parameter values.
    fn at(shape: Arc<Shape>, parameters: Vec<f64>) -> Self {
        let k = &shape.coefficients;
        let values: Vec<f64> = k
            .variables()
            .iter()
            .map(|v| parameters.get(kind_of(*v).1).copied().unwrap_or(f64::NAN))
            .collect();
        let c = shape.c.with_coefficients(|t| k.eval(t, &values));
        Reference {
            shape,
            parameters,
            c,
        }
    }

    /// The same for another arm: when its chain has the same shape (the
    /// random arms of [`super::family`] do), the terms are reused at its
    /// values; otherwise they are derived anew.
    pub fn for_arm(&self, model: &ArmModel) -> Result<Self, AuditError> {
        let chain = ChainPoly::build(model, &rule(), ParameterTable::default()).map_err(|e| {
            AuditError::Derivation {
                urdf: model.source().to_string(),
                message: e.to_string(),
            }
        })?;
        if !self.shape.chain.same_shape(&chain) {
            return Reference::new(model);
        }
        Ok(Reference::at(Arc::clone(&self.shape), chain.table.values()))
    }

    /// The value of each slot of `compiled` at (q, q̇).
    fn values(&self, compiled: &Compiled, q: &DVector<f64>, qd: &DVector<f64>) -> Vec<f64> {
        let value = self
            .shape
            .chain
            .table
            .evaluator(q.as_slice(), qd.as_slice(), &[]);
        compiled
            .variables()
            .iter()
            .map(|v| match kind_of(*v) {
                (VarKind::Param, k) => self.parameters[k],
                _ => value(*v),
            })
            .collect()
    }

    /// Christoffel's C at (q, q̇).
    pub fn christoffel(&self, q: &DVector<f64>, qd: &DVector<f64>) -> DMatrix<f64> {
        let c = &self.c;
        let values = self.values(c, q, qd);
        let n = q.len();
        DMatrix::from_fn(n, n, |i, j| c.eval(i * n + j, &values))
    }

    /// Ṁ at (q, q̇).
    pub fn m_dot(&self, q: &DVector<f64>, qd: &DVector<f64>) -> DMatrix<f64> {
        let d = &self.shape.d;
        let values = self.values(d, q, qd);
        let n = q.len();
        DMatrix::from_fn(n, n, |i, j| {
            (0..n)
                .map(|k| d.eval((k * n + i) * n + j, &values) * qd[k])
                .sum()
        })
    }
}

/// Judges the file's C items as one matrix (see the module documentation).
pub fn judge_matrix(
    model: &ArmModel,
    eq: &Equations,
    options: &AuditOptions,
    items: &mut [ItemReport],
) -> Result<(), AuditError> {
    let entries: Vec<(usize, usize, usize)> = eq
        .items
        .iter()
        .enumerate()
        .filter_map(|(k, item)| match item.term {
            Term::Coriolis(i, j) => Some((k, i, j)),
            _ => None,
        })
        .collect();
    if entries.is_empty()
        || entries
            .iter()
            .all(|(k, ..)| items[*k].verdict == Verdict::Holds)
    {
        return Ok(());
    }
    let mut e = Evaluator::new(model.clone(), eq, options.reference.clone(), None)?;
    let reference = e.coriolis.take().ok_or_else(|| AuditError::Derivation {
        urdf: model.source().to_string(),
        message: "no Christoffel reference".into(),
    })?;
    let n = model.dof();
    let mut rng = SplitMix64::new(options.seed);
    let (mut bias_error, mut skew_error): (f64, f64) = (0.0, 0.0);
    let mut b = DVector::zeros(n);
    for _ in 0..options.states {
        let q = e.random_q(&mut rng, None, None);
        let qd = DVector::from_fn(n, |_, _| rng.uniform(-2.0, 2.0));
        e.set_joints(&q, &qd);
        let mut c = DMatrix::zeros(n, n);
        for (k, i, j) in &entries {
            c[(*i, *j)] = eq.items[*k].program.eval(&e.table, &mut e.stack);
        }
        e.reference.bias(&q, &qd, &mut b)?;
        let cqd = &c * &qd;
        bias_error = bias_error.max((cqd - &b).amax() / b.amax().max(f64::MIN_POSITIVE));
        let s = reference.m_dot(&q, &qd) - 2.0 * &c;
        let scale = s.amax().max(f64::MIN_POSITIVE);
        skew_error = skew_error.max((&s + s.transpose()).amax() / scale);
    }
    let bias_ok = bias_error <= options.tolerance;
    let skew_ok = skew_error <= options.tolerance;
    let note = match (bias_ok, skew_ok) {
        (true, true) => format!(
            "a valid factorisation, not Christoffel's: C q̇ = b (relative {bias_error:.1e}) and Ṁ − 2C is skew-symmetric (relative {skew_error:.1e})"
        ),
        (false, true) => {
            format!("C q̇ ≠ b (relative error {bias_error:.2e}); Ṁ − 2C is skew-symmetric")
        }
        (true, false) => {
            format!("Ṁ − 2C is not skew-symmetric (relative error {skew_error:.2e}); C q̇ = b")
        }
        (false, false) => format!(
            "C q̇ ≠ b (relative error {bias_error:.2e}) and Ṁ − 2C is not skew-symmetric (relative error {skew_error:.2e})"
        ),
    };
    let verdict = if bias_ok && skew_ok {
        Verdict::Holds
    } else {
        Verdict::Wrong
    };
    for (k, ..) in &entries {
        let item = &mut items[*k];
        item.verdict = verdict;
        item.note = Some(match &item.note {
            Some(n) => format!("{n}; {note}"),
            None => note.clone(),
        });
        if verdict == Verdict::Holds {
            item.condition = None;
            item.difference = None;
            item.correct = None;
        }
    }
    Ok(())
}
