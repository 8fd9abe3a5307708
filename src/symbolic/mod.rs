//! Exact symbolic algebra for rigid-body terms, and the closed forms of a
//! serial arm derived in it.
//!
//! - [`rational`]: exact rationals on `i128`, every operation checked;
//! - [`coef`]: coefficients, exact or floats with an error bound;
//! - [`poly`]: sparse polynomials in cᵢ, sᵢ, qᵢ (prismatic), q̇ᵢ, q̈ᵢ and
//!   named parameters, canonical modulo sᵢ² + cᵢ² = 1;
//! - [`print`](mod@print): the equations language and LaTeX, with angle sums and
//!   multiple angles recognised;
//! - [`params`], [`chain`]: the arm's quantities as symbols or exact numbers;
//! - [`derive`](mod@derive): M by the composite-rigid-body recursion, the Christoffel C,
//!   b = C q̇, G and the tool's forward kinematics;
//! - [`regressor`]: Y(q, q̇, q̈) with τ = Y π over the ten standard
//!   parameters of every body, by Newton–Euler over the ring;
//! - [`base`]: the base parameters, by the numerical rank of Y stacked
//!   over random states and exact rational combinations;
//! - [`report`]: `armcheck derive`'s output (JSON, TOML the audit reads,
//!   LaTeX, Markdown).
//!
//! ```
//! use armcheck::symbolic::poly::{Poly, VarKind, var};
//! let (c, s) = (Poly::var(var(VarKind::Cos, 0)), Poly::var(var(VarKind::Sin, 0)));
//! let one = c.mul(&c)?.add(&s.mul(&s)?)?;
//! assert_eq!(one, Poly::one());
//! # Ok::<(), armcheck::symbolic::poly::PolyError>(())
//! ```

pub mod base;
pub mod chain;
pub mod coef;
pub mod derive;
pub mod params;
pub mod poly;
pub mod print;
pub mod rational;
pub mod regressor;
pub mod regressor_report;
pub mod report;

use thiserror::Error;

pub use poly::PolyError;
pub use rational::Overflow;

/// Why a derivation failed.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SymbolicError {
    /// An exact coefficient outgrew 128 bits.
    #[error("{0}: keep more quantities symbolic (--symbols all), whose coefficients stay small")]
    Overflow(#[from] Overflow),
    /// A term outgrew the size bounds ([`poly::MAX_MONOMIALS`],
    /// [`poly::MAX_PRODUCT_PAIRS`], [`derive::MAX_HELD_MONOMIALS`], [`derive::MAX_HELD_BYTES`]).
    #[error(
        "{term}: {size}; derive fewer terms (--terms), a shorter chain (--tip) or with fewer symbols (--symbols none, or a subset such as mass)"
    )]
    TooLarge {
        /// The term being derived (empty until the derivation names it).
        term: String,
        /// The size reached and the bound passed.
        size: String,
    },
    /// A number of the arm is not finite.
    #[error("{what} is {value}, not a finite number")]
    NotFinite {
        /// Which quantity.
        what: String,
        /// Its value.
        value: f64,
    },
    /// A request that cannot be served (an unknown --symbols or --terms word).
    #[error("{0}")]
    Usage(String),
    /// The same, for one URDF.
    #[error("{file}: {source}")]
    In {
        /// The URDF.
        file: String,
        /// What went wrong.
        source: Box<SymbolicError>,
    },
}

impl From<PolyError> for SymbolicError {
    fn from(e: PolyError) -> Self {
        match e {
            PolyError::Overflow(o) => SymbolicError::Overflow(o),
            size => SymbolicError::TooLarge {
                term: String::new(),
                size: size.to_string(),
            },
        }
    }
}

impl SymbolicError {
    /// A size error not yet naming its term names `term`; any other error is returned as it is.
    pub fn in_term(self, term: impl FnOnce() -> String) -> Self {
        match self {
            SymbolicError::TooLarge { term: t, size } if t.is_empty() => {
                SymbolicError::TooLarge { term: term(), size }
            }
            other => other,
        }
    }
}
