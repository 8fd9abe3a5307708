//! A corpus of robot descriptions, audited one description at a time: one
//! [`Row`] each (load, lint, crosscheck, MuJoCo's importer with the feature
//! `mujoco`, base parameters), one JSON line per row.
//!
//! - [`corpus`]: the descriptions under the given paths, in a stable order,
//!   and the shard `K/N` of it.
//! - [`survey_one`]: one description's row, in this process (a panic is
//!   caught at this boundary and becomes the row's failure).
//! - [`isolate`]: one description in a child process, under a wall-time
//!   budget and a memory cap (a hang cannot be interrupted in a thread), on
//!   a pool of workers, rows appended to the output as each finishes.
//! - [`merge`]: shards' rows joined (duplicates refused, gaps named) into a
//!   summary table (Markdown, HTML or JSON).
//!
//! # Example
//!
//! ```no_run
//! use armcheck::survey::{SurveyOptions, corpus, survey_one};
//! let found = corpus::discover(&["robots".into()])?;
//! let options = SurveyOptions::default();
//! for d in &found {
//!     let row = survey_one(d, &options);
//!     println!("{} {}", row.file, row.status);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::crosscheck::{self, TermOptions};
use crate::lint::{self, LintOptions};
use crate::model::{ModelError, UrdfDocument, UrdfRobot, read_bounded};
use crate::{ArmModel, LoadOptions};

pub mod corpus;
pub mod isolate;
pub mod merge;

pub use corpus::Description;

/// Why a survey (not one description: that is its row) could not go on.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SurveyError {
    /// A path to search, or a file of rows, could not be read.
    #[error("{}: {message}", path.display())]
    Read {
        /// The path.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// The output could not be written.
    #[error("{}: {message}", path.display())]
    Write {
        /// The output.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// A line of a rows file is not a row.
    #[error("{}:{line}: not a survey row: {message}", path.display())]
    BadRow {
        /// The file.
        path: PathBuf,
        /// The line, from 1.
        line: usize,
        /// Why.
        message: String,
    },
    /// Two searched paths hold descriptions of the same relative name.
    #[error("two descriptions are both '{file}': {} and {}; survey them separately", first.display(), second.display())]
    SameName {
        /// The relative name.
        file: String,
        /// The first found.
        first: PathBuf,
        /// The second.
        second: PathBuf,
    },
    /// `--shard` is not `K/N` with 1 ≤ K ≤ N.
    #[error("--shard '{0}': give K/N with 1 ≤ K ≤ N, e.g. 2/8")]
    Shard(String),
    /// `--budget` is not a positive number of seconds.
    #[error("--budget {0}: give a positive number of seconds")]
    Budget(f64),
    /// `--resume` found rows surveyed with other options or another armcheck.
    #[error("{}: the row of '{file}' was surveyed with other options or another armcheck version; resume with the same options, or survey into a new file", path.display())]
    Resume {
        /// The output.
        path: PathBuf,
        /// The first such row's file.
        file: String,
    },
    /// Merge: one description in two rows.
    #[error("'{file}' has two rows, in {} and {}: a shard was run twice or the shards overlap", first.display(), second.display())]
    Duplicate {
        /// The description.
        file: String,
        /// The first file holding it.
        first: PathBuf,
        /// The second.
        second: PathBuf,
    },
    /// Merge: rows of corpora of different sizes.
    #[error("the rows come from different corpora: '{}' is one of {} descriptions, '{}' one of {}", first.0, first.1, second.0, second.1)]
    Corpora {
        /// A row's file and its corpus's size.
        first: (String, usize),
        /// Another's.
        second: (String, usize),
    },
    /// Merge: an output format other than `.md`, `.html`, `.json`.
    #[error("{}: write the summary as .md, .html or .json", .0.display())]
    Format(PathBuf),
    /// The child process could not read its description or set its cap.
    #[error("survey child: {0}")]
    Child(String),
}

/// The default wall-time budget of one description, seconds: the slowest
/// description of example-robot-data (`tiago_no_hand.urdf`, whose
/// crosscheck stepped its closed loop at 10 µs and below for a damping
/// pole of 2.5e5 /s) took 102 s of wall time, 15 s of CPU, alone on the
/// shared 2-core machine at load 15; since the study steps over such a
/// pole (`crosscheck::convergence::StiffDamping`) it takes 0.4 s and the
/// slowest about 2 s. Three times the old worst leaves room for bigger
/// corpora and a busier machine, and a true hang costs five minutes of
/// one worker.
pub const DEFAULT_BUDGET: f64 = 300.0;

/// A test hook: when this environment variable names a description (its
/// `file`, relative to the searched path), that description's survey panics
/// right after its lint, so that a test can see a panic caught at the
/// boundary ([`survey_one`]) become the row's failure while the survey goes
/// on. It is read in every build (the tests drive the release binary, whose
/// children inherit the environment); unset, it does nothing.
pub const PANIC_HOOK: &str = "ARMCHECK_SURVEY_PANIC";

/// The default memory cap of one description's process, MiB (address space).
pub const DEFAULT_MEMORY_MIB: u64 = 4096;

/// What every description is surveyed with; recorded in each row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurveyOptions {
    /// Where `package://` meshes are found (lint).
    pub package_paths: Vec<PathBuf>,
    /// Wall-time budget of one description, seconds.
    pub budget: f64,
    /// Memory cap of one description's process, MiB.
    pub memory_mib: u64,
}

