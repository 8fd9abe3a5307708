//! Why a URDF could not be read, and the crate's one length error. Every
//! message names the file and the joint, link or value at fault.

use thiserror::Error;

/// Where in a file an element starts, shown as `:line:column` after the
/// file's name; empty when the element was not found in the text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Place(pub Option<(u32, u32)>);

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some((line, column)) => write!(f, ":{line}:{column}"),
            None => Ok(()),
        }
    }
}

/// Why a URDF could not become an [`crate::model::ArmModel`].
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Io {
        /// The file.
        file: String,
        #[source]
        /// The underlying error.
        source: std::io::Error,
    },
    /// The text is not well-formed XML.
    #[error("{file}:{line}:{column}: malformed XML: {message}")]
    Xml {
        /// The file.
        file: String,
        /// Line (from 1).
        line: u32,
        /// Column (from 1).
        column: u32,
        /// What is wrong.
        message: String,
    },
    /// The XML is not a URDF that urdf-rs understands.
    #[error("{file}: not a valid URDF: {message}")]
    Urdf {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// Two links share a name.
    #[error("{file}{at}: link '{}' is defined twice", crate::quote::Shown(link))]
    DuplicateLink {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The link.
        link: String,
    },
    /// A joint names a link that does not exist.
    #[error(
        "{file}{at}: joint '{}' names {role} link '{}', which is not defined",
        crate::quote::Shown(joint),
        crate::quote::Shown(link)
    )]
    MissingLink {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The joint.
        joint: String,
        /// Its role (parent or child).
        role: &'static str,
        /// The link.
        link: String,
    },
    /// A link is the child of two joints.
    #[error(
        "{file}{at}: link '{}' is the child of several joints: {joints:?}",
        crate::quote::Shown(link)
    )]
    SeveralParents {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The link.
        link: String,
        /// The joints that claim it.
        joints: Vec<String>,
    },
    /// The joints form a loop.
    #[error(
        "{file}{at}: the joints form a cycle through link '{}'",
        crate::quote::Shown(link)
    )]
    Cycle {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The link.
        link: String,
    },
    /// More than one link has no parent.
    #[error("{file}: several root links (links that are no joint's child): {roots:?}")]
    SeveralRoots {
        /// The file.
        file: String,
        /// The root links found.
        roots: Vec<String>,
    },
    /// `--tip` names no link.
    #[error("{file}: no link named '{}' (--tip)", crate::quote::Shown(tip))]
    UnknownTip {
        /// The file.
        file: String,
        /// The tip link.
        tip: String,
    },
    /// A `--lock` names no joint.
    #[error("{file}: no joint named '{}' (--lock)", crate::quote::Shown(joint))]
    UnknownJoint {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
    },
    /// A `--lock` names a moving joint of the chain itself.
    #[error(
        "{file}: --lock names joint '{}', which moves on the chain to '{}'; only joints off the chain can be locked",
        crate::quote::Shown(joint),
        crate::quote::Shown(tip)
    )]
    LockOnChain {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// The tip link.
        tip: String,
    },
    /// The default tip rule found several leaves.
    #[error(
        "{file}: several leaf links end a chain of moving joints; they branch at link '{branch}': take it as the tip (--tip {branch}), and the moving joints below it, {below:?}, are locked at 0 (set each with --lock JOINT=VALUE); or choose one leaf with --tip: {candidates:?}"
    )]
    AmbiguousTip {
        /// The file.
        file: String,
        /// The candidates.
        candidates: Vec<String>,
        /// The deepest link every candidate's chain passes through (a wrist, a hand).
        branch: String,
        /// The moving joints below `branch`, document order.
        below: Vec<String>,
    },
    /// The robot has no link at all.
    #[error("{file}: the robot has no links (an empty <robot>): nothing to load")]
    NoLinks {
        /// The file.
        file: String,
    },
    /// No moving joint between the root and the tip.
    #[error(
        "{file}: no moving joint between the root and link '{}'",
        crate::quote::Shown(tip)
    )]
    NoMovingJoint {
        /// The file.
        file: String,
        /// The tip link.
        tip: String,
    },
    /// A joint axis of zero length.
    #[error(
        "{file}{at}: joint '{}' has a zero-length axis {axis:?}",
        crate::quote::Shown(joint)
    )]
    ZeroAxis {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: [f64; 3],
    },
    /// A moving link without positive mass.
    #[error(
        "{file}{at}: link '{}' has mass {} kg; a moving link needs a positive mass",
        crate::quote::Shown(link), crate::number::Num(*mass)
    )]
    BadMass {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The link.
        link: String,
        /// The mass (kg).
        mass: f64,
    },
    /// An inertia tensor that no rigid body has.
    #[error("{file}{at}: link '{}': inertia {reason}", crate::quote::Shown(link))]
    BadInertia {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The link.
        link: String,
        /// Why.
        reason: String,
    },
    /// A floating, planar or spherical joint where a 1-DoF joint is needed.
    #[error(
        "{file}{at}: joint '{}' is {kind}; only revolute, continuous, prismatic and fixed joints are supported",
        crate::quote::Shown(joint)
    )]
    UnsupportedJoint {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The joint.
        joint: String,
        /// The kind.
        kind: String,
    },
    /// A moving link with no `<inertial>`.
    #[error(
        "{file}{at}: link '{}' moves but has no <inertial> (allow a small default with --allow-missing-inertial)",
        crate::quote::Shown(link)
    )]
    MissingInertial {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The link.
        link: String,
    },
    /// Position limits in the wrong order.
    #[error(
        "{file}{at}: joint '{}' has lower limit {} above upper limit {}",
        crate::quote::Shown(joint), crate::number::Num(*lower), crate::number::Num(*upper)
    )]
    BadLimits {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The joint.
        joint: String,
        /// The lower limit.
        lower: f64,
        /// The upper limit.
        upper: f64,
    },
    /// Negative or non-finite damping or friction.
    #[error(
        "{file}{at}: joint '{}' has {what} {}; it must be finite and non-negative",
        crate::quote::Shown(joint), crate::number::Num(*value)
    )]
    BadDynamics {
        /// The file.
        file: String,
        /// Where in the file.
        at: Place,
        /// The joint.
        joint: String,
        /// What was checked.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An element of the URDF is malformed (found by our own pass before urdf-rs).
    #[error("{file}:{line}:{column}: {owner}: <{element}> {message}")]
    Element {
        /// The file.
        file: String,
        /// Line of the element (1-based).
        line: u32,
        /// Column of the element (1-based).
        column: u32,
        /// What holds the element: "link 'NAME'", "joint 'NAME'" or "`<robot>`".
        owner: String,
        /// The element's tag.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// The file still holds xacro macros or substitutions.
    #[error(
        "{file}:{line}:{column}: this is a xacro file; expand it with `xacro {file} > {expanded}` first (found {found})"
    )]
    Xacro {
        /// The file.
        file: String,
        /// Line of the first xacro trace.
        line: u32,
        /// Column of the first xacro trace.
        column: u32,
        /// The element or attribute that gave it away.
        found: String,
        /// The suggested output file name.
        expanded: String,
    },
    /// XML elements nested deeper than any URDF needs.
    #[error("{file}:{line}:{column}: XML elements are nested more than {limit} deep")]
    TooDeep {
        /// The file.
        file: String,
        /// Line of the first element beyond the limit.
        line: u32,
        /// Its column.
        column: u32,
        /// The deepest nesting accepted.
        limit: usize,
    },
    /// The file is larger than the reader accepts.
    #[error("{file}: the file has more than {limit} bytes ({size}); a URDF that large is refused")]
    TooLarge {
        /// The file.
        file: String,
        /// Its size in bytes (at least `limit + 1`).
        size: u64,
        /// The largest size read.
        limit: u64,
    },
    /// The path is a directory, a device or a pipe.
    #[error("{file}: not a regular file ({kind}); give the path of a URDF file")]
    NotAFile {
        /// The path.
        file: String,
        /// What it is instead.
        kind: String,
    },
    /// More moving joints on the chain than the models support.
    #[error(
        "{file}: the chain to '{}' has {count} moving joints; at most {limit} are supported (choose a nearer --tip)",
        crate::quote::Shown(tip)
    )]
    TooManyJoints {
        /// The file.
        file: String,
        /// The tip link.
        tip: String,
        /// Moving joints on the chain.
        count: usize,
        /// The most supported.
        limit: usize,
    },
    /// A `--lock` value that is NaN or infinite.
    #[error(
        "{file}: --lock {joint}={}: the position must be a finite number",
        crate::number::Num(*value)
    )]
    BadLock {
        /// The file.
        file: String,
        /// The locked joint.
        joint: String,
        /// The value given.
        value: f64,
    },
    /// A gravity vector with a NaN or infinite component.
    #[error("{file}: gravity {gravity:?} has a component that is not a finite number")]
    BadGravity {
        /// The file.
        file: String,
        /// The gravity given.
        gravity: [f64; 3],
    },
    /// Finite inputs whose combination overflowed (a pose or merged inertial).
    #[error("{file}: {what} is not finite: the URDF's numbers are too large to combine")]
    Overflow {
        /// The file.
        file: String,
        /// The quantity that overflowed, naming its joint or link.
        what: String,
    },
    /// An edit ([`crate::model::ArmModel::edit`]) that leaves no valid arm.
    #[error("{file}: the edited arm is not valid: {part}: {reason}")]
    BadEdit {
        /// The model's source.
        file: String,
        /// The joint, body or setting at fault (`joint 'j2'`, `body 'link3'`, `gravity`).
        part: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A joint vector of the wrong length.
    #[error(transparent)]
    WrongLength(#[from] WrongLength),
}

impl ModelError {
    /// The XML error `e` of `text`, read from `file`. roxmltree places an
    /// unexpected end of the text (a truncated file) and an unclosed root
    /// at 1:1; those are placed where the text ends, and say so.
    pub(crate) fn xml(file: &str, text: &str, e: &roxmltree::Error) -> Self {
        let ((line, column), message) = match e {
            roxmltree::Error::UnexpectedEndOfStream | roxmltree::Error::UnclosedRootNode => {
                let end = crate::quote::position_at(text, text.len());
                (
                    end,
                    format!("the file ends inside the document ({e}): is it cut short?"),
                )
            }
            _ => {
                let pos = e.pos();
                ((pos.row, pos.col), e.to_string())
            }
        };
        ModelError::Xml {
            file: file.to_string(),
            line,
            column,
            message,
        }
    }
}

/// A joint vector (or a matrix side) with the wrong number of entries: the one
/// length error of the crate, carried by every layer's error type.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("{what} has {got} values; the chain has {expected} moving joints")]
pub struct WrongLength {
    /// What was given (`q`, `--goal-q`, `the bias output`, …).
    pub what: String,
    /// The number of moving joints.
    pub expected: usize,
    /// The number given.
    pub got: usize,
}

/// Checks that `what` has one entry per moving joint.
pub fn check_len(what: &str, got: usize, expected: usize) -> Result<(), WrongLength> {
    if got == expected {
        Ok(())
    } else {
        Err(WrongLength {
            what: what.to_string(),
            expected,
            got,
        })
    }
}
