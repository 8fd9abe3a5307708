//! Exact rational numbers on `i128`, with every operation checked.
//!
//! Our own type rather than `num-rational`: that crate is not among the
//! project's allowed dependencies, and its `Ratio<i128>` panics on overflow
//! (its `Checked*` traits cover only some operations), while here an
//! overflow must be an error. Rigid-body coefficients built from decimal
//! literals of a URDF stay far below `i128`'s 1.7e38 for arms of ordinary
//! size; when they do not, the caller gets [`Overflow`] and can keep that
//! quantity symbolic instead.

use std::fmt;

/// An arithmetic result did not fit in `i128`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("an exact coefficient does not fit in 128 bits")]
pub struct Overflow;

/// num / den in lowest terms, den > 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rational {
    num: i128,
    den: i128,
}

/// gcd(|a|, |b|), by Stein's binary algorithm: shifts and subtractions,
/// none of the 128-bit divisions of Euclid's, which dominated the exact
/// arithmetic of the derivations. Only gcd(i128::MIN, 0) and
/// gcd(i128::MIN, i128::MIN), 2¹²⁷, do not fit and come out as i128::MIN,
/// below 1 (the callers take max(1)).
fn gcd(a: i128, b: i128) -> i128 {
    let (mut a, mut b) = (a.unsigned_abs(), b.unsigned_abs());
    if a == 0 || b == 0 {
        return (a | b) as i128;
    }
    if a == 1 || b == 1 {
        return 1;
    }
    // A power of two (the denominators of the halves that trigonometric
    // products bring) shares only its factors 2: no loop.
    if a & (a - 1) == 0 || b & (b - 1) == 0 {
        return (1u128 << a.trailing_zeros().min(b.trailing_zeros())) as i128;
    }
    if let (Ok(a), Ok(b)) = (u64::try_from(a), u64::try_from(b)) {
        return i128::from(gcd64(a, b));
    }
    let shift = (a | b).trailing_zeros();
    a >>= a.trailing_zeros();
    loop {
        b >>= b.trailing_zeros();
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        b -= a;
        if b == 0 {
            return (a << shift) as i128;
        }
    }
}

/// [`gcd`] of two nonzero numbers on 64 bits (most coefficients fit): the
/// same binary algorithm on registers half as wide.
fn gcd64(mut a: u64, mut b: u64) -> u64 {
    let shift = (a | b).trailing_zeros();
    a >>= a.trailing_zeros();
    loop {
        b >>= b.trailing_zeros();
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        b -= a;
        if b == 0 {
            return a << shift;
        }
    }
}

/// a / g for a divisor g ≥ 1 of a (every caller divides by a gcd): by 1
/// and by a power of two without a division (a shift is exact on a
/// multiple), else on 64 bits when a fits (most coefficients do): a
/// 128-bit division is a call several times slower.
fn div(a: i128, g: i128) -> i128 {
    if g & (g - 1) == 0 {
        return a >> g.trailing_zeros();
    }
    match (i64::try_from(a), i64::try_from(g)) {
        (Ok(a), Ok(g)) => i128::from(a / g),
        _ => a / g,
    }
}

/// True for a power of two (a denominator, so d ≥ 1).
fn dyadic(d: i128) -> bool {
    d & (d - 1) == 0
}

/// a · b, `None` past `i128`: one widening multiply when both fit in 64
/// bits (their product cannot overflow), else the checked 128-bit one.
fn mul128(a: i128, b: i128) -> Option<i128> {
    match (i64::try_from(a), i64::try_from(b)) {
        (Ok(a), Ok(b)) => Some(i128::from(a) * i128::from(b)),
        _ => a.checked_mul(b),
    }
}

// add/sub/mul/neg return Result (overflow is an error), so they cannot be the std operator traits.
#[allow(clippy::should_implement_trait)]
impl Rational {
    /// Zero.
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    /// One.
    pub const ONE: Rational = Rational { num: 1, den: 1 };

    /// The integer `n`.
    pub const fn integer(n: i128) -> Rational {
        Rational { num: n, den: 1 }
    }

