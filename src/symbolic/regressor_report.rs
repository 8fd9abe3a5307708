//! `armcheck derive --terms regressor`'s part of the output: Y with its
//! π, and the base parameters, as one serialisable value and in each format.

use std::time::Instant;

use serde::Serialize;

use crate::model::ArmModel;

use super::SymbolicError;
use super::base::{BaseParameters, base_parameters};
use super::chain::{ChainPoly, Parameterisation};
use super::params::{ParameterTable, SymbolChoice, SymbolKind};
use super::print::{Expansions, Printer};
use super::regressor::{StandardParameter, regressor, standard_parameters};
use super::report::{Derivation, DeriveOptions, mark_used, toml_string};

/// How Y and π are laid out, as the output states it.
pub const REGRESSOR_CONVENTION: &str = "tau = Y(q, qd, qdd) pi; pi holds ten standard parameters per moving body k, root first: mk (mass), MXk, MYk, MZk (first moment m*c, c the centre of mass in the body frame), XXk, XYk, XZk, YYk, YZk, ZZk (inertia about the body-frame origin, body axes, tensor entries as URDF writes them: ixy = -sum m*x*y); column 10(k-1)+j+1 of Y is the j-th of these; a body is its link with every link fixed to it merged in";

/// How `--symbols` acts on the regressor, as the output states it.
pub const REGRESSOR_SYMBOLS: &str = "pi is the symbolic part: Y does not depend on masses, centres of mass or inertias, so --symbols mass, com and inertia do not change it; length and gravity symbols stay in Y as --symbols asks; the base parameters use the URDF's numbers for the geometry, whatever --symbols says";

/// One nonzero entry of Y.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegressorItem {
    /// Its id (the term itself).
    pub id: String,
    /// `Y[i,k]`: row i (joint), column k (π's order), 1-based.
    pub term: String,
    /// The standard parameter of column k.
    pub parameter: String,
    /// The entry in the equations language.
    pub expr: String,
    /// The entry in LaTeX.
    pub latex: String,
}

/// The regressor of `armcheck derive --terms regressor`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegressorReport {
    /// The layout of Y and π.
    pub convention: String,
    /// How `--symbols` acts on Y.
    pub symbols: String,
    /// π, in column order, with the URDF's values.
    pub parameters: Vec<StandardParameter>,
    /// The nonzero entries of Y, row by row; every other entry is 0.
    pub items: Vec<RegressorItem>,
    /// Number of entries of Y that are 0 (not listed).
    pub zero_entries: usize,
    /// Monomials of all entries, canonical form.
    pub monomials: usize,
    /// Wall time of deriving Y (s), printing excluded.
    pub seconds: f64,
    /// Wall time of the base parameters (s), with the Y of the URDF's
    /// geometry they need when `--symbols` keeps lengths or gravity.
    pub base_seconds: f64,
}

/// Y over `chain` (marking the parameters it uses in `used`), π, and the base parameters (over a chain with the
/// URDF's geometry when `chain` keeps lengths or gravity symbolic).
pub(super) fn regressor_and_base(
    model: &ArmModel,
    options: &DeriveOptions,
    chain: &ChainPoly,
    p: &Printer,
    used: &mut [bool],
) -> Result<(RegressorReport, BaseParameters), SymbolicError> {
    let started = Instant::now();
    let y = regressor(chain)?;
    let seconds = started.elapsed().as_secs_f64();
    mark_used(y.iter().flatten(), used);
    let pi = standard_parameters(model);
    let mut items = Vec::new();
    let mut monomials = 0;
    let mut expansions = Expansions::default();
    for (i, row) in y.iter().enumerate() {
        for (k, e) in row.iter().enumerate() {
            if e.is_zero() {
                continue;
            }
            monomials += e.len();
            let term = format!("Y[{},{}]", i + 1, k + 1);
            let (expr, latex) = p.text_and_latex(e, &mut expansions)?;
            items.push(RegressorItem {
                id: term.clone(),
                term,
                parameter: pi[k].name.clone(),
                expr,
                latex,
            });
        }
    }
    let started = Instant::now();
    let symbolic_geometry = [SymbolKind::Length, SymbolKind::Gravity]
        .iter()
        .any(|k| options.symbols.names(*k));
    let numeric = symbolic_geometry
        .then(|| {
            ChainPoly::build(
                model,
                &Parameterisation::Symbols(SymbolChoice(Vec::new())),
                ParameterTable::default(),
            )
        })
        .transpose()?;
    let numeric_y = numeric.as_ref().map(regressor).transpose()?;
    let (base_y, table) = match (&numeric, &numeric_y) {
        (Some(c), Some(ny)) => (ny.as_slice(), &c.table),
        _ => (y.as_slice(), &chain.table),
    };
    let base = base_parameters(
        model,
        base_y,
        table,
        &pi,
        options.base_states,
        options.base_seed,
    )?;
    let base_seconds = started.elapsed().as_secs_f64();
    let zero_entries = y.len() * pi.len() - items.len();
    Ok((
        RegressorReport {
            convention: REGRESSOR_CONVENTION.into(),
            symbols: REGRESSOR_SYMBOLS.into(),
            parameters: pi,
            items,
            zero_entries,
            monomials,
            seconds,
            base_seconds,
        },
        base,
    ))
}

