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
use crate::symbolic::chain::Parameterisation;
use crate::symbolic::derive::TermSet;
use crate::symbolic::params::{ParameterTable, SymbolChoice};
use crate::symbolic::poly::Poly;
use crate::symbolic::report::derive_terms;

/// The exact M, ∂M/∂q and Christoffel C of one arm.
pub struct Reference {
    table: ParameterTable,
    /// d[k][i][j] = ∂M_ij/∂q_k.
    d: Vec<Vec<Vec<Poly>>>,
    c: Vec<Vec<Poly>>,
}

impl Reference {
    /// Derives them for `model` (every quantity a symbol, so coefficients stay small).
    pub fn new(model: &ArmModel) -> Result<Self, AuditError> {
        let rule = Parameterisation::Symbols(SymbolChoice::all());
        let set = TermSet {
            mass: true,
            coriolis: true,
            ..TermSet::default()
        };
        let (chain, terms) =
            derive_terms(model, &rule, ParameterTable::default(), set).map_err(|e| {
                AuditError::Derivation {
                    urdf: model.source.clone(),
                    message: e.to_string(),
                }
            })?;
        let mut d = Vec::new();
        for (k, joint) in model.joints.iter().enumerate() {
            let prismatic = joint.kind == JointKind::Prismatic;
            let dk = terms
                .mass
                .iter()
                .map(|row| {
                    row.iter()
                        .map(|m| m.derivative(k, prismatic))
                        .collect::<Result<Vec<_>, _>>()
                })
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| AuditError::Derivation {
                    urdf: model.source.clone(),
                    message: e.to_string(),
                })?;
            d.push(dk);
        }
        Ok(Reference {
            table: chain.table,
            d,
            c: terms.coriolis,
        })
    }

    /// Christoffel's C at (q, q̇).
    pub fn christoffel(&self, q: &DVector<f64>, qd: &DVector<f64>) -> DMatrix<f64> {
        let value = self.table.evaluator(q.as_slice(), qd.as_slice(), &[]);
        let n = q.len();
        DMatrix::from_fn(n, n, |i, j| self.c[i][j].eval(&value))
    }

    /// Ṁ at (q, q̇).
    pub fn m_dot(&self, q: &DVector<f64>, qd: &DVector<f64>) -> DMatrix<f64> {
        let value = self.table.evaluator(q.as_slice(), qd.as_slice(), &[]);
        let n = q.len();
        DMatrix::from_fn(n, n, |i, j| {
            (0..n).map(|k| self.d[k][i][j].eval(&value) * qd[k]).sum()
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
    let mut e = Evaluator::new(model.clone(), eq, options.reference.clone())?;
    let reference = e.coriolis.take().ok_or_else(|| AuditError::Derivation {
        urdf: model.source.clone(),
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
            c[(*i, *j)] = eq.items[*k].expr.eval(&e.table);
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
