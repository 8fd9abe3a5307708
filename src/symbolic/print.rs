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
use std::hash::BuildHasherDefault;

use super::coef::Coef;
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

/// Sums the alike monomials of `terms` and sorts them as [`Poly::sorted_terms`]
/// does, with the sums of [`Poly::add_term`] called on each in turn: a stable
/// sort keeps alike monomials in the order they came, each sum runs in that
/// order, a zero coefficient adds nothing and a sum that cancels drops its
/// monomial until the next one alike comes. The result is that polynomial's
/// sorted terms, bit for bit, without its hash table.
fn collapse(terms: &mut Part) -> Result<(), PolyError> {
    terms.sort_by(|a, b| a.0.len().cmp(&b.0.len()).then_with(|| a.0.cmp(&b.0)));
    let mut out: Part = Vec::with_capacity(terms.len());
    for (m, c) in terms.drain(..) {
        if c.is_zero() {
            continue;
        }
        match out.last_mut() {
            Some((last, sum)) if *last == m => {
                let total = sum.add(c)?;
                if total.is_zero() {
                    out.pop();
                } else {
                    *sum = total;
                }
            }
            _ => out.push((m, c)),
        }
    }
    *terms = out;
    Ok(())
}

/// cos/sin of Σ nⱼ qⱼ, as a sparse map joint → nⱼ plus the kind.
type Wave = (BTreeMap<usize, i32>, bool);

/// The harmonic products of one cos/sin part: (index of the product, the factor of each group).
/// With each product, its factors multiplied out (exact, as the factors
/// are; `None` had it overflowed).
type Expansion = Vec<(usize, Vec<Coef>, Option<Coef>)>;

/// A map only looked up (never iterated), with the monomials' fast hash.
type Lookup<K, V> = HashMap<K, V, BuildHasherDefault<MonoHasher>>;

/// What printing the terms of one arm shares: the harmonic products met
/// (each with its factors' text and LaTeX once asked) and the expansion of
/// each cos/sin part met.
#[derive(Debug, Default)]
pub struct Expansions {
    /// The harmonic products met, by index.
    keys: Vec<TrigKey>,
    /// The index of each.
    index: Lookup<TrigKey, usize>,
    /// Each product's harmonics as text and as LaTeX, once asked.
    texts: Lookup<(usize, bool), Vec<String>>,
    /// The expansion of each cos/sin part met.
    parts: Lookup<Mono, Expansion>,
}

impl Expansions {
    /// The harmonics of product `key` as factors, in LaTeX or text.
    fn texts(&mut self, key: usize, latex: bool) -> &[String] {
        let keys = &self.keys;
        self.texts.entry((key, latex)).or_insert_with(|| {
            keys[key]
                .iter()
                .map(|h| Printer::harmonic_text(h, latex))
                .collect()
        })
    }
}

