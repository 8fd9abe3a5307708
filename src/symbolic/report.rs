//! `armcheck derive`: the derived terms of an arm as one serialisable value,
//! and its TOML (an equations file the audit reads), LaTeX and Markdown forms.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::Serialize;

use crate::model::{ArmModel, JointKind};

use super::SymbolicError;
use super::base::{BaseParameters, DEFAULT_SEED, DEFAULT_STATES};
use super::chain::{ChainPoly, Parameterisation};
use super::derive::{DerivedTerms, TermSet, derive};
use super::params::{Parameter, ParameterTable, SymbolChoice};
use super::poly::{Poly, VarKind, kind_of};
use super::print::Printer;
use super::regressor_report::{RegressorReport, regressor_and_base};

/// What `derive` is asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct DeriveOptions {
    /// Which kinds of quantities are symbols.
    pub symbols: SymbolChoice,
    /// Which terms.
    pub terms: TermSet,
    /// The regressor Y and the base parameters too.
    pub regressor: bool,
    /// Random states stacked for the base parameters' numerical rank.
    pub base_states: usize,
    /// Their seed.
    pub base_seed: u64,
}

impl Default for DeriveOptions {
    fn default() -> Self {
        DeriveOptions {
            symbols: SymbolChoice::all(),
            terms: TermSet {
                mass: true,
                coriolis: true,
                gravity: true,
                bias: true,
                fk: false,
            },
            regressor: false,
            base_states: DEFAULT_STATES,
            base_seed: DEFAULT_SEED,
        }
    }
}

/// Parses `--terms`: a comma-separated list of M, C, G, b, fk, regressor;
/// the terms, and whether the regressor is asked for.
pub fn parse_terms(text: &str) -> Result<(TermSet, bool), SymbolicError> {
    let mut set = TermSet::default();
    let mut regressor = false;
    for word in text.split(',') {
        match word.trim() {
            "M" => set.mass = true,
            "C" => set.coriolis = true,
            "G" => set.gravity = true,
            "b" => set.bias = true,
            "fk" => set.fk = true,
            "regressor" => regressor = true,
            other => {
                return Err(SymbolicError::Usage(format!(
                    "--terms: '{other}' is not one of M, C, G, b, fk, regressor"
                )));
            }
        }
    }
    Ok((set, regressor))
}

/// One derived term.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DerivedTerm {
    /// Its id (the term itself).
    pub id: String,
    /// The term, as the equations language names it: `M[1,2]`.
    pub term: String,
    /// The closed form in the equations language.
    pub expr: String,
    /// The closed form in LaTeX.
    pub latex: String,
    /// Its LaTeX left-hand side.
    #[serde(skip)]
    pub lhs: String,
    /// Number of monomials of its canonical polynomial.
    #[serde(skip)]
    pub monomials: usize,
}

/// Size and time of the derivation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stats {
    /// Monomials of all derived terms, canonical form.
    pub monomials: usize,
    /// Wall time of the whole derivation (s): the chain, the terms, their
    /// printing, and the regressor and base parameters when asked for.
    pub seconds: f64,
}

/// The output of `armcheck derive`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Derivation {
    /// The URDF.
    pub urdf: String,
    /// The robot's name.
    pub robot: String,
    /// The tip of the chain.
    pub tip: String,
    /// Moving joints.
    pub dof: usize,
    /// The terms.
    pub terms: Vec<DerivedTerm>,
    /// The symbols and named constants that the output uses, by name.
    pub parameters: BTreeMap<String, Parameter>,
    /// Size and time of `terms`.
    pub stats: Stats,
    /// Y(q, q̇, q̈) and π, when asked for (`--terms regressor`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub regressor: Option<RegressorReport>,
    /// The base parameters, with the regressor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base: Option<BaseParameters>,
}

/// Joint groups for printing: consecutive revolute joints whose axes stay parallel.
pub(crate) fn parallel_groups(model: &ArmModel) -> Vec<usize> {
    let mut group = Vec::with_capacity(model.dof());
    for (j, joint) in model.joints().iter().enumerate() {
        let joined = j > 0 && {
            let prev = &model.joints()[j - 1];
            let here = joint.origin.rotation * joint.axis.into_inner();
            prev.kind != JointKind::Prismatic
                && joint.kind != JointKind::Prismatic
                && here.cross(&prev.axis).norm() < 1e-12
        };
        group.push(if joined { group[j - 1] } else { j });
    }
    group
}

