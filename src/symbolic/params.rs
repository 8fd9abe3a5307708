//! The quantities of an arm that enter its terms, and whether each becomes a
//! named symbol, an exact number, or a named numeric constant.
//!
//! A symbol is bound the way the audit's equations files bind parameters
//! (`m2 = "mass(link2)"`), so derived terms can be audited as they stand.
//! A number enters as the exact rational of its shortest round-trip decimal,
//! which for a value read from a URDF literal of up to 17 significant digits
//! is that literal (a number needing more than 12 decimal places becomes a
//! named constant, see [`MAX_EXACT_DENOMINATOR`]). A rotation entry within a few ulps of 0 or ±1 (an angle
//! that is a multiple of π/2) is that integer; any other rotation entry is a
//! float coefficient ([`Inexact::Float`], see [`super::coef`]) whatever the
//! symbols: named constants would hide the relations between them
//! (k₁² + k₂² = 1 for a rotation's cos and sin) from the algebra, and every
//! product of them would stay a monomial of its own. Any other number whose
//! exact value does not fit becomes a named numeric constant `k1, k2, …`
//! that the output lists, or, where nothing is a symbol (`--symbols none`),
//! a float coefficient.

use std::collections::BTreeMap;

use serde::Serialize;

use super::SymbolicError;
use super::coef::Coef;
use super::poly::{MAX_INDEX, Poly, VarKind, var};
use super::rational::Rational;

/// Numbers with a larger denominator (more than 12 decimal places, such as
/// an inertia entry rotated into the body axes) become named constants: a
/// product of four of them would outgrow 128 bits.
pub const MAX_EXACT_DENOMINATOR: i128 = 1_000_000_000_000;

/// How a number without a small exact form enters the polynomials.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inexact {
    /// As a named numeric constant `k1, k2, …`.
    Constant,
    /// As a float coefficient with its error bound.
    Float,
}

/// A rotation or axis entry's error bound, absolute (the entries are at
/// most 1): the distance within which [`ParameterTable::direction`] takes
/// it for 0 or ±1, a few roundings of the trigonometry that made it.
pub const DIRECTION_ERROR: f64 = 8.0 * f64::EPSILON;

/// A physical quantity of the arm that a symbol can stand for.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Quantity {
    /// Mass of body k (model body index; 0 is the base).
    Mass(usize),
    /// Coordinate of body k's centre of mass in its frame.
    Com(usize, usize),
    /// Entry (r, c), r ≤ c, of body k's inertia about its centre of mass, body axes.
    Inertia(usize, usize, usize),
    /// Distance from body k's frame to the next joint (or the tip).
    Length(usize),
    /// Coordinate of the next joint's (or the tip's) origin in body k's frame.
    Offset(usize, usize),
    /// |gravity|.
    Gravity,
}

/// The kinds `--symbols` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SymbolKind {
    /// Masses mₖ.
    Mass,
    /// Centre-of-mass coordinates.
    Com,
    /// Inertia entries.
    Inertia,
    /// Joint offsets and link lengths.
    Length,
    /// |g|.
    Gravity,
}

impl Quantity {
    /// The kind of symbol that stands for it.
    pub fn kind(&self) -> SymbolKind {
        match self {
            Quantity::Mass(_) => SymbolKind::Mass,
            Quantity::Com(..) => SymbolKind::Com,
            Quantity::Inertia(..) => SymbolKind::Inertia,
            Quantity::Length(_) | Quantity::Offset(..) => SymbolKind::Length,
            Quantity::Gravity => SymbolKind::Gravity,
        }
    }
}

/// Which kinds are symbols: `all`, `none`, or a list such as `mass,com`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct SymbolChoice(pub Vec<SymbolKind>);

impl SymbolChoice {
    /// Every kind.
    pub fn all() -> Self {
        SymbolChoice(vec![
            SymbolKind::Mass,
            SymbolKind::Com,
            SymbolKind::Inertia,
            SymbolKind::Length,
            SymbolKind::Gravity,
        ])
    }

    /// Parses `all`, `none` or a comma-separated list of mass, com, inertia, length (or offset), gravity.
    pub fn parse(text: &str) -> Result<Self, SymbolicError> {
        match text.trim() {
            "all" => return Ok(Self::all()),
            "none" => return Ok(SymbolChoice(Vec::new())),
            _ => {}
        }
        let mut kinds = Vec::new();
        for word in text.split(',') {
            kinds.push(match word.trim() {
                "mass" => SymbolKind::Mass,
                "com" => SymbolKind::Com,
                "inertia" => SymbolKind::Inertia,
                "length" | "offset" => SymbolKind::Length,
                "gravity" => SymbolKind::Gravity,
                other => {
                    return Err(SymbolicError::Usage(format!(
                        "--symbols: '{other}' is not all, none, or a list of mass, com, inertia, length, gravity"
                    )));
                }
            });
        }
        kinds.sort();
        kinds.dedup();
        Ok(SymbolChoice(kinds))
    }

    /// True when quantities of this kind are symbols.
    pub fn names(&self, kind: SymbolKind) -> bool {
        self.0.contains(&kind)
    }
}

