//! The base parameters of a serial chain: the linear combinations of the
//! standard parameters π that the joint torques determine, and only those.
//!
//! 1. Y is evaluated at random states (the crate's seeded
//!    [`RandomState`]) and stacked, rows = states × joints, columns = 10n.
//! 2. Its numerical rank r comes from a Householder QR with column pivoting
//!    by the largest remaining column norm (Businger–Golub; nalgebra's
//!    `col_piv_qr` pivots on the largest single entry, which does not reveal
//!    rank): r counts the |R_kk| above max(rows, columns)·ε·|R₁₁|, and the
//!    gap |R_rr| / |R_r+1,r+1| is reported.
//! 3. r independent columns B are chosen greedily in a fixed order of
//!    preference (bodies root first, and within a body XX, XY, XZ, YZ, ZZ,
//!    MX, MY before YY, MZ, m), so that a body's mass, MZ and YY regroup
//!    into the parameters before them as in the classical tables; the
//!    other columns D are combinations Y_D = Y_B K of them, and
//!    τ = Y_B π_B with π_B = π_B + K π_D.
//! 4. K is solved exactly over the rationals from the exact Y (geometry
//!    numeric): Y_D = Y_B K is a linear system on the coefficients of every
//!    monomial of every row. Gaussian elimination (checked `i128`
//!    rationals) on the rows of fewest unknowns finds r independent rows and
//!    K; then Y_B K = Y_D is checked as a polynomial identity, row by row, so
//!    an exact K is proven, not only fitted. Where that fails (a coefficient
//!    outgrows 128 bits, or the combinations involve a float coefficient of
//!    a rotation that is not a multiple of π/2), K is the least-squares solution
//!    in floating point and the result says so.

use std::collections::HashMap;
use std::hash::BuildHasherDefault;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::dynamics::RandomState;

use super::SymbolicError;
use super::params::ParameterTable;
use super::poly::{Mono, MonoHasher, Poly, PolyError, Var, VarKind, kind_of};
use super::rational::Rational;
use super::regressor::{MAX_DOF, StandardParameter};

/// States stacked for the numerical rank, unless asked otherwise.
pub const DEFAULT_STATES: usize = 100;
/// Their seed.
pub const DEFAULT_SEED: u64 = 15;
/// The most entries of the stacked regressor, states · 10n² (40 MB of floats;
/// 100 states of 64 joints need 4.1 million).
pub const MAX_STACKED: usize = 5_000_000;

/// Preference among a body's ten columns (indices into its block of π) when
/// choosing the independent ones: the first independent ones are kept.
pub const PREFERENCE: [usize; 10] = [4, 5, 6, 8, 9, 1, 2, 7, 3, 0];

/// One term of a base parameter: coefficient × standard parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CombinationTerm {
    /// The standard parameter.
    pub parameter: String,
    /// Its coefficient: an exact rational (`7/20`, `0.1225`) or, without an exact form, a float.
    pub coefficient: String,
    /// The coefficient as a number.
    pub coefficient_value: f64,
}

/// One base parameter π_B,b = π_b + Σ_d K_bd π_d.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaseCombination {
    /// Its name: the kept standard parameter's, with `R` (regrouped) when others enter it.
    pub name: String,
    /// The kept standard parameter, whose column of Y the base parameter multiplies.
    pub parameter: String,
    /// That column of Y (1-based, π's order).
    pub column: usize,
    /// The combination in the equations language: `ZZ1 + 0.1225*m2`.
    pub expr: String,
    /// The same in LaTeX.
    pub latex: String,
    /// Its value for the URDF.
    pub value: f64,
    /// Its terms, the kept parameter first (coefficient 1).
    pub terms: Vec<CombinationTerm>,
}

/// The base parameters of an arm, as `derive --terms regressor` reports them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaseParameters {
    /// Number of base parameters: the numerical rank of the stacked regressor.
    pub count: usize,
    /// Number of standard parameters (10 per moving body).
    pub standard: usize,
    /// Random states stacked.
    pub states: usize,
    /// Their seed.
    pub seed: u64,
    /// Rows of the stacked regressor (states × joints).
    pub rows: usize,
    /// The rank rule.
    pub rule: String,
    /// The threshold on |R_kk| that the rule gives here.
    pub threshold: f64,
    /// |R_kk| of the pivoted QR, in pivot order.
    pub r_diagonal: Vec<f64>,
    /// |R_rr| / |R_r+1,r+1|: how clearly the rank stands out (`None` at full
    /// rank, at rank 0, or when the other columns are exactly 0: no finite gap).
    pub gap: Option<f64>,
    /// True when K is exact (rational, proven as a polynomial identity).
    pub exact: bool,
    /// Why K is not exact, when it is not.
    pub note: Option<String>,
    /// The base parameters, in π's order of their kept parameter.
    pub combinations: Vec<BaseCombination>,
    /// Standard parameters that enter only through combinations.
    pub regrouped: Vec<String>,
    /// Standard parameters with no effect on τ at all (their column of Y is 0).
    pub no_effect: Vec<String>,
}