    /// num / den in lowest terms; an error when den is 0 or the sign flip overflows.
    pub fn new(num: i128, den: i128) -> Result<Rational, Overflow> {
        if den == 0 {
            return Err(Overflow);
        }
        let g = gcd(num, den).max(1);
        let (mut num, mut den) = (div(num, g), div(den, g));
        if den < 0 {
            num = num.checked_neg().ok_or(Overflow)?;
            den = den.checked_neg().ok_or(Overflow)?;
        }
        Ok(Rational { num, den })
    }

    /// The numerator (lowest terms, carries the sign).
    pub fn numer(self) -> i128 {
        self.num
    }

    /// The denominator (lowest terms, positive).
    pub fn denom(self) -> i128 {
        self.den
    }

    /// True for 0.
    pub fn is_zero(self) -> bool {
        self.num == 0
    }

    /// True for an integer.
    pub fn is_integer(self) -> bool {
        self.den == 1
    }

    /// The nearest `f64`.
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// self + other.
    #[inline]
    pub fn add(self, other: Rational) -> Result<Rational, Overflow> {
        if let Some(r) = self.small_dyadic(other, false) {
            return Ok(r);
        }
        if dyadic(self.den) && dyadic(other.den) {
            // Over the larger of the two powers of two, then its common
            // factors 2 with the numerator cancelled: the products and the
            // lowest terms of the general way below, without its divisions.
            let (sa, sb) = (self.den.trailing_zeros(), other.den.trailing_zeros());
            let s = sa.max(sb);
            let num = mul128(self.num, 1 << (s - sa))
                .and_then(|a| mul128(other.num, 1 << (s - sb)).and_then(|b| a.checked_add(b)))
                .ok_or(Overflow)?;
            if num == 0 {
                return Ok(Rational::ZERO);
            }
            let t = num.trailing_zeros().min(s);
            return Ok(Rational {
                num: num >> t,
                den: 1 << (s - t),
            });
        }
        if self.den == other.den {
            let num = self.num.checked_add(other.num).ok_or(Overflow)?;
            return if self.den == 1 {
                Ok(Rational { num, den: 1 })
            } else {
                Rational::new(num, self.den)
            };
        }
        let g = gcd(self.den, other.den);
        let (da, db) = (div(self.den, g), div(other.den, g));
        let num = mul128(self.num, db)
            .and_then(|a| mul128(other.num, da).and_then(|b| a.checked_add(b)))
            .ok_or(Overflow)?;
        let den = mul128(self.den, db).ok_or(Overflow)?;
        Rational::new(num, den)
    }

    /// −self.
    pub fn neg(self) -> Result<Rational, Overflow> {
        Ok(Rational {
            num: self.num.checked_neg().ok_or(Overflow)?,
            den: self.den,
        })
    }

    /// self − other.
    pub fn sub(self, other: Rational) -> Result<Rational, Overflow> {
        self.add(other.neg()?)
    }

    /// self × other.
    #[inline]
    pub fn mul(self, other: Rational) -> Result<Rational, Overflow> {
        if other == Rational::ONE {
            return Ok(self);
        }
        if self == Rational::ONE {
            return Ok(other);
        }
        if let Some(r) = self.small_dyadic(other, true) {
            return Ok(r);
        }
        if dyadic(self.den) && dyadic(other.den) {
            // Integers and the halves of trigonometric products: the
            // cross-cancellation below, its gcds the common powers of two.
            let t1 = self.num.trailing_zeros().min(other.den.trailing_zeros());
            let t2 = other.num.trailing_zeros().min(self.den.trailing_zeros());
            return Ok(Rational {
                num: mul128(self.num >> t1, other.num >> t2).ok_or(Overflow)?,
                den: mul128(self.den >> t2, other.den >> t1).ok_or(Overflow)?,
            });
        }
        // Cross-cancel first so that the products stay small.
        let g1 = gcd(self.num, other.den).max(1);
        let g2 = gcd(other.num, self.den).max(1);
        let num = mul128(div(self.num, g1), div(other.num, g2)).ok_or(Overflow)?;
        let den = mul128(div(self.den, g2), div(other.den, g1)).ok_or(Overflow)?;
        Ok(Rational { num, den })
    }

