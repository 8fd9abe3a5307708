//! Each description in a child process of its own: a hang cannot be
//! interrupted inside a thread, but a process can be killed at the budget,
//! and a memory cap (`RLIMIT_AS`) set in the child bounds what one
//! description can take without touching the others. The child is the
//! current program re-run with a hidden subcommand ([`Child`]); it calls
//! [`child_row`] and prints the row. Rows are appended to the output, one
//! `write` of one whole line each, as each finishes, by a pool of workers.

use std::collections::BTreeSet;
use std::ffi::OsString;
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::corpus::{Description, Shard};
use super::{Row, Status, SurveyError, SurveyOptions, survey_one};

/// How to start a child that surveys one description: `program args…
/// DESCRIPTION_JSON OPTIONS_JSON`, which must print [`child_row`]'s row as
/// one JSON line.
#[derive(Debug, Clone)]
pub struct Child {
    /// The program (the CLI: itself, `std::env::current_exe()`).
    pub program: PathBuf,
    /// Its arguments before the two JSON documents (the CLI: its hidden subcommand).
    pub args: Vec<OsString>,
}

/// How often a running child is looked at.
const POLL: Duration = Duration::from_millis(10);

/// The last bytes of a child's standard error kept for its row's message.
const STDERR_TAIL: usize = 2000;

/// The row of the description `description` (JSON of [`Description`]) with
/// `options` (JSON of [`SurveyOptions`]), in the child: the memory cap set
/// first, then [`survey_one`].
pub fn child_row(description: &str, options: &str) -> Result<Row, SurveyError> {
    let d: Description = serde_json::from_str(description)
        .map_err(|e| SurveyError::Child(format!("description: {e}")))?;
    let options: SurveyOptions =
        serde_json::from_str(options).map_err(|e| SurveyError::Child(format!("options: {e}")))?;
    cap_memory(options.memory_mib)?;
    let mut row = survey_one(&d, &options);
    if let (Status::Failed, Some(m)) = (row.status, &mut row.message)
        && m.starts_with("panic:")
    {
        // Under the cap a failed allocation aborts, a thread that cannot start panics.
        m.push_str(&format!(
            " (under the memory cap of {} MiB: a thread that cannot start panics)",
            options.memory_mib
        ));
    }
    Ok(row)
}

/// Caps this process's address space at `mib` MiB.
fn cap_memory(mib: u64) -> Result<(), SurveyError> {
    let bytes = mib.saturating_mul(1 << 20) as libc::rlim_t;
    let limit = libc::rlimit {
        rlim_cur: bytes,
        rlim_max: bytes,
    };
    // SAFETY: setrlimit reads the struct we pass; it changes only this process's limit.
    if unsafe { libc::setrlimit(libc::RLIMIT_AS, &limit) } != 0 {
        return Err(SurveyError::Child(format!(
            "setrlimit(RLIMIT_AS, {mib} MiB): {}",
            std::io::Error::last_os_error()
        )));
    }
    Ok(())
}

/// One description surveyed in a child process under `options`' budget:
/// the child's row, or a row saying it timed out (killed) or died.
pub fn run_isolated(child: &Child, d: &Description, options: &SurveyOptions) -> Row {
    let start = Instant::now();
    let failed = |status, message: String| {
        let mut row = Row::bare(d, options, status, message);
        row.seconds = start.elapsed().as_secs_f64();
        row
    };
    let (Ok(description), Ok(opts)) = (serde_json::to_string(d), serde_json::to_string(options))
    else {
        return failed(Status::Failed, "unserialisable description".to_string());
    };
    let spawned = Command::new(&child.program)
        .args(&child.args)
        .arg(description)
        .arg(opts)
        // The pool is the parallelism: one thread per child.
        .env("RAYON_NUM_THREADS", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let mut process = match spawned {
        Ok(p) => p,
        Err(e) => {
            return failed(
                Status::Failed,
                format!("could not start {}: {e}", child.program.display()),
            );
        }
    };
    let reader = |pipe: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(mut p) = pipe {
                let _ = p.read_to_end(&mut bytes);
            }
            bytes
        })
    };
    let stdout = reader(process.stdout.take().map(|p| Box::new(p) as _));
    let stderr = reader(process.stderr.take().map(|p| Box::new(p) as _));
    let budget = Duration::from_secs_f64(options.budget);
    let status = loop {
        match process.try_wait() {
            Ok(Some(status)) => break Some(status),
            Ok(None) if start.elapsed() >= budget => {
                let _ = process.kill();
                let _ = process.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(POLL),
            Err(e) => {
                let _ = process.kill();
                return failed(Status::Failed, format!("waiting for the child: {e}"));
            }
        }
    };
    let out = stdout.join().unwrap_or_default();
    let err = stderr.join().unwrap_or_default();
    let Some(status) = status else {
        return Row::timed_out(d, options, start.elapsed().as_secs_f64());
    };
    let text = String::from_utf8_lossy(&out);
    match serde_json::from_str::<Row>(text.trim()) {
        Ok(mut row) if status.success() => {
            row.seconds = start.elapsed().as_secs_f64();
            row
        }
        _ => {
            let err = String::from_utf8_lossy(&err);
            let tail: String = {
                let t = err.trim();
                let cut = t.len().saturating_sub(STDERR_TAIL);
                let cut = (cut..=t.len())
                    .find(|&i| t.is_char_boundary(i))
                    .unwrap_or(0);
                t[cut..].to_string()
            };
            let how = {
                use std::os::unix::process::ExitStatusExt;
                match (status.code(), status.signal()) {
                    (_, Some(libc::SIGABRT)) | (_, Some(libc::SIGSEGV)) => format!(
                        "the process was aborted (signal {}; an allocation over the memory cap of {} MiB aborts)",
                        status.signal().unwrap_or(0),
                        options.memory_mib
                    ),
                    (_, Some(signal)) => format!("the process was killed by signal {signal}"),
                    (Some(code), None) => format!("the process exited with status {code}"),
                    (None, None) => "the process ended without a status".to_string(),
                }
            };
            failed(
                Status::Failed,
                if tail.is_empty() {
                    how
                } else {
                    format!("{how}: {tail}")
                },
            )
        }
    }
}

