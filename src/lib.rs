//! # armcheck
//!
//! Are the dynamics of your arm right? armcheck reads a robot arm from URDF
//! into one validated [`ArmModel`], builds independent dynamics models of that
//! one description — the recursive algorithms (RNEA, CRBA, ABA), the textbook
//! Lagrange–Euler formulation, the Rapier physics engine, and for the paper's
//! arm its closed form and its equations as printed — drives them with the
//! same controller torques, and says with numbers where they agree and where a
//! derivation is wrong.
//!
//! Load an arm, build a model of it, ask for M(q):
//!
//! ```
//! # use armcheck::{ArmModel, LoadOptions, dynamics::{Dynamics, recursive::Recursive}, nalgebra::{DMatrix, DVector}};
//! let arm = ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "arm", &LoadOptions::default())?;
//! let (mut model, mut m) = (Recursive::new(&arm), DMatrix::zeros(arm.dof(), arm.dof()));
//! model.mass_matrix(&DVector::from_vec(vec![0.1, -0.4, 0.9]), &mut m)?;
//! # assert!((&m - m.transpose()).norm() < 1e-12 && m.cholesky().is_some()); // symmetric, positive definite
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Start with [`ArmModel`] (load a URDF) and the [`dynamics::Dynamics`] trait
//! (what every model answers):
//!
//! ```
//! use armcheck::dynamics::{Dynamics, recursive::Recursive};
//! use armcheck::{ArmModel, LoadOptions};
//! use nalgebra::{DMatrix, DVector};
//!
//! // `ArmModel::from_urdf_file("my_arm.urdf", …)` reads a file; here, the paper's arm.
//! let arm = ArmModel::from_urdf_str(armcheck::paper::ARM_URDF, "arm", &LoadOptions::default())?;
//! let mut model = Recursive::new(&arm);
//! let (q, qd, qdd) = (
//!     DVector::from_vec(vec![0.1, -0.4, 0.9]),
//!     DVector::zeros(arm.dof()),
//!     DVector::zeros(arm.dof()),
//! );
//! let mut tau = DVector::zeros(arm.dof());
//! model.inverse_dynamics(&q, &qd, &qdd, &mut tau)?; // RNEA: at rest, τ = G(q)
//! let mut m = DMatrix::zeros(arm.dof(), arm.dof());
//! model.mass_matrix(&q, &mut m)?; // CRBA
//! let mut qdd_back = DVector::zeros(arm.dof());
//! model.forward_dynamics(&q, &qd, &tau, &mut qdd_back)?; // ABA
//! assert!(qdd_back.norm() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! `examples/rnea.rs` is the same as a program; `examples/` has more.
//!
//! ## Layers
//!
//! Bottom up; a module imports only from the layers below it (a test,
//! `tests/layers.rs`, enforces it):
//!
//! | layer | module | holds |
//! |---|---|---|
//! | base | [`input`], [`number`], [`quote`], [`verdict`], [`rng`] | the one bounded reader of every file read (regular files only, never blocking); how numbers and quoted user text print; the verdict words; the seeded generator |
//! | spatial | [`spatial`] | 6D algebra (Featherstone's convention); depends on nothing else of the crate |
//! | model | [`model`] | URDF → [`ArmModel`]: validated, SI, immutable |
//! | kinematics | [`kinematics`] | chain FK, Jacobian, DH frames, numerical IK |
//! | dynamics | [`dynamics`] | the `Dynamics` trait; `recursive`, `lagrange_euler` |
//! | symbolic | [`symbolic`] | exact trig-polynomial algebra; derived M, C, G, regressor, base parameters |
//! | engine | [`engine`] | the Rapier multibody (and MuJoCo): models and plants |
//! | paper's arm | [`paper_arm`] | the paper's arm form, closed-form IK, closed-form and printed models |
//! | registry | [`registry`] | model names → `ModelBuilder`s, the lookup and its error, terms of several models |
//! | log | [`log`] | measured joint logs: CSV → uniform grid, zero-phase filter, differences; the log check |
//! | identify | [`identify`] | inertial parameters and friction from a measured torque log |
//! | control | [`control`] | the `Controller` trait and `State`; linearisation, CARE, LQR, PID |
//! | sim | [`sim`] | plants, integrators, the closed loop, trajectories, recorders |
//! | metrics | [`metrics`] | settling, overshoot, peak torque, effort, cost |
//! | scenario | [`scenario`] | point-to-point moves: plants × controllers, runs, metrics; what a run streams into (`StreamRuns`, implemented by `output`) |
//! | checks | [`crosscheck`], [`audit`], [`lint`], [`diff`] | the judgements |
//! | paper | [`paper`] | the paper's experiment, printed checks, trade-off |
//! | output | [`output`] | atomic files and staged folders, run CSVs, SVG figures, the reproduction report; `reproduce` and `simulate` in one call |
//! | view, survey | [`view`], [`survey`] | one self-contained HTML page of the arm (feature `lint`); a corpus of descriptions, each checked in a child process under a budget; shards, rows, the merged table (features `runs` and `lint`) |
//!
//! The `armcheck` binary (feature `cli`, on by default) sits on top: it parses
//! arguments and prints library values, one file per command in `src/cli/`.
//!
//! ## Features
//!
//! With `default-features = false` the crate is the model, spatial algebra,
//! kinematics, every dynamics model but the engines (and the registry of
//! them), symbolic, sim's analytic plant and loop, control, metrics, audit,
//! crosscheck's term comparison, diff and the paper's forms, on nalgebra,
//! roxmltree, urdf-rs, serde, serde_json, toml and thiserror. Features add:
//!
//! | feature | adds | on |
//! |---|---|---|
//! | `rapier` | the Rapier multibody: `engine`'s model and `sim::RapierPlant`, model `rapier` | rapier3d-f64 |
//! | `mujoco` | MuJoCo as a model and a plant | the MuJoCo C library |
//! | `rapier3d-urdf` | `diff --engine rapier3d-urdf` | rapier3d-urdf |
//! | `lint` | [`lint`] | parry3d-f64, mesh-loader, tempfile |
//! | `plot` | [`output`]: SVG figures (`output::plot`, `output::scatter`, `output::log_figure`) and atomic files | plotters, tempfile |
//! | `parallel` | audit items on all cores | rayon |
//! | `runs` | [`scenario`], crosscheck's closed loop, the paper's experiment, and in `output` the run CSVs, the gap figure and the report | `rapier`, `plot`, `parallel` |
//! | `cli` (default) | the `armcheck` binary | clap, `runs`, `lint` |

