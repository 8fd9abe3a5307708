//! Sparse polynomials with exact rational (or float, see [`super::coef`]) coefficients in the variables of
//! rigid-body terms: cᵢ = cos qᵢ, sᵢ = sin qᵢ (revolute joints), qᵢ
//! (prismatic joints), q̇ᵢ, q̈ᵢ and named parameters.
//!
//! Every polynomial is kept in the canonical form modulo sᵢ² + cᵢ² = 1: no
//! monomial holds sᵢ more than once (sᵢ² is replaced by 1 − cᵢ²). That is
//! the normal form with respect to the Gröbner basis {sᵢ² + cᵢ² − 1} (an
//! order with sᵢ above cᵢ), so two polynomials are equal as functions of q
//! exactly when their canonical forms are equal, and `==` tells.

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::hash::{BuildHasherDefault, Hasher};

use smallvec::SmallVec;

use super::coef::Coef;
use super::rational::{Overflow, Rational};

/// Most monomials one polynomial may hold: about 5 MB (see [`Poly::bytes`]).
/// The closed forms of the shipped arms stay below it.
pub const MAX_MONOMIALS: usize = 50_000;

/// Most pairs of monomials one product may multiply: the work of one
/// product, bounded before it starts.
pub const MAX_PRODUCT_PAIRS: usize = 5_000_000;

/// Why a polynomial operation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PolyError {
    /// An exact coefficient outgrew 128 bits.
    #[error(transparent)]
    Overflow(#[from] Overflow),
    /// A result would pass [`MAX_MONOMIALS`].
    #[error(
        "{monomials} monomials reached (about {bytes} bytes), past the bound of {MAX_MONOMIALS} monomials per polynomial"
    )]
    TooLarge {
        /// Monomials reached.
        monomials: usize,
        /// Bytes the polynomial held then.
        bytes: usize,
    },
    /// A product would multiply more than [`MAX_PRODUCT_PAIRS`] pairs of monomials.
    #[error(
        "a product of {left} by {right} monomials ({bytes} bytes) would multiply {pairs} pairs, past the bound of {MAX_PRODUCT_PAIRS} pairs per product"
    )]
    ProductTooLarge {
        /// Monomials of the smaller factor.
        left: usize,
        /// Monomials of the larger factor.
        right: usize,
        /// Their product.
        pairs: usize,
        /// Bytes of the two factors.
        bytes: usize,
    },
}

/// A variable: its kind in the top four bits, its index below.
pub type Var = u16;

const KIND_SHIFT: u16 = 12;
const INDEX_MASK: u16 = (1 << KIND_SHIFT) - 1;

/// What a variable stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum VarKind {
    /// cos qᵢ of revolute joint i.
    Cos,
    /// sin qᵢ of revolute joint i.
    Sin,
    /// qᵢ of a prismatic joint i.
    Q,
    /// q̇ᵢ.
    Qd,
    /// q̈ᵢ.
    Qdd,
    /// A named parameter (its index in the caller's table).
    Param,
}

const KINDS: [VarKind; 6] = [
    VarKind::Cos,
    VarKind::Sin,
    VarKind::Q,
    VarKind::Qd,
    VarKind::Qdd,
    VarKind::Param,
];

/// The variable of a kind and index (joint index or parameter index, 0-based).
pub fn var(kind: VarKind, index: usize) -> Var {
    let k = KINDS.iter().position(|x| *x == kind).unwrap_or(0) as u16;
    (k << KIND_SHIFT) | (index as u16 & INDEX_MASK)
}

/// The kind and index of a variable.
pub(crate) fn kind_of(v: Var) -> (VarKind, usize) {
    (
        KINDS[usize::from(v >> KIND_SHIFT).min(KINDS.len() - 1)],
        usize::from(v & INDEX_MASK),
    )
}

/// Largest index a variable can carry (joints or parameters).
pub const MAX_INDEX: usize = INDEX_MASK as usize;

/// Variables a monomial holds without a heap allocation of its own.
const INLINE_VARIABLES: usize = 12;

/// A product of variables, sorted, a variable repeated as often as its power.
/// Up to 12 of them are held in place (a longer one goes
/// to the heap), so that making, copying and dropping a monomial costs no
/// allocation; it hashes and compares as the slice of its variables.
pub type Mono = SmallVec<[Var; INLINE_VARIABLES]>;