impl Default for SurveyOptions {
    fn default() -> Self {
        SurveyOptions {
            package_paths: Vec::new(),
            budget: DEFAULT_BUDGET,
            memory_mib: DEFAULT_MEMORY_MIB,
        }
    }
}

/// How a description's survey ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// Loaded, and every check ran (whatever its verdict).
    Ok,
    /// The description was refused: it does not load (the reason is the message).
    Refused,
    /// A check could not run (an engine error, a panic, the memory cap).
    Failed,
    /// The budget ran out; the process was killed.
    TimedOut,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Status::Ok => "ok",
            Status::Refused => "refused",
            Status::Failed => "failed",
            Status::TimedOut => "timed-out",
        })
    }
}

/// One check's outcome: a verdict word, and the check's own report (what
/// the command's `--json` prints) or why it did not run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// `clean`, `warnings`, `errors` (lint); `agrees`, `disagrees`
    /// (crosscheck, diff); `refused` (MuJoCo's importer refused the file);
    /// `counted` (base parameters); `failed`.
    pub verdict: String,
    /// Why it failed or was refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// The check's report.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub report: Option<Value>,
}

impl Check {
    fn done(verdict: &str, report: Value) -> Self {
        Check {
            verdict: verdict.to_string(),
            message: None,
            report: Some(report),
        }
    }

    fn not_run(verdict: &str, message: String) -> Self {
        Check {
            verdict: verdict.to_string(),
            message: Some(message),
            report: None,
        }
    }

    /// The check could not run.
    pub fn failed(&self) -> bool {
        self.verdict == "failed"
    }
}

/// The checks of one description, in the order they ran.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Checks {
    /// `armcheck lint`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lint: Option<Check>,
    /// `armcheck crosscheck` (terms and closed loop, default options).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crosscheck: Option<Check>,
    /// `armcheck diff --engine mujoco` (feature `mujoco`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diff_mujoco: Option<Check>,
    /// The base parameters of the inertial regressor: `count` and `names`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_parameters: Option<Check>,
}

impl Checks {
    /// The checks that ran, with their names.
    pub fn named(&self) -> impl Iterator<Item = (&'static str, &Check)> {
        [
            ("lint", &self.lint),
            ("crosscheck", &self.crosscheck),
            ("diff_mujoco", &self.diff_mujoco),
            ("base_parameters", &self.base_parameters),
        ]
        .into_iter()
        .filter_map(|(name, c)| c.as_ref().map(|c| (name, c)))
    }
}