/// The LaTeX name of a base parameter: its kept parameter's, with a superscript R when regrouped.
fn base_latex(r: &RegressorReport, c: &super::base::BaseCombination) -> String {
    let kept = &r.parameters[c.column - 1].latex;
    if c.terms.len() > 1 {
        format!("{kept}^{{R}}")
    } else {
        kept.clone()
    }
}

impl BaseParameters {
    /// One line: the count, how the rank was found, and whether K is exact.
    fn summary(&self) -> String {
        format!(
            "{} base parameters of {} standard: the rank of Y stacked over {} random states (seed {}, {} rows); {}, threshold {:e}; gap |R_rr|/|R_r+1,r+1| = {}; coefficients {}",
            self.count,
            self.standard,
            self.states,
            self.seed,
            self.rows,
            self.rule,
            self.threshold,
            match self.gap {
                Some(g) => format!("{g:.3e}"),
                None if self.count == self.standard => "none (full rank)".to_string(),
                None => "infinite (the other columns are exactly 0)".to_string(),
            },
            match &self.note {
                Some(n) if !self.exact => n.clone(),
                Some(n) => format!("exact (proven as polynomial identities); {n}"),
                None => "exact (proven as polynomial identities)".to_string(),
            }
        )
    }

    fn lists(&self) -> String {
        format!(
            "regrouped into the base parameters: {}\nno effect on the torques: {}\n",
            or_none(&self.regrouped),
            or_none(&self.no_effect)
        )
    }
}

