//! The output layer: everything the runs and checks below write to files,
//! on top of every other layer (nothing below imports it): the runs' CSVs
//! ([`csv`], [`runs`]), the SVG figures ([`plot`], [`scatter`],
//! [`log_figure`], [`gap_figure`]), the reproduction report ([`report`]),
//! and two commands in one call each, for the CLI and the Python package:
//! `reproduce` ([`reproduce`]) and `simulate` ([`simulate`]).
//!
//! Its files are never half-written: one file at a time through a
//! temporary file persisted onto its name ([`write_atomic`]), and a set of
//! files staged in a temporary folder and moved into place only when the
//! whole set is written ([`OutputDir`]).

#[cfg(feature = "runs")]
pub mod csv;
#[cfg(feature = "runs")]
pub mod gap_figure;
pub mod log_figure;
pub mod plot;
#[cfg(feature = "runs")]
pub mod report;
#[cfg(feature = "runs")]
pub mod reproduce;
#[cfg(feature = "runs")]
pub mod runs;
pub mod scatter;
#[cfg(feature = "runs")]
pub mod simulate;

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
/// persisted onto `path` only when `fill` and the flush succeed. The
/// temporary file is removed on any failure, and on SIGINT, SIGTERM or
/// SIGHUP while it is being written (a thread of signal-hook removes it before the process ends).
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let error = OutputError::at(path);
    remove_unfinished_on_signals();
    let mut file = {
        let mut unfinished = live();
        // Not the temporary file's name: the file being written.
        let file = tempfile::NamedTempFile::new_in(parent_of(path)).map_err(|e| {
            OutputError::at(path)(std::io::Error::new(e.kind(), e.kind().to_string()))
        })?;
        unfinished.push(file.path().to_path_buf());
        file
    };
    let written = {
        let mut out = std::io::BufWriter::new(file.as_file_mut());
        fill(&mut out).and_then(|()| out.flush())
    };
    let mut unfinished = live();
    let temporary = file.path().to_path_buf();
    // Under the lock, so a signal's removal comes before or after, never
    // during: a failed persist drops (removes) the file here.
    let result = match written {
        Ok(()) => file.persist(path).map(|_| ()).map_err(|e| error(e.error)),
        Err(e) => Err(error(e)),
    };
    unfinished.retain(|p| *p != temporary);
    result
}

/// Writes `bytes` to `path` atomically (see [`write_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_with(path, |out| out.write_all(bytes))
}

/// Temporary files being written and staging folders of sets not yet
/// finished, removed by the signal handler.
static LIVE: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// On SIGINT, SIGTERM or SIGHUP, removes every unfinished temporary file and
/// staging folder and then ends the process as the signal would have.
/// Installed once, by the first [`write_with`] or [`OutputDir::new`]: a
/// thread waits for the signals (signal-hook), so the removal never runs
/// inside a signal handler; it takes the same lock as the final rename of
/// [`write_with`] and [`OutputDir::finish`], so a file or set being moved
/// into place is finished first.
fn remove_unfinished_on_signals() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
            return;
        };
        std::thread::spawn(move || {
            if let Some(signal) = signals.forever().next() {
                let unfinished = live();
                for path in unfinished.iter() {
                    if path.is_dir() {
                        let _ = std::fs::remove_dir_all(path);
                    } else {
                        let _ = std::fs::remove_file(path);
                    }
                }
                let _ = signal_hook::low_level::emulate_default_handler(signal);
                std::process::exit(128 + signal);
            }
        });
    });
}

/// The prefix of staging folders: `.armcheck-PID-` and a random tail.
const STAGING_PREFIX: &str = ".armcheck-";

/// Removes staging folders in `dir` left by armcheck runs that no longer
/// exist (a `kill -9`): named `.armcheck-PID-…` with no process PID.
fn remove_stale(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix(STAGING_PREFIX))
            .and_then(|rest| rest.split('-').next())
            .and_then(|pid| pid.parse::<i32>().ok())
        else {
            continue;
        };
        // SAFETY: kill with signal 0 sends nothing; it asks whether PID exists.
        let gone = pid > 0
            && unsafe { libc::kill(pid, 0) } == -1
            && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH);
        if gone && entry.file_type().is_ok_and(|t| t.is_dir()) {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

fn refused(path: &Path, why: String) -> OutputError {
    OutputError {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, why),
    }
}

/// Whether a folder (or a link to one) is at `path`: `false` when nothing
/// is; refused, with `need` said, when a file, a device or a dangling
/// symbolic link is (which the system reports only as "File exists" or
/// "Not a directory").
fn folder_at(path: &Path, need: &str) -> Result<bool, OutputError> {
    use std::io::ErrorKind;
    let meta = match std::fs::symlink_metadata(path) {
        // Not a directory: a part above is a file, which the caller's walk
        // up the path names.
        Err(e) if matches!(e.kind(), ErrorKind::NotFound | ErrorKind::NotADirectory) => {
            return Ok(false);
        }
        Err(e) => return Err(OutputError::at(path)(e)),
        Ok(meta) => meta,
    };
    let meta = if meta.file_type().is_symlink() {
        std::fs::metadata(path).map_err(|_| {
            let to = std::fs::read_link(path).unwrap_or_default();
            refused(
                path,
                format!(
                    "is a symbolic link to {}, which does not exist; {need}",
                    to.display()
                ),
            )
        })?
    } else {
        meta
    };
    if !meta.is_dir() {
        let kind = if meta.is_file() {
            "a file".to_string()
        } else {
            crate::input::FileKind::of(meta.file_type()).to_string()
        };
        return Err(refused(path, format!("is {kind}, not a folder; {need}")));
    }
    Ok(true)
}

