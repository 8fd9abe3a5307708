//! Output files that are never half-written: one file at a time through a
//! temporary file persisted onto its name ([`write_atomic`]), and a set of
//! files staged in a temporary folder and moved into place only when the
//! whole set is written ([`OutputDir`]).

use std::io::Write;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// Why an output file or folder could not be written.
#[derive(Debug, Error)]
#[error("{}: {source}", path.display())]
pub struct OutputError {
    /// The file or folder.
    pub path: PathBuf,
    /// What the system said.
    #[source]
    pub source: std::io::Error,
}

impl OutputError {
    fn at(path: &Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |source| OutputError {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// The folder a path's file goes in (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes what `fill` writes to `path`: into a temporary file beside it,
/// persisted onto `path` only when `fill` and the flush succeed.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let error = OutputError::at(path);
    let mut file = match tempfile::NamedTempFile::new_in(parent_of(path)) {
        Ok(f) => f,
        Err(e) => return Err(error(e)),
    };
    let written = {
        let mut out = std::io::BufWriter::new(file.as_file_mut());
        fill(&mut out).and_then(|()| out.flush())
    };
    match written {
        Ok(()) => file.persist(path).map(|_| ()).map_err(|e| error(e.error)),
        Err(e) => Err(error(e)),
    }
}

/// Writes `bytes` to `path` atomically (see [`write_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_with(path, |out| out.write_all(bytes))
}

/// A set of output files staged in a temporary folder beside the target
/// folder and moved into it by [`OutputDir::finish`]. Dropped unfinished (a
/// failed run), the staging folder and everything in it is removed, and the
/// target is left as it was.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: tempfile::TempDir,
}

impl OutputDir {
    /// Stages output for `target`, a folder that may not exist yet. Refuses a
    /// target that exists and is not a folder, before any work is done.
    pub fn new(target: &Path) -> Result<Self, OutputError> {
        if target.exists() && !target.is_dir() {
            return Err(OutputError {
                path: target.to_path_buf(),
                source: std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    "exists and is not a folder; --out takes a folder",
                ),
            });
        }
        let parent = parent_of(target);
        std::fs::create_dir_all(parent).map_err(OutputError::at(parent))?;
        let staging = tempfile::Builder::new()
            .prefix(".armcheck-")
            .tempdir_in(parent)
            .map_err(OutputError::at(parent))?;
        Ok(OutputDir {
            target: target.to_path_buf(),
            staging,
        })
    }

    /// The staging folder, where the set's files are written.
    pub fn staging(&self) -> &Path {
        self.staging.path()
    }

    /// Where to write the file `name` of the set (in the staging folder).
    pub fn file(&self, name: &str) -> PathBuf {
        self.staging.path().join(name)
    }

    /// The final path of the file `name`, once the set is finished.
    pub fn final_path(&self, name: &str) -> PathBuf {
        self.target.join(name)
    }

    /// Moves the set into place: the staging folder becomes the target when
    /// the target does not exist; otherwise each file is renamed into it.
    /// Returns the final paths, sorted.
    pub fn finish(self) -> Result<Vec<PathBuf>, OutputError> {
        let OutputDir { target, staging } = self;
        let staging_path = staging.path().to_path_buf();
        let staging_dir = staging;
        let staging = staging_path.as_path();
        let mut names = Vec::new();
        for entry in std::fs::read_dir(staging).map_err(OutputError::at(staging))? {
            names.push(entry.map_err(OutputError::at(staging))?.file_name());
        }
        names.sort();
        if target.exists() {
            for name in &names {
                let to = target.join(name);
                std::fs::rename(staging.join(name), &to).map_err(OutputError::at(&to))?;
            }
        } else {
            let kept = staging_dir.keep();
            std::fs::rename(&kept, &target).map_err(OutputError::at(&target))?;
        }
        Ok(names.iter().map(|n| target.join(n)).collect())
    }
}
