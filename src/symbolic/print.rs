//! Printing canonical polynomials as people write rigid-body terms: the
//! equations language of `audit` (which reads it back) and LaTeX.
//!
//! The trigonometric part is rewritten in the Fourier basis within each group
//! of joints whose axes stay parallel (a planar sub-chain), so that
//! c₂c₃ − s₂s₃ prints as cos(q2 + q3) and 2s₂c₂ as sin(2*q2); across groups
//! the factors stay products, cos(q1)*cos(q2 + q3). Both bases are bases of
//! the trigonometric polynomials, so the printed form is as canonical as the
//! polynomial.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write;
use std::hash::BuildHasherDefault;

use super::coef::Coef;
use smallvec::SmallVec;

use super::poly::{Mono, MonoHasher, Poly, PolyError, Var, VarKind, kind_of};
use super::rational::{Overflow, Rational};

/// One trigonometric factor: cos or sin of Σ nⱼ qⱼ.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Harmonic {
    /// (joint, nⱼ), sorted by joint, nⱼ ≠ 0, the first nⱼ positive.
    pub angle: Vec<(usize, i32)>,
    /// sin rather than cos.
    pub sin: bool,
}

/// A product of harmonics, one per group of parallel joints.
pub type TrigKey = Vec<Harmonic>;

/// The rewriting of a polynomial into Σ (polynomial in the other variables) × Π harmonics.
pub type Fourier = BTreeMap<TrigKey, Poly>;

/// How to print: parameter names and the groups of parallel joints.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Printer {
    /// Parameter names in the equations language, by parameter index.
    pub names: Vec<String>,
    /// The same in LaTeX.
    pub latex: Vec<String>,
    /// `group[j]`: the group of joint j (joints of one group have parallel axes).
    pub group: Vec<usize>,
}

/// One harmonic product's coefficient in the Fourier form: its monomials in
/// the other variables and their coefficients, distinct and sorted as
/// [`Poly::sorted_terms`] sorts them (the order they print in).
type Part = Vec<(Mono, Coef)>;

/// A sort key of a monomial of at most [`PACKED`] variables: its length
/// in the top 16 bits, then its variables, 16 bits each, so that keys
/// order as [`Poly::sorted_terms`] orders monomials (degree, then
/// variables) and are equal exactly when the monomials are.
fn packed(mono: &[Var]) -> u128 {
    let mut key = (mono.len() as u128) << (16 * PACKED);
    for (k, v) in mono.iter().enumerate() {
        key |= u128::from(*v) << (16 * (PACKED - 1 - k));
    }
    key
}

/// Most variables [`packed`] holds.
const PACKED: usize = 7;

/// Σ nⱼ qⱼ: the (joint, nⱼ) sorted by joint, no nⱼ = 0.
type Angle = Vec<(usize, i32)>;

/// cos/sin of an angle: the angle, plus the kind.
type Wave = (Angle, bool);

/// The harmonic products of one cos/sin part: (index of the product, the factor of each group).
/// With each product, its factors multiplied out (exact, as the factors
/// are; `None` had it overflowed).
type Expansion = Vec<(usize, Vec<Coef>, Option<Coef>)>;

/// A map only looked up (never iterated), with the monomials' fast hash.
type Lookup<K, V> = HashMap<K, V, BuildHasherDefault<MonoHasher>>;

/// What printing the terms of one arm shares: the harmonic products met,
/// each with its factors' text and LaTeX, and the expansion of each cos/sin
/// part met. Once prepared for a polynomial it is only read
/// to print it, so that terms print on several threads from one.
#[derive(Debug, Default)]
pub struct Expansions {
    /// The harmonic products met, by index.
    keys: Vec<TrigKey>,
    /// The index of each, by its harmonics' numbers.
    index: Lookup<SmallVec<[u32; 8]>, usize>,
    /// The harmonics met, by number.
    harmonics: Vec<Harmonic>,
    /// The number of each.
    harmonic_numbers: Lookup<Harmonic, u32>,
    /// The waves of each group's part of a cos/sin part met: (the number of
    /// its harmonic, [`CONSTANT`] for cos 0 = 1; its coefficient).
    group_waves: Lookup<Mono, Vec<(u32, Coef)>>,
    /// Each product's harmonics' numbers, by index.
    numbers: Vec<SmallVec<[u32; 8]>>,
    /// Each harmonic as text ([0]) and as LaTeX ([1]), by number.
    texts: Vec<[String; 2]>,
    /// The expansion of each cos/sin part met, by the part.
    parts: Lookup<Mono, usize>,
    /// The expansions, by index.
    expanded: Vec<Expansion>,
}