/// The printer for a parameter table.
pub(crate) fn printer(model: &ArmModel, table: &ParameterTable) -> Printer {
    Printer {
        names: table.list.iter().map(|p| p.name.clone()).collect(),
        latex: table.list.iter().map(|p| p.latex.clone()).collect(),
        group: parallel_groups(model),
    }
}

/// The chain of `model` and its terms, with quantities made by `rule`.
pub fn derive_terms(
    model: &ArmModel,
    rule: &Parameterisation,
    table: ParameterTable,
    set: TermSet,
) -> Result<(ChainPoly, DerivedTerms), SymbolicError> {
    let chain = ChainPoly::build(model, rule, table)?;
    let terms = derive(&chain, set)?;
    Ok((chain, terms))
}

/// Derives the asked terms of `model`.
pub fn derive_arm(model: &ArmModel, options: &DeriveOptions) -> Result<Derivation, SymbolicError> {
    let within = |e: SymbolicError| SymbolicError::In {
        file: model.source().to_string(),
        source: Box::new(e),
    };
    let started = Instant::now();
    let rule = Parameterisation::Symbols(options.symbols.clone());
    let (chain, terms) =
        derive_terms(model, &rule, ParameterTable::default(), options.terms).map_err(within)?;
    let p = printer(model, &chain.table);
    // Each term named, then all printed at once (on all cores with the
    // feature `parallel`).
    let mut named: Vec<(String, String, &Poly)> = Vec::new();
    let n = model.dof();
    for i in 0..n {
        for j in i..n {
            if let Some(m) = terms.mass.get(i).and_then(|r| r.get(j)) {
                named.push((
                    format!("M[{},{}]", i + 1, j + 1),
                    format!("M_{{{},{}}}", i + 1, j + 1),
                    m,
                ));
            }
        }
    }
    for (i, row) in terms.coriolis.iter().enumerate() {
        for (j, c) in row.iter().enumerate() {
            named.push((
                format!("C[{},{}]", i + 1, j + 1),
                format!("C_{{{},{}}}", i + 1, j + 1),
                c,
            ));
        }
    }
    for (i, b) in terms.bias.iter().enumerate() {
        named.push((format!("b[{}]", i + 1), format!("b_{{{}}}", i + 1), b));
    }
    for (i, g) in terms.gravity.iter().enumerate() {
        named.push((format!("G[{}]", i + 1), format!("G_{{{}}}", i + 1), g));
    }
    for (a, x) in terms.position.iter().enumerate() {
        let axis = ["x", "y", "z"][a];
        named.push((
            format!("fk[{}].{axis}", model.tip()),
            format!("p_{{{axis}}}"),
            x,
        ));
    }
    for (r, row) in terms.rotation.iter().enumerate() {
        for (c, x) in row.iter().enumerate() {
            named.push((
                format!("fk[{}].R[{},{}]", model.tip(), r + 1, c + 1),
                format!("R_{{{},{}}}", r + 1, c + 1),
                x,
            ));
        }
    }
    let polys: Vec<&Poly> = named.iter().map(|t| t.2).collect();
    let printed = p.texts_and_latex(&polys).map_err(|e| within(e.into()))?;
    let mut out = Vec::with_capacity(named.len());
    for ((term, lhs, poly), (expr, latex)) in named.into_iter().zip(printed) {
        out.push(DerivedTerm {
            id: term.clone(),
            term,
            expr,
            latex,
            lhs,
            monomials: poly.len(),
        });
    }
    let monomials = out.iter().map(|t| t.monomials).sum();
    let mut used = vec![false; chain.table.list.len()];
    let all_terms = terms
        .mass
        .iter()
        .chain(&terms.coriolis)
        .chain(&terms.rotation)
        .flatten()
        .chain(&terms.bias)
        .chain(&terms.gravity)
        .chain(&terms.position);
    mark_used(all_terms, &mut used);
    let (regressor, base) = if options.regressor {
        let (r, b) = regressor_and_base(model, options, &chain, &p, &mut used).map_err(within)?;
        (Some(r), Some(b))
    } else {
        (None, None)
    };
    let seconds = started.elapsed().as_secs_f64();
    Ok(Derivation {
        urdf: model.source().to_string(),
        robot: model.name().to_string(),
        tip: model.tip().to_string(),
        dof: n,
        terms: out,
        parameters: chain
            .table
            .list
            .iter()
            .zip(&used)
            .filter(|(_, used)| **used)
            .map(|(p, _)| (p.name.clone(), p.clone()))
            .collect(),
        stats: Stats { monomials, seconds },
        regressor,
        base,
    })
}