#![deny(missing_docs)]

pub mod rng;

mod par;

pub mod input;

pub mod number;

pub mod verdict;

pub mod quote;

pub mod spatial;

pub mod model;

pub mod kinematics;

pub mod dynamics;

pub mod symbolic;

pub mod identify;

pub mod engine;

pub mod paper_arm;

pub mod registry;

/// The registry's old name, kept for code written before it was renamed.
#[doc(hidden)]
pub use registry as models;

pub mod log;

pub mod control;

pub mod sim;

pub mod metrics;

#[cfg(feature = "runs")]
pub mod scenario;

pub mod audit;
pub mod crosscheck;
pub mod diff;
#[cfg(feature = "lint")]
pub mod lint;

pub mod paper;
/// One self-contained HTML page of the arm, its inertias, findings and motion.
#[cfg(feature = "lint")]
pub mod view;

#[cfg(feature = "plot")]
pub mod output;

#[cfg(all(feature = "runs", feature = "lint"))]
pub mod survey;

pub use model::{ArmModel, LoadOptions, ModelError};

/// The exit status of a program whose work is `result`: success, or the
/// error's message on stderr (its `Display`, where `fn main() -> Result`
/// would print the `Debug` struct) and status 1. The examples end with it:
///
/// ```no_run
/// fn run() -> Result<(), Box<dyn std::error::Error>> {
///     Err("no arm".into())
/// }
/// fn main() -> std::process::ExitCode {
///     armcheck::exit_status(run()) // prints "error: no arm", exits 1
/// }
/// ```
pub fn exit_status<E: std::fmt::Display>(result: Result<(), E>) -> std::process::ExitCode {
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The linear algebra of every public signature (`DVector`, `DMatrix`,
/// `Vector3`, …), re-exported so that a user's nalgebra is the crate's own.
pub use nalgebra;