/// Scratch of one polynomial's Fourier form, reused from one to the next:
/// by product index, the polynomial (its number) that last met the product
/// and the product's slot in it.
#[derive(Debug, Default)]
struct Scratch {
    slots: Vec<(usize, usize)>,
    polys: usize,
}

impl Expansions {
    /// Expands every cos/sin part of `p` not met before, with the text and
    /// LaTeX of the harmonic products that brings; the index of each
    /// monomial's expansion, in the order of [`Poly::terms`].
    fn prepare(&mut self, printer: &Printer, p: &Poly) -> Result<Vec<usize>, PolyError> {
        let mut found = Vec::with_capacity(p.len());
        for (mono, _) in p.terms() {
            let trig = &mono[..trig_len(mono)];
            let at = match self.parts.get(trig) {
                Some(at) => *at,
                None => {
                    let expansion = self.expand(printer, trig)?;
                    self.expanded.push(expansion);
                    self.parts
                        .insert(Mono::from_slice(trig), self.expanded.len() - 1);
                    self.expanded.len() - 1
                }
            };
            found.push(at);
        }
        Ok(found)
    }
}

/// The wave cos 0 = 1 among a group's waves: no harmonic.
const CONSTANT: u32 = u32::MAX;

impl Expansions {
    /// The harmonic products of one monomial's cos/sin part, each with the
    /// factor its group's wave contributes, in the order of the groups; a
    /// product not met before gets its index in `keys`. Each group's waves
    /// are expanded once per arm (many parts share a group's part), their
    /// harmonics numbered, and a product is found by its harmonics' numbers.
    fn expand(&mut self, printer: &Printer, trig: &[Var]) -> Result<Expansion, PolyError> {
        // The groups of the part, in order, each with its variables (in the part's order).
        let mut groups: Vec<(usize, Mono)> = Vec::new();
        for v in trig {
            let group = printer.group_of(kind_of(*v).1);
            match groups.binary_search_by_key(&group, |(g, _)| *g) {
                Ok(at) => groups[at].1.push(*v),
                Err(at) => groups.insert(at, (group, smallvec::smallvec![*v])),
            }
        }
        // The product over groups: every choice of one wave per group.
        let mut products: Vec<(SmallVec<[u32; 8]>, Vec<Coef>)> =
            vec![(SmallVec::new(), Vec::new())];
        for (_, vars) in &groups {
            if !self.group_waves.contains_key(vars.as_slice()) {
                // The sum of waves of the group's factors.
                let mut waves = vec![((Vec::new(), false), Coef::ONE)];
                for v in vars {
                    let (kind, j) = kind_of(*v);
                    waves = times(waves, j, kind == VarKind::Sin)?;
                }
                let mut numbered = Vec::with_capacity(waves.len());
                for ((angle, sin), c) in waves {
                    let number = if angle.is_empty() {
                        CONSTANT
                    } else {
                        let h = Harmonic { angle, sin };
                        match self.harmonic_numbers.get(&h) {
                            Some(k) => *k,
                            None => {
                                let k = u32::try_from(self.harmonics.len()).unwrap_or(CONSTANT);
                                self.texts.push([
                                    Printer::harmonic_text(&h, false),
                                    Printer::harmonic_text(&h, true),
                                ]);
                                self.harmonics.push(h.clone());
                                self.harmonic_numbers.insert(h, k);
                                k
                            }
                        }
                    };
                    numbered.push((number, c));
                }
                self.group_waves.insert(vars.clone(), numbered);
            }
            let waves = &self.group_waves[vars.as_slice()];
            let mut next = Vec::with_capacity(products.len() * waves.len());
            for (numbers, factors) in &products {
                for (number, c) in waves {
                    let mut numbers = numbers.clone();
                    if *number != CONSTANT {
                        numbers.push(*number);
                    }
                    let mut factors = factors.clone();
                    factors.push(*c);
                    next.push((numbers, factors));
                }
            }
            products = next;
        }
        let mut out = Vec::with_capacity(products.len());
        for (numbers, factors) in products {
            let at = match self.index.get(&numbers) {
                Some(at) => *at,
                None => {
                    let key: TrigKey = numbers
                        .iter()
                        .map(|k| self.harmonics[*k as usize].clone())
                        .collect();
                    self.keys.push(key);
                    self.numbers.push(numbers.clone());
                    self.index.insert(numbers, self.keys.len() - 1);
                    self.keys.len() - 1
                }
            };
            let whole = factors.iter().try_fold(Coef::ONE, |k, c| k.mul(*c)).ok();
            out.push((at, factors, whole));
        }
        Ok(out)
    }
}

