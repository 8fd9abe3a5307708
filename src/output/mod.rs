//! The output layer: everything the runs and checks below write to files,
//! on top of every other layer (nothing below imports it).

#[cfg(feature = "runs")]
pub mod csv;
#[cfg(feature = "runs")]
pub mod gap_figure;
pub mod log_figure;
pub mod plot;
#[cfg(feature = "runs")]
pub mod report;
#[cfg(feature = "runs")]
pub mod runs;
pub mod scatter;
