//! A serial chain over the polynomial ring: each joint's fixed rotation and
//! offset, axis, and each body's mass, first moment and inertia about its
//! frame origin, as canonical polynomials.

// 3×3 and n×n index loops read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use std::collections::BTreeMap;

use crate::model::{ArmModel, JointKind};

use super::SymbolicError;
use super::params::{Inexact, Parameter, ParameterTable, Quantity, SymbolChoice, SymbolKind};
use super::poly::Poly;
use super::rational::Rational;

/// A 3-vector of polynomials.
pub type V3 = [Poly; 3];
/// A 3×3 matrix of polynomials (rows).
pub type M3 = [[Poly; 3]; 3];

const AXES: [&str; 3] = ["x", "y", "z"];

/// How the arm's quantities become polynomials.
#[derive(Debug, Clone, PartialEq)]
pub enum Parameterisation {
    /// Quantities of these kinds are symbols of their own (a zero quantity stays 0); the others exact numbers.
    Symbols(SymbolChoice),
    /// Only the quantities named here are symbols (with these names); a
    /// centre of mass or offset of a body whose length is named is that
    /// length times its exact ratio, and an inertia of a body whose mass and
    /// length are named is m·a² times its exact ratio, the way random arms of
    /// the same shape scale them in the audit; anything else is a number.
    Bound(BTreeMap<Quantity, String>),
}

impl Parameterisation {
    /// How numbers without a small exact form enter: floats where nothing is
    /// a symbol (the terms are numbers then anyway), else named constants.
    /// Rotation and axis entries are floats under every rule (see
    /// [`ParameterTable::direction`]).
    pub fn inexact(&self) -> Inexact {
        match self {
            Parameterisation::Symbols(choice) if choice.0.is_empty() => Inexact::Float,
            _ => Inexact::Constant,
        }
    }
}

/// The value of a quantity on the URDF.
pub(crate) fn quantity_value(model: &ArmModel, q: &Quantity) -> f64 {
    let offset = |k: usize| match model.joints().get(k) {
        Some(j) => j.origin.translation.vector,
        None => model.tool().translation.vector,
    };
    match q {
        Quantity::Mass(k) => model.bodies()[*k].inertial.mass,
        Quantity::Com(k, a) => model.bodies()[*k].inertial.com[*a],
        Quantity::Inertia(k, r, c) => model.bodies()[*k].inertial.inertia[(*r, *c)],
        Quantity::Length(k) => offset(*k).norm(),
        Quantity::Offset(k, a) => offset(*k)[*a],
        Quantity::Gravity => model.gravity().norm(),
    }
}

fn describe(model: &ArmModel, q: &Quantity) -> (String, String, String, String) {
    // (name, latex, binding, meaning)
    let link = |k: usize| model.bodies()[k].name.clone();
    match q {
        Quantity::Mass(k) => (
            format!("m{k}"),
            format!("m_{{{k}}}"),
            format!("mass({})", link(*k)),
            format!("mass of {}", link(*k)),
        ),
        Quantity::Com(k, a) => (
            format!("r{k}{}", AXES[*a]),
            format!("r_{{{k}{}}}", AXES[*a]),
            format!("com({}).{}", link(*k), AXES[*a]),
            format!(
                "{} coordinate of the centre of mass of {}",
                AXES[*a],
                link(*k)
            ),
        ),
        Quantity::Inertia(k, r, c) => {
            let e = format!("{}{}", AXES[*r], AXES[*c]);
            (
                format!("I{k}{e}"),
                format!("I_{{{k},{e}}}"),
                format!("inertia({}).{e}", link(*k)),
                format!("inertia entry {e} of {} about its centre of mass", link(*k)),
            )
        }
        Quantity::Length(k) => (
            format!("a{k}"),
            format!("a_{{{k}}}"),
            format!("length({})", link(*k)),
            format!(
                "distance from the frame of {} to the next joint or the tip",
                link(*k)
            ),
        ),
        Quantity::Offset(k, a) => (
            format!("a{k}{}", AXES[*a]),
            format!("a_{{{k}{}}}", AXES[*a]),
            format!("offset({}).{}", link(*k), AXES[*a]),
            format!(
                "{} coordinate of the next joint or the tip in the frame of {}",
                AXES[*a],
                link(*k)
            ),
        ),
        Quantity::Gravity => (
            "g".into(),
            "g".into(),
            "gravity".into(),
            "magnitude of gravity".into(),
        ),
    }
}