/// Variables of a monomial's cos/sin part (they come first in its order).
fn trig_len(mono: &[Var]) -> usize {
    mono.partition_point(|v| matches!(kind_of(*v).0, VarKind::Cos | VarKind::Sin))
}

/// The wave with its first nⱼ positive (cos(−x) = cos x, sin(−x) = −sin x,
/// the sign going to the coefficient); `None` for sin 0 = 0.
fn normalise(mut wave: Wave, coef: Coef) -> Result<Option<(Wave, Coef)>, Overflow> {
    wave.0.retain(|(_, n)| *n != 0);
    let mut coef = coef;
    if wave.0.first().is_some_and(|(_, n)| *n < 0) {
        for (_, n) in &mut wave.0 {
            *n = -*n;
        }
        if wave.1 {
            coef = coef.neg()?;
        }
    }
    if wave.0.is_empty() && wave.1 {
        return Ok(None);
    }
    Ok(Some((wave, coef)))
}

/// Multiplies a sum of waves by cos qⱼ (sin = false) or sin qⱼ: the sum
/// sorted by angle, cos before sin, its zero terms dropped.
fn times(waves: Vec<(Wave, Coef)>, joint: usize, sin: bool) -> Result<Vec<(Wave, Coef)>, Overflow> {
    let half = Coef::from(Rational::new(1, 2)?);
    // (angle, [cos coefficient, sin coefficient]), sorted by angle.
    let mut out: Vec<(Angle, [Coef; 2])> = Vec::with_capacity(2 * waves.len());
    for ((angle, is_sin), c) in waves {
        let shifted = |d: i32| {
            let mut a = angle.clone();
            match a.binary_search_by_key(&joint, |(j, _)| *j) {
                Ok(k) => a[k].1 += d,
                Err(k) => a.insert(k, (joint, d)),
            }
            a
        };
        let h = c.mul(half)?;
        // cos A cos B = ½[cos(A+B) + cos(A−B)]; sin A cos B = ½[sin(A+B) + sin(A−B)]
        // cos A sin B = ½[sin(A+B) − sin(A−B)]; sin A sin B = ½[cos(A−B) − cos(A+B)]
        let parts: [(i32, bool, Coef); 2] = match (is_sin, sin) {
            (false, false) => [(1, false, h), (-1, false, h)],
            (true, false) => [(1, true, h), (-1, true, h)],
            (false, true) => [(1, true, h), (-1, true, h.neg()?)],
            (true, true) => [(-1, false, h), (1, false, h.neg()?)],
        };
        for (d, s, k) in parts {
            if let Some(((a, s), k)) = normalise((shifted(d), s), k)? {
                let at = match out.binary_search_by(|(b, _)| b.cmp(&a)) {
                    Ok(at) => at,
                    Err(at) => {
                        out.insert(at, (a, [Coef::ZERO; 2]));
                        at
                    }
                };
                let slot = &mut out[at].1[usize::from(s)];
                *slot = slot.add(k)?;
            }
        }
    }
    let mut waves = Vec::with_capacity(2 * out.len());
    for (a, [c, s]) in out {
        if !c.is_zero() {
            waves.push(((a.clone(), false), c));
        }
        if !s.is_zero() {
            waves.push(((a, true), s));
        }
    }
    Ok(waves)
}

impl Printer {
    fn group_of(&self, joint: usize) -> usize {
        self.group.get(joint).copied().unwrap_or(joint)
    }