/// One description's line of the survey.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// armcheck's version.
    pub armcheck: String,
    /// What the description was surveyed with.
    pub options: SurveyOptions,
    /// The description, relative to the path it was found under.
    pub file: String,
    /// The file as found.
    pub path: PathBuf,
    /// Its place in the whole corpus's order, from 0.
    pub index: usize,
    /// Descriptions in the whole corpus.
    pub total: usize,
    /// How it ended.
    pub status: Status,
    /// The refusal, failure or timeout.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// The chain as loaded (`info --json`), with `tips` (the leaves the
    /// default tip rule chose among) and `branch` (where they part).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub info: Option<Value>,
    /// The checks.
    pub checks: Checks,
    /// Wall time, seconds (the one value that differs between runs).
    pub seconds: f64,
}

impl Row {
    /// A row with no result yet: `status` and `message` say why.
    pub fn bare(d: &Description, options: &SurveyOptions, status: Status, message: String) -> Self {
        Row {
            armcheck: env!("CARGO_PKG_VERSION").to_string(),
            options: options.clone(),
            file: d.file.clone(),
            path: d.path.clone(),
            index: d.index,
            total: d.total,
            status,
            message: Some(message),
            info: None,
            checks: Checks::default(),
            seconds: 0.0,
        }
    }

    /// The row of a description whose budget ran out (its process killed).
    pub fn timed_out(d: &Description, options: &SurveyOptions, seconds: f64) -> Self {
        let mut row = Row::bare(
            d,
            options,
            Status::TimedOut,
            format!("over the budget of {} s: killed", options.budget),
        );
        row.seconds = seconds;
        row
    }

    /// The moving joints of the chain surveyed.
    pub fn dof(&self) -> Option<u64> {
        self.info.as_ref()?.get("dof")?.as_u64()
    }
}

/// The survey of one description, in this process; never panics (a panic
/// in a check is caught here and becomes the row's failure).
pub fn survey_one(d: &Description, options: &SurveyOptions) -> Row {
    let start = Instant::now();
    let mut row = Row::bare(d, options, Status::Ok, String::new());
    row.message = None;
    let outcome = catch_unwind(AssertUnwindSafe(|| checks(d, options, &mut row)));
    match outcome {
        Ok(Ok(())) => {}
        Ok(Err(refusal)) => {
            row.status = Status::Refused;
            row.message = Some(refusal);
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_string());
            row.status = Status::Failed;
            row.message = Some(format!("panic: {what}"));
        }
    }
    if row.status == Status::Ok
        && let Some((name, c)) = row.checks.named().find(|(_, c)| c.failed())
    {
        row.status = Status::Failed;
        row.message = Some(format!(
            "{name}: {}",
            c.message.as_deref().unwrap_or("failed")
        ));
    }
    row.seconds = start.elapsed().as_secs_f64();
    row
}

fn to_value<T: Serialize>(report: &T) -> Value {
    serde_json::to_value(report).unwrap_or_else(|e| json!({ "unserialisable": e.to_string() }))
}