/// Marks in `used` every parameter that a monomial of `polys` holds.
pub(super) fn mark_used<'a>(polys: impl Iterator<Item = &'a Poly>, used: &mut [bool]) {
    for p in polys {
        for (mono, _) in p.terms() {
            for v in mono {
                if let (VarKind::Param, k) = kind_of(*v)
                    && let Some(u) = used.get_mut(k)
                {
                    *u = true;
                }
            }
        }
    }
}

pub(super) fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

impl Derivation {
    /// An equations file the audit reads: `armcheck audit URDF --equations` it.
    pub fn toml(&self) -> String {
        let mut t = format!(
            "# Derived by armcheck derive from {} (tip {}): exact closed forms.\n",
            self.urdf, self.tip
        );
        t += &format!(
            "title = {}\nsource = {}\n\n[parameters]\n",
            toml_string(&format!("{}: derived closed form", self.robot)),
            toml_string(&self.urdf)
        );
        for (name, p) in &self.parameters {
            match &p.binding {
                Some(b) => t += &format!("{name} = {}\n", toml_string(b)),
                None => {
                    t += &format!(
                        "{name} = {:e}  # {} (a numeric constant)\n",
                        p.value, p.meaning
                    )
                }
            }
        }
        for term in &self.terms {
            t += &format!(
                "\n[[item]]\nid = {}\nterm = {}\nexpr = {}\n",
                toml_string(&term.id),
                toml_string(&term.term),
                toml_string(&term.expr)
            );
        }
        t + &self.regressor_toml()
    }

    /// One amsmath `align*` block, one equation per term.
    pub fn latex(&self) -> String {
        let mut t = format!(
            "% {} (tip {}), derived by armcheck; needs \\usepackage{{amsmath}}\n",
            self.urdf, self.tip
        );
        t += &self.constants_comment("% ");
        if self.terms.is_empty() {
            return t + &self.regressor_latex();
        }
        t += "\\begin{align*}\n";
        let lines: Vec<String> = self
            .terms
            .iter()
            .map(|x| format!("  {} &= {}", x.lhs, x.latex))
            .collect();
        t += &lines.join(" \\\\\n");
        t + "\n\\end{align*}\n" + &self.regressor_latex()
    }

    fn constants_comment(&self, prefix: &str) -> String {
        self.parameters
            .iter()
            .filter(|(_, p)| p.binding.is_none())
            .map(|(n, p)| {
                format!(
                    "{prefix}{n} = {:e}: {}, not a multiple of π/2 or without a small exact form\n",
                    p.value, p.meaning
                )
            })
            .collect()
    }

    /// A Markdown section: parameters, then a table of the terms.
    pub fn markdown(&self) -> String {
        let mut t = format!(
            "### Closed form of `{}` (tip `{}`)\n\n",
            self.robot, self.tip
        );
        t += "| symbol | binding | value | meaning |\n|---|---|---|---|\n";
        for (n, p) in &self.parameters {
            t += &format!(
                "| `{n}` | {} | {} | {} |\n",
                p.binding
                    .as_deref()
                    .map_or("numeric constant".to_string(), |b| format!("`{b}`")),
                p.value,
                p.meaning
            );
        }
        if self.terms.is_empty() {
            return t + &self.regressor_markdown();
        }
        t += "\n| term | closed form |\n|---|---|\n";
        for x in &self.terms {
            t += &format!("| `{}` | `{}` |\n", x.term, x.expr);
        }
        t + &format!(
            "\n{} monomials, derived in {:.2} ms.\n",
            self.stats.monomials,
            self.stats.seconds * 1e3
        ) + &self.regressor_markdown()
    }

    /// Plain text: one `term = expr` line each.
    pub fn text(&self) -> String {
        let mut t = format!("{} (tip {}), {} joints\n", self.urdf, self.tip, self.dof);
        for (n, p) in &self.parameters {
            t += &format!(
                "  {n:<8} {:<28} {:>12e}  {}\n",
                p.binding.as_deref().unwrap_or("(constant)"),
                p.value,
                p.meaning
            );
        }
        if self.terms.is_empty() {
            return t + &self.regressor_text();
        }
        t += "\n";
        for x in &self.terms {
            t += &format!("{} = {}\n", x.term, x.expr);
        }
        t + &format!(
            "\n{} monomials, {:.3} ms\n",
            self.stats.monomials,
            self.stats.seconds * 1e3
        ) + &self.regressor_text()
    }
}