/// Builds polynomials for quantities under one parameterisation.
pub struct Quantities<'a> {
    /// The arm.
    pub model: &'a ArmModel,
    /// The rule.
    pub rule: &'a Parameterisation,
    /// The parameters made so far.
    pub table: ParameterTable,
}

impl Quantities<'_> {
    /// A named symbol for `q` (bound as the equations language binds it); `name` overrides the default name.
    pub fn symbol(&mut self, q: Quantity, name: Option<&str>) -> Result<Poly, SymbolicError> {
        let value = quantity_value(self.model, &q);
        let (default, latex, binding, meaning) = describe(self.model, &q);
        let kind = format!("{:?}", q.kind()).to_lowercase();
        let name = name.map_or(default, str::to_string);
        let latex = if matches!(self.rule, Parameterisation::Bound(_)) {
            name.clone()
        } else {
            latex
        };
        self.table.symbol(Some(q), || Parameter {
            name,
            latex,
            binding: Some(binding),
            value,
            kind,
            meaning,
        })
    }

    fn number(&mut self, q: &Quantity) -> Result<Poly, SymbolicError> {
        let value = quantity_value(self.model, q);
        let model = self.model;
        let how = self.rule.inexact();
        self.table.number(value, || describe(model, q).3, how)
    }

    /// `ratio(value, base) · base_poly`, exactly, or the plain number when the ratio has no exact form.
    fn scaled(&mut self, q: &Quantity, base_value: f64, base: Poly) -> Result<Poly, SymbolicError> {
        let value = quantity_value(self.model, q);
        let ratio = Rational::from_decimal_f64(value)
            .zip(Rational::from_decimal_f64(base_value))
            .and_then(|(v, b)| b.recip().ok().and_then(|b| v.mul(b).ok()));
        match ratio {
            Some(r) if base_value != 0.0 => Ok(base.scale(r)?),
            _ => self.number(q),
        }
    }

    /// The polynomial of one quantity.
    pub fn get(&mut self, q: Quantity) -> Result<Poly, SymbolicError> {
        let value = quantity_value(self.model, &q);
        if value == 0.0 {
            return Ok(Poly::zero());
        }
        match self.rule.clone() {
            Parameterisation::Symbols(choice) => {
                if choice.names(q.kind()) {
                    self.symbol(q, None)
                } else {
                    self.number(&q)
                }
            }
            Parameterisation::Bound(names) => {
                if let Some(name) = names.get(&q) {
                    return self.symbol(q, Some(name));
                }
                match q {
                    Quantity::Com(k, _) | Quantity::Offset(k, _)
                        if names.contains_key(&Quantity::Length(k)) =>
                    {
                        let len = quantity_value(self.model, &Quantity::Length(k));
                        let a = self.symbol(
                            Quantity::Length(k),
                            names.get(&Quantity::Length(k)).map(String::as_str),
                        )?;
                        self.scaled(&q, len, a)
                    }
                    Quantity::Inertia(k, ..)
                        if names.contains_key(&Quantity::Length(k))
                            && names.contains_key(&Quantity::Mass(k)) =>
                    {
                        let len = quantity_value(self.model, &Quantity::Length(k));
                        let m = quantity_value(self.model, &Quantity::Mass(k));
                        let a = self.symbol(
                            Quantity::Length(k),
                            names.get(&Quantity::Length(k)).map(String::as_str),
                        )?;
                        let mass = self.symbol(
                            Quantity::Mass(k),
                            names.get(&Quantity::Mass(k)).map(String::as_str),
                        )?;
                        let base = mass.mul(&a.mul(&a)?)?;
                        self.scaled(&q, m * len * len, base)
                    }
                    _ => self.number(&q),
                }
            }
        }
    }

    /// The offset of the next joint (or the tip) in body k's frame.
    fn offset(&mut self, k: usize) -> Result<V3, SymbolicError> {
        let values: Vec<f64> = (0..3)
            .map(|a| quantity_value(self.model, &Quantity::Offset(k, a)))
            .collect();
        let nonzero: Vec<usize> = (0..3).filter(|a| values[*a] != 0.0).collect();
        if let (Parameterisation::Symbols(choice), [a]) = (self.rule, nonzero.as_slice())
            && choice.names(SymbolKind::Length)
        {
            // One coordinate: ± the length symbol.
            let len = self.symbol(Quantity::Length(k), None)?;
            let mut v = zero3();
            v[*a] = if values[*a] < 0.0 { len.neg()? } else { len };
            return Ok(v);
        }
        Ok([
            self.get(Quantity::Offset(k, 0))?,
            self.get(Quantity::Offset(k, 1))?,
            self.get(Quantity::Offset(k, 2))?,
        ])
    }

    /// A rotation or axis entry (see [`ParameterTable::direction`]): one
    /// off 0 and ±1 is a float coefficient whatever the symbols, since a
    /// named constant would hide the rotation's orthonormality from the
    /// algebra (SO-100 under any `--symbols` but `none` passed the size bound
    /// at its first composite inertia with its rotations as constants).
    fn direction(
        &mut self,
        value: f64,
        meaning: impl FnOnce() -> String,
    ) -> Result<Poly, SymbolicError> {
        self.table.direction(value, meaning, Inexact::Float)
    }

    fn rotation(&mut self, r: &nalgebra::Matrix3<f64>, what: &str) -> Result<M3, SymbolicError> {
        let mut m = zero33();
        for (i, row) in m.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                *e = self.direction(r[(i, j)], || {
                    format!("rotation entry ({},{}) of {what}", i + 1, j + 1)
                })?;
            }
        }
        Ok(m)
    }
}