/// The value of a variable at one state, the parameters at their values.
fn value(v: Var, s: &RandomState, params: &[f64]) -> f64 {
    let (kind, i) = kind_of(v);
    match kind {
        VarKind::Cos => s.q[i].cos(),
        VarKind::Sin => s.q[i].sin(),
        VarKind::Q => s.q[i],
        VarKind::Qd => s.qd[i],
        VarKind::Qdd => s.qdd[i],
        VarKind::Param => params[i],
    }
}

/// Y evaluated at each state, stacked: rows = states × joints. The
/// polynomials are flattened once (coefficients as floats, variables as
/// slots of a per-state table), then evaluated state by state.
pub fn stacked(y: &[Vec<Poly>], table: &ParameterTable, states: &[RandomState]) -> DMatrix<f64> {
    let n = y.len();
    let columns = y.first().map_or(0, Vec::len);
    let mut slots: Vec<Var> = Vec::new();
    let mut slot_of: HashMap<Var, usize> = HashMap::new();
    // (row, column, first term); terms as (coefficient, first factor), factors as slots.
    let mut entries: Vec<(usize, usize, usize)> = Vec::new();
    let mut terms: Vec<(f64, usize)> = Vec::new();
    let mut factors: Vec<usize> = Vec::new();
    for (i, row) in y.iter().enumerate() {
        for (c, p) in row.iter().enumerate() {
            if p.is_zero() {
                continue;
            }
            entries.push((i, c, terms.len()));
            for (mono, coef) in p.terms() {
                terms.push((coef.to_f64(), factors.len()));
                for v in mono {
                    let slot = *slot_of.entry(*v).or_insert_with(|| {
                        slots.push(*v);
                        slots.len() - 1
                    });
                    factors.push(slot);
                }
            }
        }
    }
    let params = table.values();
    let mut values = vec![0.0; slots.len()];
    let mut a = DMatrix::zeros(states.len() * n, columns);
    for (k, s) in states.iter().enumerate() {
        for (x, v) in values.iter_mut().zip(&slots) {
            *x = value(*v, s, &params);
        }
        for (e, &(i, c, first)) in entries.iter().enumerate() {
            let last = entries.get(e + 1).map_or(terms.len(), |next| next.2);
            let mut sum = 0.0;
            for t in first..last {
                let (coef, from) = terms[t];
                let to = terms.get(t + 1).map_or(factors.len(), |next| next.1);
                sum += factors[from..to]
                    .iter()
                    .fold(coef, |acc, slot| acc * values[*slot]);
            }
            a[(k * n + i, c)] = sum;
        }
    }
    a
}

/// Householder QR with column pivoting by the largest remaining column
/// norm: the column order and |R_kk|.
pub(crate) fn pivoted_qr(mut a: DMatrix<f64>) -> (Vec<usize>, Vec<f64>) {
    let (m, n) = a.shape();
    let mut order: Vec<usize> = (0..n).collect();
    let mut diagonal = Vec::with_capacity(m.min(n));
    for k in 0..m.min(n) {
        let norm = |a: &DMatrix<f64>, j: usize| a.column(j).rows(k, m - k).norm();
        let mut best = k;
        for j in k + 1..n {
            if norm(&a, j) > norm(&a, best) {
                best = j;
            }
        }
        a.swap_columns(k, best);
        order.swap(k, best);
        let r = norm(&a, k);
        diagonal.push(r);
        if r == 0.0 {
            continue;
        }
        let mut v: DVector<f64> = a.column(k).rows(k, m - k).clone_owned();
        let alpha = if v[0] > 0.0 { -r } else { r };
        v[0] -= alpha;
        let vv = v.norm_squared();
        if vv == 0.0 {
            continue;
        }
        for j in k..n {
            let mut col = a.column_mut(j);
            let mut col = col.rows_mut(k, m - k);
            let s = 2.0 * v.dot(&col) / vv;
            col.axpy(-s, &v, 1.0);
        }
    }
    (order, diagonal)
}