/// A small fast hasher for monomials (the FxHash mix).
#[derive(Default, Clone, Copy)]
pub struct MonoHasher(u64);

impl Hasher for MonoHasher {
    /// Each 8 bytes as a little-endian word, the last ones zero-padded.
    fn write(&mut self, bytes: &[u8]) {
        let mut words = bytes.chunks_exact(8);
        for w in &mut words {
            self.mix(u64::from_le_bytes([
                w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7],
            ]));
        }
        let rest = words.remainder();
        if !rest.is_empty() {
            let word = rest
                .iter()
                .enumerate()
                .fold(0u64, |w, (k, b)| w | u64::from(*b) << (8 * k));
            self.mix(word);
        }
    }
    fn write_usize(&mut self, n: usize) {
        self.mix(n as u64);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

impl MonoHasher {
    fn mix(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

type Monomials = HashMap<Mono, Coef, BuildHasherDefault<MonoHasher>>;

/// A polynomial in canonical form (see the module documentation).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Poly {
    terms: Monomials,
}

/// Refuses a new monomial when `terms` already holds [`MAX_MONOMIALS`].
fn room(terms: &Monomials) -> Result<(), PolyError> {
    if terms.len() >= MAX_MONOMIALS {
        return Err(PolyError::TooLarge {
            monomials: terms.len() + 1,
            bytes: bytes_of(terms),
        });
    }
    Ok(())
}

/// Heap and table bytes of a set of terms (an estimate: the table's slots and the buffers of monomials too long to be held in place).
fn bytes_of(terms: &Monomials) -> usize {
    let slot = std::mem::size_of::<(Mono, Coef)>() + 1;
    let variables: usize = terms
        .keys()
        .filter(|m| m.spilled())
        .map(|m| m.capacity())
        .sum();
    terms.capacity() * slot + variables * std::mem::size_of::<Var>()
}

/// Adds `coef · mono` into `terms`, dropping a coefficient that cancels:
/// one hash and one probe (the table's entry), which places a new
/// monomial in the slot a lookup then an insert would, so the table's order
/// is theirs.
fn accumulate(terms: &mut Monomials, mono: Mono, coef: Coef) -> Result<(), PolyError> {
    if coef.is_zero() {
        return Ok(());
    }
    if terms.len() >= MAX_MONOMIALS && !terms.contains_key(&mono) {
        return room(terms);
    }
    match terms.entry(mono) {
        Entry::Occupied(mut e) => {
            let c = e.get().add(coef)?;
            if c.is_zero() {
                e.remove();
            } else {
                *e.get_mut() = c;
            }
        }
        Entry::Vacant(e) => {
            e.insert(coef);
        }
    }
    Ok(())
}

/// `accumulate` for a borrowed monomial: one held in place is copied (no
/// allocation) and accumulated; a longer one is copied only when it is new.
fn accumulate_ref(terms: &mut Monomials, mono: &[Var], coef: Coef) -> Result<(), PolyError> {
    if mono.len() <= INLINE_VARIABLES {
        return accumulate(terms, Mono::from_slice(mono), coef);
    }
    if coef.is_zero() {
        return Ok(());
    }
    match terms.get_mut(mono) {
        Some(c) => {
            *c = c.add(coef)?;
            if c.is_zero() {
                terms.remove(mono);
            }
        }
        None => {
            room(terms)?;
            terms.insert(Mono::from_slice(mono), coef);
        }
    }
    Ok(())
}

/// The cos partner of a sin variable.
fn cos_of(sin: Var) -> Var {
    var(VarKind::Cos, kind_of(sin).1)
}

/// Adds `coef · mono` reduced modulo sᵢ² = 1 − cᵢ².
fn accumulate_reduced(terms: &mut Monomials, mono: Mono, coef: Coef) -> Result<(), PolyError> {
    let square = mono
        .windows(2)
        .position(|w| w[0] == w[1] && kind_of(w[0]).0 == VarKind::Sin);
    let Some(at) = square else {
        return accumulate(terms, mono, coef);
    };
    let c = cos_of(mono[at]);
    let mut rest = mono;
    rest.drain(at..at + 2);
    let mut with_c2 = rest.clone();
    let insert = with_c2.partition_point(|v| *v < c);
    with_c2.insert_many(insert, [c, c]);
    accumulate_reduced(terms, rest, coef)?;
    accumulate_reduced(terms, with_c2, coef.neg()?)
}

fn merge(a: &[Var], b: &[Var]) -> Mono {
    if a.len() + b.len() <= INLINE_VARIABLES {
        // In place: merged into the inline buffer itself.
        let mut buf = [0 as Var; INLINE_VARIABLES];
        let (mut i, mut j) = (0, 0);
        for slot in &mut buf[..a.len() + b.len()] {
            if j == b.len() || (i < a.len() && a[i] <= b[j]) {
                *slot = a[i];
                i += 1;
            } else {
                *slot = b[j];
                j += 1;
            }
        }
        return Mono::from_buf_and_len(buf, a.len() + b.len());
    }
    let mut out = Mono::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if a[i] <= b[j] {
            out.push(a[i]);
            i += 1;
        } else {
            out.push(b[j]);
            j += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

// add/sub/mul/neg return Result (overflow is an error), so they cannot be the std operator traits.
#[allow(clippy::should_implement_trait)]
impl Poly {
    /// 0.
    pub fn zero() -> Poly {
        Poly::default()
    }

    /// A constant.
    pub fn constant(c: impl Into<Coef>) -> Poly {
        let c = c.into();
        let mut p = Poly::zero();
        if !c.is_zero() {
            p.terms.insert(Mono::new(), c);
        }
        p
    }

    /// 1.
    pub fn one() -> Poly {
        Poly::constant(Coef::ONE)
    }

    /// A single variable.
    pub fn var(v: Var) -> Poly {
        let mut p = Poly::zero();
        p.terms.insert(smallvec::smallvec![v], Coef::ONE);
        p
    }

    /// True for 0.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Number of monomials.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Bytes the polynomial holds (an estimate: its table's slots and its monomials' buffers).
    pub fn bytes(&self) -> usize {
        bytes_of(&self.terms)
    }

    /// True for 0 (no monomial).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The value when the polynomial is an exact constant.
    pub fn as_constant(&self) -> Option<Rational> {
        match self.terms.len() {
            0 => Some(Rational::ZERO),
            1 => self.terms.get::<[Var]>(&[]).and_then(|c| c.exact()),
            _ => None,
        }
    }

    /// True when some coefficient is a float.
    pub fn has_floats(&self) -> bool {
        self.terms.values().any(|c| c.exact().is_none())
    }

    /// The monomials and their coefficients, in no particular order.
    pub fn terms(&self) -> impl Iterator<Item = (&Mono, Coef)> {
        self.terms.iter().map(|(m, c)| (m, *c))
    }

    /// The monomials sorted (total degree, then variables): a stable order for printing.
    pub fn sorted_terms(&self) -> Vec<(&Mono, Coef)> {
        let mut t: Vec<_> = self.terms().collect();
        t.sort_by(|a, b| a.0.len().cmp(&b.0.len()).then_with(|| a.0.cmp(b.0)));
        t
    }

    /// Builds a polynomial from monomials (sorted or not; reduced here).
    pub fn from_terms(terms: impl IntoIterator<Item = (Mono, Coef)>) -> Result<Poly, PolyError> {
        let mut p = Poly::zero();
        for (mut m, c) in terms {
            m.sort_unstable();
            accumulate_reduced(&mut p.terms, m, c)?;
        }
        Ok(p)
    }

    /// self += coef · mono, `mono` sorted and holding no sᵢ more than once.
    pub fn add_term(&mut self, mono: &[Var], coef: Coef) -> Result<(), PolyError> {
        accumulate_ref(&mut self.terms, mono, coef)
    }

    /// self += other.
    pub fn add_assign(&mut self, other: &Poly) -> Result<(), PolyError> {
        for (m, c) in &other.terms {
            accumulate_ref(&mut self.terms, m, *c)?;
        }
        Ok(())
    }

    /// self += k · other.
    pub fn add_scaled(&mut self, other: &Poly, k: impl Into<Coef>) -> Result<(), PolyError> {
        let k = k.into();
        for (m, c) in &other.terms {
            accumulate_ref(&mut self.terms, m, c.mul(k)?)?;
        }
        Ok(())
    }

    /// self + other.
    pub fn add(&self, other: &Poly) -> Result<Poly, PolyError> {
        let mut p = self.clone();
        p.add_assign(other)?;
        Ok(p)
    }

    /// self − other.
    pub fn sub(&self, other: &Poly) -> Result<Poly, PolyError> {
        let mut p = self.clone();
        p.add_scaled(other, Rational::integer(-1))?;
        Ok(p)
    }

    /// k · self.
    pub fn scale(&self, k: impl Into<Coef>) -> Result<Poly, PolyError> {
        let mut p = Poly::zero();
        p.add_scaled(self, k)?;
        Ok(p)
    }

    /// −self.
    pub fn neg(&self) -> Result<Poly, PolyError> {
        self.scale(Rational::integer(-1))
    }

    /// self × other, reduced.
    pub fn mul(&self, other: &Poly) -> Result<Poly, PolyError> {
        let mut p = Poly::zero();
        p.add_product(self, other)?;
        Ok(p)
    }

    /// self += a × b, reduced; refused before it starts when it would
    /// multiply more than [`MAX_PRODUCT_PAIRS`] pairs of monomials.
    pub fn add_product(&mut self, a: &Poly, b: &Poly) -> Result<(), PolyError> {
        let (small, large) = if a.len() <= b.len() { (a, b) } else { (b, a) };
        let pairs = small.len().saturating_mul(large.len());
        if pairs > MAX_PRODUCT_PAIRS {
            return Err(PolyError::ProductTooLarge {
                left: small.len(),
                right: large.len(),
                pairs,
                bytes: small.bytes() + large.bytes(),
            });
        }
        for (ma, ca) in &small.terms {
            for (mb, cb) in &large.terms {
                accumulate_reduced(&mut self.terms, merge(ma, mb), ca.mul(*cb)?)?;
            }
        }
        Ok(())
    }

    /// self × v (one variable), reduced.
    pub fn mul_var(&self, v: Var) -> Result<Poly, PolyError> {
        let mut p = Poly::zero();
        // Only a sin can square (the monomials of self hold each sᵢ once).
        let sin = kind_of(v).0 == VarKind::Sin;
        for (m, c) in &self.terms {
            if sin {
                accumulate_reduced(&mut p.terms, merge(m, &[v]), *c)?;
            } else {
                accumulate(&mut p.terms, merge(m, &[v]), *c)?;
            }
        }
        Ok(p)
    }

    /// self raised to a small power.
    pub fn pow(&self, n: u32) -> Result<Poly, PolyError> {
        let mut p = Poly::one();
        for _ in 0..n {
            p = p.mul(self)?;
        }
        Ok(p)
    }

    /// ∂/∂qⱼ, with dcⱼ = −sⱼ dqⱼ, dsⱼ = cⱼ dqⱼ for a revolute joint and
    /// `prismatic` telling that qⱼ itself is the variable.
    pub fn derivative(&self, joint: usize, prismatic: bool) -> Result<Poly, PolyError> {
        let mut p = Poly::zero();
        let (c, s, q) = (
            var(VarKind::Cos, joint),
            var(VarKind::Sin, joint),
            var(VarKind::Q, joint),
        );
        for (m, coef) in &self.terms {
            if prismatic {
                let power = m.iter().filter(|v| **v == q).count();
                if power > 0 {
                    let mut rest = m.clone();
                    if let Some(k) = rest.iter().position(|v| *v == q) {
                        rest.remove(k);
                    }
                    accumulate(
                        &mut p.terms,
                        rest,
                        coef.mul(Rational::integer(power as i128).into())?,
                    )?;
                }
                continue;
            }
            let cos_power = m.iter().filter(|v| **v == c).count();
            if cos_power > 0 {
                // d(c^a) = −a c^(a−1) s
                let mut rest = m.clone();
                if let Some(k) = rest.iter().position(|v| *v == c) {
                    rest.remove(k);
                }
                let rest = merge(&rest, &[s]);
                accumulate_reduced(
                    &mut p.terms,
                    rest,
                    coef.mul(Rational::integer(-(cos_power as i128)).into())?,
                )?;
            }
            if let Some(k) = m.iter().position(|v| *v == s) {
                let mut rest = m.clone();
                rest.remove(k);
                accumulate(&mut p.terms, merge(&rest, &[c]), *coef)?;
            }
        }
        Ok(p)
    }

    /// The value with every variable given by `value`.
    pub fn eval(&self, value: &dyn Fn(Var) -> f64) -> f64 {
        self.terms
            .iter()
            .map(|(m, c)| m.iter().fold(c.to_f64(), |acc, v| acc * value(*v)))
            .sum()
    }

    /// The largest power of one variable.
    pub fn degree_in(&self, v: Var) -> usize {
        self.terms
            .keys()
            .map(|m| m.iter().filter(|x| **x == v).count())
            .max()
            .unwrap_or(0)
    }

    /// The polynomial with every occurrence of the variables for which
    /// `value` answers replaced by that polynomial.
    pub fn substitute(&self, value: &dyn Fn(Var) -> Option<Poly>) -> Result<Poly, PolyError> {
        let mut out = Poly::zero();
        for (m, c) in &self.terms {
            let mut kept = Mono::new();
            let mut factor = Poly::constant(*c);
            for v in m {
                match value(*v) {
                    Some(p) => factor = factor.mul(&p)?,
                    None => kept.push(*v),
                }
            }
            let mut term = Poly::zero();
            for (fm, fc) in &factor.terms {
                accumulate_reduced(&mut term.terms, merge(fm, &kept), *fc)?;
            }
            out.add_assign(&term)?;
        }
        Ok(out)
    }
}

/// Polynomials flattened for evaluation at many points: coefficients as
/// floats, variables as slots of a value table, each polynomial summed in
/// the order of [`Poly::terms`], each monomial folded from its coefficient.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Compiled {
    /// The variable of each slot.
    variables: Vec<Var>,
    /// First term of each polynomial (and one past the last).
    first_term: Vec<usize>,
    /// (coefficient, first factor) of each term (and one past the last factor).
    terms: Vec<(f64, usize)>,
    /// The slot of each factor.
    factors: Vec<usize>,
}

impl Compiled {
    /// The polynomials, flattened once.
    pub fn new<'a>(polys: impl IntoIterator<Item = &'a Poly>) -> Compiled {
        Compiled::split(polys, |_| true).0
    }

    /// Each polynomial split by the part of its monomials in the variables
    /// that `keep` accepts: the polynomials over those variables, flattened,
    /// each term's coefficient 1 (alike monomials merged, in the order they
    /// come), and the polynomial in the other variables that is each term's
    /// coefficient (set them with [`Compiled::with_coefficients`]).
    pub fn split<'a>(
        polys: impl IntoIterator<Item = &'a Poly>,
        keep: impl Fn(Var) -> bool,
    ) -> (Compiled, Vec<Poly>) {
        let mut c = Compiled::default();
        let mut coefficients = Vec::new();
        let mut slot_of: HashMap<Var, usize> = HashMap::new();
        for p in polys {
            c.first_term.push(c.terms.len());
            let mut merged: Vec<(Mono, Vec<(Mono, Coef)>)> = Vec::new();
            let mut index: HashMap<Mono, usize> = HashMap::new();
            for (mono, coef) in p.terms() {
                let (kept, other): (Mono, Mono) = mono.iter().copied().partition(|v| keep(*v));
                match index.get(&kept) {
                    Some(i) => merged[*i].1.push((other, coef)),
                    None => {
                        index.insert(kept.clone(), merged.len());
                        merged.push((kept, vec![(other, coef)]));
                    }
                }
            }
            for (mono, parts) in merged {
                let whole = parts.len() == 1 && parts[0].0.is_empty();
                c.terms.push((
                    if whole { parts[0].1.to_f64() } else { 1.0 },
                    c.factors.len(),
                ));
                coefficients.push(parts);
                for v in mono {
                    let slot = *slot_of.entry(v).or_insert_with(|| {
                        c.variables.push(v);
                        c.variables.len() - 1
                    });
                    c.factors.push(slot);
                }
            }
        }
        c.first_term.push(c.terms.len());
        c.terms.push((0.0, c.factors.len()));
        let coefficients = coefficients
            .into_iter()
            .map(|parts| {
                let mut p = Poly::zero();
                for (m, k) in parts {
                    // Distinct monomials of a canonical polynomial: no sum can fail.
                    let _ = accumulate(&mut p.terms, m, k);
                }
                p
            })
            .collect();
        (c, coefficients)
    }

    /// The same polynomials with coefficient `value(t)` for term t (in [`Compiled::split`]'s order).
    pub fn with_coefficients(&self, value: impl Fn(usize) -> f64) -> Compiled {
        let mut c = self.clone();
        let n = c.terms.len() - 1;
        for (t, term) in c.terms[..n].iter_mut().enumerate() {
            term.0 = value(t);
        }
        c
    }

    /// The variable of each slot of the value table.
    pub fn variables(&self) -> &[Var] {
        &self.variables
    }

    /// Number of polynomials.
    pub fn len(&self) -> usize {
        self.first_term.len() - 1
    }

    /// True when no polynomial was given.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Polynomial `k` at the slot values `values` (one per [`Compiled::variables`]).
    pub fn eval(&self, k: usize, values: &[f64]) -> f64 {
        let mut sum = 0.0;
        for t in self.first_term[k]..self.first_term[k + 1] {
            let (coef, from) = self.terms[t];
            let to = self.terms[t + 1].1;
            sum += self.factors[from..to]
                .iter()
                .fold(coef, |acc, slot| acc * values[*slot]);
        }
        sum
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// cos qᵢ.
    pub(crate) fn c(i: usize) -> Poly {
        Poly::var(var(VarKind::Cos, i))
    }
    /// sin qᵢ.
    pub(crate) fn s(i: usize) -> Poly {
        Poly::var(var(VarKind::Sin, i))
    }
    /// The integer n.
    pub(crate) fn k(n: i128) -> Poly {
        Poly::constant(Rational::integer(n))
    }

    #[test]
    fn pythagoras_reduces_to_one() {
        let p = c(0)
            .mul(&c(0))
            .unwrap()
            .add(&s(0).mul(&s(0)).unwrap())
            .unwrap();
        assert_eq!(p, k(1));
        // s⁴ = (1 − c²)² = 1 − 2c² + c⁴
        let s4 = s(1).pow(4).unwrap();
        let c2 = c(1).pow(2).unwrap();
        let expected = k(1)
            .sub(&c2.scale(Rational::integer(2)).unwrap())
            .unwrap()
            .add(&c2.pow(2).unwrap())
            .unwrap();
        assert_eq!(s4, expected);
    }

    #[test]
    fn derivative_of_sin_cos_product() {
        // d/dq (s c) = c² − s² = 2c² − 1
        let p = s(0).mul(&c(0)).unwrap();
        let d = p.derivative(0, false).unwrap();
        let expected = c(0)
            .pow(2)
            .unwrap()
            .scale(Rational::integer(2))
            .unwrap()
            .sub(&k(1))
            .unwrap();
        assert_eq!(d, expected);
        // d/dq q³ = 3 q²
        let q = Poly::var(var(VarKind::Q, 2));
        assert_eq!(
            q.pow(3).unwrap().derivative(2, true).unwrap(),
            q.pow(2).unwrap().scale(Rational::integer(3)).unwrap()
        );
    }

    /// The hash of a monomial is the FxHash mix of its length, then of its
    /// bytes 8 at a time, the last word zero-padded: the tables' layout
    /// (and so the order of Poly::terms) depends on it.
    #[test]
    fn monomial_hash_is_the_word_mix() {
        use std::hash::BuildHasher;
        let mix = |h: u64, w: u64| (h.rotate_left(5) ^ w).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        for len in [0usize, 1, 3, 4, 5, 12, 13] {
            let vars: Vec<Var> = (0..len as u16).map(|k| 0x1234 * (k + 1)).collect();
            let mono = Mono::from_slice(&vars);
            let mut h = mix(0, len as u64);
            let bytes: Vec<u8> = vars.iter().flat_map(|v| v.to_le_bytes()).collect();
            for chunk in bytes.chunks(8) {
                let mut word = [0u8; 8];
                word[..chunk.len()].copy_from_slice(chunk);
                h = mix(h, u64::from_le_bytes(word));
            }
            let build = BuildHasherDefault::<MonoHasher>::default();
            assert_eq!(build.hash_one(&mono), h, "{len} variables");
        }
    }

    #[test]
    fn merge_sorts_inline_and_spilled() {
        let a: Vec<Var> = vec![1, 3, 3, 9];
        let b: Vec<Var> = vec![0, 3, 4, 10, 11];
        assert_eq!(merge(&a, &b).as_slice(), &[0, 1, 3, 3, 3, 4, 9, 10, 11]);
        assert_eq!(merge(&[], &b).as_slice(), b.as_slice());
        let long: Vec<Var> = (0..10).collect();
        let m = merge(&long, &a);
        assert_eq!(m.as_slice(), &[0, 1, 1, 2, 3, 3, 3, 4, 5, 6, 7, 8, 9, 9]);
    }

    #[test]
    fn variables_round_trip() {
        for kind in KINDS {
            assert_eq!(kind_of(var(kind, 37)), (kind, 37));
        }
    }
}
