//! What is wrong in a term: the user's expression parsed into the exact
//! algebra of [`crate::symbolic`], against the term derived in the same
//! parameters, as `difference` (yours − correct) and `correct`.
//!
//! The correct term is written in the file's own parameters: a quantity
//! the file names is its symbol; a centre of mass or offset of a body whose
//! length the file names is that length times its exact ratio at this URDF,
//! and an inertia of a body whose mass and length it names is m·a² times its
//! ratio (the shapes the audit's random arms keep); anything else is its
//! exact URDF number.

use std::collections::BTreeMap;

use serde::Serialize;

use super::equations::{Binding, Equations, Item, Term};
use super::expr::{Expr, Func};
use super::family::body_of;
use crate::model::{ArmModel, JointKind};
use crate::symbolic::chain::{Parameterisation, Quantities};
use crate::symbolic::derive::{DerivedTerms, TermSet};
use crate::symbolic::params::{ParameterTable, Quantity};
use crate::symbolic::poly::{Poly, VarKind, var};
use crate::symbolic::print::{Printer, harmonic_poly};
use crate::symbolic::rational::Rational;
use crate::symbolic::report::{derive_terms, printer};

/// The exact difference and the correct term, in the equations language.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnosis {
    /// yours − correct, canonical.
    pub difference: String,
    /// The correct term.
    pub correct: String,
}

/// The derived terms of one arm in one file's parameters.
pub struct Diagnoser<'a> {
    eq: &'a Equations,
    dof: usize,
    prismatic: Vec<bool>,
    /// Per parameter slot: its polynomial (a symbol, or a plain number).
    slots: Vec<Poly>,
    terms: DerivedTerms,
    printer: Printer,
}