/// One moving joint over the ring.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPoly {
    /// Fixed rotation of the joint frame in the parent body frame.
    pub rotation: M3,
    /// Offset of the joint frame in the parent body frame.
    pub offset: V3,
    /// Unit axis in the joint frame.
    pub axis: V3,
    /// Prismatic (else revolute).
    pub prismatic: bool,
}

/// One moving body over the ring, in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPoly {
    /// Mass.
    pub mass: Poly,
    /// First moment m·c.
    pub moment: V3,
    /// Inertia about the frame origin.
    pub inertia: M3,
}

/// The chain over the ring.
#[derive(Debug, Clone)]
pub struct ChainPoly {
    /// Joints, root first.
    pub joints: Vec<JointPoly>,
    /// `bodies[j]` is moved by `joints[j]`.
    pub bodies: Vec<BodyPoly>,
    /// The tool frame in the last body.
    pub tool_rotation: M3,
    /// The tool offset in the last body.
    pub tool_offset: V3,
    /// Gravity in the root frame.
    pub gravity: V3,
    /// The parameters the polynomials use.
    pub table: ParameterTable,
}

/// [0, 0, 0].
pub(crate) fn zero3() -> V3 {
    [Poly::zero(), Poly::zero(), Poly::zero()]
}

/// The zero matrix.
pub(crate) fn zero33() -> M3 {
    [zero3(), zero3(), zero3()]
}

