//! How a number prints for people: six significant digits, trailing zeros
//! dropped, and an exponent when the magnitude reaches 1e6 or falls below
//! 1e-4 (C's `%g`), so that no message, table or figure shows 40 digits.
//!
//! ```
//! use armcheck::number::{Num, sig};
//! assert_eq!(Num(1e40).to_string(), "1e40");
//! assert_eq!(Num(1.1135000000000002).to_string(), "1.1135");
//! assert_eq!(Num(0.0026).to_string(), "0.0026");
//! assert_eq!(Num(-2.5e-7).to_string(), "-2.5e-7");
//! assert_eq!(sig(1.1135000000000002, 3), "1.11");
//! ```

use std::fmt;

/// Significant digits of [`Num`].
pub const SIGNIFICANT: usize = 6;
/// Magnitudes at or above this print with an exponent.
pub const EXPONENT_ABOVE: f64 = 1e6;
/// Non-zero magnitudes below this print with an exponent.
pub const EXPONENT_BELOW: f64 = 1e-4;

/// A number that displays with [`SIGNIFICANT`] digits (see the module).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = sig(self.0, SIGNIFICANT);
        // Width and alignment apply to the whole number (`{:>10}`).
        f.pad(&text)
    }
}

/// `x` with `digits` significant digits (at least 1), in the style of [`Num`].
pub fn sig(x: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    if x == 0.0 {
        return "0".into();
    }
    // Rounded once, in scientific form, so that 999999.7 becomes 1e6.
    let scientific = format!("{:.*e}", digits - 1, x);
    let (mantissa, exponent) = scientific
        .split_once('e')
        .expect("`{:e}` always writes an exponent");
    let exponent: i32 = exponent.parse().expect("`{:e}` writes an integer exponent");
    let magnitude = 10f64.powi(exponent);
    if !(EXPONENT_BELOW..EXPONENT_ABOVE).contains(&magnitude) {
        return format!("{}e{exponent}", trimmed(mantissa));
    }
    let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
    trimmed(&format!("{x:.decimals$}")).to_string()
}

/// `text` without trailing zeros after a decimal point (and without the
/// point itself when nothing follows it); "-0" becomes "0".
fn trimmed(text: &str) -> &str {
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    };
    if text == "-0" { "0" } else { text }
}

/// Numbers as [`Num`], joined by ", ".
pub fn list(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| Num(*v).to_string()).collect();
    parts.join(", ")
}

/// A row of numbers, each right-aligned in 12 columns ([`Num`]).
pub fn columns(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|x| format!("{:>12}", Num(*x))).collect();
    parts.join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prints_like_percent_g() {
        let cases = [
            (1e40, "1e40"),
            (1.0000000000000001e40, "1e40"),
            (4000000120.5, "4e9"),
            (123456.4, "123456"),
            (999999.7, "1e6"),
            (1e6, "1e6"),
            (1e-4, "0.0001"),
            (9.99e-5, "9.99e-5"),
            (0.30000000000000004, "0.3"),
            (-12.5, "-12.5"),
            (-0.0, "0"),
            (f64::MAX, "1.79769e308"),
            (f64::MIN_POSITIVE, "2.22507e-308"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (x, text) in cases {
            assert_eq!(sig(x, SIGNIFICANT), text, "{x:e}");
        }
    }

    #[test]
    fn pads_as_a_whole() {
        assert_eq!(format!("{:>8}", Num(2.5)), "     2.5");
        assert_eq!(list(&[1.0, 1e-9]), "1, 1e-9");
    }
}