    /// The Fourier form of `p`: each monomial's cos/sin factors rewritten as
    /// harmonics per group of parallel joints.
    pub fn fourier(&self, p: &Poly) -> Result<Fourier, PolyError> {
        let mut expansions = Expansions::default();
        let parts = self.prepared(p, &mut expansions)?;
        let mut out = Fourier::new();
        for (key, part) in parts {
            let mut p = Poly::zero();
            for (m, c) in &part {
                p.add_term(m, *c)?;
            }
            out.insert(expansions.keys[key].clone(), p);
        }
        Ok(out)
    }

    /// The Fourier form of `p` with the harmonic products as indices into
    /// `expansions`, in the order of the products, each product's
    /// coefficient as its [`Part`]. Many monomials share
    /// their cos/sin part (the variables before all others in a monomial's
    /// order), within a polynomial and across the terms of one arm, so each
    /// distinct part is expanded once into `expansions`; every coefficient is
    /// still summed in the order of [`Poly::terms`], so that float
    /// coefficients round the same whichever way the expansion is found.
    fn fourier_in(
        &self,
        p: &Poly,
        found: &[usize],
        expansions: &Expansions,
        scratch: &mut Scratch,
    ) -> Result<Vec<(usize, Part)>, PolyError> {
        let keys = &expansions.keys;
        // The products met, in the order met, and the slot of each.
        let mut products: Vec<usize> = Vec::new();
        scratch.polys += 1;
        let this = scratch.polys;
        scratch.slots.resize(keys.len(), (0, 0));
        let slots = &mut scratch.slots;
        // Every contribution (slot, coefficient, the monomial's other
        // variables), in the order of Poly::terms.
        let mut contributions: Vec<(usize, Coef, &[Var])> = Vec::with_capacity(p.len());
        for ((mono, coef), at) in p.terms().zip(found) {
            let rest = &mono[trig_len(mono)..];
            for (key, factors, whole) in &expansions.expanded[*at] {
                // An exact coefficient times the exact factors is one
                // rational whichever way it is multiplied: once, by their
                // product; a float is multiplied factor by factor, so that
                // it rounds as it always did.
                let k = match (coef, whole) {
                    (Coef::Exact(_), Some(w @ Coef::Exact(_))) => coef.mul(*w)?,
                    _ => {
                        let mut k = coef;
                        for c in factors {
                            k = k.mul(*c)?;
                        }
                        k
                    }
                };
                if slots[*key].0 != this {
                    slots[*key] = (this, products.len());
                    products.push(*key);
                }
                let slot = slots[*key].1;
                contributions.push((slot, k, rest));
            }
        }
        // The products in the order of their keys.
        let mut order: Vec<usize> = (0..products.len()).collect();
        order.sort_unstable_by(|a, b| keys[products[*a]].cmp(&keys[products[*b]]));
        let mut rank = vec![0; products.len()];
        for (r, slot) in order.iter().enumerate() {
            rank[*slot] = r;
        }
        // The contributions by product (a counting sort, which keeps their
        // order), then within each product by monomial as
        // Poly::sorted_terms sorts them (a stable sort).
        let mut start = vec![0; products.len() + 1];
        for (slot, _, _) in &contributions {
            start[rank[*slot] + 1] += 1;
        }
        for r in 0..products.len() {
            start[r + 1] += start[r];
        }
        let mut next = start.clone();
        let mut sorted: Vec<(u128, usize)> = vec![(0, 0); contributions.len()];
        for (at, (slot, _, rest)) in contributions.iter().enumerate() {
            let r = rank[*slot];
            sorted[next[r]] = (packed(rest), at);
            next[r] += 1;
        }
        let short = contributions
            .iter()
            .all(|(_, _, rest)| rest.len() <= PACKED);
        for r in 0..products.len() {
            let bucket = &mut sorted[start[r]..start[r + 1]];
            if short {
                bucket.sort_by_key(|(key, _)| *key);
            } else {
                bucket.sort_by(|a, b| {
                    let (x, y) = (contributions[a.1].2, contributions[b.1].2);
                    x.len().cmp(&y.len()).then_with(|| x.cmp(y))
                });
            }
        }
        // Each product's alike monomials summed, with the sums of
        // [`Poly::add_term`] called on each in turn: each sum runs in the
        // order the contributions came, a zero coefficient adds nothing and
        // a sum that cancels drops its monomial until the next one alike
        // comes. The result is that polynomial's sorted terms, bit for bit,
        // without its hash table.
        let mut sums: Vec<(usize, Part)> = Vec::with_capacity(products.len());
        for r in 0..products.len() {
            let mut part = Part::with_capacity(start[r + 1] - start[r]);
            for (_, at) in &sorted[start[r]..start[r + 1]] {
                let (_, c, rest) = contributions[*at];
                if c.is_zero() {
                    continue;
                }
                match part.last_mut() {
                    Some((last, sum)) if last.as_slice() == rest => {
                        let total = sum.add(c)?;
                        if total.is_zero() {
                            part.pop();
                        } else {
                            *sum = total;
                        }
                    }
                    _ => part.push((Mono::from_slice(rest), c)),
                }
            }
            if !part.is_empty() {
                sums.push((products[order[r]], part));
            }
        }
        Ok(sums)
    }