impl<'a> Diagnoser<'a> {
    /// Derives the terms of `model` in the parameters of `eq`; `None` when
    /// the file binds something the algebra does not express (an inertia
    /// about the origin) or the derivation does not fit.
    pub fn new(model: &ArmModel, eq: &'a Equations) -> Option<Diagnoser<'a>> {
        let mut names = BTreeMap::new();
        let mut quantities = Vec::new();
        for (name, binding) in &eq.bindings {
            let body = |l: &str| body_of(model, l);
            let q = match binding {
                Binding::Value(v) => {
                    quantities.push((name, None, Some(*v)));
                    continue;
                }
                Binding::Mass(l) => Quantity::Mass(body(l)?),
                Binding::Length(l) => Quantity::Length(body(l)?),
                Binding::Offset(l, a) => Quantity::Offset(body(l)?, *a),
                Binding::Com(l, a) => Quantity::Com(body(l)?, *a),
                Binding::Inertia(l, r, c) => Quantity::Inertia(body(l)?, *r.min(c), *r.max(c)),
                Binding::InertiaOrigin(..) => return None,
                Binding::Gravity => Quantity::Gravity,
            };
            names.insert(q.clone(), name.clone());
            quantities.push((name, Some(q), None));
        }
        let rule = Parameterisation::Bound(names);
        let mut qs = Quantities {
            model,
            rule: &rule,
            table: ParameterTable::default(),
        };
        let mut slots = Vec::new();
        for (name, q, value) in quantities {
            slots.push(match (q, value) {
                (Some(q), _) => qs.symbol(q, Some(name)).ok()?,
                (None, Some(v)) => Poly::constant(Rational::from_decimal_f64(v)?),
                (None, None) => return None,
            });
        }
        let table = qs.table;
        let set = TermSet {
            mass: true,
            coriolis: true,
            gravity: true,
            bias: true,
            fk: true,
        };
        let (chain, terms) = derive_terms(model, &rule, table, set).ok()?;
        Some(Diagnoser {
            eq,
            dof: model.dof(),
            prismatic: model
                .joints()
                .iter()
                .map(|j| j.kind == JointKind::Prismatic)
                .collect(),
            slots,
            terms,
            printer: printer(model, &chain.table),
        })
    }

    /// The derived polynomial of a term (fk of the tool frame only).
    fn correct(&self, term: &Term, tip: &str) -> Option<&Poly> {
        match term {
            Term::Mass(i, j) => self.terms.mass.get(*i)?.get(*j),
            Term::Coriolis(i, j) => self.terms.coriolis.get(*i)?.get(*j),
            Term::Bias(i) => self.terms.bias.get(*i),
            Term::Gravity(i) => self.terms.gravity.get(*i),
            Term::Position(f, a) if f == tip => self.terms.position.get(*a),
            Term::Rotation(f, r, c) if f == tip => self.terms.rotation.get(*r)?.get(*c),
            _ => None,
        }
    }

    /// The diagnosis of an item, when its expression is a trigonometric polynomial.
    pub fn diagnose(&self, item: &Item, tip: &str) -> Option<Diagnosis> {
        let correct = self.correct(&item.term, tip)?;
        let yours = self.poly(&item.expr)?;
        let difference = yours.sub(correct).ok()?;
        Some(Diagnosis {
            difference: self.printer.text(&difference).ok()?,
            correct: self.printer.text(correct).ok()?,
        })
    }

    /// The joint of a slot of q1…qn.
    fn joint(&self, slot: usize) -> Option<usize> {
        let q = self.eq.layout.q_slot();
        (q..q + self.dof).contains(&slot).then(|| slot - q)
    }

    /// An expression as a polynomial: numbers, parameters, q̇, prismatic q,
    /// + − × ÷ by a constant, integer powers, and sin/cos of integer combinations of q.
    fn poly(&self, e: &Expr) -> Option<Poly> {
        Some(match e {
            Expr::Number(x) => Poly::constant(Rational::from_decimal_f64(*x)?),
            Expr::Slot(s) => {
                let layout = &self.eq.layout;
                if let Some(p) = self.slots.get(*s) {
                    p.clone()
                } else if let Some(j) = self.joint(*s) {
                    if !self.prismatic[j] {
                        return None;
                    }
                    Poly::var(var(VarKind::Q, j))
                } else if (layout.qd_slot()..layout.qd_slot() + self.dof).contains(s) {
                    Poly::var(var(VarKind::Qd, s - layout.qd_slot()))
                } else {
                    return None;
                }
            }
            Expr::Neg(x) => self.poly(x)?.neg().ok()?,
            Expr::Sum(terms) => {
                let mut acc: Option<Poly> = None;
                for (minus, t) in terms {
                    let t = self.poly(t)?;
                    acc = Some(match acc {
                        None => t,
                        Some(a) if *minus => a.sub(&t).ok()?,
                        Some(a) => a.add(&t).ok()?,
                    });
                }
                acc?
            }
            Expr::Product(factors) => {
                let mut acc: Option<Poly> = None;
                for (divide, f) in factors {
                    let f = self.poly(f)?;
                    acc = Some(match acc {
                        None => f,
                        Some(a) if *divide => a.scale(f.as_constant()?.recip().ok()?).ok()?,
                        Some(a) => a.mul(&f).ok()?,
                    });
                }
                acc?
            }
            Expr::Power(a, b) => {
                let (a, b) = (self.poly(a)?, self.poly(b)?);
                let n = b
                    .as_constant()
                    .filter(|r| r.is_integer() && (0..=32).contains(&r.numer()))?;
                a.pow(n.numer() as u32).ok()?
            }
            Expr::Call(f @ (Func::Sin | Func::Cos), args) => {
                let angle = self.angle(args.first()?)?;
                let whole: Vec<(usize, i32)> = angle
                    .iter()
                    .filter(|(_, n)| !n.is_zero())
                    .map(|(j, n)| {
                        n.is_integer()
                            .then(|| i32::try_from(n.numer()).ok().map(|n| (*j, n)))?
                    })
                    .collect::<Option<_>>()?;
                if whole.iter().any(|(j, _)| self.prismatic[*j]) {
                    return None;
                }
                let (re, im) = harmonic_poly(&whole).ok()?;
                if *f == Func::Cos { re } else { im }
            }
            Expr::Call(..) => return None,
        })
    }

    /// Σ nⱼ qⱼ with rational nⱼ, or `None` when the argument is not such a sum.
    fn angle(&self, e: &Expr) -> Option<BTreeMap<usize, Rational>> {
        let combine = |a: BTreeMap<usize, Rational>, b: BTreeMap<usize, Rational>, sign: i128| {
            let mut out = a;
            for (j, n) in b {
                let slot = out.entry(j).or_insert(Rational::ZERO);
                *slot = slot.add(n.mul(Rational::integer(sign)).ok()?).ok()?;
            }
            Some(out)
        };
        let scaled = |a: BTreeMap<usize, Rational>, k: Rational| {
            a.into_iter()
                .map(|(j, n)| n.mul(k).ok().map(|n| (j, n)))
                .collect::<Option<BTreeMap<_, _>>>()
        };
        match e {
            Expr::Slot(s) => Some(BTreeMap::from([(self.joint(*s)?, Rational::ONE)])),
            Expr::Neg(x) => scaled(self.angle(x)?, Rational::integer(-1)),
            Expr::Sum(terms) => {
                let mut acc = BTreeMap::new();
                for (minus, t) in terms {
                    acc = combine(acc, self.angle(t)?, if *minus { -1 } else { 1 })?;
                }
                Some(acc)
            }
            Expr::Product(factors) => {
                // One factor is an angle, every other a number (multiplied or divided).
                let mut k = Rational::ONE;
                let mut angle = None;
                for (divide, f) in factors {
                    match (self.number(f), *divide) {
                        (Some(x), false) => k = k.mul(x).ok()?,
                        (Some(x), true) => k = k.mul(x.recip().ok()?).ok()?,
                        (None, false) if angle.is_none() => angle = Some(self.angle(f)?),
                        _ => return None,
                    }
                }
                scaled(angle?, k)
            }
            _ => None,
        }
    }

    fn number(&self, e: &Expr) -> Option<Rational> {
        match e {
            Expr::Number(x) => Rational::from_decimal_f64(*x),
            Expr::Neg(x) => self.number(x)?.neg().ok(),
            _ => None,
        }
    }
}