/// Every check into `row`; `Err` is the refusal of the description.
fn checks(d: &Description, options: &SurveyOptions, row: &mut Row) -> Result<(), String> {
    let file = d.path.display().to_string();
    let text = read_bounded(&d.path, &file).map_err(|e| e.to_string())?;
    let doc = UrdfDocument::parse(&text, &file).map_err(|e| e.to_string())?;
    let lint_options = LintOptions {
        package_paths: options.package_paths.clone(),
        ..LintOptions::default()
    };
    let base = d.path.parent().unwrap_or(Path::new(""));
    row.checks.lint = Some(match lint::lint_document(&doc, base, &lint_options) {
        Ok(report) => {
            let s = report.summary;
            let verdict = if s.errors > 0 {
                "errors"
            } else if s.warnings > 0 {
                "warnings"
            } else {
                "clean"
            };
            Check::done(verdict, to_value(&report))
        }
        Err(e) => Check::not_run("failed", e.to_string()),
    });
    if std::env::var_os(PANIC_HOOK).is_some_and(|f| f == d.file.as_str()) {
        panic!("planted by {PANIC_HOOK} for '{}'", d.file);
    }
    let urdf = doc.robot().map_err(|e| e.to_string())?;
    let (model, load, tips) = load(&urdf).map_err(|e| e.to_string())?;
    let mut info = to_value(&crate::model::ArmSummary::new(&model));
    if let (Some(obj), Some((tips, branch))) = (info.as_object_mut(), tips) {
        obj.insert("tips".into(), json!(tips));
        obj.insert("branch".into(), json!(branch));
    }
    row.info = Some(info);
    let registry = default_registry();
    row.checks.crosscheck = Some(
        match crosscheck::crosscheck(&model, &registry, &TermOptions::default()) {
            Ok(r) => Check::done(if r.agree { "agrees" } else { "disagrees" }, to_value(&r)),
            Err(e) => Check::not_run("failed", e.to_string()),
        },
    );
    row.checks.diff_mujoco = diff_mujoco(&urdf, &model, &load);
    let names = crate::identify::base_parameter_names(&model);
    row.checks.base_parameters = Some(Check::done(
        "counted",
        json!({ "count": names.len(), "names": names }),
    ));
    Ok(())
}

/// The model by the default tip rule; when it finds several leaves (a
/// legged robot, a hand), the chain to the first of them, the others'
/// joints locked at 0, with the leaves and their branch point.
#[allow(clippy::type_complexity)]
fn load(
    urdf: &UrdfRobot,
) -> Result<(ArmModel, LoadOptions, Option<(Vec<String>, String)>), ModelError> {
    let options = LoadOptions::default();
    match ArmModel::from_urdf(urdf, &options) {
        Err(ModelError::AmbiguousTip {
            candidates, branch, ..
        }) => {
            let options = LoadOptions {
                tip: candidates.first().cloned(),
                ..LoadOptions::default()
            };
            let model = ArmModel::from_urdf(urdf, &options)?;
            Ok((model, options, Some((candidates, branch))))
        }
        other => other.map(|m| (m, options, None)),
    }
}

/// The registry the crosscheck compares, MuJoCo read with its default options (feature).
fn default_registry() -> Vec<crate::registry::ModelBuilder> {
    #[cfg(feature = "mujoco")]
    {
        crate::registry::with_mujoco(&crate::engine::mujoco::MujocoOptions::default())
    }
    #[cfg(not(feature = "mujoco"))]
    {
        crate::registry::ALL.to_vec()
    }
}

/// armcheck's reading against MuJoCo's importer, `diff --engine mujoco`'s defaults.
#[cfg(feature = "mujoco")]
fn diff_mujoco(urdf: &UrdfRobot, model: &ArmModel, load: &LoadOptions) -> Option<Check> {
    use crate::diff::{self, Described, NameMap, States};
    let states = States::sample(model, diff::DEFAULT_STATES, diff::DEFAULT_SEED);
    let map = NameMap(Vec::new());
    let options = crate::engine::mujoco::MujocoOptions::default();
    let report = diff::mujoco::read_mujoco(urdf, model, &options, &states).and_then(|b| {
        let a = Described {
            urdf,
            model,
            options: load,
        };
        diff::diff(&a, &b, &states, &map, diff::DEFAULT_TOL)
    });
    Some(match report {
        Ok(r) => Check::done(if r.agree { "agrees" } else { "disagrees" }, to_value(&r)),
        // MuJoCo's importer refusing what armcheck loads is a finding of the
        // comparison, not a failure to make it.
        Err(diff::DiffError::Mujoco(crate::engine::mujoco::MujocoError::Compile {
            message,
            ..
        })) => Check::not_run("refused", message),
        Err(e) => Check::not_run("failed", e.to_string()),
    })
}

/// Without the feature `mujoco` there is no importer to compare with.
#[cfg(not(feature = "mujoco"))]
fn diff_mujoco(_: &UrdfRobot, _: &ArmModel, _: &LoadOptions) -> Option<Check> {
    None
}
