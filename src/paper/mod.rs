//! Everything specific to the paper (Saraf & Ponnalagu's 3-DoF spherical
//! articulated manipulator): its arm and models (from [`crate::paper_arm`],
//! re-exported here: the arm form and its DH table, the closed-form inverse
//! kinematics (3)–(12), the closed-form and as-printed dynamics models),
//! Table IV's experiment and the reproduction report.
//!
//! The layers below know nothing of the paper's experiment; this module
//! builds on them.

#[cfg(feature = "runs")]
pub mod experiment;
#[cfg(feature = "runs")]
pub mod printed_checks;
#[cfg(feature = "runs")]
pub mod report;
#[cfg(feature = "runs")]
pub mod reproduce;
#[cfg(feature = "runs")]
pub mod tradeoff;

pub use crate::paper_arm::*;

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
