//! Coriolis-matrix items, `C[i,j]`: the file's C items together are one
//! matrix, judged as what it is.
//!
//! Each entry is first measured against the Christoffel matrix derived
//! exactly ([`crate::symbolic`]; over numbers, with float coefficients that
//! carry their rounding bounds, on an arm whose symbolic terms pass the size
//! bounds). When every entry holds, the matrix is
//! Christoffel's. Otherwise the whole matrix is checked at the URDF's
//! parameters, over the audit's random states: C q̇ = b (the reference
//! model's bias) and Ṁ − 2C skew-symmetric (Ṁ = Σₖ ∂M/∂qₖ q̇ₖ from the exact
//! M). Both hold: every C item `holds`, noted "a valid factorisation, not
//! Christoffel's". Either fails: every C item is `wrong`, and the note says
//! which. Entries the file does not give count as 0.

use nalgebra::{DMatrix, DVector};

use super::equations::{Equations, Term};
use super::{AuditError, AuditOptions, Evaluator, ItemReport, Verdict};
use crate::dynamics::recursive::{Chain, Workspace, coriolis_matrix};
use crate::model::{ArmModel, JointKind};
use crate::rng::SplitMix64;
use std::sync::Arc;

use crate::symbolic::SymbolicError;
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
    /// Derived over numbers (the arm's own values), not over symbols.
    over_numbers: bool,
}

/// The exact Christoffel C and ∂M/∂q of one arm, at its parameter values.
#[derive(Debug, Clone)]
pub struct Reference {
    shape: Arc<Shape>,
    /// The value of every parameter of the chain.
    parameters: Vec<f64>,
    /// C with those values folded in, flattened.
    c: Compiled,
    /// The numeric Christoffel matrix, which tells which entries can be C's
    /// largest; `None` where it was not found to agree with `c`.
    numeric: Option<Numeric>,
    /// Slot values of `c` at the last state (scratch).
    values: Vec<f64>,
}

/// C by the recursive algorithm of Echeandia & Wensing
/// ([`coriolis_matrix`]): O(n³) work where the exact matrix costs its
/// thousands of terms.
#[derive(Debug, Clone)]
struct Numeric {
    chain: Arc<Chain>,
    ws: Workspace,
    c: DMatrix<f64>,
}

/// How far the numeric C may stray from the exact one, relative to its
/// largest entry, and still serve to find that entry: a million times the
/// rounding of either (both agree to about 1e-15).
const FILTER_MARGIN: f64 = 1e-9;

/// States at which a new [`Reference`] checks the numeric C against the exact one.
const FILTER_CHECKS: usize = 4;

/// True when `e` is a derivation past its size bounds.
fn too_large(e: &SymbolicError) -> bool {
    match e {
        SymbolicError::TooLarge { .. } => true,
        SymbolicError::In { source, .. } => too_large(source),
        _ => false,
    }
}

/// Every quantity a symbol, so that coefficients stay small and the terms serve any values.
fn rule() -> Parameterisation {
    Parameterisation::Symbols(SymbolChoice::all())
}

impl Reference {
    /// Derives them for `model` (every quantity a symbol, so coefficients
    /// stay small, or over numbers past the size bound).
    pub fn new(model: &ArmModel) -> Result<Self, AuditError> {
        Self::derive(model, true)
    }