/// Columns of `a` taken in `order`, kept when their part outside the span of
/// those kept before is above `threshold`: the kept and the rest, each in `order`.
/// [`base_parameters`] and [`crate::identify`] choose base columns with it.
pub(crate) fn greedy_columns(
    a: &DMatrix<f64>,
    threshold: f64,
    order: impl Iterator<Item = usize>,
) -> (Vec<usize>, Vec<usize>) {
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let (mut kept, mut rest) = (Vec::new(), Vec::new());
    for c in order {
        let mut v: DVector<f64> = a.column(c).into();
        // Gram–Schmidt twice: one pass loses orthogonality to rounding.
        for _ in 0..2 {
            for b in &basis {
                let d = b.dot(&v);
                v.axpy(-d, b, 1.0);
            }
        }
        let r = v.norm();
        if r > threshold {
            basis.push(v / r);
            kept.push(c);
        } else {
            rest.push(c);
        }
    }
    (kept, rest)
}

/// The order of preference over `bodies` bodies: body by body, [`PREFERENCE`] within each.
pub(crate) fn preference_order(bodies: usize) -> impl Iterator<Item = usize> {
    (0..bodies).flat_map(|b| PREFERENCE.iter().map(move |j| 10 * b + j))
}

fn height(r: Rational) -> u128 {
    r.numer().unsigned_abs().max(r.denom().unsigned_abs())
}

/// Why an exact K could not be had.
fn why_not(e: impl Into<PolyError>) -> String {
    match e.into() {
        PolyError::Overflow(_) => "an exact coefficient outgrew 128 bits".to_string(),
        size => size.to_string(),
    }
}

/// K with Y_D = Y_B K exactly, proven as a polynomial identity; an error says why not.
fn exact_k(
    y: &[Vec<Poly>],
    kept: &[usize],
    dropped: &[usize],
) -> Result<Vec<Vec<Rational>>, String> {
    let (r, width) = (kept.len(), kept.len() + dropped.len());
    let mut rows: HashMap<(usize, Mono), Vec<Rational>, BuildHasherDefault<MonoHasher>> =
        HashMap::default();
    for (slot, &c) in kept.iter().chain(dropped).enumerate() {
        for (i, row) in y.iter().enumerate() {
            for (mono, coef) in row[c].terms() {
                let coef = coef.exact().ok_or_else(|| {
                    "the regressor holds float coefficients (rotations that are not multiples of π/2, or numbers without a small exact form)".to_string()
                })?;
                rows.entry((i, mono.clone()))
                    .or_insert_with(|| vec![Rational::ZERO; width])[slot] = coef;
            }
        }
    }
    // Each row with its number of unknowns, counted once: by fewest, then by (row, monomial).
    let mut rows: Vec<(usize, (usize, Mono), Vec<Rational>)> = rows
        .into_iter()
        .map(|(key, v)| (v[..r].iter().filter(|x| !x.is_zero()).count(), key, v))
        .collect();
    rows.sort_unstable_by(|a, b| (a.0, &a.1).cmp(&(b.0, &b.1)));
    // Reduced row echelon form on the kept part; (pivot column, row).
    let mut basis: Vec<(usize, Vec<Rational>)> = Vec::with_capacity(r);
    for (_, _, mut v) in rows {
        if basis.len() == r {
            break;
        }
        for (pc, b) in &basis {
            let f = v[*pc];
            if !f.is_zero() {
                for c in 0..width {
                    if !b[c].is_zero() {
                        v[c] = v[c].sub(f.mul(b[c]).map_err(why_not)?).map_err(why_not)?;
                    }
                }
            }
        }
        let Some(pc) = (0..r)
            .filter(|c| !v[*c].is_zero())
            .min_by_key(|c| height(v[*c]))
        else {
            continue;
        };
        let inverse = v[pc].recip().map_err(why_not)?;
        for x in &mut v {
            *x = x.mul(inverse).map_err(why_not)?;
        }
        for (_, b) in &mut basis {
            let f = b[pc];
            if !f.is_zero() {
                for c in 0..width {
                    if !v[c].is_zero() {
                        b[c] = b[c].sub(f.mul(v[c]).map_err(why_not)?).map_err(why_not)?;
                    }
                }
            }
        }
        basis.push((pc, v));
    }
    if basis.len() < r {
        return Err(format!(
            "the exact regressor's kept columns have rank {} below the numerical rank {r}",
            basis.len()
        ));
    }
    let mut k = vec![vec![Rational::ZERO; dropped.len()]; r];
    for (pc, row) in &basis {
        k[*pc].copy_from_slice(&row[r..]);
    }
    for (d, &c) in dropped.iter().enumerate() {
        for (i, row) in y.iter().enumerate() {
            let mut sum = row[c].neg().map_err(why_not)?;
            for (b, &kc) in kept.iter().enumerate() {
                if !k[b][d].is_zero() {
                    sum.add_scaled(&row[kc], k[b][d]).map_err(why_not)?;
                }
            }
            if !sum.is_zero() {
                return Err(format!(
                    "column {} of Y is not an exact rational combination of the kept columns (row {})",
                    c + 1,
                    i + 1
                ));
            }
        }
    }
    Ok(k)
}

