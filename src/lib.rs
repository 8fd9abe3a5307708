//! armcheck: one URDF arm, several independent dynamics models, the same
//! controller torques on each, and numbers that say where they agree.

pub mod dynamics;
pub mod engine;
pub mod error;
pub mod kinematics;
pub mod model;
pub mod rng;
pub mod sim;

pub use error::ModelError;
pub use model::{ArmModel, LoadOptions};