    /// Appends the name of variable `v`.
    fn push_var(&self, out: &mut String, v: Var, latex: bool) {
        let (kind, i) = kind_of(v);
        // Writing into a String cannot fail.
        let _ = match (kind, latex) {
            (VarKind::Param, false) => match self.names.get(i) {
                Some(name) => {
                    out.push_str(name);
                    Ok(())
                }
                None => write!(out, "p{i}"),
            },
            (VarKind::Param, true) => match self.latex.get(i) {
                Some(name) => {
                    out.push_str(name);
                    Ok(())
                }
                None => write!(out, "p_{{{i}}}"),
            },
            (VarKind::Q, false) => write!(out, "q{}", i + 1),
            (VarKind::Q, true) => write!(out, "q_{{{}}}", i + 1),
            (VarKind::Qd, false) => write!(out, "qd{}", i + 1),
            (VarKind::Qd, true) => write!(out, "\\dot{{q}}_{{{}}}", i + 1),
            (VarKind::Qdd, false) => write!(out, "qdd{}", i + 1),
            (VarKind::Qdd, true) => write!(out, "\\ddot{{q}}_{{{}}}", i + 1),
            (VarKind::Cos, false) => write!(out, "cos(q{})", i + 1),
            (VarKind::Cos, true) => write!(out, "\\cos q_{{{}}}", i + 1),
            (VarKind::Sin, false) => write!(out, "sin(q{})", i + 1),
            (VarKind::Sin, true) => write!(out, "\\sin q_{{{}}}", i + 1),
        };
    }

    /// Appends the variables of a monomial as factors, `sep` between them: `a2^2*m3`.
    fn push_factors(&self, out: &mut String, mono: &[Var], latex: bool) {
        let sep = if latex { " " } else { "*" };
        let mut k = 0;
        while k < mono.len() {
            let v = mono[k];
            let power = mono[k..].iter().take_while(|x| **x == v).count();
            if k > 0 {
                out.push_str(sep);
            }
            self.push_var(out, v, latex);
            // Writing into a String cannot fail.
            let _ = match (power, latex) {
                (1, _) => Ok(()),
                (p, false) => write!(out, "^{p}"),
                (p, true) => write!(out, "^{{{p}}}"),
            };
            k += power;
        }
    }

    fn harmonic_text(h: &Harmonic, latex: bool) -> String {
        let g = h.angle.iter().fold(0, |g, (_, n)| gcd(g, n.unsigned_abs()));
        let g = g.max(1) as i32;
        let mut out = String::from(match (h.sin, latex) {
            (false, false) => "cos(",
            (true, false) => "sin(",
            (false, true) => "\\cos(",
            (true, true) => "\\sin(",
        });
        let sep = if latex { " " } else { "*" };
        // Writing into a String cannot fail.
        let grouped = g != 1 && h.angle.len() > 1;
        if g != 1 {
            let _ = write!(out, "{g}{sep}");
            if grouped {
                out.push('(');
            }
        }
        for (k, (j, n)) in h.angle.iter().enumerate() {
            let n = n / g;
            out.push_str(if n < 0 {
                " - "
            } else if k > 0 {
                " + "
            } else {
                ""
            });
            let mag = n.unsigned_abs();
            if mag != 1 {
                let _ = write!(out, "{mag}{sep}");
            }
            let _ = if latex {
                write!(out, "q_{{{}}}", j + 1)
            } else {
                write!(out, "q{}", j + 1)
            };
        }
        if grouped {
            out.push(')');
        }
        out.push(')');
        out
    }