    /// self × other (`product`) or self + other when both are over powers
    /// of two and all four numbers fit in 64 bits (nearly every
    /// coefficient of a derivation): the shifts of the dyadic ways of
    /// [`Rational::mul`] and [`Rational::add`] on 64-bit registers, where no
    /// product or sum can pass 128 bits; `None` otherwise.
    #[inline]
    fn small_dyadic(self, other: Rational, product: bool) -> Option<Rational> {
        let (Ok(an), Ok(ad), Ok(bn), Ok(bd)) = (
            i64::try_from(self.num),
            i64::try_from(self.den),
            i64::try_from(other.num),
            i64::try_from(other.den),
        ) else {
            return None;
        };
        if ad & (ad - 1) != 0 || bd & (bd - 1) != 0 {
            return None;
        }
        if product {
            let t1 = an.trailing_zeros().min(bd.trailing_zeros());
            let t2 = bn.trailing_zeros().min(ad.trailing_zeros());
            return Some(Rational {
                num: i128::from(an >> t1) * i128::from(bn >> t2),
                den: i128::from(ad >> t2) * i128::from(bd >> t1),
            });
        }
        let (sa, sb) = (ad.trailing_zeros(), bd.trailing_zeros());
        let s = sa.max(sb);
        // |n| < 2⁶³ and s ≤ 62: each part below 2¹²⁵, the sum below 2¹²⁶.
        let num = (i128::from(an) << (s - sa)) + (i128::from(bn) << (s - sb));
        if num == 0 {
            return Some(Rational::ZERO);
        }
        let t = num.trailing_zeros().min(s);
        Some(Rational {
            num: num >> t,
            den: 1 << (s - t),
        })
    }

    /// 1 / self; an error for 0.
    pub fn recip(self) -> Result<Rational, Overflow> {
        Rational::new(self.den, self.num)
    }

    /// The exact value of the decimal a number was most likely written as:
    /// the shortest decimal of at most 12 significant digits within 4 ulps
    /// of `x` (this undoes the rounding of arithmetic on literals, such as
    /// 0.20000000000000004 from merging a fixed joint into a body whose
    /// centre of mass is written 0.2), else the shortest decimal that reads
    /// back as `x` (Rust's round-trip formatting). For a number read from a
    /// decimal literal of up to 17 significant digits, that is the literal's
    /// own value. `None` for a non-finite `x` or one whose decimal does not fit.
    pub fn from_decimal_f64(x: f64) -> Option<Rational> {
        if !x.is_finite() {
            return None;
        }
        for digits in 0..12 {
            let text = format!("{x:.digits$e}");
            if let Ok(y) = text.parse::<f64>()
                && (y - x).abs() <= 4.0 * f64::EPSILON * x.abs()
            {
                return Rational::parse_decimal(&text);
            }
        }
        Rational::parse_decimal(&format!("{x:e}"))
    }

    /// The exact value of a decimal literal such as `-0.13585`, `2.5e-3` or `12`.
    pub fn parse_decimal(text: &str) -> Option<Rational> {
        let text = text.trim();
        let (mantissa, exponent) = match text.find(['e', 'E']) {
            Some(k) => (&text[..k], text[k + 1..].parse::<i32>().ok()?),
            None => (text, 0),
        };
        let (negative, mantissa) = match mantissa.strip_prefix('-') {
            Some(m) => (true, m),
            None => (false, mantissa.strip_prefix('+').unwrap_or(mantissa)),
        };
        let (whole, fraction) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        if whole.is_empty() && fraction.is_empty() {
            return None;
        }
        let mut num: i128 = 0;
        for c in whole.chars().chain(fraction.chars()) {
            let d = c.to_digit(10)?;
            num = num.checked_mul(10)?.checked_add(i128::from(d))?;
        }
        if negative {
            num = -num;
        }
        let shift = exponent.checked_sub(i32::try_from(fraction.len()).ok()?)?;
        let power = 10i128.checked_pow(shift.unsigned_abs())?;
        if shift >= 0 {
            Rational::new(num.checked_mul(power)?, 1).ok()
        } else {
            Rational::new(num, power).ok()
        }
    }

