//! The commands whose arguments and printing live in a file of their own.

pub mod derive;
pub mod diff;
pub mod excite;
pub mod identify;
pub mod lint;
pub mod log;
pub mod log_check;
pub mod mujoco;
pub mod progress;
