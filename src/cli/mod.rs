//! The commands, one file each: its clap `Args` struct, its `run`, and its
//! printing. The files without a command hold what several commands share:
//! [`args`] (the arm, `--json`, joint vectors, the LQR design, value
//! parsers), [`print`] (standard output and errors), [`log`], [`mujoco`]
//! and [`progress`].

pub mod args;
pub mod audit;
pub mod completions;
pub mod crosscheck;
pub mod derive;
pub mod diff;
pub mod dynamics;
pub mod excite;
pub mod fk;
pub mod identify;
pub mod ik;
pub mod info;
pub mod lint;
pub mod log;
pub mod log_check;
pub mod lqr;
pub mod mujoco;
pub mod print;
pub mod progress;
pub mod reproduce;
pub mod simulate;
pub mod survey;
pub mod view;

/// The error of a command: printed as `armcheck: error: …`, status 1.
pub(crate) type Failure = Box<dyn std::error::Error>;