    /// When the denominator is 2ᵃ5ᵇ (the value has a finite decimal
    /// expansion): the value times 10ᵖ, an integer, and p ≥ 1.
    fn decimal(self) -> Option<(i128, u32)> {
        let mut d = self.den;
        let (mut twos, mut fives) = (0u32, 0u32);
        while d % 2 == 0 {
            d /= 2;
            twos += 1;
        }
        while d % 5 == 0 {
            d /= 5;
            fives += 1;
        }
        if d != 1 || self.den == 1 {
            return None;
        }
        let places = twos.max(fives);
        let scaled = self
            .num
            .checked_mul(10i128.checked_pow(places)? / self.den)?;
        Some((scaled, places))
    }
}

/// Decimal digits of `n`.
fn digits(n: u128) -> usize {
    match u64::try_from(n) {
        Ok(n) => n.checked_ilog10().map_or(1, |d| d as usize + 1),
        Err(_) => n.checked_ilog10().map_or(1, |d| d as usize + 1),
    }
}

/// Characters of `n` in decimal, its sign included.
fn printed_len(n: i128) -> usize {
    digits(n.unsigned_abs()) + usize::from(n < 0)
}

impl fmt::Display for Rational {
    /// An integer, a decimal when that is shorter than the fraction, else
    /// `n/d`; the lengths are counted before anything is written.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Formatting on 64 bits where the numbers fit: 128-bit formatting
        // divides on 128 bits.
        let int = |f: &mut fmt::Formatter<'_>, n: i128| match i64::try_from(n) {
            Ok(n) => write!(f, "{n}"),
            Err(_) => write!(f, "{n}"),
        };
        if self.den == 1 {
            return int(f, self.num);
        }
        let fraction = printed_len(self.num) + 1 + printed_len(self.den);
        if let Some((scaled, places)) = self.decimal() {
            // The digits of |scaled|, padded with zeros to places + 1, with
            // the point before the last `places` of them.
            let magnitude = scaled.unsigned_abs();
            let width = digits(magnitude).max(places as usize + 1);
            if usize::from(scaled < 0) + width + 1 < fraction {
                let unit = 10u128.pow(places);
                let sign = if scaled < 0 { "-" } else { "" };
                return write!(
                    f,
                    "{sign}{}.{:0>width$}",
                    magnitude / unit,
                    magnitude % unit,
                    width = places as usize
                );
            }
        }
        int(f, self.num)?;
        f.write_str("/")?;
        int(f, self.den)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(n: i128, d: i128) -> Rational {
        Rational::new(n, d).unwrap()
    }

    #[test]
    fn arithmetic_is_exact_and_reduced() {
        assert_eq!(r(1, 3).add(r(1, 6)).unwrap(), r(1, 2));
        assert_eq!(r(2, -4), r(-1, 2));
        assert_eq!(r(3, 4).mul(r(8, 9)).unwrap(), r(2, 3));
        assert_eq!(r(3, 4).sub(r(3, 4)).unwrap(), Rational::ZERO);
        assert_eq!(r(-5, 7).recip().unwrap(), r(-7, 5));
        assert_eq!(Rational::ZERO.recip(), Err(Overflow));
    }

    /// Stein's gcd and the 64-bit division against Euclid's algorithm and
    /// plain 128-bit division, on both sides of the 64-bit boundary.
    #[test]
    fn binary_gcd_and_short_division_agree_with_euclid() {
        fn euclid(mut a: u128, mut b: u128) -> u128 {
            while b != 0 {
                (a, b) = (b, a % b);
            }
            a
        }
        let values: [i128; 16] = [
            0,
            1,
            8,
            -(1 << 70),
            1 << 62,
            -6,
            12,
            2717 * 64,
            -(1 << 40) * 3 * 7,
            i64::MAX as i128,
            i64::MIN as i128,
            (i64::MAX as i128 + 1) * 10,
            -(1i128 << 100) * 45,
            i128::MAX,
            i128::MIN + 1,
            i128::MIN,
        ];
        for a in values {
            for b in values {
                let g = gcd(a, b);
                assert_eq!(
                    g as u128,
                    euclid(a.unsigned_abs(), b.unsigned_abs()),
                    "{a} {b}"
                );
                if g > 0 {
                    assert_eq!(div(a, g), a / g, "{a} / {g}");
                }
                assert_eq!(mul128(a, b), a.checked_mul(b), "{a} * {b}");
            }
        }
        // 2¹²⁷ does not fit: below 1, as the callers expect.
        assert_eq!(gcd(i128::MIN, 0), i128::MIN);
    }

    /// Sums and products, dyadic (the shortcut) or not, are the reduced
    /// fractions of the schoolbook formulas.
    #[test]
    fn sums_and_products_are_the_schoolbook_fractions() {
        let values = [
            r(0, 1),
            r(1, 1),
            r(-1, 1),
            r(6, 1),
            r(-12, 1),
            r(1, 2),
            r(-3, 8),
            r(5, 64),
            r(-7, 1 << 40),
            r(3, 10),
            r(-2717, 20000),
            r(1, 3),
            r(4, 1),
        ];
        for a in values {
            for b in values {
                let (n, d) = (
                    a.numer() * b.denom() + b.numer() * a.denom(),
                    a.denom() * b.denom(),
                );
                assert_eq!(a.add(b).unwrap(), r(n, d), "{a} + {b}");
                assert_eq!(
                    a.mul(b).unwrap(),
                    r(a.numer() * b.numer(), a.denom() * b.denom()),
                    "{a} * {b}"
                );
            }
        }
        // Past 128 bits on the shortcut too.
        let big = r(i128::MAX, 1 << 3);
        assert_eq!(big.mul(Rational::integer(24)), Err(Overflow));
        assert_eq!(
            big.mul(Rational::integer(8)),
            Ok(Rational::integer(i128::MAX))
        );
        assert_eq!(Rational::integer(i128::MAX).add(r(1, 2)), Err(Overflow));
    }

    #[test]
    fn overflow_is_an_error_not_a_wrap() {
        let big = Rational::integer(i128::MAX / 2 + 1);
        assert_eq!(big.add(big), Err(Overflow));
        assert_eq!(big.mul(Rational::integer(2)), Err(Overflow));
        assert_eq!(Rational::integer(i128::MIN).neg(), Err(Overflow));
        let tiny = r(1, i128::MAX);
        assert_eq!(tiny.add(r(1, i128::MAX - 1)), Err(Overflow));
    }

    #[test]
    fn decimals_enter_exactly() {
        assert_eq!(Rational::parse_decimal("0.13585"), Some(r(2717, 20000)));
        assert_eq!(Rational::parse_decimal("-2.5e-3"), Some(r(-1, 400)));
        assert_eq!(Rational::parse_decimal("12"), Some(Rational::integer(12)));
        assert_eq!(Rational::parse_decimal("1E2"), Some(Rational::integer(100)));
        assert_eq!(Rational::parse_decimal("x"), None);
        assert_eq!(Rational::parse_decimal("1e400"), None);
        // The f64 read from "0.10625" formats back to that literal.
        assert_eq!(Rational::from_decimal_f64(0.10625), Some(r(17, 160)));
        assert_eq!(Rational::from_decimal_f64(f64::NAN), None);
        // Arithmetic noise on a literal is undone; a long literal is kept.
        assert_eq!(Rational::from_decimal_f64(0.1 + 0.2), Some(r(3, 10)));
        assert_eq!(
            Rational::from_decimal_f64(0.06614583333333333),
            Some(r(6614583333333333, 100_000_000_000_000_000))
        );
    }

    #[test]
    fn display_picks_the_shorter_form() {
        assert_eq!(r(981, 100).to_string(), "9.81");
        assert_eq!(r(1, 3).to_string(), "1/3");
        assert_eq!(r(1, 4).to_string(), "1/4");
        assert_eq!(r(-3, 2).to_string(), "-3/2");
        assert_eq!(r(-1, 400).to_string(), "-1/400");
        assert_eq!(r(2717, 20000).to_string(), "0.13585");
        assert_eq!(r(-2717, 20000).to_string(), "-0.13585");
        assert_eq!(r(-1, 20000).to_string(), "-1/20000");
        // Ties keep the fraction; the integer part and the padding of the decimals.
        assert_eq!(r(1, 2).to_string(), "1/2");
        assert_eq!(r(-5, 2).to_string(), "-5/2");
        assert_eq!(r(-1, 20).to_string(), "-1/20");
        assert_eq!(r(123, 10).to_string(), "12.3");
        assert_eq!(r(7, 1000).to_string(), "0.007");
        assert_eq!(r(-100_001, 1000).to_string(), "-100.001");
        assert_eq!(Rational::integer(-40).to_string(), "-40");
    }
}
