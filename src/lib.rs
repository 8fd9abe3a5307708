//! armcheck: one URDF arm, several independent dynamics models, the same
//! controller torques on each, and numbers that say where they agree.

pub mod error;
pub mod model;

pub use error::ModelError;
pub use model::{ArmModel, LoadOptions};
pub mod dynamics;
pub mod sim;
