//! CSV output of a [`Trajectory`]: header `t,q1..qn,qd1..qdn,tau1..taun`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::Trajectory;

/// Why a trajectory could not be written.
#[derive(Debug, Error)]
pub enum CsvError {
    /// The file could not be written or renamed into place.
    #[error("{file}: cannot write the trajectory: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
}

impl Trajectory {
    /// Writes the samples as CSV, one row per sample, full `f64` precision.
    ///
    /// The text goes to `PATH.tmp` first and is renamed to `path` only when
    /// complete, so a failure never leaves a partial file at `path`.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), CsvError> {
        let path = path.as_ref();
        let mut tmp = PathBuf::from(path);
        tmp.as_mut_os_string().push(".tmp");
        let io = |file: &Path| {
            let file = file.display().to_string();
            move |source| CsvError::Io { file, source }
        };
        let result = File::create(&tmp).and_then(|file| {
            let mut out = BufWriter::new(file);
            self.write_rows(&mut out)?;
            out.into_inner()
                .map_err(std::io::IntoInnerError::into_error)?
                .sync_all()
        });
        if let Err(e) = result {
            let _ = std::fs::remove_file(&tmp);
            return Err(io(&tmp)(e));
        }
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io(path)(e)
        })
    }

    fn write_rows(&self, out: &mut impl Write) -> std::io::Result<()> {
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