fn normalise(mut wave: Wave, coef: Coef) -> Result<Option<(Wave, Coef)>, Overflow> {
    wave.0.retain(|_, n| *n != 0);
    let mut coef = coef;
    if wave.0.values().next().is_some_and(|n| *n < 0) {
        for n in wave.0.values_mut() {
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

/// Multiplies a sum of waves by cos qⱼ (sin = false) or sin qⱼ.
fn times(waves: Vec<(Wave, Coef)>, joint: usize, sin: bool) -> Result<Vec<(Wave, Coef)>, Overflow> {
    let half = Coef::from(Rational::new(1, 2)?);
    let mut out: BTreeMap<Vec<(usize, i32)>, [Coef; 2]> = BTreeMap::new();
    for ((angle, is_sin), c) in waves {
        let shifted = |d: i32| {
            let mut a = angle.clone();
            *a.entry(joint).or_insert(0) += d;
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
                let key: Vec<(usize, i32)> = a.into_iter().collect();
                let slot = &mut out.entry(key).or_insert([Coef::ZERO; 2])[usize::from(s)];
                *slot = slot.add(k)?;
            }
        }
    }
    Ok(out
        .into_iter()
        .flat_map(|(a, [c, s])| {
            let map: BTreeMap<usize, i32> = a.into_iter().collect();
            [((map.clone(), false), c), ((map, true), s)]
        })
        .filter(|(_, k)| !k.is_zero())
        .collect())
}

impl Printer {
    fn group_of(&self, joint: usize) -> usize {
        self.group.get(joint).copied().unwrap_or(joint)
    }

    /// The Fourier form of `p`: each monomial's cos/sin factors rewritten as
    /// harmonics per group of parallel joints.
    pub fn fourier(&self, p: &Poly) -> Result<Fourier, PolyError> {
        let mut expansions = Expansions::default();
        let parts = self.fourier_in(p, &mut expansions)?;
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
        expansions: &mut Expansions,
    ) -> Result<Vec<(usize, Part)>, PolyError> {
        // The contributions to each product met, in the order met (sorted below).
        let mut sums: Vec<(usize, Part)> = Vec::new();
        let mut at: Lookup<usize, usize> = Lookup::default();
        for (mono, coef) in p.terms() {
            let split =
                mono.partition_point(|v| matches!(kind_of(*v).0, VarKind::Cos | VarKind::Sin));
            let (trig, rest) = mono.split_at(split);
            if !expansions.parts.contains_key(trig) {
                let expansion = self.expand(trig, &mut expansions.keys, &mut expansions.index)?;
                expansions.parts.insert(Mono::from_slice(trig), expansion);
            }
            for (key, factors, whole) in &expansions.parts[trig] {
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
                let slot = *at.entry(*key).or_insert_with(|| {
                    sums.push((*key, Part::new()));
                    sums.len() - 1
                });
                sums[slot].1.push((Mono::from_slice(rest), k));
            }
        }
        for (_, part) in &mut sums {
            collapse(part)?;
        }
        sums.retain(|(_, part)| !part.is_empty());
        sums.sort_unstable_by(|a, b| expansions.keys[a.0].cmp(&expansions.keys[b.0]));
        Ok(sums)
    }

    /// The harmonic products of one monomial's cos/sin part, each with the
    /// factor its group's wave contributes, in the order of the groups; a
    /// product not met before gets its index in `keys`.
    fn expand(
        &self,
        trig: &[Var],
        keys: &mut Vec<TrigKey>,
        index: &mut Lookup<TrigKey, usize>,
    ) -> Result<Expansion, PolyError> {
        // Per group: the sum of waves of its factors.
        let mut per_group: BTreeMap<usize, Vec<(Wave, Coef)>> = BTreeMap::new();
        for v in trig {
            let (kind, j) = kind_of(*v);
            let g = per_group
                .entry(self.group_of(j))
                .or_insert_with(|| vec![((BTreeMap::new(), false), Coef::ONE)]);
            *g = times(std::mem::take(g), j, kind == VarKind::Sin)?;
        }
        // The product over groups: every choice of one wave per group.
        let mut products: Vec<(TrigKey, Vec<Coef>)> = vec![(Vec::new(), Vec::new())];
        for waves in per_group.into_values() {
            let mut next = Vec::with_capacity(products.len() * waves.len());
            for (key, factors) in &products {
                for ((angle, sin), c) in &waves {
                    let mut key = key.clone();
                    if !angle.is_empty() {
                        key.push(Harmonic {
                            angle: angle.iter().map(|(j, n)| (*j, *n)).collect(),
                            sin: *sin,
                        });
                    }
                    let mut factors = factors.clone();
                    factors.push(*c);
                    next.push((key, factors));
                }
            }
            products = next;
        }
        Ok(products
            .into_iter()
            .map(|(key, factors)| {
                let at = *index.entry(key).or_insert_with_key(|key| {
                    keys.push(key.clone());
                    keys.len() - 1
                });
                let whole = factors.iter().try_fold(Coef::ONE, |k, c| k.mul(*c)).ok();
                (at, factors, whole)
            })
            .collect())
    }

    fn var_text(&self, v: Var, latex: bool) -> String {
        let (kind, i) = kind_of(v);
        match (kind, latex) {
            (VarKind::Param, false) => self
                .names
                .get(i)
                .cloned()
                .unwrap_or_else(|| format!("p{i}")),
            (VarKind::Param, true) => self
                .latex
                .get(i)
                .cloned()
                .unwrap_or_else(|| format!("p_{{{i}}}")),
            (VarKind::Q, false) => format!("q{}", i + 1),
            (VarKind::Q, true) => format!("q_{{{}}}", i + 1),
            (VarKind::Qd, false) => format!("qd{}", i + 1),
            (VarKind::Qd, true) => format!("\\dot{{q}}_{{{}}}", i + 1),
            (VarKind::Qdd, false) => format!("qdd{}", i + 1),
            (VarKind::Qdd, true) => format!("\\ddot{{q}}_{{{}}}", i + 1),
            (VarKind::Cos, false) => format!("cos(q{})", i + 1),
            (VarKind::Cos, true) => format!("\\cos q_{{{}}}", i + 1),
            (VarKind::Sin, false) => format!("sin(q{})", i + 1),
            (VarKind::Sin, true) => format!("\\sin q_{{{}}}", i + 1),
        }
    }

    /// The variables of a monomial as factors: `a2^2*m3`.
    fn factors(&self, mono: &[Var], latex: bool) -> Vec<String> {
        let mut out = Vec::new();
        let mut k = 0;
        while k < mono.len() {
            let v = mono[k];
            let power = mono[k..].iter().take_while(|x| **x == v).count();
            let name = self.var_text(v, latex);
            out.push(match (power, latex) {
                (1, _) => name,
                (p, false) => format!("{name}^{p}"),
                (p, true) => format!("{name}^{{{p}}}"),
            });
            k += power;
        }
        out
    }

    fn harmonic_text(h: &Harmonic, latex: bool) -> String {
        let g = h.angle.iter().fold(0, |g, (_, n)| gcd(g, n.unsigned_abs()));
        let g = g.max(1) as i32;
        let mut inner = String::new();
        for (k, (j, n)) in h.angle.iter().enumerate() {
            let n = n / g;
            let q = if latex {
                format!("q_{{{}}}", j + 1)
            } else {
                format!("q{}", j + 1)
            };
            let sign = if n < 0 {
                " - "
            } else if k > 0 {
                " + "
            } else {
                ""
            };
            let sep = if latex { " " } else { "*" };
            let mag = n.unsigned_abs();
            inner += sign;
            inner += &if mag == 1 {
                q
            } else {
                format!("{mag}{sep}{q}")
            };
        }
        let arg = match (g, h.angle.len(), latex) {
            (1, _, _) => inner,
            (g, 1, false) => format!("{g}*{inner}"),
            (g, 1, true) => format!("{g} {inner}"),
            (g, _, false) => format!("{g}*({inner})"),
            (g, _, true) => format!("{g} ({inner})"),
        };
        match (h.sin, latex) {
            (false, false) => format!("cos({arg})"),
            (true, false) => format!("sin({arg})"),
            (false, true) => format!("\\cos({arg})"),
            (true, true) => format!("\\sin({arg})"),
        }
    }

    /// `p` in the equations language (`0` for the zero polynomial).
    pub fn text(&self, p: &Poly) -> Result<String, PolyError> {
        let mut expansions = Expansions::default();
        let parts = self.fourier_in(p, &mut expansions)?;
        Ok(self.render(&parts, &mut expansions, false))
    }

    /// `p` in LaTeX.
    pub fn latex(&self, p: &Poly) -> Result<String, PolyError> {
        let mut expansions = Expansions::default();
        let parts = self.fourier_in(p, &mut expansions)?;
        Ok(self.render(&parts, &mut expansions, true))
    }

    /// `p` in the equations language and in LaTeX, from one Fourier form;
    /// `expansions` keeps what one arm's terms share (pass the same one for
    /// all of them).
    pub fn text_and_latex(
        &self,
        p: &Poly,
        expansions: &mut Expansions,
    ) -> Result<(String, String), PolyError> {
        let parts = self.fourier_in(p, expansions)?;
        Ok((
            self.render(&parts, expansions, false),
            self.render(&parts, expansions, true),
        ))
    }

    fn render(&self, parts: &[(usize, Part)], expansions: &mut Expansions, latex: bool) -> String {
        let mut out = String::new();
        for (key, terms) in parts {
            let trig = expansions.texts(*key, latex).to_vec();
            if trig.is_empty() {
                // The constant harmonic: its monomials stand on their own.
                self.push_sum(&mut out, terms, latex);
                continue;
            }
            let (negative, body) = if terms.len() == 1 {
                let (m, c) = &terms[0];
                let (m, c) = (m, *c);
                let mut fs = self.factors(m, latex);
                fs.extend(trig);
                (c.is_negative(), self.product(c, fs, latex))
            } else {
                let inner = self.sum(terms, latex);
                let mut fs = vec![if latex {
                    format!("\\left({inner}\\right)")
                } else {
                    format!("({inner})")
                }];
                fs.extend(trig);
                (false, fs.join(if latex { " " } else { "*" }))
            };
            push_signed(&mut out, negative, &body);
        }
        if out.is_empty() { "0".to_string() } else { out }
    }

    fn sum(&self, terms: &[(Mono, Coef)], latex: bool) -> String {
        let mut out = String::new();
        self.push_sum(&mut out, terms, latex);
        out
    }

    /// Appends ± each monomial to `out`.
    fn push_sum(&self, out: &mut String, terms: &[(Mono, Coef)], latex: bool) {
        for (m, c) in terms {
            let body = self.product(*c, self.factors(m, latex), latex);
            push_signed(out, c.is_negative(), &body);
        }
    }

    /// |c| times the factors (the caller writes the sign).
    fn product(&self, c: Coef, factors: Vec<String>, latex: bool) -> String {
        let text = c.to_string();
        let magnitude = text.strip_prefix('-').unwrap_or(&text);
        let coef = match (c, latex) {
            (Coef::Exact(r), true) if magnitude.contains('/') => {
                format!("\\frac{{{}}}{{{}}}", r.numer().unsigned_abs(), r.denom())
            }
            (Coef::Float { .. }, true) => match magnitude.split_once('e') {
                Some((mantissa, "0")) => mantissa.to_string(),
                Some((mantissa, exponent)) => format!("{mantissa} \\cdot 10^{{{exponent}}}"),
                None => magnitude.to_string(),
            },
            _ => magnitude.to_string(),
        };
        let sep = if latex { " " } else { "*" };
        match (factors.is_empty(), c.is_unit()) {
            (true, _) => coef,
            (false, true) => factors.join(sep),
            (false, false) => format!("{coef}{sep}{}", factors.join(sep)),
        }
    }
}

fn push_signed(out: &mut String, negative: bool, body: &str) {
    match (out.is_empty(), negative) {
        (true, false) => out.push_str(body),
        (true, true) => {
            out.push('-');
            out.push_str(body);
        }
        (false, false) => {
            out.push_str(" + ");
            out.push_str(body);
        }
        (false, true) => {
            out.push_str(" - ");
            out.push_str(body);
        }
    }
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