fn or_none(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

impl Derivation {
    /// The regressor and base parameters as TOML tables (empty without them).
    pub(super) fn regressor_toml(&self) -> String {
        let (Some(r), Some(b)) = (&self.regressor, &self.base) else {
            return String::new();
        };
        let list = |xs: Vec<String>| format!("[{}]", xs.join(", "));
        let mut t = format!(
            "\n# The regressor: not an audit item; the audit leaves these tables aside.\n[regressor]\nconvention = {}\nsymbols = {}\nparameters = {}\nvalues = {}\nzero_entries = {}\n",
            toml_string(&r.convention),
            toml_string(&r.symbols),
            list(r.parameters.iter().map(|p| toml_string(&p.name)).collect()),
            list(
                r.parameters
                    .iter()
                    .map(|p| format!("{:e}", p.value))
                    .collect()
            ),
            r.zero_entries
        );
        for x in &r.items {
            t += &format!(
                "\n[[regressor.item]]\nid = {}\nterm = {}\nparameter = {}\nexpr = {}\n",
                toml_string(&x.id),
                toml_string(&x.term),
                toml_string(&x.parameter),
                toml_string(&x.expr)
            );
        }
        t += &format!(
            "\n[base]\ncount = {}\nstandard = {}\nstates = {}\nseed = {}\nrows = {}\nrule = {}\nthreshold = {:e}\nexact = {}\nregrouped = {}\nno_effect = {}\n",
            b.count,
            b.standard,
            b.states,
            b.seed,
            b.rows,
            toml_string(&b.rule),
            b.threshold,
            b.exact,
            list(b.regrouped.iter().map(|n| toml_string(n)).collect()),
            list(b.no_effect.iter().map(|n| toml_string(n)).collect()),
        );
        if let Some(g) = b.gap {
            t += &format!("gap = {g:e}\n");
        }
        if let Some(n) = &b.note {
            t += &format!("note = {}\n", toml_string(n));
        }
        for c in &b.combinations {
            t += &format!(
                "\n[[base.combination]]\nname = {}\ncolumn = {}\nexpr = {}\nvalue = {:e}\n",
                toml_string(&c.name),
                c.column,
                toml_string(&c.expr),
                c.value
            );
        }
        t
    }

    /// The regressor and base parameters as amsmath blocks (empty without them).
    pub(super) fn regressor_latex(&self) -> String {
        let (Some(r), Some(b)) = (&self.regressor, &self.base) else {
            return String::new();
        };
        let pi: Vec<&str> = r.parameters.iter().map(|p| p.latex.as_str()).collect();
        let mut t = format!(
            "% The regressor: \\tau = Y \\pi; entries of Y not listed are 0.\n% {}\n\\begin{{align*}}\n  \\pi &= \\left({}\\right)^T",
            r.convention,
            pi.join(",\\ ")
        );
        for x in &r.items {
            let (i, k) = x
                .term
                .trim_start_matches("Y[")
                .trim_end_matches(']')
                .split_once(',')
                .unwrap_or(("?", "?"));
            t += &format!(" \\\\\n  Y_{{{i},{k}}} &= {}", x.latex);
        }
        t += "\n\\end{align*}\n";
        t += &format!("% Base parameters: {}\n\\begin{{align*}}\n", b.summary());
        let lines: Vec<String> = b
            .combinations
            .iter()
            .map(|c| format!("  {} &= {}", base_latex(r, c), c.latex))
            .collect();
        t + &lines.join(" \\\\\n") + "\n\\end{align*}\n"
    }

    /// The regressor and base parameters as Markdown (empty without them).
    pub(super) fn regressor_markdown(&self) -> String {
        let (Some(r), Some(b)) = (&self.regressor, &self.base) else {
            return String::new();
        };
        let mut t = format!(
            "\n#### Regressor: τ = Y(q, q̇, q̈) π\n\n{}.\n{}.\n\n| parameter | link | value | meaning |\n|---|---|---|---|\n",
            r.convention, r.symbols
        );
        for p in &r.parameters {
            t += &format!(
                "| `{}` | `{}` | {} | {} |\n",
                p.name, p.link, p.value, p.meaning
            );
        }
        t += &format!(
            "\n{} nonzero entries ({} are 0), {} monomials, derived in {:.2} ms.\n\n| term | parameter | entry |\n|---|---|---|\n",
            r.items.len(),
            r.zero_entries,
            r.monomials,
            r.seconds * 1e3
        );
        for x in &r.items {
            t += &format!("| `{}` | `{}` | `{}` |\n", x.term, x.parameter, x.expr);
        }
        t += &format!(
            "\n#### Base parameters\n\n{}.\n\n| base parameter | combination | value |\n|---|---|---|\n",
            b.summary()
        );
        for c in &b.combinations {
            t += &format!("| `{}` | `{}` | {:.6e} |\n", c.name, c.expr, c.value);
        }
        t + "\n" + &b.lists().replace('\n', "\n\n")
    }

    /// The regressor and base parameters as plain text (empty without them).
    pub(super) fn regressor_text(&self) -> String {
        let (Some(r), Some(b)) = (&self.regressor, &self.base) else {
            return String::new();
        };
        let mut t = format!("\nRegressor: {}\n{}\n\n", r.convention, r.symbols);
        for p in &r.parameters {
            t += &format!(
                "  {:<6} {:<16} {:>13e}  {}\n",
                p.name, p.link, p.value, p.meaning
            );
        }
        t += "\n";
        for x in &r.items {
            t += &format!("{} = {}\n", x.term, x.expr);
        }
        t += &format!(
            "\n{} nonzero entries ({} are 0), {} monomials, {:.3} ms\n\nBase parameters: {}\n",
            r.items.len(),
            r.zero_entries,
            r.monomials,
            r.seconds * 1e3,
            b.summary()
        );
        for c in &b.combinations {
            t += &format!("  {} = {}  (= {:e})\n", c.name, c.expr, c.value);
        }
        t + &b.lists()
    }
}
