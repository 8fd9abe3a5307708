//! Why a log could not be read; every error names the file, and where it
//! can the line (1 is the header), the column and the value.

use thiserror::Error;

use crate::model::ModelError;

/// Why a joint log was refused. Nothing is written when a log is refused.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LogError {
    /// The file could not be read (missing, not a file, too large, not UTF-8).
    #[error("{0}")]
    Read(#[source] ModelError),
    /// The path is a directory, a device or a pipe.
    #[error("{file}: not a regular file ({kind}); give the path of a CSV log")]
    NotAFile {
        /// The path.
        file: String,
        /// What it is instead.
        kind: String,
    },
    /// The file has no header line, or no data under it.
    #[error("{file}: {what}")]
    Empty {
        /// The log.
        file: String,
        /// What is missing.
        what: &'static str,
    },
    /// Two columns of the header have the same name.
    #[error("{file}: columns {first} and {second} are both called `{name}`")]
    DuplicateColumn {
        /// The log.
        file: String,
        /// The name.
        name: String,
        /// The first column (1-based).
        first: usize,
        /// The second column (1-based).
        second: usize,
    },
    /// A quantity the check needs has no column.
    #[error("{file}: no column for {what}: looked for {tried} (map one with --columns {key}=NAME)")]
    MissingColumn {
        /// The log.
        file: String,
        /// The quantity, e.g. "the position of joint 3 (panda_joint3)".
        what: String,
        /// The header names looked for.
        tried: String,
        /// Its key in `--columns`.
        key: String,
    },
    /// Two columns could each be the same quantity.
    #[error(
        "{file}: columns `{first}` and `{second}` both name {what}: map one with --columns {key}=NAME"
    )]
    AmbiguousColumn {
        /// The log.
        file: String,
        /// The quantity.
        what: String,
        /// One header name.
        first: String,
        /// The other.
        second: String,
        /// Its key in `--columns`.
        key: String,
    },
    /// Velocities are given for some joints but not all.
    #[error("{file}: velocities are logged for {found} but not for {missing}: give all or none")]
    PartialVelocities {
        /// The log.
        file: String,
        /// The joints with a velocity column.
        found: String,
        /// The joints without.
        missing: String,
    },
    /// A `--columns` entry is not KEY=NAME with a known key and a column of the log.
    #[error("{file}: --columns {key}={name}: {reason}")]
    BadMapping {
        /// The log.
        file: String,
        /// The key (`t`, `q3`, `qd3`, `tau3`).
        key: String,
        /// The header name it maps to.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The log has columns for joints the URDF's chain does not have.
    #[error(
        "{file}: column {column} `{name}` is for a joint the URDF's chain does not have; the chain has {dof} moving joints: {joints} (choose the chain with --tip, or map columns with --columns)"
    )]
    JointMismatch {
        /// The log.
        file: String,
        /// The column (1-based).
        column: usize,
        /// Its header name.
        name: String,
        /// Moving joints of the chain.
        dof: usize,
        /// Their names.
        joints: String,
    },
    /// A row has a different number of fields than the header.
    #[error("{file}: line {line} has {found} fields, the header {expected}")]
    RowLength {
        /// The log.
        file: String,
        /// The line (1 is the header).
        line: usize,
        /// Fields on the line.
        found: usize,
        /// Fields of the header.
        expected: usize,
    },
    /// A cell that is used is not a finite number (NaN, infinite, empty, text).
    #[error("{file}: line {line}, column `{column}`: '{text}' is not a finite number")]
    NotFinite {
        /// The log.
        file: String,
        /// The line (1 is the header).
        line: usize,
        /// The column's header name.
        column: String,
        /// The cell as written.
        text: String,
    },
    /// Time does not increase.
    #[error(
        "{file}: line {line}: time {time} s does not come after {previous} s on the line before"
    )]
    TimeNotIncreasing {
        /// The log.
        file: String,
        /// The line (1 is the header).
        line: usize,
        /// The time before.
        previous: f64,
        /// This line's time.
        time: f64,
    },
    /// A revolute position beyond ±2π in a log read as radians.
    #[error(
        "{file}: line {line}, column `{column}`: position {value} is beyond ±2π rad; is the log in degrees? (then pass --degrees)"
    )]
    LooksLikeDegrees {
        /// The log.
        file: String,
        /// The line (1 is the header).
        line: usize,
        /// The column's header name.
        column: String,
        /// The value.
        value: f64,
    },
    /// No stretch of the log is long enough for the filter and its trimmed edges.
    #[error(
        "{file}: the longest stretch without a gap has {samples} samples at {dt} s; the filter at {cutoff_hz} Hz trims {trim} at each end and needs at least {needed}"
    )]
    TooShort {
        /// The log.
        file: String,
        /// Samples of the longest stretch on the uniform grid.
        samples: usize,
        /// The grid step (s).
        dt: f64,
        /// The filter's cutoff (Hz).
        cutoff_hz: f64,
        /// Samples trimmed at each end.
        trim: usize,
        /// Samples needed.
        needed: usize,
    },
    /// An option is out of its range for this log.
    #[error("{file}: {option} = {value}: {reason}")]
    BadOption {
        /// The log.
        file: String,
        /// The option (`--cutoff`, `--max-gap`, `filter order`).
        option: &'static str,
        /// Its value.
        value: f64,
        /// Why it does not fit.
        reason: String,
    },
    /// The uniform grid would hold more samples than the reader allows.
    #[error("{file}: resampling at {dt} s would make {samples} samples, more than {limit}")]
    TooManySamples {
        /// The log.
        file: String,
        /// The grid step (s).
        dt: f64,
        /// Samples it would make.
        samples: usize,
        /// The most allowed.
        limit: usize,
    },
}
