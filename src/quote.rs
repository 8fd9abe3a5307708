//! How messages quote what a user wrote: an excerpt of at most
//! [`SHOWN`] characters (a 50 MB attribute is not echoed back), and the
//! line and column of a place in a text.
//!
//! ```
//! use armcheck::quote::{Shown, position_at};
//! assert_eq!(Shown("q1 + q2").to_string(), "q1 + q2");
//! let long = "x".repeat(1000);
//! assert_eq!(
//!     Shown(&long).to_string(),
//!     format!("{}… (1000 characters)", "x".repeat(120))
//! );
//! assert_eq!(position_at("ab\ncd", 5), (2, 3));
//! ```

use std::fmt;

/// The most characters of a user's text that a message quotes.
pub const SHOWN: usize = 120;

/// User text as a message quotes it: whole up to [`SHOWN`] characters,
/// else its first [`SHOWN`], an ellipsis and its length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shown<'a>(pub &'a str);

impl fmt::Display for Shown<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0.char_indices().nth(SHOWN) {
            Some((cut, _)) => write!(
                f,
                "{}… ({} characters)",
                &self.0[..cut],
                self.0.chars().count()
            ),
            None => f.write_str(self.0),
        }
    }
}

/// [`Shown`] as a string.
pub fn shown(text: &str) -> String {
    Shown(text).to_string()
}

/// The line and column (from 1; the column in characters) of byte `at` of
/// `text` (clamped to its length, and back to a character boundary);
/// `text.len()` is just past its last character.
pub fn position_at(text: &str, at: usize) -> (u32, u32) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |n| n + 1);
    let column = before[start..].chars().count() + 1;
    let clip = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
    (clip(line), clip(column))
}