/// Creates the folder `dir` and its parents, after checking the path: its
/// nearest part that exists must be a folder (else the error names that
/// part and what it is).
pub fn create_folder(dir: &Path) -> Result<(), OutputError> {
    for part in dir.ancestors().filter(|p| !p.as_os_str().is_empty()) {
        let need = if part == dir {
            "a folder is needed here".to_string()
        } else {
            format!("{} cannot be made inside it", dir.display())
        };
        if folder_at(part, &need)? {
            break;
        }
    }
    std::fs::create_dir_all(dir).map_err(OutputError::at(dir))
}

/// A set of output files staged in a temporary folder and moved into the
/// target folder by [`OutputDir::finish`]: staged inside the target when it
/// exists (so every move is a rename within one folder, also when the
/// target is a mount point), beside it when it does not (then the staging
/// folder is renamed into the target). After any failure or signal the
/// target holds exactly its previous files or the whole new set, and no
/// staging folder remains.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: tempfile::TempDir,
    /// The target existed: files are renamed into it one by one.
    into_existing: bool,
}

impl OutputDir {
    /// Stages output for `target`, a folder that may not exist yet. Refuses,
    /// before any work is done, a target that is a file, a device or a
    /// dangling symbolic link; removes stale staging folders of dead runs.
    pub fn new(target: &Path) -> Result<Self, OutputError> {
        let into_existing = folder_at(target, "--out takes a folder")?;
        let home = if into_existing {
            target.to_path_buf()
        } else {
            let parent = parent_of(target).to_path_buf();
            create_folder(&parent)?;
            parent
        };
        remove_stale(&home);
        remove_unfinished_on_signals();
        let mut staged = live();
        let staging = tempfile::Builder::new()
            .prefix(&format!("{STAGING_PREFIX}{}-", std::process::id()))
            .tempdir_in(&home)
            .map_err(|e| {
                OutputError::at(&home)(std::io::Error::new(e.kind(), e.kind().to_string()))
            })?;
        staged.push(staging.path().to_path_buf());
        Ok(OutputDir {
            target: target.to_path_buf(),
            staging,
            into_existing,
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
    /// the target did not exist; otherwise each file replaces its namesake,
    /// all or none (a namesake of another kind, such as a folder where a
    /// file goes, stops the move before anything changes; a failed rename
    /// puts the previous files back). Returns the final paths, sorted.
    pub fn finish(self) -> Result<Vec<PathBuf>, OutputError> {
        let mut staged = live();
        let result = self.move_into_place();
        let path = self.staging.path().to_path_buf();
        staged.retain(|p| *p != path);
        // Dropped now, the staging folder is removed with the previous files
        // (or, renamed onto the target, is no longer there).
        result
    }

    fn move_into_place(&self) -> Result<Vec<PathBuf>, OutputError> {
        let staging = self.staging.path();
        let mut names = Vec::new();
        for entry in std::fs::read_dir(staging).map_err(OutputError::at(staging))? {
            names.push(entry.map_err(OutputError::at(staging))?.file_name());
        }
        names.sort();
        let finals: Vec<PathBuf> = names.iter().map(|n| self.target.join(n)).collect();
        if !self.into_existing {
            std::fs::rename(staging, &self.target).map_err(OutputError::at(&self.target))?;
            return Ok(finals);
        }
        for (name, to) in names.iter().zip(&finals) {
            let new_dir = staging.join(name).is_dir();
            if let Ok(old) = std::fs::symlink_metadata(to)
                && old.is_dir() != new_dir
            {
                let what = if old.is_dir() { "a folder" } else { "a file" };
                return Err(refused(
                    to,
                    format!(
                        "is {what} where the new set has {}; nothing was replaced, the previous files are kept",
                        if new_dir { "a folder" } else { "a file" }
                    ),
                ));
            }
        }
        // The previous files go into a folder inside the staging folder
        // (removed with it), then the new ones into the target; on a failure
        // each step is undone in reverse.
        let old = staging.join(format!("{STAGING_PREFIX}previous"));
        std::fs::create_dir(&old).map_err(OutputError::at(staging))?;
        let mut saved = Vec::new();
        let mut placed = Vec::new();
        let mut step = || -> Result<(), OutputError> {
            for (name, to) in names.iter().zip(&finals) {
                if std::fs::symlink_metadata(to).is_ok() {
                    std::fs::rename(to, old.join(name)).map_err(OutputError::at(to))?;
                    saved.push((name, to));
                }
            }
            for (name, to) in names.iter().zip(&finals) {
                std::fs::rename(staging.join(name), to).map_err(OutputError::at(to))?;
                placed.push((name, to));
            }
            Ok(())
        };
        let moved = step();
        if moved.is_err() {
            for (name, to) in placed.iter().rev() {
                let _ = std::fs::rename(to, staging.join(name));
            }
            for (name, to) in saved.iter().rev() {
                let _ = std::fs::rename(old.join(name), to);
            }
        }
        moved.map(|()| finals)
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        let path = self.staging.path().to_path_buf();
        live().retain(|p| *p != path);
    }
}
