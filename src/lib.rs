//! armcheck: one URDF arm, several independent dynamics models, the same
//! controller torques on each, and numbers that say where they agree.

pub mod audit;
pub mod control;
pub mod crosscheck;
pub mod dh;
pub mod dynamics;
pub mod engine;
pub mod error;
pub mod experiment;
pub mod kinematics;
pub mod metrics;
pub mod model;
pub mod plot;
pub mod report;
pub mod rng;
pub mod sim;
pub mod spatial;
pub mod spherical;
pub mod summary;
pub mod symbolic;

pub use error::ModelError;
pub use model::{ArmModel, LoadOptions};
