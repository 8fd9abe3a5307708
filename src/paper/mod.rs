//! Everything specific to the paper (Saraf & Ponnalagu's 3-DoF spherical
//! articulated manipulator): the arm form and its DH table, the closed-form
//! inverse kinematics (3)–(12), the closed-form and as-printed dynamics models,
//! Table IV's experiment and the reproduction report.
//!
//! The layers below know nothing of the paper; this module builds on them.

pub mod closed_form;
#[cfg(feature = "runs")]
pub mod experiment;
pub mod ik;
pub mod printed;
#[cfg(feature = "runs")]
pub mod printed_checks;
#[cfg(feature = "runs")]
pub mod report;
pub mod spherical;
mod three_dof;
#[cfg(feature = "runs")]
pub mod tradeoff;

pub use closed_form::ClosedForm;
pub use ik::{
    Branch, PositionIk, PositionIkError, Reach, UnknownBranch, Unreachable, position_ik,
    spherical_ik, spherical_ik_all,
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

/// Gives `setup` its default LQR weights for `model`: the paper's (eqs
/// 42–43, as [`crate::scenario::MoveSetup::new`] sets them) on an arm of the
/// paper's form, which they were chosen for, and the arm's own
/// ([`crate::control::ArmWeights`]) on any other, where the paper's put the
/// poles anywhere (1.7e5 /s on the UR5's light wrist).
#[cfg(feature = "runs")]
pub fn default_weights(
    model: &crate::model::ArmModel,
    setup: &mut crate::scenario::MoveSetup,
) -> Result<(), crate::scenario::ScenarioError> {
    if SphericalArm::from_model(model).is_ok() {
        setup.weights = crate::control::LqrWeights::default_for(model.dof());
        setup.weight_rule = crate::scenario::WeightRule::Paper;
        Ok(())
    } else {
        setup.use_arm_weights(model)
    }
}