/// How a survey runs: which shard, how many workers, whether to resume.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The slice of the corpus this run surveys.
    pub shard: Shard,
    /// Workers (children running at once).
    pub jobs: usize,
    /// Keep the output's rows and survey only the descriptions it lacks.
    pub resume: bool,
}

/// What a survey run did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Ran {
    /// Descriptions in the shard.
    pub in_shard: usize,
    /// Of those, already in the output (`--resume`).
    pub skipped: usize,
    /// Surveyed now.
    pub surveyed: usize,
}

/// The rows of a JSONL file of rows, with their line numbers (from 1).
pub fn read_rows(path: &Path) -> Result<Vec<Row>, SurveyError> {
    let text = std::fs::read_to_string(path).map_err(|e| SurveyError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, l)| {
            serde_json::from_str(l).map_err(|e| SurveyError::BadRow {
                path: path.to_path_buf(),
                line: k + 1,
                message: e.to_string(),
            })
        })
        .collect()
}

/// The output opened for appending: emptied, or with `resume` kept (a
/// last line cut short by a killed run is dropped) and its files returned.
fn open_output(
    output: &Path,
    resume: bool,
    options: &SurveyOptions,
) -> Result<(File, BTreeSet<String>), SurveyError> {
    let io = |e: std::io::Error| SurveyError::Write {
        path: output.to_path_buf(),
        message: e.to_string(),
    };
    let mut done = BTreeSet::new();
    if resume && output.exists() {
        let text = std::fs::read(output).map_err(io)?;
        let whole = text.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
        if whole < text.len() {
            let f = OpenOptions::new().write(true).open(output).map_err(io)?;
            f.set_len(whole as u64).map_err(io)?;
        }
        for row in read_rows(output)? {
            if row.options != *options || row.armcheck != env!("CARGO_PKG_VERSION") {
                return Err(SurveyError::Resume {
                    path: output.to_path_buf(),
                    file: row.file,
                });
            }
            done.insert(row.file);
        }
    }
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .truncate(false)
        .open(output)
        .map_err(io)?;
    if !resume {
        file.set_len(0).map_err(io)?;
    }
    Ok((file, done))
}

/// Surveys `plan.shard` of `corpus` with `options`, each description in a
/// child process, `plan.jobs` at a time, appending each row to `output` as
/// it finishes; `each` sees every row.
pub fn survey(
    corpus: &[Description],
    options: &SurveyOptions,
    plan: &Plan,
    child: &Child,
    output: &Path,
    each: impl Fn(&Row) + Sync,
) -> Result<Ran, SurveyError> {
    if !(options.budget > 0.0 && options.budget.is_finite()) {
        return Err(SurveyError::Budget(options.budget));
    }
    let (file, done) = open_output(output, plan.resume, options)?;
    let shard: Vec<&Description> = corpus
        .iter()
        .filter(|d| plan.shard.holds(d.index))
        .collect();
    let todo: Vec<&Description> = shard
        .iter()
        .copied()
        .filter(|d| !done.contains(&d.file))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.jobs.max(1))
        .build()
        .map_err(|e| SurveyError::Child(format!("worker pool: {e}")))?;
    let file = Mutex::new(file);
    let written: Result<(), SurveyError> = pool.install(|| {
        todo.par_iter().with_max_len(1).try_for_each(|d| {
            let row = run_isolated(child, d, options);
            let mut line = serde_json::to_string(&row).map_err(|e| SurveyError::Write {
                path: output.to_path_buf(),
                message: e.to_string(),
            })?;
            line.push('\n');
            {
                let mut f = file.lock().unwrap_or_else(|p| p.into_inner());
                f.write_all(line.as_bytes())
                    .map_err(|e| SurveyError::Write {
                        path: output.to_path_buf(),
                        message: e.to_string(),
                    })?;
            }
            each(&row);
            Ok(())
        })
    });
    written?;
    Ok(Ran {
        in_shard: shard.len(),
        skipped: shard.len() - todo.len(),
        surveyed: todo.len(),
    })
}