    /// Derives them for `model`: over symbols first when `symbols_first`,
    /// else (or past the size bound) over numbers.
    fn derive(model: &ArmModel, symbols_first: bool) -> Result<Self, AuditError> {
        let failed = |e: crate::symbolic::SymbolicError| AuditError::Derivation {
            urdf: model.source().to_string(),
            message: e.to_string(),
        };
        let set = TermSet {
            mass: true,
            coriolis: true,
            ..TermSet::default()
        };
        // Every quantity a symbol first; an arm whose terms pass the size
        // bound that way (SO-101's C[1,1]: rotations off multiples of π/2
        // make dense float coefficients) is derived
        // over numbers instead (float coefficients, each with its rounding
        // bound: the reference is then its own arm's only, and
        // [`Reference::for_arm`] derives each random arm's over numbers too).
        let over_numbers = || {
            derive_terms(
                model,
                &Parameterisation::Symbols(SymbolChoice(Vec::new())),
                ParameterTable::default(),
                set,
            )
            .map(|derived| (derived, true))
        };
        let ((chain, terms), over_numbers) = if symbols_first {
            match derive_terms(model, &rule(), ParameterTable::default(), set) {
                Err(e) if too_large(&e) => over_numbers(),
                derived => derived.map(|derived| (derived, false)),
            }
        } else {
            over_numbers()
        }
        .map_err(failed)?;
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
            over_numbers,
        });
        Ok(Reference::at(shape, parameters).with_filter(model))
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
            numeric: None,
            values: Vec::new(),
        }
    }

    /// The reference of `model` with its numeric filter, kept only when it
    /// agrees with the exact C within [`FILTER_MARGIN`] at a few random states.
    fn with_filter(mut self, model: &ArmModel) -> Self {
        let chain = Chain::new(model);
        let n = model.dof();
        let mut numeric = Numeric {
            ws: Workspace::new(&chain),
            chain: Arc::new(chain),
            c: DMatrix::zeros(n, n),
        };
        let mut rng = SplitMix64::new(0x00c0_7105);
        let agrees = (0..FILTER_CHECKS).all(|_| {
            let q = DVector::from_fn(n, |_, _| rng.uniform(-3.0, 3.0));
            let qd = DVector::from_fn(n, |_, _| rng.uniform(-2.0, 2.0));
            coriolis_matrix(&numeric.chain, &mut numeric.ws, &q, &qd, &mut numeric.c);
            let exact = self.christoffel(&q, &qd);
            (exact - &numeric.c).amax() <= 0.5 * FILTER_MARGIN * numeric.c.amax()
        });
        self.numeric = agrees.then_some(numeric);
        self
    }

    /// The same for another arm: when its chain has the same shape (the
    /// random arms of [`super::family`] do), the terms are reused at its
    /// values; otherwise they are derived anew (over numbers at once when
    /// this arm's had to be).
    pub fn for_arm(&self, model: &ArmModel) -> Result<Self, AuditError> {
        if self.shape.over_numbers {
            return Self::derive(model, false);
        }
        let chain = ChainPoly::build(model, &rule(), ParameterTable::default()).map_err(|e| {
            AuditError::Derivation {
                urdf: model.source().to_string(),
                message: e.to_string(),
            }
        })?;
        if !self.shape.chain.same_shape(&chain) {
            return Reference::new(model);
        }
        Ok(Reference::at(Arc::clone(&self.shape), chain.table.values()).with_filter(model))
    }

    /// The value of each slot of `compiled` at (q, q̇), into `out`.
    fn values_into(
        &self,
        compiled: &Compiled,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        out: &mut Vec<f64>,
    ) {
        let value = self
            .shape
            .chain
            .table
            .evaluator(q.as_slice(), qd.as_slice(), &[]);
        out.clear();
        out.extend(compiled.variables().iter().map(|v| match kind_of(*v) {
            (VarKind::Param, k) => self.parameters[k],
            _ => value(*v),
        }));
    }

    /// The value of each slot of `compiled` at (q, q̇).
    fn values(&self, compiled: &Compiled, q: &DVector<f64>, qd: &DVector<f64>) -> Vec<f64> {
        let mut out = Vec::new();
        self.values_into(compiled, q, qd, &mut out);
        out
    }

    /// Entry (i, j) of Christoffel's C at (q, q̇), and the largest |entry|,
    /// both as [`Reference::christoffel`] gives them, bit for bit. The
    /// numeric C names the entries within 1e-9 (relative) of its largest;
    /// only those are evaluated exactly (each checked against its numeric
    /// value), and all of them when a check fails or there is no filter.
    pub fn entry(&mut self, i: usize, j: usize, q: &DVector<f64>, qd: &DVector<f64>) -> (f64, f64) {
        let n = q.len();
        let mut values = std::mem::take(&mut self.values);
        self.values_into(&self.c, q, qd, &mut values);
        let c = &self.c;
        let exact = |r: usize, s: usize| c.eval(r * n + s, &values);
        let full = || {
            (0..n)
                .flat_map(|r| (0..n).map(move |s| (r, s)))
                .fold(0.0f64, |m, (r, s)| m.max(exact(r, s).abs()))
        };
        let value = exact(i, j);
        let scale = match self.numeric.as_mut() {
            Some(nu) => {
                coriolis_matrix(&nu.chain, &mut nu.ws, q, qd, &mut nu.c);
                let top = nu.c.amax();
                let margin = FILTER_MARGIN * top;
                let mut best: Option<f64> = Some(0.0);
                for r in 0..n {
                    for s in 0..n {
                        let approx = nu.c[(r, s)];
                        if approx.abs() >= top - margin {
                            let e = exact(r, s);
                            best = best
                                .filter(|_| (e - approx).abs() <= 0.5 * margin)
                                .map(|b| b.max(e.abs()));
                        }
                    }
                }
                best.unwrap_or_else(full)
            }
            None => full(),
        };
        self.values = values;
        (value, scale)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LoadOptions;
    use crate::audit::family::Family;

    fn ur5() -> ArmModel {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/ur5.urdf");
        ArmModel::from_urdf_file(std::path::Path::new(path), &LoadOptions::default()).unwrap()
    }

    /// `entry` against the whole exact matrix at random states, bit for bit.
    fn same_as_full(reference: &mut Reference, n: usize) {
        let mut rng = SplitMix64::new(7);
        for k in 0..200 {
            let q = DVector::from_fn(n, |_, _| rng.uniform(-3.0, 3.0));
            let qd = DVector::from_fn(n, |_, _| rng.uniform(-2.0, 2.0));
            let c = reference.christoffel(&q, &qd);
            let (i, j) = (k % n, (k / n) % n);
            let (value, scale) = reference.entry(i, j, &q, &qd);
            assert_eq!(value.to_bits(), c[(i, j)].to_bits(), "state {k}");
            assert_eq!(scale.to_bits(), c.amax().to_bits(), "state {k}");
        }
    }

    #[test]
    fn the_numeric_filter_gives_the_exact_scale_bit_for_bit() {
        let arm = ur5();
        let mut reference = Reference::new(&arm).unwrap();
        // The recursive C is Christoffel's: the filter is kept.
        assert!(reference.numeric.is_some());
        same_as_full(&mut reference, arm.dof());
    }

    #[test]
    fn a_filter_that_disagrees_is_caught() {
        // The numeric C of another arm (masses and sizes scaled) disagrees
        // with this one's exact C: a new reference checked against it drops
        // it, and one given it anyway falls back to the whole matrix.
        let arm = ur5();
        let other = Family::random(&arm, &mut SplitMix64::new(3))
            .apply(&arm)
            .unwrap();
        let mut reference = Reference::new(&arm).unwrap();
        let at = |r: &Reference| Reference::at(Arc::clone(&r.shape), r.parameters.clone());
        assert!(at(&reference).with_filter(&other).numeric.is_none());
        reference.numeric = Reference::new(&other).unwrap().numeric;
        assert!(reference.numeric.is_some());
        same_as_full(&mut reference, arm.dof());
    }
}
