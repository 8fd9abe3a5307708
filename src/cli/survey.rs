//! `armcheck survey`: arguments only; the survey is [`armcheck::survey`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};

use armcheck::survey::corpus::{Shard, discover};
use armcheck::survey::isolate::{self, Child, Plan};
use armcheck::survey::{self, SurveyOptions, merge};

use super::Failure;
use super::args::positive;
use super::print::say;

/// Arguments of `survey`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub(crate) struct SurveyArgs {
    #[command(subcommand)]
    merge: Option<SurveyCommand>,
    /// Files or folders (searched recursively for .urdf files).
    #[arg(required = true)]
    paths: Vec<PathBuf>,
    /// The rows, one JSON line per description, appended as each finishes.
    #[arg(short = 'o', long = "out", value_name = "FILE.jsonl", required = true)]
    out: Option<PathBuf>,
    /// Where package:// meshes are found (repeatable; then ROS_PACKAGE_PATH).
    #[arg(long = "package-path", value_name = "DIR")]
    package_paths: Vec<PathBuf>,
    /// Wall-time budget of one description, seconds; over it, its process is killed and its row says timed-out.
    #[arg(long, default_value_t = survey::DEFAULT_BUDGET, value_parser = positive)]
    budget: f64,
    /// Memory cap of one description's process (address space), MiB.
    #[arg(long = "memory", value_name = "MIB", default_value_t = survey::DEFAULT_MEMORY_MIB)]
    memory_mib: u64,
    /// Survey only shard K of N: every N-th description of the sorted corpus from the K-th (1 ≤ K ≤ N).
    #[arg(long, value_name = "K/N", default_value = "1/1")]
    shard: Shard,
    /// Keep the rows already in the output and survey only the descriptions it lacks.
    #[arg(long)]
    resume: bool,
    /// Descriptions surveyed at once (default: the cores).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Print one JSON document on stdout (what was surveyed) instead of a line.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Subcommand)]
enum SurveyCommand {
    /// Join shards' rows into a summary table: .md, .html or .json.
    Merge(MergeArgs),
}

/// Arguments of `survey merge`.
#[derive(Args)]
struct MergeArgs {
    /// The shards' rows.
    #[arg(required = true)]
    rows: Vec<PathBuf>,
    /// The summary: FILE.md, FILE.html or FILE.json.
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    out: PathBuf,
}

/// Arguments of the hidden `survey-one`, the child process of one description.
#[derive(Args)]
pub(crate) struct SurveyOneArgs {
    /// The description (JSON).
    description: String,
    /// The options (JSON).
    options: String,
}

/// The subcommand a survey re-runs this program with, one description a child.
pub(crate) const CHILD_COMMAND: &str = "survey-one";

/// Runs `survey` or `survey merge`.
pub(crate) fn run(args: &SurveyArgs) -> Result<ExitCode, Failure> {
    if let Some(SurveyCommand::Merge(m)) = &args.merge {
        let rows = merge::merge_rows(&m.rows)?;
        let summary = merge::summarise(&rows);
        let text = merge::render(&summary, &m.out)?;
        armcheck::output::write_atomic(&m.out, text.as_bytes())?;
        if !summary.gaps.is_empty() {
            eprintln!(
                "armcheck: warning: {} of {} descriptions have no row (listed in {})",
                summary.gaps.len(),
                summary.total,
                m.out.display()
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let Some(out) = &args.out else {
        return Err("give the rows' file with -o FILE.jsonl".into());
    };
    let corpus = discover(&args.paths)?;
    let options = SurveyOptions {
        package_paths: armcheck::lint::package_search_path(&args.package_paths),
        budget: args.budget,
        memory_mib: args.memory_mib,
    };
    let plan = Plan {
        shard: args.shard,
        jobs: args
            .jobs
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
        resume: args.resume,
    };
    let child = Child {
        program: std::env::current_exe()?,
        args: vec![CHILD_COMMAND.into()],
    };
    let count = std::sync::atomic::AtomicUsize::new(0);
    let ran = isolate::survey(&corpus, &options, &plan, &child, out, |row| {
        let k = count.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        eprintln!(
            "[{k}] {} {} {:.1} s{}",
            row.file,
            row.status,
            row.seconds,
            row.message
                .as_deref()
                .map(|m| format!(": {}", m.lines().next().unwrap_or("")))
                .unwrap_or_default()
        );
    })?;
    if args.json {
        say(&(serde_json::to_string_pretty(&serde_json::json!({
            "out": out,
            "corpus": corpus.len(),
            "shard": args.shard.to_string(),
            "in_shard": ran.in_shard,
            "skipped": ran.skipped,
            "surveyed": ran.surveyed,
        }))? + "\n"))?;
    } else {
        say(&format!(
            "shard {} of {} descriptions: {} surveyed, {} already in {}\n",
            args.shard,
            corpus.len(),
            ran.surveyed,
            ran.skipped,
            out.display()
        ))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs the hidden `survey-one`: one description's row on stdout.
pub(crate) fn run_one(args: &SurveyOneArgs) -> Result<ExitCode, Failure> {
    let row = isolate::child_row(&args.description, &args.options)?;
    say(&(serde_json::to_string(&row)? + "\n"))?;
    Ok(ExitCode::SUCCESS)
}
