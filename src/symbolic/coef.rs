//! Coefficients of the polynomials: exact rationals, or floats that carry a
//! bound on their own rounding error.
//!
//! A number with no small exact form (a rotation entry of an angle that is
//! not a multiple of π/2, under `--symbols none`) enters as a float. Sums and
//! products of floats propagate a running error bound (Higham, *Accuracy and
//! Stability of Numerical Algorithms*, §3.3): for ŝ = fl(a + b),
//! e = e_a + e_b + u|ŝ|; for p̂ = fl(a b), e = |a| e_b + |b| e_a + e_a e_b + u|p̂|,
//! u = 2⁻⁵³. A float no larger than its bound is indistinguishable from 0
//! and counts as 0 ([`Coef::is_zero`]), so that terms which cancel exactly
//! in the algebra (the rows of a rotation are orthonormal) cancel here too
//! instead of leaving rounding residues as monomials. An exact coefficient
//! stays exact until it meets a float.

use std::fmt;

use super::rational::{Overflow, Rational};

/// The unit roundoff of `f64`.
const UNIT: f64 = f64::EPSILON / 2.0;

/// A coefficient: exact, or a float with a bound on its error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coef {
    /// An exact rational.
    Exact(Rational),
    /// A float `value` within `error` of the exact result of the same algebra on the given numbers.
    Float {
        /// The value.
        value: f64,
        /// The bound on |value − exact|.
        error: f64,
    },
}

impl From<Rational> for Coef {
    fn from(r: Rational) -> Coef {
        Coef::Exact(r)
    }
}

// add/mul/neg return Result (overflow is an error), so they cannot be the std operator traits.
#[allow(clippy::should_implement_trait)]
impl Coef {
    /// Exact 0.
    pub const ZERO: Coef = Coef::Exact(Rational::ZERO);
    /// Exact 1.
    pub const ONE: Coef = Coef::Exact(Rational::ONE);

    /// The float `value`, within `error` of the number it stands for.
    pub fn float(value: f64, error: f64) -> Coef {
        Coef::Float {
            value,
            error: error.abs(),
        }
    }

    /// True for 0, and for a float no larger than its error bound.
    pub fn is_zero(self) -> bool {
        match self {
            Coef::Exact(r) => r.is_zero(),
            Coef::Float { value, error } => value.abs() <= error,
        }
    }

    /// True when the value is below 0.
    pub fn is_negative(self) -> bool {
        match self {
            Coef::Exact(r) => r.numer() < 0,
            Coef::Float { value, .. } => value < 0.0,
        }
    }

    /// True for exactly ±1.
    pub fn is_unit(self) -> bool {
        matches!(self, Coef::Exact(r) if r.denom() == 1 && r.numer().abs() == 1)
    }

    /// The nearest `f64` (the value, for a float).
    pub fn to_f64(self) -> f64 {
        match self {
            Coef::Exact(r) => r.to_f64(),
            Coef::Float { value, .. } => value,
        }
    }

    /// The exact value, when the coefficient is exact.
    pub fn exact(self) -> Option<Rational> {
        match self {
            Coef::Exact(r) => Some(r),
            Coef::Float { .. } => None,
        }
    }

    /// The value as a float and the bound on its error: an exact
    /// coefficient converts without error when numerator and denominator
    /// are exact in `f64` and the denominator a power of 2, else within 2ε.
    fn approx(self) -> (f64, f64) {
        match self {
            Coef::Float { value, error } => (value, error),
            Coef::Exact(r) => {
                let v = r.to_f64();
                let exact = r.numer().unsigned_abs() <= 1 << 53
                    && r.denom() <= 1 << 53
                    && r.denom() & (r.denom() - 1) == 0;
                (
                    v,
                    if exact {
                        0.0
                    } else {
                        2.0 * f64::EPSILON * v.abs()
                    },
                )
            }
        }
    }

    /// self + other.
    #[inline]
    pub fn add(self, other: Coef) -> Result<Coef, Overflow> {
        if let (Coef::Exact(a), Coef::Exact(b)) = (self, other) {
            return Ok(Coef::Exact(a.add(b)?));
        }
        let ((a, ea), (b, eb)) = (self.approx(), other.approx());
        let value = a + b;
        Ok(Coef::float(value, ea + eb + UNIT * value.abs()))
    }

    /// self × other.
    #[inline]
    pub fn mul(self, other: Coef) -> Result<Coef, Overflow> {
        if let (Coef::Exact(a), Coef::Exact(b)) = (self, other) {
            return Ok(Coef::Exact(a.mul(b)?));
        }
        let ((a, ea), (b, eb)) = (self.approx(), other.approx());
        let value = a * b;
        Ok(Coef::float(
            value,
            a.abs() * eb + b.abs() * ea + ea * eb + UNIT * value.abs(),
        ))
    }

    /// −self.
    pub fn neg(self) -> Result<Coef, Overflow> {
        match self {
            Coef::Exact(r) => Ok(Coef::Exact(r.neg()?)),
            Coef::Float { value, error } => Ok(Coef::Float {
                value: -value,
                error,
            }),
        }
    }
}

impl fmt::Display for Coef {
    /// An exact coefficient as [`Rational`] prints it; a float in exponent
    /// form with the shortest digits that read back as its value (`6.32679e-6`),
    /// so that a reader tells the two apart and an audit reads the same float.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Coef::Exact(r) => write!(f, "{r}"),
            Coef::Float { value, .. } => write!(f, "{value:e}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_stays_exact_until_it_meets_a_float() {
        let half = Coef::Exact(Rational::new(1, 2).unwrap());
        assert_eq!(half.add(half).unwrap(), Coef::Exact(Rational::integer(1)));
        let x = Coef::float(0.1, 0.0);
        let p = half.mul(x).unwrap();
        assert!(matches!(p, Coef::Float { value, .. } if value == 0.05));
    }

    #[test]
    fn cancellation_to_rounding_is_zero_and_a_small_value_is_not() {
        // cos²θ + sin²θ − 1 over floats: a residue of a few ulps, within the bound.
        // SO-100's rpy of 1.57079, not π/2.
        let angle: f64 = "1.57079".parse().unwrap();
        let (c, s) = (angle.cos(), angle.sin());
        let (fc, fs) = (Coef::float(c, f64::EPSILON), Coef::float(s, f64::EPSILON));
        let one = fc.mul(fc).unwrap().add(fs.mul(fs).unwrap()).unwrap();
        let residue = one.add(Coef::Exact(Rational::integer(-1))).unwrap();
        assert!(residue.is_zero(), "{residue:?}");
        // cos θ itself, 6.3e-6, is far above its own bound.
        assert!(!fc.is_zero());
        assert!(!fc.mul(fc).unwrap().mul(fc).unwrap().is_zero());
    }

    #[test]
    fn display_tells_floats_from_exact_numbers() {
        assert_eq!(
            Coef::Exact(Rational::new(981, 100).unwrap()).to_string(),
            "9.81"
        );
        assert_eq!(Coef::float(6.5e-6, 0.0).to_string(), "6.5e-6");
        assert_eq!(Coef::float(-0.25, 0.0).to_string(), "-2.5e-1");
    }
}
