//! The physics engines, built from the same [`crate::ArmModel`] as every
//! analytic model: the Rapier multibody (feature `rapier`, this module's
//! items) and MuJoCo (feature `mujoco`, module `mujoco`).

#[cfg(feature = "rapier")]
mod dynamics;
#[cfg(feature = "mujoco")]
pub mod mujoco;
#[cfg(feature = "rapier")]
mod rapier;

#[cfg(feature = "rapier")]
pub use dynamics::RapierDynamics;
#[cfg(feature = "rapier")]
pub use rapier::*;