/// A coefficient of K: exact or a float.
#[derive(Debug, Clone, Copy)]
enum Coefficient {
    Exact(Rational),
    Float(f64),
}

impl Coefficient {
    fn value(self) -> f64 {
        match self {
            Coefficient::Exact(r) => r.to_f64(),
            Coefficient::Float(x) => x,
        }
    }

    /// |coefficient| as text, and its LaTeX.
    fn magnitude(self) -> (String, String) {
        match self {
            Coefficient::Exact(r) => {
                let text = r.to_string();
                let text = text.trim_start_matches('-').to_string();
                let latex = match text.split_once('/') {
                    Some((n, d)) => format!("\\frac{{{n}}}{{{d}}}"),
                    None => text.clone(),
                };
                (text, latex)
            }
            Coefficient::Float(x) => {
                let text = format!("{:.11e}", x.abs())
                    .parse::<f64>()
                    .map_or_else(|_| x.abs().to_string(), |v| v.to_string());
                (text.clone(), text)
            }
        }
    }
}

/// The combination of a kept parameter and its terms.
fn combination(
    pi: &[StandardParameter],
    column: usize,
    terms: &[(usize, Coefficient)],
) -> BaseCombination {
    let p = &pi[column];
    let mut expr = p.name.clone();
    let mut latex = p.latex.clone();
    let mut value = p.value;
    let mut out = vec![CombinationTerm {
        parameter: p.name.clone(),
        coefficient: "1".into(),
        coefficient_value: 1.0,
    }];
    for (d, k) in terms {
        let q = &pi[*d];
        let v = k.value();
        let (text, tex) = k.magnitude();
        let sign = if v < 0.0 { " - " } else { " + " };
        expr += sign;
        latex += sign;
        if text == "1" {
            expr += &q.name;
            latex += &q.latex;
        } else {
            expr += &format!("{text}*{}", q.name);
            latex += &format!("{tex}\\,{}", q.latex);
        }
        value += v * q.value;
        out.push(CombinationTerm {
            parameter: q.name.clone(),
            coefficient: match k {
                Coefficient::Exact(r) => r.to_string(),
                Coefficient::Float(_) => format!("{}{text}", if v < 0.0 { "-" } else { "" }),
            },
            coefficient_value: v,
        });
    }
    BaseCombination {
        name: if terms.is_empty() {
            p.name.clone()
        } else {
            format!("{}R", p.name)
        },
        parameter: p.name.clone(),
        column: column + 1,
        expr,
        latex,
        value,
        terms: out,
    }
}

