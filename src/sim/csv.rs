//! CSV output of a [`Trajectory`]: header `t,q1..qn,qd1..qdn,tau1..taun`.

use std::io::Write;
use std::path::Path;

use thiserror::Error;

use super::Trajectory;
use super::output::{OutputError, write_with};

/// Why a trajectory could not be written.
#[derive(Debug, Error)]
pub enum CsvError {
    /// The file could not be written or moved into place.
    #[error("cannot write the trajectory: {0}")]
    Output(#[from] OutputError),
}

impl Trajectory {
    /// Writes the samples as CSV, one row per sample, full `f64` precision,
    /// atomically ([`write_with`]): a failure never leaves a partial file.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), CsvError> {
        Ok(write_with(path.as_ref(), |out| self.write_rows(out))?)
    }

    fn write_rows(&self, out: &mut dyn Write) -> std::io::Result<()> {
        let n = self.q.first().map_or(0, |q| q.len());
        let mut header = vec!["t".to_string()];
        for prefix in ["q", "qd", "tau"] {
            header.extend((1..=n).map(|i| format!("{prefix}{i}")));
        }
        writeln!(out, "{}", header.join(","))?;
        for k in 0..self.len() {
            write!(out, "{}", self.t[k])?;
            for v in [&self.q[k], &self.qd[k], &self.tau[k]] {
                for x in v.iter() {
                    write!(out, ",{x}")?;
                }
            }
            writeln!(out)?;
        }
        Ok(())
    }
}