    /// `p` in the equations language (`0` for the zero polynomial).
    pub fn text(&self, p: &Poly) -> Result<String, PolyError> {
        let mut expansions = Expansions::default();
        let parts = self.prepared(p, &mut expansions)?;
        Ok(self.render(&parts, &expansions, false))
    }

    /// `p` in LaTeX.
    pub fn latex(&self, p: &Poly) -> Result<String, PolyError> {
        let mut expansions = Expansions::default();
        let parts = self.prepared(p, &mut expansions)?;
        Ok(self.render(&parts, &expansions, true))
    }

    /// The Fourier form of `p`, `expansions` prepared for it first.
    fn prepared(
        &self,
        p: &Poly,
        expansions: &mut Expansions,
    ) -> Result<Vec<(usize, Part)>, PolyError> {
        let found = expansions.prepare(self, p)?;
        self.fourier_in(p, &found, expansions, &mut Scratch::default())
    }

    /// `p` in the equations language and in LaTeX, from one Fourier form;
    /// `expansions` keeps what one arm's terms share (pass the same one for
    /// all of them).
    pub fn text_and_latex(
        &self,
        p: &Poly,
        expansions: &mut Expansions,
    ) -> Result<(String, String), PolyError> {
        let parts = self.prepared(p, expansions)?;
        Ok((
            self.render(&parts, expansions, false),
            self.render(&parts, expansions, true),
        ))
    }

    /// [`Printer::text_and_latex`] of every polynomial of `polys`, in
    /// order: their cos/sin parts expanded once, on this thread, then each
    /// printed from them, on all cores with the feature `parallel` (a term
    /// prints the same whichever terms share its expansions).
    pub fn texts_and_latex(&self, polys: &[&Poly]) -> Result<Vec<(String, String)>, PolyError> {
        let mut expansions = Expansions::default();
        let mut found = Vec::with_capacity(polys.len());
        for p in polys {
            found.push((*p, expansions.prepare(self, p)?));
        }
        let expansions = &expansions;
        crate::par::map_init(&found, Scratch::default, |scratch, _, (p, found)| {
            let parts = self.fourier_in(p, found, expansions, scratch)?;
            Ok((
                self.render(&parts, expansions, false),
                self.render(&parts, expansions, true),
            ))
        })
        .into_iter()
        .collect()
    }

    /// The terms written one after the other, straight into one string:
    /// a harmonic product with one monomial as a signed product of its
    /// coefficient, variables and harmonics, with several as their sum in
    /// parentheses times the harmonics.
    fn render(&self, parts: &[(usize, Part)], expansions: &Expansions, latex: bool) -> String {
        let mut out = String::new();
        let sep = if latex { " " } else { "*" };
        for (key, terms) in parts {
            let trig = Trig {
                numbers: &expansions.numbers[*key],
                texts: &expansions.texts,
                latex,
            };
            if trig.is_empty() {
                // The constant harmonic: its monomials stand on their own.
                self.push_sum(&mut out, 0, terms, latex);
                continue;
            }
            if let [(m, c)] = terms.as_slice() {
                push_sign(&mut out, 0, c.is_negative());
                self.push_product(&mut out, *c, m, &trig);
            } else {
                push_sign(&mut out, 0, false);
                out.push_str(if latex { "\\left(" } else { "(" });
                let start = out.len();
                self.push_sum(&mut out, start, terms, latex);
                out.push_str(if latex { "\\right)" } else { ")" });
                for t in trig.iter() {
                    out.push_str(sep);
                    out.push_str(t);
                }
            }
        }
        if out.is_empty() { "0".to_string() } else { out }
    }

    /// Appends ± each monomial to `out`, whose sum starts at byte `start`.
    fn push_sum(&self, out: &mut String, start: usize, terms: &[(Mono, Coef)], latex: bool) {
        for (m, c) in terms {
            push_sign(out, start, c.is_negative());
            let none = Trig {
                numbers: &[],
                texts: &[],
                latex,
            };
            self.push_product(out, *c, m, &none);
        }
    }

