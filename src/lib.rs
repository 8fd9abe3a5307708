//! armcheck: one URDF arm, several independent dynamics models, the same
//! controller torques on each, and numbers that say where they agree.

pub mod audit;
pub mod crosscheck;
pub mod dh;
pub mod dynamics;
pub mod engine;
pub mod error;
pub mod kinematics;
pub mod model;
pub mod rng;
pub mod sim;
pub mod spherical;
pub mod summary;

pub use error::ModelError;
pub use model::{ArmModel, LoadOptions};