/// One parameter of derived terms: a symbol or a numeric constant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    /// Its name in the equations language.
    #[serde(skip)]
    pub name: String,
    /// Its name in LaTeX.
    pub latex: String,
    /// How the equations file binds it (`mass(link2)`), or `None` for a numeric constant.
    pub binding: Option<String>,
    /// Its value for this URDF.
    pub value: f64,
    /// mass, com, inertia, length, gravity, or constant.
    pub kind: String,
    /// What it is.
    pub meaning: String,
}

/// `value` when it is finite (with its description, still unevaluated), else the error naming it.
fn finite<F: FnOnce() -> String>(value: f64, meaning: F) -> Result<(f64, F), SymbolicError> {
    if value.is_finite() {
        Ok((value, meaning))
    } else {
        Err(SymbolicError::NotFinite {
            what: meaning(),
            value,
        })
    }
}

/// The parameters created so far, each a variable of the polynomials.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParameterTable {
    /// In variable order.
    pub list: Vec<Parameter>,
    by_quantity: BTreeMap<Quantity, usize>,
}

impl ParameterTable {
    /// The variable of a parameter, made on first use.
    pub fn symbol(
        &mut self,
        quantity: Option<Quantity>,
        make: impl FnOnce() -> Parameter,
    ) -> Result<Poly, SymbolicError> {
        if let Some(k) = quantity.as_ref().and_then(|q| self.by_quantity.get(q)) {
            return Ok(Poly::var(var(VarKind::Param, *k)));
        }
        let k = self.list.len();
        if k > MAX_INDEX {
            return Err(SymbolicError::Usage(format!(
                "more than {MAX_INDEX} parameters"
            )));
        }
        self.list.push(make());
        if let Some(q) = quantity {
            self.by_quantity.insert(q, k);
        }
        Ok(Poly::var(var(VarKind::Param, k)))
    }

    /// A named numeric constant for `value` (a rotation entry, or a number without a small exact form).
    pub fn constant(&mut self, value: f64, meaning: String) -> Result<Poly, SymbolicError> {
        if let Some(k) = self
            .list
            .iter()
            .position(|p| p.binding.is_none() && p.value == value)
        {
            return Ok(Poly::var(var(VarKind::Param, k)));
        }
        let n = self.list.iter().filter(|p| p.binding.is_none()).count() + 1;
        self.symbol(None, || Parameter {
            name: format!("k{n}"),
            latex: format!("k_{{{n}}}"),
            binding: None,
            value,
            kind: "constant".into(),
            meaning,
        })
    }

    /// A number without a small exact form, within `error` of what it stands for.
    fn inexact(
        &mut self,
        value: f64,
        error: f64,
        meaning: String,
        how: Inexact,
    ) -> Result<Poly, SymbolicError> {
        match how {
            Inexact::Constant => self.constant(value, meaning),
            Inexact::Float => Ok(Poly::constant(Coef::float(value, error))),
        }
    }

    /// An exact number, or, when it has no exact form that fits, `how` says what.
    pub fn number(
        &mut self,
        value: f64,
        meaning: impl FnOnce() -> String,
        how: Inexact,
    ) -> Result<Poly, SymbolicError> {
        let (value, meaning) = finite(value, meaning)?;
        match Rational::from_decimal_f64(value) {
            Some(r) if r.denom() <= MAX_EXACT_DENOMINATOR => Ok(Poly::constant(r)),
            // The float read from the URDF, within its last bit.
            _ => self.inexact(value, f64::EPSILON * value.abs(), meaning(), how),
        }
    }

    /// A rotation or axis entry: 0 or ±1 when within [`DIRECTION_ERROR`] of
    /// one (an angle that is a multiple of π/2), else `how` says what.
    pub fn direction(
        &mut self,
        value: f64,
        meaning: impl FnOnce() -> String,
        how: Inexact,
    ) -> Result<Poly, SymbolicError> {
        let (value, meaning) = finite(value, meaning)?;
        let round = value.round();
        if round.abs() <= 1.0 && (value - round).abs() <= DIRECTION_ERROR {
            return Ok(Poly::constant(Rational::integer(round as i128)));
        }
        self.inexact(value, DIRECTION_ERROR, meaning(), how)
    }

    /// The value of each variable at joint positions `q`, rates `qd` and
    /// accelerations `qdd`, the parameters at their URDF values.
    pub fn evaluator<'a>(
        &'a self,
        q: &'a [f64],
        qd: &'a [f64],
        qdd: &'a [f64],
    ) -> impl Fn(super::poly::Var) -> f64 + 'a {
        move |v| {
            let (kind, i) = super::poly::kind_of(v);
            match kind {
                VarKind::Cos => q[i].cos(),
                VarKind::Sin => q[i].sin(),
                VarKind::Q => q[i],
                VarKind::Qd => qd[i],
                VarKind::Qdd => qdd[i],
                VarKind::Param => self.list[i].value,
            }
        }
    }

    /// The value of every parameter, by index.
    pub fn values(&self) -> Vec<f64> {
        self.list.iter().map(|p| p.value).collect()
    }
}
