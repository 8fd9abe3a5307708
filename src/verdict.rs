//! The verdict of a check on one claim: it holds, holds only under a stated
//! condition, or is wrong. The audit gives one per equation item, the log
//! check one per joint; both spell it the same way in JSON.

use serde::Serialize;

/// The verdict on one claim (an equation item, a model on a joint's log).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Within the check's tolerance.
    Holds,
    /// Within tolerance only under a condition the report states (the
    /// audit: at this URDF's parameters only; the log check: with the
    /// fitted friction added).
    HoldsIf,
    /// Beyond tolerance.
    Wrong,
}

impl Verdict {
    /// The contract's word for it, as the JSON spells it.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::HoldsIf => "holds-if",
            Verdict::Wrong => "wrong",
        }
    }
}