    /// Appends |c| times the variables of `mono` and the harmonics `trig`
    /// (the caller writes the sign): the factors alone for |c| = 1, the
    /// coefficient alone without factors.
    fn push_product(&self, out: &mut String, c: Coef, mono: &[Var], trig: &Trig) {
        let latex = trig.latex;
        let sep = if latex { " " } else { "*" };
        let bare = mono.is_empty() && trig.is_empty();
        if bare || !c.is_unit() {
            push_magnitude(out, c, latex);
            if bare {
                return;
            }
            out.push_str(sep);
        }
        self.push_factors(out, mono, latex);
        for (k, t) in trig.iter().enumerate() {
            if k > 0 || !mono.is_empty() {
                out.push_str(sep);
            }
            out.push_str(t);
        }
    }
}

/// The harmonics of one product as factors, in text or LaTeX.
struct Trig<'a> {
    numbers: &'a [u32],
    texts: &'a [[String; 2]],
    latex: bool,
}

impl Trig<'_> {
    fn is_empty(&self) -> bool {
        self.numbers.is_empty()
    }

    fn iter(&self) -> impl Iterator<Item = &str> {
        self.numbers
            .iter()
            .map(|k| self.texts[*k as usize][usize::from(self.latex)].as_str())
    }
}

/// Appends |c| as the coefficient of a product: as [`Coef`] prints it
/// without its sign, a fraction in LaTeX as `\frac{n}{d}`, a float's
/// exponent in LaTeX as `\cdot 10^{e}` (none for `e0`).
fn push_magnitude(out: &mut String, c: Coef, latex: bool) {
    let at = out.len();
    // Writing into a String cannot fail.
    let _ = write!(out, "{c}");
    if out[at..].starts_with('-') {
        out.remove(at);
    }
    if !latex {
        return;
    }
    match c {
        Coef::Exact(r) if out[at..].contains('/') => {
            out.truncate(at);
            let _ = write!(
                out,
                "\\frac{{{}}}{{{}}}",
                r.numer().unsigned_abs(),
                r.denom()
            );
        }
        Coef::Float { .. } => {
            if let Some(e) = out[at..].find('e') {
                let exponent = out[at + e + 1..].to_string();
                out.truncate(at + e);
                if exponent != "0" {
                    let _ = write!(out, " \\cdot 10^{{{exponent}}}");
                }
            }
        }
        Coef::Exact(_) => {}
    }
}