impl ChainPoly {
    /// The chain of `model` with quantities made by `rule`; the table may
    /// already hold parameters (a caller's names).
    pub fn build(
        model: &ArmModel,
        rule: &Parameterisation,
        table: ParameterTable,
    ) -> Result<ChainPoly, SymbolicError> {
        let mut qs = Quantities { model, rule, table };
        let mut joints = Vec::new();
        for (j, joint) in model.joints().iter().enumerate() {
            let what = format!("joint {}'s origin", joint.name);
            let rotation =
                qs.rotation(joint.origin.rotation.to_rotation_matrix().matrix(), &what)?;
            let offset = qs.offset(j)?;
            let mut axis = zero3();
            for (a, e) in axis.iter_mut().enumerate() {
                *e = qs.direction(joint.axis[a], || {
                    format!("{} coordinate of joint {}'s axis", AXES[a], joint.name)
                })?;
            }
            joints.push(JointPoly {
                rotation,
                offset,
                axis,
                prismatic: joint.kind == JointKind::Prismatic,
            });
        }
        let mut bodies = Vec::new();
        for k in 1..=model.dof() {
            let mass = qs.get(Quantity::Mass(k))?;
            let mut com = zero3();
            for (a, e) in com.iter_mut().enumerate() {
                *e = qs.get(Quantity::Com(k, a))?;
            }
            let mut central = zero33();
            for r in 0..3 {
                for c in r..3 {
                    let e = qs.get(Quantity::Inertia(k, r, c))?;
                    central[c][r] = e.clone();
                    central[r][c] = e;
                }
            }
            // Inertia about the origin: I_c + m (|c|² 1 − c cᵀ).
            let moment = [mass.mul(&com[0])?, mass.mul(&com[1])?, mass.mul(&com[2])?];
            let mut inertia = central;
            for r in 0..3 {
                for c in 0..3 {
                    let mut shift = Poly::zero();
                    if r == c {
                        for (a, ca) in com.iter().enumerate() {
                            if a != r {
                                shift.add_product(&moment[a], ca)?;
                            }
                        }
                    } else {
                        shift.add_product(&moment[r], &com[c])?;
                        shift = shift.neg()?;
                    }
                    inertia[r][c].add_assign(&shift)?;
                }
            }
            bodies.push(BodyPoly {
                mass,
                moment,
                inertia,
            });
        }
        let tool_rotation = qs.rotation(
            model.tool().rotation.to_rotation_matrix().matrix(),
            "the tool frame",
        )?;
        let tool_offset = qs.offset(model.dof())?;
        let g = model.gravity().norm();
        let mut gravity = zero3();
        if g > 0.0 {
            let magnitude = qs.get(Quantity::Gravity)?;
            for (a, e) in gravity.iter_mut().enumerate() {
                let d = qs.direction(model.gravity()[a] / g, || {
                    format!("{} coordinate of the direction of gravity", AXES[a])
                })?;
                *e = d.mul(&magnitude)?;
            }
        }
        Ok(ChainPoly {
            joints,
            bodies,
            tool_rotation,
            tool_offset,
            gravity,
            table: qs.table,
        })
    }
}

impl ChainPoly {
    /// True when `other` is this chain with other values of its symbols: the
    /// same polynomials over the same parameters (names, bindings, and the
    /// values of numeric constants), so that every term derived from one is
    /// the other's too, at its own values.
    pub fn same_shape(&self, other: &ChainPoly) -> bool {
        let same = |a: &Parameter, b: &Parameter| {
            a.name == b.name
                && a.binding == b.binding
                && (a.binding.is_some() || a.value == b.value)
        };
        self.joints == other.joints
            && self.bodies == other.bodies
            && self.tool_rotation == other.tool_rotation
            && self.tool_offset == other.tool_offset
            && self.gravity == other.gravity
            && self.table.list.len() == other.table.list.len()
            && self
                .table
                .list
                .iter()
                .zip(&other.table.list)
                .all(|(a, b)| same(a, b))
    }
}

/// a × b over the ring.
pub(crate) fn mat_mul(a: &M3, b: &M3) -> Result<M3, SymbolicError> {
    let mut m = zero33();
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                m[i][j].add_product(&a[i][k], &b[k][j])?;
            }
        }
    }
    Ok(m)
}

/// a v.
pub(crate) fn mat_vec(a: &M3, v: &V3) -> Result<V3, SymbolicError> {
    let mut out = zero3();
    for i in 0..3 {
        for k in 0..3 {
            out[i].add_product(&a[i][k], &v[k])?;
        }
    }
    Ok(out)
}

/// aᵀ v.
pub(crate) fn mat_t_vec(a: &M3, v: &V3) -> Result<V3, SymbolicError> {
    let mut out = zero3();
    for i in 0..3 {
        for k in 0..3 {
            out[i].add_product(&a[k][i], &v[k])?;
        }
    }
    Ok(out)
}

/// a × b.
pub fn cross(a: &V3, b: &V3) -> Result<V3, SymbolicError> {
    let mut out = zero3();
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        out[i].add_product(&a[j], &b[k])?;
        out[i] = out[i].sub(&a[k].mul(&b[j])?)?;
    }
    Ok(out)
}

/// a · b.
pub fn dot(a: &V3, b: &V3) -> Result<Poly, SymbolicError> {
    let mut out = Poly::zero();
    for i in 0..3 {
        out.add_product(&a[i], &b[i])?;
    }
    Ok(out)
}

/// a + b.
pub(crate) fn add3(a: &V3, b: &V3) -> Result<V3, SymbolicError> {
    Ok([a[0].add(&b[0])?, a[1].add(&b[1])?, a[2].add(&b[2])?])
}