/// The base parameters from the exact regressor `y` (n × 10n, geometry
/// numeric, variables valued by `table`) and π, over `states` random states from `seed`.
pub fn base_parameters(
    model: &crate::model::ArmModel,
    y: &[Vec<Poly>],
    table: &ParameterTable,
    pi: &[StandardParameter],
    states: usize,
    seed: u64,
) -> Result<BaseParameters, SymbolicError> {
    if y.len() > MAX_DOF
        || y.len() != model.dof()
        || y.iter().any(|row| row.len() != 10 * y.len())
        || pi.len() != 10 * y.len()
    {
        return Err(SymbolicError::Usage(format!(
            "the base parameters need Y of n × 10n entries and π of 10n, n the arm's {} joints (at most {MAX_DOF}), not {} rows and {} parameters",
            model.dof(),
            y.len(),
            pi.len()
        )));
    }
    let entries = states.saturating_mul(10 * y.len() * y.len());
    if states == 0 || entries > MAX_STACKED {
        return Err(SymbolicError::Usage(format!(
            "the base parameters stack at least one state and at most {MAX_STACKED} entries of Y, not {states} states of {} joints",
            y.len()
        )));
    }
    let draws = RandomState::many(model, seed, states);
    let a = stacked(y, table, &draws);
    let (rows, columns) = a.shape();
    let (order, r_diagonal) = pivoted_qr(a.clone());
    let largest = r_diagonal.first().copied().unwrap_or(0.0);
    let threshold = rows.max(columns) as f64 * f64::EPSILON * largest;
    let count = r_diagonal.iter().take_while(|r| **r > threshold).count();
    let gap = match (count.checked_sub(1), r_diagonal.get(count)) {
        (Some(last), Some(next)) if *next > 0.0 => Some(r_diagonal[last] / next),
        _ => None,
    };
    let mut note = None;
    let (mut kept, _) = greedy_columns(&a, threshold, preference_order(a.ncols() / 10));
    kept.sort_unstable();
    if kept.len() != count {
        note = Some(format!(
            "the preferred order gave {} independent columns, not {count}: the pivot order's are kept",
            kept.len()
        ));
        kept = order[..count].to_vec();
        kept.sort_unstable();
    }
    let dropped: Vec<usize> = (0..columns).filter(|c| !kept.contains(c)).collect();
    let (k, exact): (Vec<Vec<Coefficient>>, bool) = match exact_k(y, &kept, &dropped) {
        Ok(k) => (
            k.into_iter()
                .map(|row| row.into_iter().map(Coefficient::Exact).collect())
                .collect(),
            true,
        ),
        Err(why) => {
            let constants = table.list.iter().any(|p| p.binding.is_none());
            let why = format!(
                "coefficients are least-squares floats: {why}{}",
                if constants {
                    " (the geometry holds named constants, numbers without a small exact form)"
                } else {
                    ""
                }
            );
            note = Some(match note {
                Some(n) => format!("{n}; {why}"),
                None => why,
            });
            (float_k(&a, &kept, &dropped), false)
        }
    };
    // A float coefficient whose share of its column is below the rank threshold is rounding.
    let negligible = |b: usize, x: f64| x.abs() * a.column(kept[b]).norm() <= threshold;
    let mut combinations = Vec::with_capacity(count);
    for (b, &c) in kept.iter().enumerate() {
        let terms: Vec<(usize, Coefficient)> = dropped
            .iter()
            .enumerate()
            .filter(|(d, _)| match k[b][*d] {
                Coefficient::Exact(r) => !r.is_zero(),
                Coefficient::Float(x) => !negligible(b, x),
            })
            .map(|(d, &col)| (col, k[b][d]))
            .collect();
        combinations.push(combination(pi, c, &terms));
    }
    let no_effect: Vec<String> = dropped
        .iter()
        .filter(|&&c| y.iter().all(|row| row[c].is_zero()))
        .map(|&c| pi[c].name.clone())
        .collect();
    let regrouped = dropped
        .iter()
        .map(|&c| pi[c].name.clone())
        .filter(|n| !no_effect.contains(n))
        .collect();
    Ok(BaseParameters {
        count,
        standard: columns,
        states,
        seed,
        rows,
        rule: "rank = number of |R_kk| > max(rows, columns)·ε·|R_11| (Householder QR, columns pivoted by largest remaining norm)".into(),
        threshold,
        r_diagonal,
        gap,
        exact,
        note,
        combinations,
        regrouped,
        no_effect,
    })
}

/// K from least squares on the stacked regressor: Y_B K = Y_D.
fn float_k(a: &DMatrix<f64>, kept: &[usize], dropped: &[usize]) -> Vec<Vec<Coefficient>> {
    let yb = a.select_columns(kept);
    let yd = a.select_columns(dropped);
    let svd = yb.svd(true, true);
    let k = svd
        .solve(&yd, f64::EPSILON)
        .unwrap_or_else(|_| DMatrix::zeros(kept.len(), dropped.len()));
    (0..kept.len())
        .map(|b| {
            (0..dropped.len())
                .map(|d| Coefficient::Float(k[(b, d)]))
                .collect()
        })
        .collect()
}