/// Writes the sign before a term of a sum that starts at byte `start` of `out`.
fn push_sign(out: &mut String, start: usize, negative: bool) {
    out.push_str(match (out.len() == start, negative) {
        (true, false) => "",
        (true, true) => "-",
        (false, false) => " + ",
        (false, true) => " - ",
    });
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// cos(Σ nⱼ qⱼ) and sin(Σ nⱼ qⱼ) as canonical polynomials in cⱼ, sⱼ
/// (the real and imaginary parts of Π (cⱼ + i sⱼ)^nⱼ).
pub(crate) fn harmonic_poly(angle: &[(usize, i32)]) -> Result<(Poly, Poly), PolyError> {
    use super::poly::var;
    let (mut re, mut im) = (Poly::one(), Poly::zero());
    for (j, n) in angle {
        let c = Poly::var(var(VarKind::Cos, *j));
        let s = Poly::var(var(VarKind::Sin, *j));
        let s = if *n < 0 { s.neg()? } else { s };
        for _ in 0..n.unsigned_abs() {
            // (re + i im)(c + i s) = (re c − im s) + i (re s + im c)
            let r = re.mul(&c)?.sub(&im.mul(&s)?)?;
            let i = re.mul(&s)?.add(&im.mul(&c)?)?;
            (re, im) = (r, i);
        }
    }
    Ok((re, im))
}

#[cfg(test)]
mod tests {
    use super::super::poly::tests::{c, k, s};
    use super::*;

    #[test]
    fn trig_identities_compare_equal() {
        let sq = |p: &Poly| p.mul(p).unwrap();
        // cos 2q = 2c² − 1 = 1 − 2s² = c² − s²
        let (cos2, sin2) = harmonic_poly(&[(0, 2)]).unwrap();
        let a = sq(&c(0))
            .scale(Rational::integer(2))
            .unwrap()
            .sub(&k(1))
            .unwrap();
        let b = k(1)
            .sub(&sq(&s(0)).scale(Rational::integer(2)).unwrap())
            .unwrap();
        let d = sq(&c(0)).sub(&sq(&s(0))).unwrap();
        assert_eq!(cos2, a);
        assert_eq!(cos2, b);
        assert_eq!(cos2, d);
        // sin 2q = 2 s c
        assert_eq!(
            sin2,
            s(0).mul(&c(0))
                .unwrap()
                .scale(Rational::integer(2))
                .unwrap()
        );
        // cos 3q = 4c³ − 3c
        let (cos3, _) = harmonic_poly(&[(0, 3)]).unwrap();
        let e = c(0)
            .pow(3)
            .unwrap()
            .scale(Rational::integer(4))
            .unwrap()
            .sub(&c(0).scale(Rational::integer(3)).unwrap())
            .unwrap();
        assert_eq!(cos3, e);
        // sin(a + b) = sa cb + ca sb; sin³ + sin cos² = sin
        let (_, sin_ab) = harmonic_poly(&[(0, 1), (1, 1)]).unwrap();
        assert_eq!(
            sin_ab,
            s(0).mul(&c(1))
                .unwrap()
                .add(&c(0).mul(&s(1)).unwrap())
                .unwrap()
        );
        assert_eq!(
            s(1).pow(3)
                .unwrap()
                .add(&s(1).mul(&sq(&c(1))).unwrap())
                .unwrap(),
            s(1)
        );
        // and what differs stays different: cos 2q ≠ c²
        assert_ne!(cos2, sq(&c(0)));
    }

    /// One Expansions shared by several terms (as derive shares it across an
    /// arm's) prints each as it prints alone: a cached expansion or
    /// harmonic text of one term never leaks into another.
    #[test]
    fn shared_expansions_print_each_term_as_alone() {
        let p = Printer {
            group: vec![0, 1, 1],
            ..Printer::default()
        };
        let (re, im) = harmonic_poly(&[(1, 2), (2, -1)]).unwrap();
        let terms = [
            re.clone(),
            c(0).mul(&im).unwrap(),
            im.add(&re.scale(Rational::integer(3)).unwrap()).unwrap(),
            Poly::zero(),
            s(1).mul(&s(2)).unwrap().mul(&c(0)).unwrap(),
            re,
        ];
        let mut shared = Expansions::default();
        for t in &terms {
            let alone = (p.text(t).unwrap(), p.latex(t).unwrap());
            assert_eq!(p.text_and_latex(t, &mut shared).unwrap(), alone);
        }
        assert_eq!(p.text(&terms[1]).unwrap(), "cos(q1)*sin(2*q2 - q3)");
    }

    #[test]
    fn angle_sums_and_double_angles_are_recognised() {
        let p = Printer {
            group: vec![0, 1, 1],
            ..Printer::default()
        };
        let sum = c(1)
            .mul(&c(2))
            .unwrap()
            .sub(&s(1).mul(&s(2)).unwrap())
            .unwrap();
        assert_eq!(p.text(&sum).unwrap(), "cos(q2 + q3)");
        let double = s(1)
            .mul(&c(1))
            .unwrap()
            .scale(Rational::integer(2))
            .unwrap();
        assert_eq!(p.text(&double).unwrap(), "sin(2*q2)");
        // Across groups the factors stay products.
        assert_eq!(
            p.text(&c(0).mul(&sum).unwrap()).unwrap(),
            "cos(q1)*cos(q2 + q3)"
        );
        let (re, im) = harmonic_poly(&[(1, 2), (2, 2)]).unwrap();
        assert_eq!(p.text(&im).unwrap(), "sin(2*(q2 + q3))");
        assert_eq!(p.text(&re).unwrap(), "cos(2*(q2 + q3))");
        let (_, minus) = harmonic_poly(&[(1, 1), (2, -1)]).unwrap();
        assert_eq!(p.text(&minus).unwrap(), "sin(q2 - q3)");
        assert_eq!(p.latex(&minus).unwrap(), "\\sin(q_{2} - q_{3})");
        assert_eq!(p.text(&Poly::zero()).unwrap(), "0");
    }
}
