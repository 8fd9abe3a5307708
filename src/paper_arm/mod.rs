//! The paper's arm (Saraf & Ponnalagu's 3-DoF spherical articulated
//! manipulator) as models: the arm form and its DH table, the closed-form
//! inverse kinematics (3)–(12), the closed-form and as-printed dynamics
//! models, and the shipped URDF and printed equations.
//!
//! The registry names these models beside the general ones; the paper's
//! experiment and its report, which run them, are [`crate::paper`] (which
//! re-exports everything here under its own name).

pub mod closed_form;
pub mod ik;
pub mod printed;
pub mod spherical;
pub(crate) mod three_dof;

pub use closed_form::ClosedForm;
pub use ik::{
    Branch, PositionIk, PositionIkError, Reach, UnknownBranch, Unreachable, joints_at, position_ik,
    spherical_ik, spherical_ik_all, units_hint,
};
pub use printed::PaperPrinted;
pub use spherical::{NotSpherical, SphericalArm};
pub use three_dof::ThreeDof;

/// The paper's arm as shipped (`urdf/spherical_arm.urdf`), compiled in.
pub const ARM_URDF: &str = include_str!("../../urdf/spherical_arm.urdf");
/// The name reports give [`ARM_URDF`].
pub const ARM_URDF_NAME: &str = "urdf/spherical_arm.urdf";
/// The paper's printed equations (`equations/paper.toml`), compiled in.
pub const EQUATIONS: &str = include_str!("../../equations/paper.toml");
/// The name reports give [`EQUATIONS`].
pub const EQUATIONS_NAME: &str = "equations/paper.toml";
